// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/planning/occupancy_grid.hpp>

#include "voxel_queries.hpp"

namespace manhole::planning {

OccupancyGrid::OccupancyGrid(Eigen::Vector3i first, Eigen::Vector3i dims, double resolution_m, std::vector<VoxelState> states)
    : first_(first), dims_(dims), resolution_m_(resolution_m), states_(std::move(states)) {
  if (states_.size() != static_cast<std::size_t>(dims_.x()) * static_cast<std::size_t>(dims_.y()) * static_cast<std::size_t>(dims_.z()) ||
      (dims_.array() < 0).any()) {
    dims_.setZero();
    states_.clear();
  }
}

Eigen::AlignedBox3d OccupancyGrid::box() const {
  return {first_.cast<double>() * resolution_m_, (first_ + dims_).cast<double>() * resolution_m_};
}

VoxelState OccupancyGrid::state(const Eigen::Vector3d& p) const noexcept {
  if (!p.allFinite()) return VoxelState::unknown;
  return state_at(voxel_index(p, resolution_m_));
}

bool OccupancyGrid::sphere_free(const Eigen::Vector3d& c, double r) const noexcept {
  return detail::sphere_free([this](const Eigen::Vector3i& i) { return state_at(i); }, c, r, resolution_m_);
}
bool OccupancyGrid::box_free(const Eigen::Vector3d& c, const Eigen::Vector3d& h) const noexcept {
  return detail::box_free([this](const Eigen::Vector3i& i) { return state_at(i); }, c, h, resolution_m_);
}
bool OccupancyGrid::segment_free(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r) const noexcept {
  return detail::segment_free([this](const Eigen::Vector3i& i) { return state_at(i); }, a, b, r, resolution_m_);
}
RayCount OccupancyGrid::cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double range) const noexcept {
  return detail::cast([this](const Eigen::Vector3i& i) { return state_at(i); }, first_,
                      first_ + dims_ - Eigen::Vector3i::Ones(), o, d, range, resolution_m_);
}

}  // namespace manhole::planning
