// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// A dense, immutable snapshot of the volumetric map over a box: one byte per voxel, so the planner's
/// millions of lookups per iteration (robot spheres, edges, gain rays) are array reads instead of
/// octree descents. Same voxel layout and the same query semantics as VolumetricMap.

#include <manhole/planning/export.hpp>
#include <manhole/planning/voxel.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace manhole::planning {

/// A dense copy of a box of voxel states (a snapshot of the map), for queries without the octree:
/// the planners' collision checks. Outside the box everything is unknown (never free).
class MANHOLE_PLANNING_EXPORT OccupancyGrid {
 public:
  /// An empty grid: every query says unknown / not free.
  OccupancyGrid() = default;
  /// `states` holds dims.x · dims.y · dims.z voxel states, x fastest; voxel (0,0,0) of the grid is
  /// world voxel `first`. Outside the grid everything is unknown. Used by VolumetricMap::snapshot().
  /// A `states` of another size than dims.x · dims.y · dims.z, a negative dimension, voxels beyond
  /// ±kMaxVoxelIndex / 2 (voxel.hpp), or a resolution that is not finite and > 0 (then 0.2 m is kept)
  /// give an empty grid.
  OccupancyGrid(Eigen::Vector3i first, Eigen::Vector3i dims, double resolution_m, std::vector<VoxelState> states);
  /// The same with the surfaces of occupied voxels (world voxel index, VoxelSurface): the sphere and
  /// segment queries then treat those voxels as occupied only behind their surface, as VolumetricMap
  /// does. Entries for voxels outside the grid or not occupied, and repeated ones after the first, are
  /// dropped; a surface with a non-finite member is dropped (the voxel stays a whole cube).
  OccupancyGrid(Eigen::Vector3i first, Eigen::Vector3i dims, double resolution_m, std::vector<VoxelState> states,
                std::vector<std::pair<Eigen::Vector3i, VoxelSurface>> surfaces);

  /// Voxel edge [m] (0.2 for a default-constructed grid).
  [[nodiscard]] double resolution_m() const noexcept { return resolution_m_; }
  /// World voxel index of the grid's voxel (0, 0, 0).
  [[nodiscard]] const Eigen::Vector3i& first() const noexcept { return first_; }
  /// Number of voxels along x, y, z (all 0 for an empty grid).
  [[nodiscard]] const Eigen::Vector3i& dims() const noexcept { return dims_; }
  /// World box covered by the grid [m].
  [[nodiscard]] Eigen::AlignedBox3d box() const;

  /// State of world voxel `index` (unknown outside the grid).
  [[nodiscard]] VoxelState state_at(const Eigen::Vector3i& index) const noexcept {
    const Eigen::Vector3i l = index - first_;
    if ((l.array() < 0).any() || (l.array() >= dims_.array()).any()) return VoxelState::unknown;
    return states_[static_cast<std::size_t>(l.x()) +
                   static_cast<std::size_t>(dims_.x()) *
                       (static_cast<std::size_t>(l.y()) + static_cast<std::size_t>(dims_.y()) * static_cast<std::size_t>(l.z()))];
  }
  /// The surface of world voxel `index` if it is occupied and has one (nullptr: a whole cube).
  [[nodiscard]] const VoxelSurface* surface_at(const Eigen::Vector3i& index) const noexcept;
  /// Occupied voxels with a surface.
  [[nodiscard]] std::size_t surface_count() const noexcept { return surfaces_.size(); }
  /// State of the voxel containing `p_m`.
  [[nodiscard]] VoxelState state(const Eigen::Vector3d& p_m) const noexcept;
  /// Every voxel whose cube comes within `radius_m` of `center_m` is free, or occupied with a surface
  /// the sphere stays in front of (VoxelSurface; false for a non-finite or negative input).
  [[nodiscard]] bool sphere_free(const Eigen::Vector3d& center_m, double radius_m) const noexcept;
  /// Every voxel whose cube meets the axis-aligned box is free.
  [[nodiscard]] bool box_free(const Eigen::Vector3d& center_m, const Eigen::Vector3d& half_extents_m) const noexcept;
  /// The robot sphere swept from a to b stays in free voxels or in front of occupied voxels' surfaces
  /// (docs/planning.md: spheres every res/2,
  /// radius enlarged to cover the capsule between them).
  [[nodiscard]] bool segment_free(const Eigen::Vector3d& a_m, const Eigen::Vector3d& b_m, double radius_m) const noexcept;
  /// The motion from a path's start `a_m`, whose own sphere need not be free, to `b_m`: within
  /// `radius_m`, a voxel that is not free blocks only where it is nearer than from `a_m` and nearer than
  /// the start's clearance plus half the distance flown (SAF-001's start rule and path_seen_free's
  /// samples every res/2: the same verdict as path_seen_free on that segment).
  [[nodiscard]] bool segment_free_leaving(const Eigen::Vector3d& a_m, const Eigen::Vector3d& b_m, double radius_m) const noexcept;
  /// Walks the ray origin + t · direction, t ∈ [0, range_m] (direction need not be unit).
  [[nodiscard]] RayCount cast(const Eigen::Vector3d& origin_m, const Eigen::Vector3d& direction,
                              double range_m) const noexcept;

  /// Precomputes an accelerator for sphere_free / segment_free with radii ≤ radius_m: for every voxel,
  /// whether all voxels within ±(⌊radius/res⌋ + 1) of it (a cube holding every voxel a sphere of that
  /// radius centred anywhere in it can meet) are free. A query whose centre lies in such a voxel is
  /// answered free at once; the others run the exact test. Answers are the same with or without it
  /// (an occupied voxel counts as not free here, whatever its surface: the accelerator only says yes
  /// where the exact test would).
  void prepare_clearance(double radius_m);

  /// The voxel states, x fastest (dims.x · dims.y · dims.z).
  [[nodiscard]] const std::vector<VoxelState>& states() const noexcept { return states_; }
  /// Linear index of world voxel `index`, or -1 outside the grid.
  [[nodiscard]] std::ptrdiff_t linear(const Eigen::Vector3i& index) const noexcept {
    const Eigen::Vector3i l = index - first_;
    if ((l.array() < 0).any() || (l.array() >= dims_.array()).any()) return -1;
    return l.x() + static_cast<std::ptrdiff_t>(dims_.x()) * (l.y() + static_cast<std::ptrdiff_t>(dims_.y()) * l.z());
  }

 private:
  Eigen::Vector3i first_ = Eigen::Vector3i::Zero();
  Eigen::Vector3i dims_ = Eigen::Vector3i::Zero();
  double resolution_m_ = 0.2;
  std::vector<VoxelState> states_;
  std::vector<std::pair<std::ptrdiff_t, VoxelSurface>> surfaces_;  // by linear index, ascending
  std::vector<std::uint8_t> clear_;   // prepare_clearance(): 1 = every voxel of the cube around it is free
  double clear_radius_m_ = -1.0;      // the radius clear_ was built for (< 0: none)
  [[nodiscard]] bool clear_at(const Eigen::Vector3d& p, double radius_m) const noexcept;
};

}  // namespace manhole::planning
