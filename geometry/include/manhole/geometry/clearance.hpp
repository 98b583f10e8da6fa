// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// Corridor clearance: how close a polyline path (the traversal through a manhole) comes to a point
/// set (the LiDAR returns of the plate and rim), and whether a sphere swept along it stays clear.
/// A CGAL AABB tree over the path segments answers the nearest-segment query for each point; the
/// winning distance is then recomputed with CGAL's exact squared-distance in an exact kernel.

#include <manhole/geometry/export.hpp>
#include <manhole/geometry/points.hpp>
#include <manhole/geometry/status.hpp>

#include <Eigen/Core>

#include <cstddef>

namespace manhole::geometry {

/// The closest approach of a path to a point set.
struct MANHOLE_GEOMETRY_EXPORT Clearance {
  double distance_m = 0.0;                               ///< Minimum distance path ↔ points [m].
  Eigen::Vector3d closest_point = Eigen::Vector3d::Zero();  ///< The point of the set that is closest [m].
  Eigen::Vector3d path_point = Eigen::Vector3d::Zero();     ///< Where on the path that distance is reached [m].
  std::size_t point_index = 0;    ///< Index of closest_point in the input set.
  std::size_t segment_index = 0;  ///< Segment i joins path vertices i and i+1 (0 for a one-vertex path).
};

/// Minimum distance from a polyline (vertices in order; one vertex is a point, repeated vertices are
/// allowed) to a point set. Errors: empty_input (no vertices or no points), non_finite_input.
/// Ties go to the lowest point index, then the lowest segment index.
[[nodiscard]] MANHOLE_GEOMETRY_EXPORT Result<Clearance> path_clearance(PointSpan path, PointSpan points);

/// Whether a sphere of `radius_m` swept along `path` stays at least `margin_m` away from every point.
struct MANHOLE_GEOMETRY_EXPORT SweepCheck {
  Clearance clearance;   ///< The closest approach.
  double slack_m = 0.0;  ///< clearance.distance_m − radius_m − margin_m; ≥ 0 means clear [m].
  bool clear = false;    ///< slack_m ≥ 0.
};
/// Errors as path_clearance, plus invalid_argument for a negative or non-finite radius or margin.
[[nodiscard]] MANHOLE_GEOMETRY_EXPORT Result<SweepCheck> sphere_sweep_clear(PointSpan path, PointSpan points, double radius_m,
                                                    double margin_m);

}  // namespace manhole::geometry
