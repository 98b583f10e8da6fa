// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Deterministic point-set makers shared by the geometry unit tests.

#include <manhole/geometry/points.hpp>

#include <Eigen/Geometry>

#include <cmath>
#include <cstdint>
#include <random>

namespace manhole::geometry::test {

/// Points on the boundary of a width x height rectangle in the plane x = 0 (y horizontal, z vertical),
/// `n` points evenly along the perimeter, with Gaussian noise sigma_m along x.
inline Points3 rectangle_rim(double width_m, double height_m, int n, double sigma_m = 0.0, std::uint64_t seed = 7) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma_m > 0 ? sigma_m : 1.0);  // unused when sigma_m = 0
  Points3 pts;
  const double perimeter = 2 * (width_m + height_m);
  for (int i = 0; i < n; ++i) {
    double s = perimeter * i / n;
    double y = 0, z = 0;
    if (s < width_m) { y = s; z = 0; }
    else if ((s -= width_m) < height_m) { y = width_m; z = s; }
    else if ((s -= height_m) < width_m) { y = width_m - s; z = height_m; }
    else { s -= width_m; y = 0; z = height_m - s; }
    const double x = sigma_m > 0 ? noise(rng) : 0.0;
    pts.emplace_back(x, y - width_m / 2, z - height_m / 2);
  }
  return pts;
}

inline Points3 transformed(const Points3& pts, const Eigen::Isometry3d& t) {
  Points3 out;
  out.reserve(pts.size());
  for (const auto& p : pts) out.push_back(t * p);
  return out;
}

inline Eigen::Isometry3d some_pose() {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = (Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(-0.3, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  t.translation() = Eigen::Vector3d(2.0, -1.0, 1.5);
  return t;
}

}  // namespace manhole::geometry::test
