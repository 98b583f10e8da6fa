// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The map queries, written once for both views (octree and dense grid): `Lookup` maps a world voxel
// index to its VoxelState (and `Surface` an occupied one to its surface, if it knows one); [lo, hi] (inclusive) is the index range outside which nothing is mapped
// (everything there is unknown), so a sphere, box or segment reaching outside it is not free, answered
// before any lookup: a query's cost is bounded by the map's size, not by its radius (a 1e6 m sphere was
// ~1e20 loop steps). The range lies within ±kMaxVoxelIndex / 2, so a clamped index is always outside.
#include <manhole/planning/voxel.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace manhole::planning::detail {

inline bool finite(const Eigen::Vector3d& v) noexcept { return v.allFinite(); }

/// The index box [a, b] lies in [lo, hi] (false for an empty range).
inline bool within(const Eigen::Vector3i& lo, const Eigen::Vector3i& hi, const Eigen::Vector3i& a,
                   const Eigen::Vector3i& b) noexcept {
  return (a.array() >= lo.array()).all() && (b.array() <= hi.array()).all();
}

/// Squared distance from p to the cube of voxel `index`.
inline double distance2_to_voxel(const Eigen::Vector3d& p, const Eigen::Vector3i& index, double res) noexcept {
  double d2 = 0.0;
  for (int a = 0; a < 3; ++a) {
    const double lo = index[a] * res;
    const double hi = lo + res;
    const double e = p[a] < lo ? lo - p[a] : (p[a] > hi ? p[a] - hi : 0.0);
    d2 += e * e;
  }
  return d2;
}

// `Surface` maps an occupied voxel's index to its VoxelSurface (nullptr: the whole cube is occupied;
// MapConfig::surface_voxels). Asked only for voxels the lookup says are occupied; unknown voxels are
// always whole cubes.
inline const VoxelSurface* no_surface(const Eigen::Vector3i&) noexcept { return nullptr; }

/// Whether the sphere (c, r), which meets the cube of an occupied voxel, meets its occupied part: the
/// whole cube without a surface, else the part behind the surface's plane (and in front of its back
/// plane, a slab's); the test is against the planes alone, so it is conservative where the sphere's
/// nearest point to them lies outside the cube.
/// Squared distance from p to the box [lo, hi] (0 inside; an infinite bound clips nothing).
inline double distance2_to_box(const Eigen::Vector3d& p, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) noexcept {
  double d2 = 0.0;
  for (int a = 0; a < 3; ++a) {
    const double e = p[a] < lo[a] ? lo[a] - p[a] : (p[a] > hi[a] ? p[a] - hi[a] : 0.0);
    d2 += e * e;
  }
  return d2;
}

inline bool meets_occupied_part(const VoxelSurface* s, const Eigen::Vector3d& c, double r) noexcept {
  if (s == nullptr) return true;
  const double h = s->normal.dot(c);
  if (distance2_to_box(c, s->part_min_m, s->part_max_m) > r * r) return false;  // clear of the clipped part across
  return !(h - r > s->offset_m) && !(h + r < s->back_offset_m);  // a NaN meets
}

/// A lower bound on the distance from p to the occupied part of voxel `index` (its cube, or the cube
/// behind `s`'s plane, or between its two, clipped across by its part box): the larger of the distances
/// to the cube ∩ part box and to the half space (or slab). A sphere of radius r about p meets that part
/// per meets_occupied_part() exactly when this is ≤ r (and the cube's).
inline double occupied_distance(const Eigen::Vector3d& p, const Eigen::Vector3i& index, double res,
                                const VoxelSurface* s) noexcept {
  if (s == nullptr) return std::sqrt(distance2_to_voxel(p, index, res));
  const Eigen::Vector3d corner = index.cast<double>() * res;
  const double cube = std::sqrt(distance2_to_box(p, corner.cwiseMax(s->part_min_m),
                                                 (corner + Eigen::Vector3d::Constant(res)).cwiseMin(s->part_max_m)));
  const double h = s->normal.dot(p);
  const double plane = std::max(h - s->offset_m, s->back_offset_m - h);
  return std::isnan(plane) ? 0.0 : std::max(cube, plane);
}

template <class Lookup, class Surface = decltype(&no_surface)>
bool sphere_free(const Lookup& lookup, const Eigen::Vector3i& map_lo, const Eigen::Vector3i& map_hi, const Eigen::Vector3d& c,
                 double r, double res, const Surface& surface = &no_surface) noexcept {
  if (!finite(c) || !std::isfinite(r) || r < 0.0) return false;
  const Eigen::Vector3i lo = voxel_index(c - Eigen::Vector3d::Constant(r), res);
  const Eigen::Vector3i hi = voxel_index(c + Eigen::Vector3d::Constant(r), res);
  // The voxel holding c − r (or c + r) on an axis, beside c's on the others, is within r of c: a box
  // reaching outside the range meets an unknown voxel. This also refuses a clamped index: a sphere
  // about a far point (1e300) met none of the voxels it looked at (they were farther than r) and was
  // answered free.
  if (!within(map_lo, map_hi, lo, hi)) return false;
  const double r2 = r * r;
  Eigen::Vector3i i;
  for (i.z() = lo.z(); i.z() <= hi.z(); ++i.z())
    for (i.y() = lo.y(); i.y() <= hi.y(); ++i.y())
      for (i.x() = lo.x(); i.x() <= hi.x(); ++i.x())
        if (distance2_to_voxel(c, i, res) <= r2) {
          const VoxelState st = lookup(i);
          if (st == VoxelState::free) continue;
          if (st == VoxelState::occupied && !meets_occupied_part(surface(i), c, r)) continue;
          return false;
        }
  return true;
}

template <class Lookup>
bool box_free(const Lookup& lookup, const Eigen::Vector3i& map_lo, const Eigen::Vector3i& map_hi, const Eigen::Vector3d& c,
              const Eigen::Vector3d& half, double res) noexcept {
  if (!finite(c) || !finite(half) || (half.array() < 0.0).any()) return false;
  const Eigen::Vector3i lo = voxel_index(c - half, res);
  const Eigen::Vector3i hi = voxel_index(c + half, res);
  if (!within(map_lo, map_hi, lo, hi)) return false;  // every voxel of the box is looked up
  Eigen::Vector3i i;
  for (i.z() = lo.z(); i.z() <= hi.z(); ++i.z())
    for (i.y() = lo.y(); i.y() <= hi.y(); ++i.y())
      for (i.x() = lo.x(); i.x() <= hi.x(); ++i.x())
        if (lookup(i) != VoxelState::free) return false;
  return true;
}

// Spheres every s ≤ res along a→b with radius sqrt(r² + (s/2)²): any point within r of the segment is
// within that radius of its nearest sample, so the union of the spheres covers the swept capsule. At
// s = res = 0.2 m and r = 0.29 m the enlargement is 1.7 cm.
inline bool never_known_clear(const Eigen::Vector3d&, double) noexcept { return false; }

// `known_clear(p, radius)` may answer true for a sphere it knows to be free (an accelerator).
template <class Lookup, class KnownClear = decltype(&never_known_clear), class Surface = decltype(&no_surface)>
bool segment_free(const Lookup& lookup, const Eigen::Vector3i& map_lo, const Eigen::Vector3i& map_hi, const Eigen::Vector3d& a,
                  const Eigen::Vector3d& b, double r, double res, KnownClear known_clear = &never_known_clear,
                  const Surface& surface = &no_surface) noexcept {
  if (!finite(a) || !finite(b) || !std::isfinite(r) || r < 0.0) return false;
  // The box of the two ends' spheres leaves the range on an axis only where one of them does, and
  // that sphere is not free: refused before any lookup.
  const Eigen::Vector3d rr = Eigen::Vector3d::Constant(r);
  if (!within(map_lo, map_hi, voxel_index(a.cwiseMin(b) - rr, res), voxel_index(a.cwiseMax(b) + rr, res))) return false;
  auto free = [&](const Eigen::Vector3d& p, double radius) {
    return known_clear(p, radius) || sphere_free(lookup, map_lo, map_hi, p, radius, res, surface);
  };
  // Ends first: most refused edges fail there or near, and two free ends lie in the range, so the
  // sample count below is bounded by the map's diagonal (a far end made it a cast of an unbounded
  // double to int).
  if (!free(a, r) || !free(b, r)) return false;
  const double length = (b - a).norm();
  const double step = res;
  const auto n = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(length / step)));
  const double s = length / static_cast<double>(n);
  const double r_cover = std::sqrt(r * r + 0.25 * s * s);
  for (std::int64_t k = 1; k <= n; ++k) {
    // Sample at the middle of each step: together with the ends every point of the segment is within
    // s/2 of a sample.
    const Eigen::Vector3d p = a + (b - a) * ((static_cast<double>(k) - 0.5) / static_cast<double>(n));
    if (!free(p, r_cover)) return false;
  }
  return true;
}

// Exact voxel traversal (Amanatides & Woo) of origin + t·dir, t ∈ [0, range] with dir normalised.
template <class Lookup>
RayCount cast(const Lookup& lookup, const Eigen::Vector3i& lo, const Eigen::Vector3i& hi, const Eigen::Vector3d& origin,
              const Eigen::Vector3d& direction, double range, double res) noexcept {
  RayCount out;
  const double norm = direction.norm();
  if (!finite(origin) || !finite(direction) || !(norm > 0.0) || !std::isfinite(range) || range < 0.0) return out;
  const Eigen::Vector3d d = direction / norm;
  Eigen::Vector3i i = voxel_index(origin, res);
  Eigen::Vector3i step;
  Eigen::Vector3d t_max, t_delta;
  const double inf = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (d[a] > 0.0) {
      step[a] = 1;
      t_max[a] = ((i[a] + 1) * res - origin[a]) / d[a];
      t_delta[a] = res / d[a];
    } else if (d[a] < 0.0) {
      step[a] = -1;
      t_max[a] = (i[a] * res - origin[a]) / d[a];
      t_delta[a] = -res / d[a];
    } else {
      step[a] = 0;
      t_max[a] = inf;
      t_delta[a] = inf;
    }
  }
  double t = 0.0;
  while (t <= range) {
    if ((i.array() < lo.array()).any() || (i.array() > hi.array()).any()) {
      out.left_bounds = true;
      return out;
    }
    const VoxelState s = lookup(i);
    if (s == VoxelState::occupied) {
      out.hit = true;
      return out;
    }
    if (s == VoxelState::free) ++out.free; else ++out.unknown;
    int a = 0;
    if (t_max[1] < t_max[a]) a = 1;
    if (t_max[2] < t_max[a]) a = 2;
    t = t_max[a];
    t_max[a] += t_delta[a];
    i[a] += step[a];
  }
  return out;
}

/// SAF-001's rule for a path's start (path_seen_free, and the planners' motions from their start). A
/// robot already closer to the map's obstacles than the check radius (pushed near a wall, or a map that
/// changed under it) is `c0_m` from the nearest occupied part (occupied_distance) or unknown voxel. A
/// voxel that is not free blocks a sample's sphere of radius r where its occupied part is within r,
/// nearer than it was from the start (`d0_m`), and nearer than c0 + kLeaveRegain · s at arc length s.
/// The robot may keep its distance to each voxel (a hover sweep beside a bracket) or leave by regaining
/// clearance at half the rate it flies: a corner of three walls along its diagonal (clearance grows at
/// 1/√3 of the distance flown), a wall at 30° or more. Flying along a wall inside the margin comes
/// closer to the voxels ahead and is refused past the start; after 2 (r − c0) at most the full radius
/// holds. A start with nothing within r gets the plain test.
inline constexpr double kLeaveRegain = 0.5;
inline bool blocks_leaving(double d_m, double d0_m, double c0_m, double s_m, double r) noexcept {
  return d_m <= r && d_m < d0_m && d_m < c0_m + kLeaveRegain * s_m;
}

/// The start's clearance for blocks_leaving(): the least occupied_distance() from `start` to a voxel that
/// is not free within `reach_m` of it (∞ if none). `state(i)` and `surface(i)` look voxel i up.
template <class State, class Surface>
double start_clearance(const State& state, const Surface& surface, const Eigen::Vector3d& start, double reach_m, double res) noexcept {
  double c0 = std::numeric_limits<double>::infinity();
  const Eigen::Vector3i lo = voxel_index(start - Eigen::Vector3d::Constant(reach_m), res);
  const Eigen::Vector3i hi = voxel_index(start + Eigen::Vector3d::Constant(reach_m), res);
  Eigen::Vector3i i;
  for (i.z() = lo.z(); i.z() <= hi.z(); ++i.z())
    for (i.y() = lo.y(); i.y() <= hi.y(); ++i.y())
      for (i.x() = lo.x(); i.x() <= hi.x(); ++i.x()) {
        if (distance2_to_voxel(start, i, res) > reach_m * reach_m) continue;
        const VoxelState st = state(i);
        if (st == VoxelState::free) continue;
        c0 = std::min(c0, occupied_distance(start, i, res, st == VoxelState::occupied ? surface(i) : nullptr));
      }
  return c0;
}

/// The spheres path_seen_free checks on the segment a→b: `a` (when `with_a`) and `b` at radius r, and
/// between them one at the middle of each of n = ⌈|b − a| / step⌉ equal steps, its radius grown to
/// sqrt(r² + (s/2)²) to cover the capsule (as segment_free). fn(p, radius) returns false to stop; the
/// answer is whether no call did.
template <class Fn>
bool for_each_cover_sphere(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r, double step, bool with_a, Fn&& fn) {
  const double len = (b - a).norm();
  const int n = std::max(1, static_cast<int>(std::ceil(len / step)));
  const double s = len / n;
  const double r_cover = std::sqrt(r * r + 0.25 * s * s);
  if (with_a && !fn(a, r)) return false;
  for (int j = 1; j <= n; ++j)
    if (!fn(a + (b - a) * ((j - 0.5) / n), r_cover)) return false;
  return fn(b, r);
}

/// The motion from a path's start `a` to `b` with the sphere of radius r, under blocks_leaving(): the
/// samples of for_each_cover_sphere at step res/2, s their distance from `a`. The same verdict as
/// path_seen_free gives that segment as a path's first (without a crossed opening).
template <class Lookup, class KnownClear = decltype(&never_known_clear), class Surface = decltype(&no_surface)>
bool segment_free_leaving(const Lookup& lookup, const Eigen::Vector3i& map_lo, const Eigen::Vector3i& map_hi, const Eigen::Vector3d& a,
                          const Eigen::Vector3d& b, double r, double res, KnownClear known_clear = &never_known_clear,
                          const Surface& surface = &no_surface) noexcept {
  if (!finite(a) || !finite(b) || !std::isfinite(r) || r < 0.0) return false;
  const Eigen::Vector3d rr = Eigen::Vector3d::Constant(r + res);
  if (!within(map_lo, map_hi, voxel_index(a.cwiseMin(b) - rr, res), voxel_index(a.cwiseMax(b) + rr, res))) return false;
  const double c0 = start_clearance(lookup, surface, a, r + res, res);
  return for_each_cover_sphere(a, b, r, 0.5 * res, true, [&](const Eigen::Vector3d& p, double radius) {
    if (known_clear(p, radius)) return true;
    const double s = (p - a).norm();
    const Eigen::Vector3i lo = voxel_index(p - Eigen::Vector3d::Constant(radius), res);
    const Eigen::Vector3i hi = voxel_index(p + Eigen::Vector3d::Constant(radius), res);
    const double r2 = radius * radius;
    Eigen::Vector3i i;
    for (i.z() = lo.z(); i.z() <= hi.z(); ++i.z())
      for (i.y() = lo.y(); i.y() <= hi.y(); ++i.y())
        for (i.x() = lo.x(); i.x() <= hi.x(); ++i.x()) {
          if (distance2_to_voxel(p, i, res) > r2) continue;
          const VoxelState st = lookup(i);
          if (st == VoxelState::free) continue;
          const VoxelSurface* sp = st == VoxelState::occupied ? surface(i) : nullptr;
          if (blocks_leaving(occupied_distance(p, i, res, sp), occupied_distance(a, i, res, sp), c0, s, radius)) return false;
        }
    return true;
  });
}

/// The robot's own vertex (or a path's start): the largest of `full` and robot_radius x {1, 0.75, 0.5,
/// 0.25, 0} at which the sphere at p is free, or −1 when its centre is not in free space (its voxel not
/// free, or for an occupied voxel with a surface, behind that surface's plane plus margin). A robot pushed
/// near a wall (or whose map changed under it) may then leave with edges checked at that radius.
template <class Grid>
double free_radius_ladder(const Grid& grid, const Eigen::Vector3d& p, double full, double robot_radius) noexcept {
  for (double f : {-1.0, 1.0, 0.75, 0.5, 0.25, 0.0}) {
    const double r = f < 0.0 ? full : f * robot_radius;
    if (grid.sphere_free(p, r)) return r;
  }
  return -1.0;
}

}  // namespace manhole::planning::detail
