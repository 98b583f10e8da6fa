// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// The robot's own, fixed occlusion of the sensor as a per-pixel mask PNG (the cage struts, propeller
/// guards): a real-robot input, read by the detector's caller and by the simulator alike.
///
/// A pixel is the robot when any of its colour samples is non-zero, at the file's own depth (no
/// conversion: 1 of 65535 counts, and so does BGR 1,0,0). Colour samples are the grey sample of a
/// greyscale or grey + alpha PNG, the three of an RGB or RGBA PNG and the palette colour (not the index)
/// of a palette PNG. Alpha is ignored: a transparent pixel painted in a colour is the robot, an opaque
/// black pixel is free. 1-, 2- and 4-bit greyscale are non-zero where the sample is.

#include <manhole/io/export.hpp>
#include <manhole/io/status.hpp>

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace manhole::io {

/// A per-pixel occlusion mask in the frame layout (destaggered, row 0 = top beam): 1 = occluded
/// (the robot, no return), 0 = free.
struct MANHOLE_IO_EXPORT OcclusionMask {
  int rows = 0;                        ///< H (0 = no mask).
  int cols = 0;                        ///< W.
  std::vector<std::uint8_t> occluded;  ///< rows · cols entries, 0 or 1, row-major.

  /// Whether there is no mask (no entries).
  [[nodiscard]] bool empty() const noexcept { return occluded.empty(); }
};

/// Decodes a mask PNG of exactly rows x cols pixels (see the file comment for which pixels are the
/// robot). The file is checked before the decoder sees it, as parse_range_png does. Errors:
/// invalid_argument (rows or cols not positive), parse_error (not a PNG, or the decoder rejects it),
/// truncated / invalid_field / too_large (the PNG's structure), unsupported (a depth and colour type
/// PNG does not define), size_mismatch (another size; the message has both sizes). Never throws.
[[nodiscard]] MANHOLE_IO_EXPORT Result<OcclusionMask> parse_occlusion_mask(std::string_view bytes, int rows, int cols);

/// Reads the file at `path` and decodes it; io_error if it cannot be read, other errors prefixed with the path.
[[nodiscard]] MANHOLE_IO_EXPORT Result<OcclusionMask> load_occlusion_mask(const std::string& path, int rows, int cols);

}  // namespace manhole::io
