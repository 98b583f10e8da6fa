// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Helpers shared by the geometry sources; not part of the public API.

#include <manhole/geometry/plane.hpp>
#include <manhole/geometry/points.hpp>
#include <manhole/geometry/status.hpp>

#include <Eigen/Core>

#include <cstddef>
#include <optional>
#include <string>

namespace manhole::geometry::internal {

/// Mean and covariance computed around points[0] (shifting first keeps 1e9 m coordinates precise).
struct Moments {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  Eigen::Vector3d eigenvalues = Eigen::Vector3d::Zero();   // ascending
  Eigen::Matrix3d eigenvectors = Eigen::Matrix3d::Identity();  // columns, matching eigenvalues
};
Moments moments(PointSpan points);

/// The collinearity tolerance of DegeneracyConfig for a set of the given diameter and coordinate scale.
double collinear_tolerance_m(const DegeneracyConfig& config, double diameter_m, double max_abs_coordinate);

/// Largest |coordinate| of the set.
double max_abs_coordinate(PointSpan points);

/// Common input checks: empty, non-finite, fewer than `min_points` entries. nullopt when fine.
template <class T>
std::optional<Result<T>> check_input(PointSpan points, std::size_t min_points, const char* what) {
  if (points.empty()) return Result<T>::failure(Status::empty_input, std::string(what) + ": no points given");
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) {
      return Result<T>::failure(Status::non_finite_input,
                                std::string(what) + ": point " + std::to_string(i) + " has a NaN or infinite coordinate");
    }
  }
  if (points.size() < min_points) {
    return Result<T>::failure(Status::too_few_points, std::string(what) + ": " + std::to_string(points.size()) +
                                                          " points given, at least " + std::to_string(min_points) +
                                                          " needed");
  }
  return std::nullopt;
}

/// Makes the normal face `viewpoint` from `centroid`, with the documented tie rule.
Eigen::Vector3d orient_normal(Eigen::Vector3d normal, const Eigen::Vector3d& centroid, const Eigen::Vector3d& viewpoint);

/// Box frame: column 0 = axis0 (unit), column 1 = axis1 with its sign fixed by the convention of
/// oriented_box.hpp (+y of orientation_from_normal(axis0), +z on a tie), column 2 = their cross product.
Eigen::Matrix3d canonical_frame(const Eigen::Vector3d& axis0, Eigen::Vector3d axis1);

}  // namespace manhole::geometry::internal
