// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// Range images as PNG: a 16-bit greyscale image in millimetres for programs, and a colour-mapped
/// 8-bit image for people.
///
/// 16-bit encoding of a range r [m] (one pixel per frame pixel, row 0 on top):
///   no return (pixel not valid, or r not finite and > 0) -> 0;
///   otherwise mm = round(r * 1000) clamped to 1 .. 65535, so returns closer than 1.5 mm read back as
///   1 mm (never as "no return") and returns beyond 65.535 m saturate at 65.535 m.
/// Decoding gives r = mm / 1000 (0 stays 0 = no return): at most 0.5 mm from the written range below
/// range_png_max_m. The range image alone carries no rays; sensor::frame_from_ranges(geometry,
/// image.range_m) turns it back into a frame.

#include <manhole/io/export.hpp>
#include <manhole/io/status.hpp>
#include <manhole/sensor/frame.hpp>

#include <string>
#include <string_view>
#include <vector>

namespace manhole::io {

/// Largest range a 16-bit millimetre PNG holds [m]; longer returns saturate to it.
inline constexpr double range_png_max_m = 65.535;

/// A range image without rays: rows x cols ranges, row-major.
struct MANHOLE_IO_EXPORT RangeImage {
  int rows = 0;                ///< H.
  int cols = 0;                ///< W.
  std::vector<float> range_m;  ///< Range per pixel [m]; 0 = no return.
};

/// Fixed colour scale of the 8-bit image: the same range has the same colour in every frame (not the
/// minimum and maximum of the frame, which would make frames incomparable).
struct MANHOLE_IO_EXPORT RangeColourMap {
  double near_m = 0.0;  ///< Range drawn with the first colour of the map (and anything closer) [m].
  double far_m = 10.0;  ///< Range drawn with the last colour (and anything farther) [m]; a ballast-tank
                        ///< compartment is 3-4 m across, so a view through two manholes fits.

  /// Empty when both are finite, near_m >= 0 and far_m > near_m; otherwise names the member.
  [[nodiscard]] std::string validate() const;
};

/// 16-bit greyscale PNG of the frame's ranges (valid pixels only; see the file comment). Errors:
/// invalid_argument for a non-positive size or range_m.size() / valid.size() != rows * cols.
[[nodiscard]] MANHOLE_IO_EXPORT Result<std::string> encode_range_png(const sensor::Frame& frame);
/// 16-bit greyscale PNG of a range image (0, NaN or negative = no return).
[[nodiscard]] MANHOLE_IO_EXPORT Result<std::string> encode_range_png(const RangeImage& image);

/// Decodes a 16-bit greyscale PNG into ranges. The file is checked before the decoder sees it:
/// colour type and bit depth other than 16-bit greyscale give unsupported; a chunk longer than the
/// rest of the file, or no IEND, gives truncated; width * height beyond max_points, or more pixels
/// than the IDAT bytes could expand to (deflate: at most 1032 : 1), give too_large. So the decoder
/// never allocates more than the file can back. Never throws (the decoder's errors become parse_error).
[[nodiscard]] MANHOLE_IO_EXPORT Result<RangeImage> parse_range_png(std::string_view bytes);
/// Reads the file at `path` and decodes it.
[[nodiscard]] MANHOLE_IO_EXPORT Result<RangeImage> load_range_png(const std::string& path);
/// encode_range_png, then writes the bytes to `path`. The value is the byte count.
[[nodiscard]] MANHOLE_IO_EXPORT Result<std::size_t> save_range_png(const std::string& path, const sensor::Frame& frame);

/// 8-bit RGB PNG for people: a pixel with range r is coloured with OpenCV's Turbo map at index
/// round(255 * clamp((r - near_m) / (far_m - near_m), 0, 1)), i.e. dark blue at near_m through green
/// and yellow to dark red at far_m; no-return pixels are black (0, 0, 0), which Turbo never produces.
/// Errors: invalid_argument for a bad map or a frame whose sizes disagree.
[[nodiscard]] MANHOLE_IO_EXPORT Result<std::string> encode_range_colour_png(const sensor::Frame& frame, const RangeColourMap& map = {});
/// encode_range_colour_png, then writes the bytes to `path`. The value is the byte count.
[[nodiscard]] MANHOLE_IO_EXPORT Result<std::size_t> save_range_colour_png(const std::string& path, const sensor::Frame& frame,
                                                        const RangeColourMap& map = {});

}  // namespace manhole::io
