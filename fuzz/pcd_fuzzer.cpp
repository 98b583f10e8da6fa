// SPDX-License-Identifier: GPL-3.0-or-later
// libFuzzer target for manhole::io::parse_pcd. Any bytes give a cloud or an error with a message,
// never a crash, an out-of-bounds read or an absurd allocation. A cloud that parses must be a
// consistent frame, and writing it in each encoding and reading it back must give it again: bit for
// bit in binary and binary_compressed, NaN for NaN in ascii (text keeps no NaN payload).

#include <manhole/io/pcd.hpp>

#include "fuzz_check.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <string_view>

namespace {

namespace mio = manhole::io;
using manhole::fuzz::same_bits;
using manhole::fuzz::same_or_both_nan;

void check_consistent(const mio::PcdCloud& c) {
  const auto& f = c.frame;
  MANHOLE_FUZZ_CHECK(f.rows > 0 && f.cols > 0);
  const std::size_t n = f.size();
  MANHOLE_FUZZ_CHECK(f.range_m.size() == n && f.xyz.size() == n && f.valid.size() == n);
  MANHOLE_FUZZ_CHECK(c.intensity.empty() || c.intensity.size() == n);
  MANHOLE_FUZZ_CHECK(c.ring.empty() || c.ring.size() == n);
  MANHOLE_FUZZ_CHECK(f.geometry == nullptr);
  for (std::size_t i = 0; i < n; ++i) {
    if (f.valid[i] == 1) {
      MANHOLE_FUZZ_CHECK(f.xyz[i].allFinite() && std::isfinite(f.range_m[i]) && f.range_m[i] > 0.0f);
    } else {
      MANHOLE_FUZZ_CHECK(f.valid[i] == 0);
      MANHOLE_FUZZ_CHECK(f.xyz[i].array().isNaN().all());
      MANHOLE_FUZZ_CHECK(f.range_m[i] == 0.0f || std::isnan(f.range_m[i]));
    }
  }
  MANHOLE_FUZZ_CHECK(f.pose.matrix().allFinite());
}

void check_round_trip(const mio::PcdCloud& c, mio::PcdEncoding encoding) {
  const auto bytes = mio::encode_pcd(c, {.encoding = encoding});
  MANHOLE_FUZZ_CHECK(bytes.ok());
  const auto back = mio::parse_pcd(bytes.value());
  MANHOLE_FUZZ_CHECK(back.ok());
  const auto& a = c.frame;
  const auto& b = back.value().frame;
  MANHOLE_FUZZ_CHECK(a.rows == b.rows && a.cols == b.cols);
  MANHOLE_FUZZ_CHECK(same_bits(a.valid, b.valid));
  MANHOLE_FUZZ_CHECK(std::memcmp(a.pose.matrix().data(), b.pose.matrix().data(), 16 * sizeof(double)) == 0);
  MANHOLE_FUZZ_CHECK(a.timestamp_ns == b.timestamp_ns);
  MANHOLE_FUZZ_CHECK(c.ring == back.value().ring);
  MANHOLE_FUZZ_CHECK(c.intensity.size() == back.value().intensity.size());
  const std::size_t n = a.size();
  if (encoding == mio::PcdEncoding::ascii) {
    MANHOLE_FUZZ_CHECK(same_or_both_nan(a.range_m.data(), b.range_m.data(), n));
    MANHOLE_FUZZ_CHECK(same_or_both_nan(a.xyz.data()->data(), b.xyz.data()->data(), 3 * n));
    MANHOLE_FUZZ_CHECK(same_or_both_nan(c.intensity.data(), back.value().intensity.data(), c.intensity.size()));
  } else {
    MANHOLE_FUZZ_CHECK(same_bits(a.range_m, b.range_m));
    MANHOLE_FUZZ_CHECK(std::memcmp(a.xyz.data(), b.xyz.data(), n * sizeof(a.xyz[0])) == 0);
    MANHOLE_FUZZ_CHECK(same_bits(c.intensity, back.value().intensity));
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  const auto r = mio::parse_pcd(bytes);
  if (!r.ok()) {
    MANHOLE_FUZZ_CHECK(!r.message.empty());
    return 0;
  }
  check_consistent(r.value());
  for (const auto e : {mio::PcdEncoding::ascii, mio::PcdEncoding::binary, mio::PcdEncoding::binary_compressed}) {
    check_round_trip(r.value(), e);
  }
  return 0;
}
