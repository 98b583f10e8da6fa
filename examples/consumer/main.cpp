// SPDX-License-Identifier: GPL-3.0-or-later
// Fits the rim of a 0.6 x 0.8 m manhole with the installed library and prints its box.
#include <manhole/geometry/oriented_box.hpp>
#include <manhole/geometry/pose.hpp>
#include <manhole/io/pcd.hpp>
#include <manhole/sensor/frame.hpp>

#include <cmath>
#include <cstdio>
#include <vector>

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

  // The rim as an unorganized frame, through the PCD encoder and parser of manhole::io.
  std::vector<Eigen::Vector3f> xyz;
  for (const auto& p : rim) xyz.push_back(p.cast<float>());
  auto frame = manhole::sensor::frame_from_organized_points(1, static_cast<int>(xyz.size()), xyz);
  if (!frame) {
    std::fprintf(stderr, "consumer: %s\n", frame.message.c_str());
    return 1;
  }
  auto bytes = manhole::io::encode_pcd(*frame);
  auto back = bytes ? manhole::io::parse_pcd(*bytes) : decltype(manhole::io::parse_pcd("")){};
  if (!bytes || !back) {
    std::fprintf(stderr, "consumer: PCD round trip failed\n");
    return 1;
  }
  std::printf("PCD round trip: %zu points\n", back->frame.size());
  return right && back->frame.size() == rim.size() ? 0 : 1;
}
