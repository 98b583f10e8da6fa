// SPDX-License-Identifier: GPL-3.0-or-later
// libFuzzer target for manhole::io::parse_range_png. Any bytes give a range image or an error with
// a message, never a crash or an allocation beyond the header checks. An image that parses holds
// whole millimetres, and encoding it and decoding it again gives the same ranges bit for bit.
// PNG chunks carry CRCs that random mutations almost never satisfy, so each input is also tried
// with its chunk CRCs recomputed: that reaches the decoder and the conversion behind it.

#include <manhole/io/range_png.hpp>

#include "fuzz_check.hpp"

#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>

namespace {

namespace mio = manhole::io;

std::uint32_t crc32(const unsigned char* p, std::size_t n) {
  static const auto table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1u) != 0 ? 0xedb88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  std::uint32_t c = 0xffffffffu;
  for (std::size_t i = 0; i < n; ++i) c = table[(c ^ p[i]) & 0xffu] ^ (c >> 8);
  return c ^ 0xffffffffu;
}

/// The input with every complete chunk's CRC recomputed (the rest unchanged).
std::string with_fixed_crcs(std::string_view in) {
  std::string s(in);
  std::size_t pos = 8;
  auto* b = reinterpret_cast<unsigned char*>(s.data());
  while (pos + 12 <= s.size()) {
    const std::size_t len = (std::size_t{b[pos]} << 24) | (std::size_t{b[pos + 1]} << 16) |
                            (std::size_t{b[pos + 2]} << 8) | std::size_t{b[pos + 3]};
    if (len > s.size() - pos - 12) break;
    const std::uint32_t crc = crc32(b + pos + 4, len + 4);
    for (int k = 0; k < 4; ++k) b[pos + 8 + len + static_cast<std::size_t>(k)] = static_cast<unsigned char>(crc >> (24 - 8 * k));
    pos += len + 12;
  }
  return s;
}

void check(std::string_view bytes) {
  const auto r = mio::parse_range_png(bytes);
  if (!r.ok()) {
    MANHOLE_FUZZ_CHECK(!r.message.empty());
    return;
  }
  const auto& img = r.value();
  MANHOLE_FUZZ_CHECK(img.rows > 0 && img.cols > 0);
  MANHOLE_FUZZ_CHECK(img.range_m.size() == static_cast<std::size_t>(img.rows) * static_cast<std::size_t>(img.cols));
  for (const float m : img.range_m) {
    MANHOLE_FUZZ_CHECK(m >= 0.0f && m <= 65.535f);
    const double mm = static_cast<double>(m) * 1000.0;
    MANHOLE_FUZZ_CHECK(std::abs(mm - std::round(mm)) < 0.01);  // whole millimetres, to float precision
  }
  const auto png = mio::encode_range_png(img);
  MANHOLE_FUZZ_CHECK(png.ok());
  const auto back = mio::parse_range_png(png.value());
  MANHOLE_FUZZ_CHECK(back.ok());
  MANHOLE_FUZZ_CHECK(back.value().rows == img.rows && back.value().cols == img.cols);
  MANHOLE_FUZZ_CHECK(manhole::fuzz::same_bits(back.value().range_m, img.range_m));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  check(bytes);
  const std::string fixed = with_fixed_crcs(bytes);
  if (fixed != bytes) check(fixed);
  return 0;
}
