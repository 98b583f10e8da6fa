// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Synthetic scans for the planning tests: the inner walls of an axis-aligned box seen from a point.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

namespace manhole::planning::test {

/// Where the ray o + t d (t > 0) leaves the box (o inside).
inline Eigen::Vector3d box_exit(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::AlignedBox3d& box) {
  double t = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (d[a] > 0) t = std::min(t, (box.max()[a] - o[a]) / d[a]);
    if (d[a] < 0) t = std::min(t, (box.min()[a] - o[a]) / d[a]);
  }
  return o + t * d;
}

/// Returns of a full-sphere scan (n_az x n_el rays, elevations in ±max_el_deg) of the box's inner walls.
inline std::vector<Eigen::Vector3d> box_scan(const Eigen::Vector3d& o, const Eigen::AlignedBox3d& box, int n_az = 360,
                                             int n_el = 90, double max_el_deg = 89.0) {
  std::vector<Eigen::Vector3d> pts;
  const double deg = std::numbers::pi / 180.0;
  for (int e = 0; e < n_el; ++e) {
    const double el = (-max_el_deg + 2.0 * max_el_deg * e / (n_el - 1)) * deg;
    for (int a = 0; a < n_az; ++a) {
      const double az = 2.0 * std::numbers::pi * a / n_az;
      const Eigen::Vector3d d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      pts.push_back(box_exit(o, d, box));
    }
  }
  return pts;
}

/// Distance from p to the box's walls (p inside).
inline double wall_distance(const Eigen::Vector3d& p, const Eigen::AlignedBox3d& box) {
  return std::min((p - box.min()).minCoeff(), (box.max() - p).minCoeff());
}

}  // namespace manhole::planning::test
