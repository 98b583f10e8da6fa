// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The PNG structure checks every PNG reader runs before OpenCV's decoder sees the bytes (not installed):
// the decoder allocates each chunk at its declared length and the image at its declared size, so both
// must be backed by the file first (fuzzing found a 1.9 GB allocation from a 100-byte file).

#include <manhole/io/status.hpp>

#include <cstdint>
#include <string>
#include <string_view>

namespace manhole::io::detail {

/// The IHDR fields a reader decides on.
struct PngHeader {
  std::uint32_t width = 0;   ///< Pixels.
  std::uint32_t height = 0;  ///< Pixels.
  unsigned depth = 0;        ///< Bits per sample: 1, 2, 4, 8 or 16.
  unsigned colour = 0;       ///< PNG colour type: 0 grey, 2 RGB, 3 palette, 4 grey + alpha, 6 RGBA.
};

/// "greyscale", "RGB", "palette", "greyscale + alpha", "RGBA" (or "unknown colour type").
const char* png_colour_name(unsigned colour);

/// Signature and IHDR; `what` prefixes the messages ("range png"). parse_error (not a PNG, no IHDR),
/// truncated (ends inside IHDR), invalid_field (a zero or > 2^31 - 1 size). Depth and colour type are
/// the caller's to check.
Result<PngHeader> png_header(std::string_view bytes, std::string_view what);

/// The chunks after the header: every chunk inside the file, an IEND, some IDAT, at most max_points
/// pixels, and no more raw scanline bytes than the compressed data can expand to (deflate: 1032 : 1).
/// too_large, truncated, invalid_field or parse_error otherwise.
Result<bool> png_chunks_fit(std::string_view bytes, const PngHeader& header, std::string_view what);

}  // namespace manhole::io::detail
