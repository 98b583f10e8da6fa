// SPDX-License-Identifier: GPL-3.0-or-later
// Fits the rim of a 0.6 x 0.8 m manhole with the installed library and prints its box.
#include <manhole/detection/allocator.hpp>
#include <manhole/detection/detector.hpp>
#include <manhole/geometry/oriented_box.hpp>
#include <manhole/geometry/pose.hpp>
#include <manhole/io/pcd.hpp>
#include <manhole/planning/exploration_planner.hpp>
#include <manhole/planning/volumetric_map.hpp>
#include <manhole/sensor/frame.hpp>
#include <manhole/version.hpp>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string_view>
#include <vector>

namespace {

// An organized 64 x 1024 cloud, as a 360-degree LiDAR driver publishes it, of a wall 2 m ahead (x = 2)
// with a 0.6 x 0.8 m opening and another wall 3 m behind it; 1 m everywhere else.
std::vector<Eigen::Vector3f> wall_with_opening(int rows, int cols) {
  std::vector<Eigen::Vector3f> xyz;
  for (int r = 0; r < rows; ++r) {
    const double el = (45.0 - 90.0 * r / (rows - 1)) * std::numbers::pi / 180.0;
    for (int c = 0; c < cols; ++c) {
      const double az = std::numbers::pi - 2.0 * std::numbers::pi * (c + 0.5) / cols;
      const Eigen::Vector3d d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      double t = 1.0;
      if (d.x() > 0.1) {
        t = 2.0 / d.x();
        const Eigen::Vector3d p = t * d;
        if (std::abs(p.y()) < 0.3 && std::abs(p.z()) < 0.4) t = 5.0 / d.x();
      }
      xyz.push_back((t * d).cast<float>());
    }
  }
  return xyz;
}

}  // namespace

int main() {
  // The headers compiled against and the library linked must be the same release.
  const manhole::Version v = manhole::version();
  if (v.major != MANHOLE_VERSION_MAJOR || v.minor != MANHOLE_VERSION_MINOR || v.patch != MANHOLE_VERSION_PATCH) {
    std::fprintf(stderr, "consumer: headers %s, library %s\n", MANHOLE_VERSION_STRING, manhole::version_string());
    return 1;
  }
  std::printf("manhole %s (headers %s)\n", manhole::version_string(), MANHOLE_VERSION_STRING);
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
  auto back = manhole::io::parse_pcd(bytes ? std::string_view(*bytes) : std::string_view());  // empty: a failure
  if (!bytes || !back) {
    std::fprintf(stderr, "consumer: PCD round trip failed\n");
    return 1;
  }
  std::printf("PCD round trip: %zu points\n", back->frame.size());

  // Detection on an organized cloud alone (no sensor model), with the heap kept between frames.
  manhole::detection::keep_heap_for_realtime();
  auto cloud = manhole::sensor::frame_from_organized_points(64, 1024, wall_with_opening(64, 1024));
  auto detector = manhole::detection::Detector::create();
  if (!cloud || !detector) {
    std::fprintf(stderr, "consumer: %s%s\n", cloud.message.c_str(), detector.message.c_str());
    return 1;
  }
  auto result = detector.value().detect(cloud.value());
  if (!result || result->detections.size() != 1) {
    std::fprintf(stderr, "consumer: detection failed: %s (%zu detections)\n", result.message.c_str(),
                 result ? result->detections.size() : 0);
    return 1;
  }
  const auto& d = result->detections[0];
  std::printf("manhole detected %.3f x %.3f m at (%.3f, %.3f, %.3f) in %.3f ms\n", d.width_m, d.height_m,
              d.position_m.x(), d.position_m.y(), d.position_m.z(), result->timings.total_ms);
  const bool found = std::abs(d.position_m.x() - 2.0) < 0.02 && std::abs(d.position_m.y()) < 0.03 &&
                     std::abs(d.position_m.z()) < 0.04;
  // The same frame into the volumetric map, and one exploration-planner iteration from the sensor.
  auto map = manhole::planning::VolumetricMap::create();
  auto planner = manhole::planning::ExplorationPlanner::create();
  if (!map || !planner) return 1;
  auto integrated = map.value().integrate(cloud.value());
  (void)map.value().set_free_sphere(Eigen::Vector3d::Zero(), 0.4);  // where the robot stands
  auto plan = planner.value().plan(map.value(), {Eigen::Vector3d::Zero(), 0.0});
  if (!integrated || !plan) {
    std::fprintf(stderr, "consumer: planning failed: %s%s\n", integrated.message.c_str(), plan.message.c_str());
    return 1;
  }
  std::printf("map: %zu occupied voxels; plan: %zu vertices, %s, path %.2f m\n", map->statistics().occupied_voxels,
              plan->vertices, plan->explored ? "explored" : "exploring", plan->path_length_m);
  return right && back->frame.size() == rim.size() && found && plan->vertices > 1 ? 0 : 1;
}
