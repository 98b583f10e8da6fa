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

// SAF-001 with surface voxels (MapConfig::surface_voxels): whatever sphere_free calls free is free in the
// truth. A room of random size with 1-3 random axis-aligned boxes in it, scanned from 1-3 random sensor
// positions (returns on the faces each ray meets first, moved along the ray by Gaussian noise of up to
// 1 cm), then 200 random spheres (half just off a face): where the map (or its snapshot) calls a sphere
// free that whole cubes refuse, it keeps its radius from every box and wall inside each occupied voxel
// whose surface it passes in front of. The tag counts the cases where the surfaces freed any.
namespace {

// The first hit of o + t d (t > 0) on the box's surface, from outside, or +inf.
double ray_box(const Vector3d& o, const Vector3d& d, const Eigen::AlignedBox3d& b) {
  double t0 = 0.0, t1 = 1e9;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d[k]) < 1e-12) {
      if (o[k] < b.min()[k] || o[k] > b.max()[k]) return 1e9;
      continue;
    }
    double ta = (b.min()[k] - o[k]) / d[k], tb = (b.max()[k] - o[k]) / d[k];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return 1e9;
  }
  return t0 > 0.0 ? t0 : 1e9;
}

}  // namespace

// REQ: SAF-001
RC_GTEST_PROP(PlanningProperty, a_sphere_free_with_surface_voxels_meets_no_true_surface, ()) {
  std::mt19937_64 rng(*rc::gen::arbitrary<std::uint64_t>());
  // Mostly 0.2 m: at 0.1 m these sparse scans rarely fill a voxel's face.
  const double res = *rc::gen::element(0.1, 0.2, 0.2);
  const Vector3d size(1.5 + 2.0 * unit(rng), 1.5 + 2.0 * unit(rng), 1.5 + 1.0 * unit(rng));
  const Eigen::AlignedBox3d room(Vector3d::Zero(), size);
  std::vector<Eigen::AlignedBox3d> boxes;
  const int n_boxes = *rc::gen::inRange(1, 4);
  for (int i = 0; i < n_boxes; ++i) {
    const Vector3d lo(unit(rng) * size.x(), unit(rng) * size.y(), unit(rng) * size.z());
    const Vector3d ext(0.02 + 0.5 * unit(rng), 0.02 + 0.5 * unit(rng), 0.02 + 0.5 * unit(rng));
    boxes.emplace_back(lo, (lo + ext).cwiseMin(size));
  }
  auto inside = [&](double margin) {
    return Vector3d(margin + unit(rng) * (size.x() - 2 * margin), margin + unit(rng) * (size.y() - 2 * margin),
                    margin + unit(rng) * (size.z() - 2 * margin));
  };
  mp::MapConfig c;
  c.resolution_m = res;
  auto map = mp::VolumetricMap::create(c);
  RC_ASSERT(map.ok());
  const double sigma = 0.01 * unit(rng);
  std::normal_distribution<double> noise(0.0, 1.0);
  const int views = *rc::gen::inRange(1, 4);
  for (int v = 0; v < views; ++v) {
    const Vector3d o = inside(0.3);
    bool in_box = false;
    for (const auto& b : boxes) in_box = in_box || b.contains(o);
    if (in_box) continue;
    std::vector<Vector3d> pts;
    const double el0 = unit(rng), az0 = unit(rng);  // the beam pattern's phase: each view samples other points
    for (int e = 0; e < 36; ++e)
      for (int a = 0; a < 100; ++a) {
        const double el = (-81.0 + 4.5 * (e + el0)) * 3.14159265358979 / 180.0, az = 3.6 * (a + az0) * 3.14159265358979 / 180.0;
        const Vector3d d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
        double t = (box_exit(o, d, room) - o).norm();
        for (const auto& b : boxes) t = std::min(t, ray_box(o, d, b));
        pts.push_back(o + d * (t + sigma * noise(rng)));
      }
    RC_ASSERT(map.value().integrate_points(o, pts).ok());
  }
  const auto grid = map.value().snapshot(Eigen::AlignedBox3d(Vector3d::Constant(-0.5), size + Vector3d::Constant(0.5)));
  int helped = 0;
  for (int k = 0; k < 200; ++k) {
    const double r = 0.05 + 0.35 * unit(rng);
    Vector3d p = inside(0.0);
    if (k % 2 == 1) {
      // Half of the spheres just off a surface (a face of the room or of a box, 2 cm into it to 10 cm
      // away), where the surfaces decide.
      const int which = static_cast<int>(unit(rng) * static_cast<double>(boxes.size() + 1));
      const Eigen::AlignedBox3d& b = which == 0 ? room : boxes[static_cast<std::size_t>(which - 1)];
      const int axis = static_cast<int>(unit(rng) * 3.0) % 3;
      const bool high = unit(rng) < 0.5;
      p = b.min() + Vector3d(unit(rng), unit(rng), unit(rng)).cwiseProduct(b.sizes());
      const double outward = (which == 0 ? -1.0 : 1.0) * (high ? 1.0 : -1.0);
      p[axis] = (high ? b.max()[axis] : b.min()[axis]) + outward * (r - 0.02 + 0.12 * unit(rng));
    }
    const bool free = map.value().sphere_free(p, r);
    RC_ASSERT(grid.sphere_free(p, r) == free);
    // What whole cubes answer (surface_voxels = false, the same voxel states): every voxel meeting the
    // sphere free. The surfaces only ever free what whole cubes refuse.
    const Eigen::Vector3i lo = mp::voxel_index(p - Vector3d::Constant(r), res), hi = mp::voxel_index(p + Vector3d::Constant(r), res);
    bool whole_free = true;
    for (int z = lo.z(); z <= hi.z(); ++z)
      for (int y = lo.y(); y <= hi.y(); ++y)
        for (int x = lo.x(); x <= hi.x(); ++x) {
          const Eigen::Vector3i i(x, y, z);
          const Eigen::AlignedBox3d cube(i.cast<double>() * res, (i + Eigen::Vector3i::Ones()).cast<double>() * res);
          if (cube.squaredExteriorDistance(p) <= r * r && map.value().state(mp::voxel_center(i, res)) != mp::VoxelState::free)
            whole_free = false;
        }
    if (whole_free) RC_ASSERT(free);
    if (!free || whole_free) continue;
    // Judged here: each occupied voxel whose cube the sphere meets but whose surface it stays in front
    // of holds no part of a box or of the room's walls within the sphere. (Against the whole truth the
    // answer is no better than the map's voxel states: a sparse scan can leave a voxel that a box only
    // partly fills free, rays through its air and none into the box; that is the map's limit with or
    // without surfaces, docs/planning.md.)
    for (int z = lo.z(); z <= hi.z(); ++z)
      for (int y = lo.y(); y <= hi.y(); ++y)
        for (int x = lo.x(); x <= hi.x(); ++x) {
          const Eigen::Vector3i i(x, y, z);
          const Vector3d vc = mp::voxel_center(i, res);
          const Eigen::AlignedBox3d cube(i.cast<double>() * res, (i + Eigen::Vector3i::Ones()).cast<double>() * res);
          if (cube.squaredExteriorDistance(p) > r * r || map.value().state(vc) != mp::VoxelState::occupied) continue;
          const auto surface = map.value().surface(vc);
          RC_ASSERT(surface.has_value());  // else the sphere would not be free
          if (surface->normal.dot(p) - r <= surface->offset_m) continue;
          ++helped;
          std::vector<Eigen::AlignedBox3d> solids = boxes;
          const double big = 100.0;
          for (int a = 0; a < 3; ++a) {  // the solid beyond each of the room's six walls
            Eigen::AlignedBox3d below(Vector3d::Constant(-big), Vector3d::Constant(big)), above = below;
            below.max()[a] = 0.0;
            above.min()[a] = size[a];
            solids.push_back(below);
            solids.push_back(above);
          }
          for (const auto& b : solids) {
            const Eigen::AlignedBox3d part = b.intersection(cube);
            if (part.isEmpty()) continue;
            RC_ASSERT(part.exteriorDistance(p) >= r);
          }
        }
  }
  RC_CLASSIFY(helped > 0, "surfaces freed a sphere");
}
