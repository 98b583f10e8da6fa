// SPDX-License-Identifier: GPL-3.0-or-later
// libFuzzer target for manhole::io::parse_ply. Any bytes give a frame or an error with a message,
// never a crash. A frame that parses holds finite vertices, and writing its valid points in both
// encodings and reading them back gives the same points bit for bit.

#include <manhole/io/ply.hpp>

#include "fuzz_check.hpp"

#include <cmath>
#include <cstdint>
#include <string_view>
#include <vector>

namespace {

namespace mio = manhole::io;

std::vector<Eigen::Vector3f> valid_points(const manhole::sensor::Frame& f) {
  std::vector<Eigen::Vector3f> out;
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (f.valid[i] != 0) out.push_back(f.xyz[i]);
  }
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  const auto r = mio::parse_ply(bytes);
  if (!r.ok()) {
    MANHOLE_FUZZ_CHECK(!r.message.empty());
    return 0;
  }
  const auto& f = r.value();
  MANHOLE_FUZZ_CHECK(f.rows == 1 && f.cols > 0);
  MANHOLE_FUZZ_CHECK(f.xyz.size() == f.size() && f.range_m.size() == f.size() && f.valid.size() == f.size());
  const auto points = valid_points(f);
  for (const auto& p : points) MANHOLE_FUZZ_CHECK(p.allFinite());
  for (const auto e : {mio::PlyEncoding::ascii, mio::PlyEncoding::binary_little_endian}) {
    const auto out = mio::encode_ply(f, {.encoding = e});
    if (points.empty()) {
      MANHOLE_FUZZ_CHECK(out.status == mio::Status::empty);
      continue;
    }
    MANHOLE_FUZZ_CHECK(out.ok());
    const auto back = mio::parse_ply(out.value());
    MANHOLE_FUZZ_CHECK(back.ok());
    const auto again = valid_points(back.value());
    MANHOLE_FUZZ_CHECK(again.size() == points.size());
    MANHOLE_FUZZ_CHECK(std::memcmp(again.data(), points.data(), points.size() * sizeof(points[0])) == 0);
  }
  return 0;
}
