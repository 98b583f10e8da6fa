// SPDX-License-Identifier: GPL-3.0-or-later
// The minimal planar box of a 0.6 x 0.8 m rim, with only the geometry component.
#include <manhole/geometry/oriented_box.hpp>
#include <manhole/version.hpp>

#include <cmath>
#include <cstdio>

int main() {
  manhole::geometry::Points3 rim;
  for (int i = 0; i < 20; ++i) {
    const double t = i / 20.0;
    rim.emplace_back(1.5, -0.3 + 0.6 * t, -0.4);
    rim.emplace_back(1.5, 0.3 - 0.6 * t, 0.4);
    rim.emplace_back(1.5, -0.3, 0.4 - 0.8 * t);
    rim.emplace_back(1.5, 0.3, -0.4 + 0.8 * t);
  }
  auto box = manhole::geometry::planar_min_box(rim);
  if (!box) {
    std::fprintf(stderr, "consumer_geometry: %s\n", box.message.c_str());
    return 1;
  }
  const auto& b = box->box;
  const bool right = std::abs(b.extents_m[1] - 0.8) < 1e-9 && std::abs(b.extents_m[2] - 0.6) < 1e-9;
  std::printf("manhole %s: box %.3f x %.3f m%s\n", manhole::version_string(), b.extents_m[1], b.extents_m[2],
              right ? "" : " (wrong)");
  return right ? 0 : 1;
}
