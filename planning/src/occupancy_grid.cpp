// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/planning/occupancy_grid.hpp>

#include "voxel_queries.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

namespace manhole::planning {

OccupancyGrid::OccupancyGrid(Eigen::Vector3i first, Eigen::Vector3i dims, double resolution_m, std::vector<VoxelState> states)
    : first_(first), dims_(dims), resolution_m_(resolution_m), states_(std::move(states)) {
  // Within ±kMaxVoxelIndex / 2 (voxel.hpp): index − first_ then fits in an int for any index
  // voxel_index() gives, and a clamped index is outside the grid.
  const Eigen::Matrix<std::int64_t, 3, 1> last = first_.cast<std::int64_t>() + dims_.cast<std::int64_t>() - Eigen::Matrix<std::int64_t, 3, 1>::Ones();
  if ((dims_.array() < 0).any() ||
      states_.size() != static_cast<std::size_t>(dims_.x()) * static_cast<std::size_t>(dims_.y()) * static_cast<std::size_t>(dims_.z()) ||
      (first_.array() < -kMaxVoxelIndex / 2).any() || (last.array() > kMaxVoxelIndex / 2).any() ||
      !std::isfinite(resolution_m) || resolution_m <= 0.0) {
    if (!std::isfinite(resolution_m) || resolution_m <= 0.0) resolution_m_ = 0.2;
    first_.setZero();
    dims_.setZero();
    states_.clear();
  }
}

OccupancyGrid::OccupancyGrid(Eigen::Vector3i first, Eigen::Vector3i dims, double resolution_m, std::vector<VoxelState> states,
                             std::vector<std::pair<Eigen::Vector3i, VoxelSurface>> surfaces)
    : OccupancyGrid(first, dims, resolution_m, std::move(states)) {
  surfaces_.reserve(surfaces.size());
  for (const auto& [index, s] : surfaces) {
    const std::ptrdiff_t l = linear(index);
    if (l < 0 || states_[static_cast<std::size_t>(l)] != VoxelState::occupied || !s.normal.allFinite() || !std::isfinite(s.offset_m) ||
        std::isnan(s.back_offset_m) || s.back_offset_m == std::numeric_limits<double>::infinity() || s.part_min_m.hasNaN() ||
        s.part_max_m.hasNaN() || (s.part_min_m.array() > s.part_max_m.array()).any())
      continue;
    surfaces_.emplace_back(l, s);
  }
  std::stable_sort(surfaces_.begin(), surfaces_.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  surfaces_.erase(std::unique(surfaces_.begin(), surfaces_.end(), [](const auto& a, const auto& b) { return a.first == b.first; }),
                  surfaces_.end());
}

const VoxelSurface* OccupancyGrid::surface_at(const Eigen::Vector3i& index) const noexcept {
  if (surfaces_.empty()) return nullptr;
  const std::ptrdiff_t l = linear(index);
  if (l < 0) return nullptr;
  const auto it = std::lower_bound(surfaces_.begin(), surfaces_.end(), l, [](const auto& e, std::ptrdiff_t v) { return e.first < v; });
  return it != surfaces_.end() && it->first == l ? &it->second : nullptr;
}

Eigen::AlignedBox3d OccupancyGrid::box() const {
  return {first_.cast<double>() * resolution_m_, (first_ + dims_).cast<double>() * resolution_m_};
}

VoxelState OccupancyGrid::state(const Eigen::Vector3d& p) const noexcept {
  if (!p.allFinite()) return VoxelState::unknown;
  return state_at(voxel_index(p, resolution_m_));
}

void OccupancyGrid::prepare_clearance(double radius_m) {
  clear_.clear();
  clear_radius_m_ = -1.0;
  if (!std::isfinite(radius_m) || radius_m < 0.0 || states_.empty()) return;
  const int k = static_cast<int>(std::floor(radius_m / resolution_m_)) + 1;
  // Separable minimum filter of (state == free) over a (2k+1)³ cube; outside the grid counts as not free.
  std::vector<std::uint8_t> a(states_.size()), b(states_.size());
  for (std::size_t i = 0; i < states_.size(); ++i) a[i] = states_[i] == VoxelState::free ? 1 : 0;
  const int n[3] = {dims_.x(), dims_.y(), dims_.z()};
  const std::ptrdiff_t stride[3] = {1, n[0], static_cast<std::ptrdiff_t>(n[0]) * n[1]};
  std::vector<std::uint8_t>* src = &a;
  std::vector<std::uint8_t>* dst = &b;
  for (int axis = 0; axis < 3; ++axis) {
    const int len = n[axis];
    const std::ptrdiff_t st = stride[axis];
    for (std::size_t base = 0; base < states_.size(); ++base) {
      // Visit each line once, from its first element.
      const auto coord = static_cast<int>((static_cast<std::ptrdiff_t>(base) / st) % len);
      if (coord != 0) continue;
      // Running count of non-free voxels in the window [i-k, i+k] (outside the line: non-free).
      int bad = 0;
      for (int j = -k; j <= k; ++j) bad += (j < 0 || j >= len) ? 1 : ((*src)[base + static_cast<std::size_t>(j * st)] == 0);
      for (int i = 0; i < len; ++i) {
        (*dst)[base + static_cast<std::size_t>(i * st)] = bad == 0 ? 1 : 0;
        const int out = i - k, in = i + k + 1;
        bad -= (out < 0 || out >= len) ? 1 : ((*src)[base + static_cast<std::size_t>(out * st)] == 0);
        bad += (in < 0 || in >= len) ? 1 : ((*src)[base + static_cast<std::size_t>(in * st)] == 0);
      }
    }
    std::swap(src, dst);
  }
  clear_ = std::move(*src);
  clear_radius_m_ = radius_m;
}

bool OccupancyGrid::clear_at(const Eigen::Vector3d& p, double r) const noexcept {
  if (clear_radius_m_ < 0.0 || !(r <= clear_radius_m_)) return false;
  const std::ptrdiff_t i = linear(voxel_index(p, resolution_m_));
  return i >= 0 && clear_[static_cast<std::size_t>(i)] != 0;
}

// The grid's index range [first_, first_ + dims_ − 1] (empty for an empty grid): outside it nothing is mapped.
bool OccupancyGrid::sphere_free(const Eigen::Vector3d& c, double r) const noexcept {
  if (c.allFinite() && clear_at(c, r)) return true;
  return detail::sphere_free([this](const Eigen::Vector3i& i) { return state_at(i); }, first_,
                             first_ + dims_ - Eigen::Vector3i::Ones(), c, r, resolution_m_,
                             [this](const Eigen::Vector3i& i) { return surface_at(i); });
}
bool OccupancyGrid::box_free(const Eigen::Vector3d& c, const Eigen::Vector3d& h) const noexcept {
  return detail::box_free([this](const Eigen::Vector3i& i) { return state_at(i); }, first_,
                          first_ + dims_ - Eigen::Vector3i::Ones(), c, h, resolution_m_);
}
bool OccupancyGrid::segment_free(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r) const noexcept {
  return detail::segment_free(
      [this](const Eigen::Vector3i& i) { return state_at(i); }, first_, first_ + dims_ - Eigen::Vector3i::Ones(), a, b, r,
      resolution_m_, [this](const Eigen::Vector3d& p, double radius) { return clear_at(p, radius); },
      [this](const Eigen::Vector3i& i) { return surface_at(i); });
}
bool OccupancyGrid::segment_free_leaving(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r) const noexcept {
  return detail::segment_free_leaving(
      [this](const Eigen::Vector3i& i) { return state_at(i); }, first_, first_ + dims_ - Eigen::Vector3i::Ones(), a, b, r,
      resolution_m_, [this](const Eigen::Vector3d& p, double radius) { return clear_at(p, radius); },
      [this](const Eigen::Vector3i& i) { return surface_at(i); });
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
