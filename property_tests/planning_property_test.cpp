// SPDX-License-Identifier: GPL-3.0-or-later
// Properties of the map's collision checks (planning::VolumetricMap and its dense OccupancyGrid view):
//  - a segment whose swept robot sphere stays inside a region known to be free is never reported
//    blocked (no false alarm that would stall the planner);
//  - a segment through an occupied voxel is always refused, at any robot radius (no miss that would
//    plan through a wall);
//  - a segment crossing a keep-out opening is always refused by the planner's keep-out test.
#include <manhole/planning/exploration_planner.hpp>
#include <manhole/planning/seen_free.hpp>
#include <manhole/planning/volumetric_map.hpp>

#include <gtest/gtest.h>

#include <rapidcheck/gtest.h>

#include <Eigen/Core>

#include <cmath>
#include <algorithm>
#include <random>
#include <vector>

namespace {

namespace mp = manhole::planning;
using Eigen::Vector3d;

double unit(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }
Vector3d in_ball(std::mt19937_64& rng, double radius) {
  for (;;) {
    const Vector3d p(2 * unit(rng) - 1, 2 * unit(rng) - 1, 2 * unit(rng) - 1);
    if (p.squaredNorm() <= 1.0) return p * radius;
  }
}
Vector3d direction(std::mt19937_64& rng) {
  for (;;) {
    const Vector3d p = in_ball(rng, 1.0);
    if (p.norm() > 0.1) return p.normalized();
  }
}

mp::VolumetricMap make_map(double res) {
  mp::MapConfig c;
  c.resolution_m = res;
  auto m = mp::VolumetricMap::create(c);
  RC_ASSERT(m.ok());
  return std::move(m).value();
}

}  // namespace

// REQ: MAP-002
RC_GTEST_PROP(PlanningProperty, a_segment_inside_free_space_is_never_blocked, ()) {
  const double res = *rc::gen::inRange(50, 301) / 1000.0;      // 0.05-0.30 m
  const double r = *rc::gen::inRange(0, 401) / 1000.0;         // robot radius 0-0.40 m
  const double big = *rc::gen::inRange(1200, 3001) / 1000.0;   // free ball radius
  std::mt19937_64 rng(*rc::gen::arbitrary<std::uint64_t>());
  auto map = make_map(res);
  const Vector3d c = in_ball(rng, 1.5);  // the ball stays inside the default bounds (z from -5 m)
  RC_ASSERT(map.set_free_sphere(c, big).ok());
  // Both ends within big − r_cover of the centre: every voxel the check can touch was marked free
  // (a voxel counts as free when its cube is within `big` of c).
  const double r_cover = std::sqrt(r * r + 0.25 * res * res);
  const double room = big - r_cover - 1e-9;
  RC_PRE(room > 0.0);
  const Vector3d a = c + in_ball(rng, room), b = c + in_ball(rng, room);
  RC_ASSERT(map.segment_free(a, b, r));
  RC_ASSERT(map.sphere_free(a, r));
  const auto grid = map.snapshot(Eigen::AlignedBox3d(c - Vector3d::Constant(big + 1), c + Vector3d::Constant(big + 1)));
  RC_ASSERT(grid.segment_free(a, b, r));
}

// REQ: MAP-002
RC_GTEST_PROP(PlanningProperty, a_segment_through_an_occupied_voxel_is_always_refused, ()) {
  const double res = *rc::gen::inRange(50, 301) / 1000.0;
  const double r = *rc::gen::inRange(0, 401) / 1000.0;
  std::mt19937_64 rng(*rc::gen::arbitrary<std::uint64_t>());
  auto map = make_map(res);
  const Vector3d c = in_ball(rng, 1.5);  // inside the default bounds, whatever follows
  RC_ASSERT(map.set_free_sphere(c, 1.0).ok());
  // One return 0.5-1.5 m from a sensor inside the free ball, seen in 4 frames (one hit does not outweigh
  // the clamped free value): its voxel becomes occupied.
  const Vector3d o = c + in_ball(rng, 0.5);
  const Vector3d hit = o + direction(rng) * (0.5 + unit(rng));
  const Vector3d pts[] = {hit};
  for (int i = 0; i < 4; ++i) RC_ASSERT(map.integrate_points(o, pts).ok());
  RC_ASSERT(map.state(hit) == mp::VoxelState::occupied);
  // A segment through a random point of that voxel's cube, in a random direction.
  const Eigen::Vector3i v = mp::voxel_index(hit, res);
  const Vector3d q = (v.cast<double>() + Vector3d(unit(rng), unit(rng), unit(rng))) * res;
  const Vector3d d = direction(rng);
  const Vector3d a = q - d * (0.05 + unit(rng)), b = q + d * (0.05 + unit(rng));
  RC_ASSERT(!map.segment_free(a, b, r));
  const auto grid = map.snapshot(Eigen::AlignedBox3d(c - Vector3d::Constant(4), c + Vector3d::Constant(4)));
  RC_ASSERT(!grid.segment_free(a, b, r));
}

RC_GTEST_PROP(PlanningProperty, a_segment_through_a_keep_out_opening_is_always_refused, ()) {
  auto planner = mp::ExplorationPlanner::create();
  RC_ASSERT(planner.ok());
  std::mt19937_64 rng(*rc::gen::arbitrary<std::uint64_t>());
  mp::KeepOut k;
  k.center_m = in_ball(rng, 5.0);
  k.normal = direction(rng);
  k.width_axis = k.normal.unitOrthogonal();
  k.width_m = 0.4 + unit(rng);
  k.height_m = 0.4 + unit(rng);
  const Vector3d h = k.normal.cross(k.width_axis);
  // A point of the opening, and a segment through it that starts on one side and ends on the other.
  const Vector3d q = k.center_m + k.width_axis * ((unit(rng) - 0.5) * k.width_m) + h * ((unit(rng) - 0.5) * k.height_m);
  Vector3d d = direction(rng);
  if (std::abs(d.dot(k.normal)) < 0.1) d = (d + k.normal).normalized();
  const Vector3d a = q - d * (0.01 + 2 * unit(rng)), b = q + d * (0.01 + 2 * unit(rng));
  const mp::KeepOut keep[] = {k};
  RC_ASSERT(!planner.value().clear_of_keep_out(a, b, keep));
  RC_ASSERT(planner.value().clear_of_keep_out(a, b, {}));
}

// SAF-001: what path_seen_free calls free is free at every point of the path. A room of random size
// (walls scanned from 1-3 random points, a random box obstacle inside) and a random 2-4 point path;
// when the check says free and the start's own sphere is free (no backing-away leave), the robot
// sphere at every centimetre of the path is all free voxels (VolumetricMap::sphere_free), so a commanded
// path never meets an occupied or unknown voxel.
namespace {

Vector3d box_exit(const Vector3d& o, const Vector3d& d, const Eigen::AlignedBox3d& box) {
  double t = 1e9;
  for (int a = 0; a < 3; ++a) {
    if (d[a] > 0) t = std::min(t, (box.max()[a] - o[a]) / d[a]);
    if (d[a] < 0) t = std::min(t, (box.min()[a] - o[a]) / d[a]);
  }
  return o + t * d;
}

}  // namespace

// REQ: SAF-001
RC_GTEST_PROP(PlanningProperty, a_path_seen_free_meets_no_occupied_or_unknown_voxel, ()) {
  std::mt19937_64 rng(*rc::gen::arbitrary<std::uint64_t>());
  const double res = *rc::gen::element(0.1, 0.2);
  const double r = *rc::gen::inRange(10, 301) / 1000.0;  // 0.01-0.30 m
  auto map = make_map(res);
  const Vector3d size(1.5 + 3.0 * unit(rng), 1.5 + 3.0 * unit(rng), 1.5 + 1.5 * unit(rng));
  const Eigen::AlignedBox3d room(Vector3d::Zero(), size);
  // An obstacle box inside the room (its faces are returns too).
  const Vector3d ob_lo(unit(rng) * size.x(), unit(rng) * size.y(), unit(rng) * size.z());
  const Eigen::AlignedBox3d obstacle(ob_lo, (ob_lo + Vector3d(0.3, 0.3, 0.3)).cwiseMin(size));
  auto inside = [&](double margin) {
    return Vector3d(margin + unit(rng) * (size.x() - 2 * margin), margin + unit(rng) * (size.y() - 2 * margin),
                    margin + unit(rng) * (size.z() - 2 * margin));
  };
  const int views = *rc::gen::inRange(1, 4);
  for (int v = 0; v < views; ++v) {
    const Vector3d o = inside(0.4);
    if (obstacle.contains(o)) continue;
    std::vector<Vector3d> pts;
    for (int e = 0; e < 30; ++e)
      for (int a = 0; a < 90; ++a) {
        const double el = (-60.0 + 4.0 * e) * 3.14159265358979 / 180.0, az = 4.0 * a * 3.14159265358979 / 180.0;
        const Vector3d d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
        Vector3d p = box_exit(o, d, room);
        // The obstacle's near face, if the ray meets it first (slab test).
        double t0 = 0.0, t1 = (p - o).norm();
        bool hit = true;
        for (int k = 0; k < 3 && hit; ++k) {
          if (std::abs(d[k]) < 1e-12) {
            hit = o[k] >= obstacle.min()[k] && o[k] <= obstacle.max()[k];
            continue;
          }
          double ta = (obstacle.min()[k] - o[k]) / d[k], tb = (obstacle.max()[k] - o[k]) / d[k];
          if (ta > tb) std::swap(ta, tb);
          t0 = std::max(t0, ta);
          t1 = std::min(t1, tb);
          hit = t0 <= t1;
        }
        if (hit && t0 > 0.0) p = o + t0 * d;
        pts.push_back(p);
      }
    RC_ASSERT(map.integrate_points(o, pts).ok());
  }
  const int n = *rc::gen::inRange(2, 5);
  std::vector<Vector3d> path;
  for (int i = 0; i < n; ++i) path.push_back(inside(0.05));
  RC_PRE(map.sphere_free(path.front(), r));
  auto check = mp::path_seen_free(map, path, r);
  RC_ASSERT(check.ok());
  if (!check.value().free) return;
  RC_TAG("seen free");
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const double len = (path[i + 1] - path[i]).norm();
    const int steps = std::max(1, static_cast<int>(std::ceil(len / 0.01)));
    for (int k = 0; k <= steps; ++k) {
      const Vector3d p = path[i] + (path[i + 1] - path[i]) * (static_cast<double>(k) / steps);
      RC_ASSERT(map.sphere_free(p, r));
    }
  }
}
