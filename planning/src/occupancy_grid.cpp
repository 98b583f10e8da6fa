// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/planning/occupancy_grid.hpp>

#include "voxel_queries.hpp"

#include <cstddef>
#include <limits>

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
// The same traversal as detail::cast (and the same counts: a test compares them), specialised for the
// dense array: a linear index stepped by strides and one bounds test per step on the axis that moved.
// The gain evaluation spends most of a planning iteration here.
RayCount OccupancyGrid::cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double range) const noexcept {
  RayCount out;
  const double norm = direction.norm();
  if (!origin.allFinite() || !direction.allFinite() || !(norm > 0.0) || !std::isfinite(range) || range < 0.0) return out;
  const Eigen::Vector3d d = direction / norm;
  const double res = resolution_m_;
  Eigen::Vector3i i = voxel_index(origin, res) - first_;
  if ((i.array() < 0).any() || (i.array() >= dims_.array()).any()) {
    out.left_bounds = true;
    return out;
  }
  const std::ptrdiff_t stride[3] = {1, dims_.x(), static_cast<std::ptrdiff_t>(dims_.x()) * dims_.y()};
  std::ptrdiff_t idx = i.x() + stride[1] * i.y() + stride[2] * i.z();
  int step[3];
  std::ptrdiff_t dstep[3];
  double t_max[3], t_delta[3];
  const double inf = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    // The same expressions as detail::cast, so that ties between axes break the same way.
    const int w = first_[a] + i[a];
    if (d[a] > 0.0) {
      step[a] = 1;
      t_max[a] = ((w + 1) * res - origin[a]) / d[a];
      t_delta[a] = res / d[a];
    } else if (d[a] < 0.0) {
      step[a] = -1;
      t_max[a] = (w * res - origin[a]) / d[a];
      t_delta[a] = -res / d[a];
    } else {
      step[a] = 0;
      t_max[a] = inf;
      t_delta[a] = inf;
    }
    dstep[a] = step[a] * stride[a];
  }
  const VoxelState* s = states_.data();
  double t = 0.0;
  while (t <= range) {
    const VoxelState v = s[idx];
    if (v == VoxelState::occupied) {
      out.hit = true;
      return out;
    }
    if (v == VoxelState::free) ++out.free; else ++out.unknown;
    int a = t_max[1] < t_max[0] ? 1 : 0;
    if (t_max[2] < t_max[a]) a = 2;
    t = t_max[a];
    t_max[a] += t_delta[a];
    i[a] += step[a];
    if (i[a] < 0 || i[a] >= dims_[a]) {
      if (t <= range) out.left_bounds = true;
      return out;
    }
    idx += dstep[a];
  }
  return out;
}

}  // namespace manhole::planning
