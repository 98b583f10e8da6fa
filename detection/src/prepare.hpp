// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Steps 1-2's per-pixel pass: check every pixel's values, mark the usable returns, and write the 8-bit
// range image with its seam pad. Internal to the detector.
#include <manhole/detection/export.hpp>
#include <manhole/sensor/frame.hpp>

#include <cstddef>
#include <cstdint>
#include <string>

namespace manhole::detection::detail {

/// Which vector width the per-pixel pass uses: `automatic` = eight lanes where the processor has them
/// (x86-64 with AVX2), else four (SSE2, NEON); `baseline` = four everywhere. The result is the same.
enum class PassWidth { automatic, baseline };
/// Whether `automatic` has a wider pass than `baseline` on this processor.
[[nodiscard]] MANHOLE_DETECTION_EXPORT bool prepare_has_wide_pass() noexcept;

/// Outcome of prepare_pixels: the usable-return count, or the first bad pixel's description.
struct Prepared {
  int usable = 0;       ///< Valid, finite, positive-range, unmasked returns.
  std::string problem;  ///< Empty when every pixel is well formed; else the first offending pixel.
};

/// One pass over the frame (sizes already checked by the caller): `usable[i]` = 1 for a valid return
/// that is not masked, and row r of the 8-bit image (`image`, `image_step` bytes per row, `cols + pad`
/// wide) = lut[range · lut_scale] (the last range entry for ranges beyond it), 255 where there is no
/// usable return (the table's last entry, `lut[lut_size - 1]`, must be 255); columns cols .. cols + pad - 1 repeat columns 0 .. pad - 1. A valid flag other than
/// 0 or 1, or a valid pixel whose range or point is not finite (or whose range is not positive), is a
/// problem: the pass stops and says which. `mask` (non-zero = robot) may be null.
/// Exported although internal (not in the installed headers): detection_tests checks its vector pass
/// against a plain reference.
[[nodiscard]] MANHOLE_DETECTION_EXPORT Prepared prepare_pixels(const sensor::Frame& frame, const std::uint8_t* mask, const std::uint8_t* lut,
                                      std::size_t lut_size, float lut_scale, int pad, std::uint8_t* image,
                                      std::size_t image_step, std::uint8_t* usable,
                                      PassWidth width = PassWidth::automatic) noexcept;

/// Rows [row_begin, row_end) of prepare_pixels (clamped to the frame), for a pass split into stripes
/// that run at the same time (they write disjoint rows of `image` and `usable`). `ok` is false when a
/// pixel of these rows is not well formed; `usable` counts these rows' usable returns.
struct PreparedRows {
  int usable = 0;
  bool ok = true;
};
[[nodiscard]] MANHOLE_DETECTION_EXPORT PreparedRows prepare_rows(const sensor::Frame& frame, const std::uint8_t* mask,
                                                                 const std::uint8_t* lut, std::size_t lut_size, float lut_scale,
                                                                 int pad, std::uint8_t* image, std::size_t image_step,
                                                                 std::uint8_t* usable, int row_begin, int row_end,
                                                                 PassWidth width = PassWidth::automatic) noexcept;
/// The first pixel (in row-major order) that is not well formed, described in one line.
[[nodiscard]] MANHOLE_DETECTION_EXPORT std::string describe_problem(const sensor::Frame& frame) noexcept;

/// The fill of isolated missing returns (DetectorConfig::fill_missing_returns). A real sensor loses a
/// few returns at any incidence (1.6 % on the shared OS0 recordings, docs/simulator.md); in the 8-bit
/// image each is a far (255) dot in the plate, and Canny draws a ring round it that joins the rim's
/// contour or becomes a candidate of its own. A pixel without a usable return of which at least
/// `min_neighbours` of the 8 neighbours (across the seam when `wraps`) have one takes the median of
/// their 8-bit values, and `filled[i]` = 1 (0 for every other pixel without a usable return; the entries
/// of usable pixels are not written, so the buffer needs no clearing between frames); the pixel keeps no 3-D point. The edge of a
/// region without returns (through an opening into nothing) has at most 5 usable neighbours and is
/// not filled. Columns cols .. cols + pad - 1 are kept equal to 0 .. pad - 1. Returns the pixels filled.
/// Exported although internal (not in the installed headers): detection_tests checks it directly.
MANHOLE_DETECTION_EXPORT int fill_isolated_holes(int rows, int cols, bool wraps, int pad, int min_neighbours, const std::uint8_t* usable,
                        std::uint8_t* filled, std::uint8_t* image, std::size_t image_step) noexcept;

}  // namespace manhole::detection::detail
