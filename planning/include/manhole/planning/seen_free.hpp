// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// The safety invariant "seen free" (docs/safety.md, SAF-001): a commanded path is flown only when the
/// robot sphere swept along it stays in voxels the map has observed free; unknown counts as occupied.
/// The one exception is the plate of an opening the path is meant to cross (the mission's current
/// target): at the map's resolution its rim voxels close a 0.6 m manhole, so voxels whose centre lies
/// within a slab about the opening's plane are left to the exact check against the raw returns
/// (planning::check_traversal); everything before and beyond that slab must be seen free.

#include <manhole/planning/export.hpp>
#include <manhole/planning/status.hpp>
#include <manhole/planning/traversal.hpp>
#include <manhole/planning/volumetric_map.hpp>
#include <manhole/planning/voxel.hpp>

#include <Eigen/Core>

#include <cstddef>
#include <span>
#include <string>

namespace manhole::planning {

/// The answer of path_seen_free().
struct MANHOLE_PLANNING_EXPORT SeenFreeCheck {
  bool free = false;                                    ///< Every checked voxel is free.
  VoxelState blocking = VoxelState::unknown;            ///< The first voxel that was not free (when !free).
  Eigen::Vector3d where_m = Eigen::Vector3d::Zero();    ///< Its centre [m].
  /// It lies beyond a crossed opening's plane (on the side away from the path's start): the space behind
  /// the opening is not observed (unknown) or holds an obstacle (occupied).
  bool beyond = false;
  std::size_t voxels_checked = 0;                       ///< Voxel lookups made (exempt ones not counted).
  std::size_t voxels_exempt = 0;                        ///< Voxels skipped in a crossed opening's plate slab.
  /// "seen free: 812 voxels", "blocked: beyond not observed: unknown voxel at (x, y, z) 0.62 m beyond the
  /// opening's plane", "blocked: occupied voxel at (...)", "blocked: not observed: unknown voxel at (...)".
  std::string reason;
};

/// Half the thickness of the slab about a crossed opening's plane left to the raw returns: a voxel
/// holding any part of a plate up to 5 cm thick (with the opening's centre estimate off by up to a few
/// cm) has its centre within res·√3/2 + 0.05 m of the plane [m].
[[nodiscard]] MANHOLE_PLANNING_EXPORT double plate_slab_half_m(double resolution_m) noexcept;

/// Checks the polyline `path_m` (two or more points) with the sphere of `radius_m` (robot radius plus
/// margin): every voxel whose cube comes within the sphere at any point of the path must be free, except
/// voxels whose centre lies within plate_slab_half_m() of the plane of one of `crossing` and within
/// `radius_m` + one voxel diagonal of its centre's normal line widened by half its larger side (the
/// plate around the opening the path passes). The path is sampled every res/2; each sample's sphere is
/// grown to cover the whole segment between samples. Errors: invalid_argument (fewer than two points,
/// non-finite points or points farther than 1e6 m from the origin, radius not in [0, 5] m, a path
/// longer than 10 km, a crossed opening with a non-finite centre or size or a zero normal).
///
/// A start closer than `radius_m` to what is not free (a robot pushed near a wall, or a map that changed
/// under it), by c0 [m], may keep its distance to each voxel or leave by regaining clearance: a voxel
/// blocks only where the path is nearer to it than the start was and, at arc length s, nearer than
/// c0 + s/2 (a hover sweep beside a bracket passes, a corner of three walls is left along its diagonal,
/// flying along a wall inside the margin is refused; the full radius after 2 (radius − c0) at most).
/// The planners' motions from their start follow the same rule (OccupancyGrid::segment_free_leaving).
/// (Between samples a voxel may come up to res/4 closer.)
[[nodiscard]] MANHOLE_PLANNING_EXPORT Result<SeenFreeCheck> path_seen_free(const VolumetricMap& map, std::span<const Eigen::Vector3d> path_m,
                                                                           double radius_m, std::span<const Opening> crossing = {});

/// The answer of line_of_sight().
struct MANHOLE_PLANNING_EXPORT LineOfSight {
  bool clear = false;   ///< No occupied voxel between the sensor and the opening.
  std::string reason;   ///< E.g. "in line of sight (9 rays)" or "no line of sight: occupied voxel on the ray to the rim point 3 (2.10 m)".
};

/// SAF-002: whether the map has no occupied voxel between a sensor at `from_m` and the opening: rays to
/// its centre and to 8 points on the circle of 0.4 x its smaller side about it, each walked voxel by
/// voxel up to plate_slab_half_m() + one voxel short of its end (the rim's own voxels are occupied).
/// Unknown voxels do not block (the frame itself will tell). Errors: invalid_argument (non-finite input,
/// a zero normal, sizes not finite and > 0).
[[nodiscard]] MANHOLE_PLANNING_EXPORT Result<LineOfSight> line_of_sight(const VolumetricMap& map, const Eigen::Vector3d& from_m,
                                                                        const Opening& opening);

/// The answer of look_through(): what the returns whose rays cross an opening's place met.
struct MANHOLE_PLANNING_EXPORT LookThrough {
  std::size_t rays = 0;      ///< Returns whose ray from the origin crosses the plane inside the disk.
  std::size_t behind = 0;    ///< Of them, at least `depth_behind_m` beyond the plane: they went through.
  std::size_t on_plate = 0;  ///< Within `plate_m` in front of the plane or less than `depth_behind_m` beyond it: a plate or a shallow pocket.
  std::size_t in_front = 0;  ///< More than `plate_m` in front of the plane (an occluder, the robot's cage): they say nothing.
  /// behind / (behind + on_plate); 0 when neither.
  [[nodiscard]] double open_fraction() const noexcept {
    const std::size_t n = behind + on_plate;
    return n > 0 ? static_cast<double>(behind) / static_cast<double>(n) : 0.0;
  }
};

/// SAF-003's evidence: whether the returns `points_m` seen from `origin_m` (one frame, world frame) look
/// through the opening's place or meet a plate there. A return counts when its ray from the origin crosses
/// the opening's plane, in front of the return, inside the disk of radius 0.5 x its smaller side less
/// `margin_m` (at least a quarter of the smaller side) about its centre: the disk lies inside the opening
/// whatever its in-plane orientation. The detector's own test of the inside of a rim, on the mission's
/// estimate of the opening rather than on a rim the detector accepted. Errors: invalid_argument
/// (non-finite origin or opening, a zero normal, sizes not finite and > 0, margin or distances not finite
/// and >= 0). Non-finite points are skipped.
[[nodiscard]] MANHOLE_PLANNING_EXPORT Result<LookThrough> look_through(std::span<const Eigen::Vector3d> points_m, const Eigen::Vector3d& origin_m,
                                                                       const Opening& opening, double margin_m, double depth_behind_m,
                                                                       double plate_m);

}  // namespace manhole::planning
