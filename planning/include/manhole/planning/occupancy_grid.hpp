// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// A dense, immutable snapshot of the volumetric map over a box: one byte per voxel, so the planner's
/// millions of lookups per iteration (robot spheres, edges, gain rays) are array reads instead of
/// octree descents. Same voxel layout and the same query semantics as VolumetricMap.

#include <manhole/planning/voxel.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace manhole::planning {

class OccupancyGrid {
 public:
  /// An empty grid: every query says unknown / not free.
  OccupancyGrid() = default;
  /// `states` holds dims.x · dims.y · dims.z voxel states, x fastest; voxel (0,0,0) of the grid is
  /// world voxel `first`. Outside the grid everything is unknown. Used by VolumetricMap::snapshot().
  OccupancyGrid(Eigen::Vector3i first, Eigen::Vector3i dims, double resolution_m, std::vector<VoxelState> states);

  [[nodiscard]] double resolution_m() const noexcept { return resolution_m_; }
  [[nodiscard]] const Eigen::Vector3i& first() const noexcept { return first_; }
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
  /// State of the voxel containing `p_m`.
  [[nodiscard]] VoxelState state(const Eigen::Vector3d& p_m) const noexcept;
  /// Every voxel whose cube comes within `radius_m` of `center_m` is free (false for a non-finite
  /// or negative input).
  [[nodiscard]] bool sphere_free(const Eigen::Vector3d& center_m, double radius_m) const noexcept;
  /// Every voxel whose cube meets the axis-aligned box is free.
  [[nodiscard]] bool box_free(const Eigen::Vector3d& center_m, const Eigen::Vector3d& half_extents_m) const noexcept;
  /// The robot sphere swept from a to b stays in free voxels (docs/planning.md: spheres every res/2,
  /// radius enlarged to cover the capsule between them).
  [[nodiscard]] bool segment_free(const Eigen::Vector3d& a_m, const Eigen::Vector3d& b_m, double radius_m) const noexcept;
  /// Walks the ray origin + t · direction, t ∈ [0, range_m] (direction need not be unit).
  [[nodiscard]] RayCount cast(const Eigen::Vector3d& origin_m, const Eigen::Vector3d& direction,
                              double range_m) const noexcept;

 private:
  Eigen::Vector3i first_ = Eigen::Vector3i::Zero();
  Eigen::Vector3i dims_ = Eigen::Vector3i::Zero();
  double resolution_m_ = 0.2;
  std::vector<VoxelState> states_;
};

}  // namespace manhole::planning
