// SPDX-License-Identifier: GPL-3.0-or-later
#include "png_check.hpp"

#include "detail.hpp"

#include <algorithm>
#include <array>
#include <cstring>
#include <limits>

namespace manhole::io::detail {
namespace {

constexpr std::array<unsigned char, 8> kSignature{0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
constexpr std::uint64_t kMaxDeflateRatio = 1032;  // zlib's documented limit for deflate.

std::uint32_t load_be32(const unsigned char* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) | std::uint32_t{p[3]};
}

unsigned samples_per_pixel(unsigned colour) {
  switch (colour) {
    case 2: return 3;
    case 4: return 2;
    case 6: return 4;
    default: return 1;  // grey, palette (and unknown types, which the caller refuses)
  }
}

}  // namespace

const char* png_colour_name(unsigned colour) {
  switch (colour) {
    case 0: return "greyscale";
    case 2: return "RGB";
    case 3: return "palette";
    case 4: return "greyscale + alpha";
    case 6: return "RGBA";
    default: return "unknown colour type";
  }
}

Result<PngHeader> png_header(std::string_view bytes, std::string_view what) {
  const std::string w(what);
  const auto* p = bytes_of(bytes);
  if (bytes.size() < kSignature.size() || !std::equal(kSignature.begin(), kSignature.end(), p)) {
    return fail<PngHeader>(Status::parse_error, w + ": not a PNG file (no PNG signature)");
  }
  // Signature, IHDR length, "IHDR", 13 bytes of header, CRC.
  if (bytes.size() < 8 + 8 + 13 + 4) return fail<PngHeader>(Status::truncated, w + ": the file ends inside IHDR");
  if (load_be32(p + 8) != 13 || std::memcmp(p + 12, "IHDR", 4) != 0) {
    return fail<PngHeader>(Status::parse_error, w + ": the first chunk is not a 13-byte IHDR");
  }
  PngHeader h;
  h.width = load_be32(p + 16);
  h.height = load_be32(p + 20);
  h.depth = p[24];
  h.colour = p[25];
  if (h.width == 0 || h.height == 0 || h.width > 0x7fffffffu || h.height > 0x7fffffffu) {
    return fail<PngHeader>(Status::invalid_field, w + ": size " + std::to_string(h.width) + " x " +
                                                      std::to_string(h.height) + " (PNG allows 1 .. 2^31 - 1)");
  }
  return succeed(h);
}

Result<bool> png_chunks_fit(std::string_view bytes, const PngHeader& header, std::string_view what) {
  const std::string w(what);
  const auto* p = bytes_of(bytes);
  const std::string dims = std::to_string(header.width) + " x " + std::to_string(header.height);
  const std::uint64_t pixels = std::uint64_t{header.width} * header.height;
  if (pixels > max_points) {
    return fail<bool>(Status::too_large, w + ": " + dims + " pixels, more than the limit " + std::to_string(max_points));
  }
  // Walk the chunks before the decoder does: it allocates each chunk at its declared length, so a
  // length beyond the file would be an allocation the file cannot back.
  std::uint64_t idat_bytes = 0;
  bool seen_iend = false;
  for (std::size_t pos = 8; pos < bytes.size() && !seen_iend;) {
    if (bytes.size() - pos < 12) {
      return fail<bool>(Status::truncated, w + ": the file ends inside the chunk at byte " + std::to_string(pos));
    }
    const std::uint32_t length = load_be32(p + pos);
    const std::string type = quote(bytes.substr(pos + 4, 4));
    if (length > 0x7fffffffu) {
      return fail<bool>(Status::invalid_field, w + ": chunk " + type + " at byte " + std::to_string(pos) + " declares " +
                                                   std::to_string(length) + " bytes (PNG allows at most 2^31 - 1)");
    }
    if (length > bytes.size() - pos - 12) {
      return fail<bool>(Status::truncated, w + ": chunk " + type + " at byte " + std::to_string(pos) + " declares " +
                                               std::to_string(length) + " bytes, " +
                                               std::to_string(bytes.size() - pos - 12) + " follow");
    }
    if (std::memcmp(p + pos + 4, "IDAT", 4) == 0) idat_bytes += length;
    if (std::memcmp(p + pos + 4, "IEND", 4) == 0) seen_iend = true;
    pos += std::size_t{length} + 12;
  }
  if (!seen_iend) return fail<bool>(Status::truncated, w + ": no IEND chunk (the file is cut off)");
  if (idat_bytes == 0) return fail<bool>(Status::parse_error, w + ": no image data (IDAT)");
  // One filter byte per row plus the row's samples must come out of the compressed image data.
  const std::uint64_t row_bits = std::uint64_t{header.width} * samples_per_pixel(header.colour) * header.depth;
  const std::uint64_t raw = std::uint64_t{header.height} * (1 + (row_bits + 7) / 8);
  if (raw > kMaxDeflateRatio * idat_bytes) {
    return fail<bool>(Status::too_large, w + ": " + dims + " pixels (" + std::to_string(raw) +
                                             " bytes) cannot come from " + std::to_string(idat_bytes) +
                                             " bytes of compressed image data");
  }
  if (bytes.size() > static_cast<std::size_t>(std::numeric_limits<int>::max())) {
    return fail<bool>(Status::too_large, w + ": a file of " + std::to_string(bytes.size()) + " bytes");
  }
  return succeed(true);
}

}  // namespace manhole::io::detail
