// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// Voxel states and the answers of the map queries shared by VolumetricMap (the OctoMap octree) and
/// OccupancyGrid (a dense snapshot of it for the planner's inner loops).
///
/// Voxel i along an axis covers [i · res, (i + 1) · res) in world metres (OctoMap's key layout), so
/// both views agree voxel for voxel.

#include <manhole/planning/export.hpp>

#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <limits>
#include <string_view>

namespace manhole::planning {

/// What the map knows about a voxel. Unknown is never free.
enum class VoxelState : std::uint8_t {
  unknown = 0,   ///< Never observed (or outside the map's bounds).
  free = 1,      ///< Occupancy probability below the threshold.
  occupied = 2,  ///< Occupancy probability at or above the threshold.
};

/// "unknown", "free", "occupied".
[[nodiscard]] MANHOLE_PLANNING_EXPORT std::string_view to_string(VoxelState state) noexcept;

/// One ray walked voxel by voxel (exact traversal) from its origin to its range or to the first
/// occupied voxel, whichever comes first.
struct MANHOLE_PLANNING_EXPORT RayCount {
  int unknown = 0;        ///< Unknown voxels passed before the first occupied one.
  int free = 0;           ///< Free voxels passed.
  bool hit = false;       ///< The ray ended on an occupied voxel.
  bool left_bounds = false;  ///< The ray left the map's (or the grid's) bounds before its range.
};

/// The occupied part of an occupied voxel whose returns lie on one plane (MapConfig::surface_voxels): the
/// cube ∩ {x : back_offset_m ≤ normal · x ≤ offset_m}. Seen from one side, `normal` (unit) points out of
/// the surface towards the sensors that saw it, `offset_m` puts the plane at the returns' front plus the
/// margin (MapConfig::surface_margin_m) and the estimate's own uncertainty, so the surface lies inside,
/// and `back_offset_m` is −∞ (everything behind is occupied). A thin plate whose voxel face each side saw
/// whole is the slab between its two faces: `back_offset_m` is finite, the same margin behind its back.
/// A surface that ends inside the voxel (a stiffener's end halfway across it, whose face cells past the
/// end rays crossed on their way farther) is also clipped across the normal to the box
/// [part_min_m, part_max_m]: the face grid's end rows and columns that rays crossed and no return fell
/// in are left out, less the margin; ±∞ (the default) leaves the cube whole across.
/// A sphere (c, r) meets that part only if it meets the cube and the box, normal · c − r ≤ offset_m and
/// normal · c + r ≥ back_offset_m.
struct MANHOLE_PLANNING_EXPORT VoxelSurface {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< Unit normal (towards the sensors; + axis for a slab).
  double offset_m = 0.0;                              ///< Occupied where normal · x ≤ offset_m [m] (world frame).
  double back_offset_m = -std::numeric_limits<double>::infinity();  ///< ... and normal · x ≥ back_offset_m [m].
  /// ... and inside this box [m] (world frame; −∞ per axis: not clipped there).
  Eigen::Vector3d part_min_m = Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity());
  /// Its upper corner [m] (+∞ per axis: not clipped there).
  Eigen::Vector3d part_max_m = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
};

/// The largest voxel index magnitude voxel_index() returns: a coordinate beyond ±kMaxVoxelIndex voxels
/// (over 53 000 km at 0.05 m) is clamped to it, and lies in no map. Maps and grids lie within
/// ±kMaxVoxelIndex / 2 voxels (VolumetricMap: ±30 000; OccupancyGrid refuses more), so a clamped index is
/// outside every map, and differences of indices and small offsets from them stay inside `int`.
inline constexpr int kMaxVoxelIndex = 1 << 30;

/// Integer voxel index of a world point: floor(p / res) per axis, clamped to [−kMaxVoxelIndex,
/// kMaxVoxelIndex] (a NaN quotient gives −kMaxVoxelIndex), so that any double has a defined index. Every
/// map query answers unknown / not free at a clamped index.
[[nodiscard]] inline Eigen::Vector3i voxel_index(const Eigen::Vector3d& p_m, double resolution_m) noexcept {
  // Clamped in double before the cast: converting a double outside int's range is undefined behaviour.
  auto axis = [resolution_m](double x) {
    const double f = std::floor(x / resolution_m);
    if (!(f > -kMaxVoxelIndex)) return -kMaxVoxelIndex;  // also NaN
    if (f >= kMaxVoxelIndex) return kMaxVoxelIndex;
    return static_cast<int>(f);
  };
  return {axis(p_m.x()), axis(p_m.y()), axis(p_m.z())};
}

/// Centre of voxel `index` [m].
[[nodiscard]] inline Eigen::Vector3d voxel_center(const Eigen::Vector3i& index, double resolution_m) noexcept {
  return (index.cast<double>() + Eigen::Vector3d::Constant(0.5)) * resolution_m;
}

}  // namespace manhole::planning
