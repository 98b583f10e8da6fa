// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/geometry/guarded.hpp>
#include <manhole/planning/seen_free.hpp>

#include "voxel_queries.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <optional>
#include <sstream>
#include <unordered_set>
#include <vector>

namespace manhole::planning {

double plate_slab_half_m(double resolution_m) noexcept { return 0.5 * std::sqrt(3.0) * resolution_m + 0.05; }

Result<SeenFreeCheck> path_seen_free(const VolumetricMap& map, std::span<const Eigen::Vector3d> path, double radius_m,
                                     std::span<const Opening> crossing) {
  return geometry::guarded<SeenFreeCheck>(Status::internal_error, "seen free", [&]() -> Result<SeenFreeCheck> {
  using R = Result<SeenFreeCheck>;
  if (path.size() < 2) return R::failure(Status::invalid_argument, "seen free: a path needs two or more points");
  double length = 0.0;
  for (std::size_t i = 0; i < path.size(); ++i) {
    if (!path[i].allFinite() || path[i].cwiseAbs().maxCoeff() > 1e6)
      return R::failure(Status::invalid_argument, "seen free: path point " + std::to_string(i) + " is non-finite or farther than 1e6 m");
    if (i > 0) length += (path[i] - path[i - 1]).norm();
  }
  if (!std::isfinite(radius_m) || radius_m < 0.0 || radius_m > 5.0)
    return R::failure(Status::invalid_argument, "seen free: radius " + std::to_string(radius_m) + " m not in [0, 5]");
  if (!(length <= 1e4)) return R::failure(Status::invalid_argument, "seen free: path longer than 10 km");
  const double res = map.resolution_m();
  struct Slab {
    Eigen::Vector3d c, n;
    double half, reach, start_side;
  };
  std::vector<Slab> slabs;
  for (const auto& o : crossing) {
    const double nn = o.normal.norm();
    if (!o.center_m.allFinite() || !std::isfinite(nn) || !(nn > 1e-9) || !std::isfinite(o.width_m) || !std::isfinite(o.height_m))
      return R::failure(Status::invalid_argument, "seen free: a crossed opening with a non-finite centre or size or a zero normal");
    const Eigen::Vector3d n = o.normal / nn;
    slabs.push_back({o.center_m, n, plate_slab_half_m(res), 0.5 * std::max(o.width_m, o.height_m) + radius_m + std::sqrt(3.0) * res,
                     n.dot(path.front() - o.center_m) < 0.0 ? -1.0 : 1.0});
  }
  auto exempt = [&](const Eigen::Vector3d& v) {
    for (const auto& s : slabs) {
      const double h = s.n.dot(v - s.c);
      if (std::abs(h) <= s.half && (v - s.c - h * s.n).norm() <= s.reach) return true;
    }
    return false;
  };
  SeenFreeCheck out;
  const double step = 0.5 * res;
  struct KeyHash {
    std::size_t operator()(const Eigen::Vector3i& i) const noexcept {
      return std::hash<std::uint64_t>{}((static_cast<std::uint64_t>(static_cast<std::uint32_t>(i.x())) * 0x9E3779B97F4A7C15ULL) ^
                                        (static_cast<std::uint64_t>(static_cast<std::uint32_t>(i.y())) << 21) ^
                                        (static_cast<std::uint64_t>(static_cast<std::uint32_t>(i.z())) << 42));
    }
  };
  std::unordered_set<Eigen::Vector3i, KeyHash> seen;  // voxels already looked up (a path revisits its neighbours)
  // SAF-001's start rule (detail::blocks_leaving): the start's clearance to what this check looks at
  // (the crossed plate's slab aside).
  std::optional<VoxelSurface> held;
  const double c0 = detail::start_clearance(
      [&](const Eigen::Vector3i& i) {
        const Eigen::Vector3d v = voxel_center(i, res);
        return exempt(v) ? VoxelState::free : map.state(v);
      },
      [&](const Eigen::Vector3i& i) -> const VoxelSurface* {
        held = map.surface(voxel_center(i, res));
        return held ? &*held : nullptr;
      },
      path.front(), radius_m + res, res);
  // `walked_m`: the sample's arc length from the path's start.
  auto check_sphere = [&](const Eigen::Vector3d& p, double r, double walked_m) -> bool {
    const Eigen::Vector3i lo = voxel_index(p - Eigen::Vector3d::Constant(r), res);
    const Eigen::Vector3i hi = voxel_index(p + Eigen::Vector3d::Constant(r), res);
    Eigen::Vector3i i;
    for (i.z() = lo.z(); i.z() <= hi.z(); ++i.z())
      for (i.y() = lo.y(); i.y() <= hi.y(); ++i.y())
        for (i.x() = lo.x(); i.x() <= hi.x(); ++i.x()) {
          const double d2 = detail::distance2_to_voxel(p, i, res);
          if (d2 > r * r) continue;
          const Eigen::Vector3d v = voxel_center(i, res);
          if (exempt(v)) {
            ++out.voxels_exempt;
            continue;
          }
          // Only free voxels are remembered: whether an occupied voxel with a surface blocks depends on
          // where the sphere is.
          if (seen.contains(i)) continue;
          ++out.voxels_checked;
          const VoxelState st = map.state(v);
          if (st == VoxelState::free) {
            seen.insert(i);
            continue;
          }
          // The distance to the voxel's occupied part (its cube, or with a surface the cube behind the
          // surface's plane; MapConfig::surface_voxels), the same for the sample and the start.
          const std::optional<VoxelSurface> surface = st == VoxelState::occupied ? map.surface(v) : std::nullopt;
          const VoxelSurface* sp = surface ? &*surface : nullptr;
          const double d = detail::occupied_distance(p, i, res, sp);
          // Near the start the robot may keep its distance to what it is already too close to, or leave
          // it by regaining clearance (detail::blocks_leaving). Free at a radius stays free at every
          // smaller one: a smaller radius sees the same or a larger start clearance and checks smaller
          // spheres, and a covering sphere grows by less than the regained clearance (generated tank 100: a rule that asked whether the
          // start's sphere held the voxel made the monitor refuse at 0.19 m what passed at 0.24 m).
          if (!detail::blocks_leaving(d, detail::occupied_distance(path.front(), i, res, sp), c0, walked_m, r)) continue;
          out.blocking = st;
          out.where_m = v;
          for (const auto& s : slabs)
            if (s.start_side * s.n.dot(v - s.c) < 0.0) out.beyond = true;
          return false;
        }
    return true;
  };
  bool ok = true;
  double walked = 0.0;  // arc length to path[k]
  for (std::size_t k = 0; ok && k + 1 < path.size(); ++k) {
    // A point within r of a step is within sqrt(r² + (h/2)²) of the step's middle (its foot on the
    // step is within h/2 of the middle, at a right angle), as in segment_free.
    ok = detail::for_each_cover_sphere(path[k], path[k + 1], radius_m, step, k == 0, [&](const Eigen::Vector3d& p, double r) {
      return check_sphere(p, r, walked + (p - path[k]).norm());
    });
    walked += (path[k + 1] - path[k]).norm();
    if (seen.size() > 200000) seen.clear();  // bounded memory on long paths: a voxel may then be looked up twice
  }
  std::ostringstream m;
  m.precision(3);
  if (ok) {
    out.free = true;
    m << "seen free: " << out.voxels_checked << " voxels";
    if (out.voxels_exempt > 0) m << " (" << out.voxels_exempt << " in the crossed plate's slab left to the raw returns)";
  } else {
    const Eigen::Vector3d& w = out.where_m;
    m << "blocked: ";
    if (out.beyond) m << "beyond " << (out.blocking == VoxelState::unknown ? "not observed" : "occupied") << ": ";
    else if (out.blocking == VoxelState::unknown) m << "not observed: ";
    m << to_string(out.blocking) << " voxel at (" << w.x() << ", " << w.y() << ", " << w.z() << ")";
    for (const auto& sl : slabs)
      if (out.beyond) {
        m << " " << std::abs(sl.n.dot(w - sl.c)) << " m beyond the opening's plane";
        break;
      }
  }
  out.reason = m.str();
  return R::success(std::move(out));
});
}

Result<LineOfSight> line_of_sight(const VolumetricMap& map, const Eigen::Vector3d& from, const Opening& o) {
  return geometry::guarded<LineOfSight>(Status::internal_error, "line of sight", [&]() -> Result<LineOfSight> {
  using R = Result<LineOfSight>;
  const double nn = o.normal.norm();
  if (!from.allFinite() || !o.center_m.allFinite() || !std::isfinite(nn) || !(nn > 1e-9) || !std::isfinite(o.width_m) ||
      !std::isfinite(o.height_m) || !(o.width_m > 0.0) || !(o.height_m > 0.0))
    return R::failure(Status::invalid_argument, "line of sight: non-finite input, a zero normal or sizes not > 0");
  const Eigen::Vector3d n = o.normal / nn;
  const Eigen::Vector3d b1 = n.unitOrthogonal(), b2 = n.cross(b1);
  const double res = map.resolution_m();
  const double stop = plate_slab_half_m(res) + res;
  const double rho = 0.4 * std::min(o.width_m, o.height_m);
  // An occupied voxel on the ray blocks it, unless the voxel knows its surface and the ray passes only
  // its free front part: the layer above a deck holds the deck's range-noise tail in its bottom
  // centimetres, and a 30° view over it sees the opening (generated tank 1). Where the whole-cube walk
  // (cast) finds an occupied voxel, the ray is sampled every centimetre against the surfaces.
  // The plate's own voxels at the rim (the slab path_seen_free leaves to the raw returns, within a voxel
  // diagonal of the opening) do not hide it: beside the hole they hold returns over part of their face
  // only, have no surface, and stand a voxel proud of the plate (generated tank 62: every side view of a
  // deck manhole from above refused).
  const double slab = plate_slab_half_m(res);
  const double rim_reach = 0.5 * std::max(o.width_m, o.height_m) + std::sqrt(3.0) * res;
  auto own_plate = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector3d v = voxel_center(voxel_index(p, res), res) - o.center_m;
    const double h = n.dot(v);
    return std::abs(h) <= slab && (v - h * n).norm() <= rim_reach;
  };
  auto blocked = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& u, double range) {
    if (!map.cast(a, u, range).hit) return false;
    const int steps = static_cast<int>(std::ceil(range / 0.01));
    for (int j = 0; j <= steps; ++j) {
      const Eigen::Vector3d p = a + u * (range * j / std::max(steps, 1));
      if (map.state(p) != VoxelState::occupied || own_plate(p)) continue;
      const auto sf = map.surface(p);
      if (!sf) return true;
      const double h = sf->normal.dot(p);
      if (h <= sf->offset_m && h >= sf->back_offset_m && detail::distance2_to_box(p, sf->part_min_m, sf->part_max_m) == 0.0) return true;
    }
    return false;
  };
  LineOfSight out;
  std::ostringstream m;
  m.precision(3);
  for (int k = 0; k <= 8; ++k) {
    const double phi = 2.0 * 3.14159265358979323846 * (k - 1) / 8.0;
    const Eigen::Vector3d q = k == 0 ? o.center_m : Eigen::Vector3d(o.center_m + rho * (std::cos(phi) * b1 + std::sin(phi) * b2));
    const Eigen::Vector3d d = q - from;
    const double dist = d.norm();
    if (dist <= stop) continue;
    if (blocked(from, d / dist, dist - stop)) {
      m << "no line of sight: an occupied voxel on the ray to the opening's " << (k == 0 ? "centre" : "rim point " + std::to_string(k))
        << " (" << dist << " m)";
      out.reason = m.str();
      return R::success(std::move(out));
    }
  }
  out.clear = true;
  out.reason = "in line of sight (9 rays)";
  return R::success(std::move(out));
});
}

Result<LookThrough> look_through(std::span<const Eigen::Vector3d> points, const Eigen::Vector3d& origin, const Opening& o, double margin_m,
                                 double depth_behind_m, double plate_m) {
  return geometry::guarded<LookThrough>(Status::internal_error, "look through", [&]() -> Result<LookThrough> {
  using R = Result<LookThrough>;
  const double nn = o.normal.norm();
  if (!origin.allFinite() || !o.center_m.allFinite() || !std::isfinite(nn) || !(nn > 1e-9) || !std::isfinite(o.width_m) ||
      !std::isfinite(o.height_m) || !(o.width_m > 0.0) || !(o.height_m > 0.0))
    return R::failure(Status::invalid_argument, "look through: non-finite origin or opening, a zero normal or sizes not > 0");
  if (!std::isfinite(margin_m) || !std::isfinite(depth_behind_m) || !std::isfinite(plate_m) || margin_m < 0.0 || depth_behind_m < 0.0 ||
      plate_m < 0.0)
    return R::failure(Status::invalid_argument, "look through: margin and distances must be finite and >= 0");
  // The normal towards the origin: "beyond" is then a negative signed distance.
  Eigen::Vector3d n = o.normal / nn;
  if (n.dot(origin - o.center_m) < 0.0) n = -n;
  const double h0 = n.dot(origin - o.center_m);  // the origin's height over the plane (>= 0)
  const double small = std::min(o.width_m, o.height_m);
  const double radius = std::max(0.5 * small - margin_m, 0.25 * small);
  LookThrough out;
  for (const auto& q : points) {
    if (!q.allFinite()) continue;
    const double hq = n.dot(q - o.center_m);  // the return's signed distance from the plane
    if (h0 - hq <= 1e-9) continue;             // the ray does not come down to the plane
    const double t = h0 / (h0 - hq);           // where it meets the plane, as a fraction of origin -> q
    if (t > 1.0 && hq > plate_m) {
      // The return is in front of the plane: only its ray's direction says whether it points at the place.
      const Eigen::Vector3d hit = origin + t * (q - origin);
      const Eigen::Vector3d v = hit - o.center_m;
      if ((v - n.dot(v) * n).norm() <= radius) {
        ++out.rays;
        ++out.in_front;
      }
      continue;
    }
    const Eigen::Vector3d hit = origin + std::min(t, 1.0) * (q - origin);
    const Eigen::Vector3d v = hit - o.center_m;
    if ((v - n.dot(v) * n).norm() > radius) continue;
    ++out.rays;
    if (hq < -depth_behind_m) ++out.behind;
    else if (hq <= plate_m) ++out.on_plate;
    else ++out.in_front;
  }
  return R::success(out);
});
}

}  // namespace manhole::planning
