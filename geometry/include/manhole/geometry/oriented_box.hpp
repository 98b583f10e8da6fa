// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// Minimal oriented bounding boxes (Algorithm 1, `orientedBoundingBox`).
///
/// For a near-planar set (a manhole rim) the box is computed in the fitted plane: the points are
/// projected onto it, CGAL's `convex_hull_2` gives their hull and CGAL's `min_rectangle_2` (rotating
/// calipers) the minimum-area enclosing rectangle, both in `Exact_predicates_inexact_constructions_kernel`
/// (EPICK): the hull's predicates are exact, the calipers' rectangles and area comparisons are rounded
/// constructions (≈1e-15 relative), so the rectangle is the minimum up to rounding and near-ties choose
/// the axes by rounding (docs/degeneracy.md; the exact-construction kernel was measured 40x slower). The
/// thickness is the extent along the normal. CGAL's 3-D `oriented_bounding_box` is wrapped for general sets, always seeded.

#include <manhole/geometry/export.hpp>
#include <manhole/geometry/plane.hpp>
#include <manhole/geometry/points.hpp>
#include <manhole/geometry/status.hpp>

#include <Eigen/Core>

#include <cstdint>
#include <string>

namespace manhole::geometry {

/// A box centred at `center` whose axes are the columns of `rotation` (right-handed, det = +1) and
/// whose full edge lengths along those axes are `extents_m`.
///
/// Convention for both box functions: axis 0 is the thinnest direction (for a planar box, the plane
/// normal), axis 1 the longest side, axis 2 the remaining side, so extents_m = [thickness, long, short]
/// with extents_m[1] ≥ extents_m[2]. Axis signs: axis 0 follows the plane normal's convention
/// (PlaneFitConfig), axis 1 is chosen so that it points along +y of orientation_from_normal(axis 0)
/// within ±90° (see pose.hpp), axis 2 = axis 0 × axis 1.
struct MANHOLE_GEOMETRY_EXPORT OrientedBox {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();           ///< Box centre [m].
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();     ///< Columns are the box axes.
  Eigen::Vector3d extents_m = Eigen::Vector3d::Zero();        ///< Full edge lengths [thickness, long, short] [m].

  /// Axis i as a unit vector.
  [[nodiscard]] Eigen::Vector3d axis(int i) const { return rotation.col(i); }
  /// True when `p` lies inside the box grown by `epsilon_m` on every side.
  [[nodiscard]] bool contains(const Eigen::Vector3d& p, double epsilon_m) const;
  /// Area of the face spanned by axes 1 and 2 [m²].
  [[nodiscard]] double face_area_m2() const noexcept { return extents_m[1] * extents_m[2]; }
  /// Volume [m³].
  [[nodiscard]] double volume_m3() const noexcept { return extents_m[0] * extents_m[1] * extents_m[2]; }
};

/// A planar minimal box and the plane it was computed in.
struct MANHOLE_GEOMETRY_EXPORT PlanarBox {
  OrientedBox box;            ///< The box (axis 0 = plane normal).
  PlaneFit fit;               ///< The TLS plane the points were projected onto.
  std::size_t hull_vertices = 0;  ///< Vertices of the 2-D convex hull of the projection.
};

/// Minimal-area oriented box of a near-planar set, in the set's own TLS plane.
/// Errors: empty_input, non_finite_input, too_few_points, collinear (as fit_plane).
[[nodiscard]] MANHOLE_GEOMETRY_EXPORT Result<PlanarBox> planar_min_box(PointSpan points, const PlaneFitConfig& config = {});

/// As `planar_min_box` but in a plane the caller already has (e.g. the RANSAC plane of the rim).
/// The points are projected onto `plane`; the thickness is their extent along its normal.
[[nodiscard]] MANHOLE_GEOMETRY_EXPORT Result<PlanarBox> planar_min_box_in_plane(PointSpan points, const Plane& plane,
                                                        const DegeneracyConfig& degeneracy = {});

/// Settings of the general 3-D box. CGAL's optimiser is randomised; the seed makes it repeatable.
struct MANHOLE_GEOMETRY_EXPORT Obb3Config {
  std::uint32_t seed = 1;        ///< CGAL::parameters::random_seed (never the clock).
  bool use_convex_hull = true;   ///< Let CGAL reduce the set to its 3-D hull first (faster, same box).

  /// Empty when valid, else the name of the offending member and why (every setting is valid: always empty).
  [[nodiscard]] std::string validate() const;
};

/// CGAL's `oriented_bounding_box` (an approximation of the optimal 3-D box, seeded), reported in the
/// same axis convention as the planar box. Needs 4 points not all in one plane: a coplanar set gets
/// Status::coplanar (use planar_min_box for it), a collinear one Status::collinear.
[[nodiscard]] MANHOLE_GEOMETRY_EXPORT Result<OrientedBox> oriented_box_3d(PointSpan points, const Obb3Config& config = {});

/// The PCA-aligned box in the TLS plane (axes = covariance eigenvectors): the comparison baseline,
/// and what the published detector does in spirit (no minimisation).
[[nodiscard]] MANHOLE_GEOMETRY_EXPORT Result<OrientedBox> pca_box(PointSpan points, const PlaneFitConfig& config = {});

}  // namespace manhole::geometry
