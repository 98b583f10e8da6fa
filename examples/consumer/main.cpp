// SPDX-License-Identifier: GPL-3.0-or-later
// Fits the rim of a 0.6 x 0.8 m manhole with the installed library and prints its box.
#include <manhole/geometry/oriented_box.hpp>
#include <manhole/geometry/pose.hpp>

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
    std::fprintf(stderr, "consumer: %s\n", box.message.c_str());
    return 1;
  }
  const auto& b = box->box;
  std::printf("manhole box %.3f x %.3f m at (%.2f, %.2f, %.2f), normal (%.2f, %.2f, %.2f)\n", b.extents_m[1],
              b.extents_m[2], b.center.x(), b.center.y(), b.center.z(), b.axis(0).x(), b.axis(0).y(), b.axis(0).z());
  const bool right = std::abs(b.extents_m[1] - 0.8) < 1e-9 && std::abs(b.extents_m[2] - 0.6) < 1e-9;
  return right ? 0 : 1;
}
