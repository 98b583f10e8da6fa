// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// Plane fitting (Algorithm 1, `fitPlane` and `removeOutliers`): total least squares, a seeded
/// RANSAC variant, outlier removal by perpendicular distance d_thp, and the exact degeneracy test
/// that decides whether a point set spans a plane at all (see docs/degeneracy.md).

#include <manhole/geometry/export.hpp>
#include <manhole/geometry/points.hpp>
#include <manhole/geometry/status.hpp>

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace manhole::geometry {

/// A plane n·x + offset = 0 with |n| = 1 (the paper's k_c = [α, β, γ, δ] = [n, offset]).
struct MANHOLE_GEOMETRY_EXPORT Plane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();  ///< Unit normal.
  double offset = 0.0;                                ///< δ: signed distance of the origin is `offset` [m].

  /// Signed perpendicular distance of `p` from the plane, positive on the side the normal points to [m].
  [[nodiscard]] double signed_distance(const Eigen::Vector3d& p) const noexcept { return normal.dot(p) + offset; }
};

/// A plane fitted to points, with how well it fits.
struct MANHOLE_GEOMETRY_EXPORT PlaneFit {
  Plane plane;                                     ///< The fitted plane.
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  ///< Mean of the points used [m].
  double rms_m = 0.0;                              ///< RMS perpendicular residual of the points used [m].
  std::size_t point_count = 0;                     ///< Number of points the plane was fitted to.
};

/// Tolerance model of the degeneracy test (docs/degeneracy.md). A set is treated as collinear when
/// CGAL's exact `collinear` predicate says so for its three extreme points a, b, c, or when c lies
/// within `tol = max(absolute_tolerance_m, relative_tolerance * |ab|, 64 ε max|coordinate|)` of line ab.
/// The last term is the rounding noise of the coordinates themselves, so huge coordinates (1e9 m)
/// cannot make noise look like a plane. The defaults are a measurement's precision, not double's: no
/// sensor resolves 1 µm, so a set that narrow (or narrower than 1e-6 of its length) has a "normal" chosen
/// by noise or by the decimals a file was written with (docs/degeneracy.md). For exact inputs (synthetic
/// sets, integer grids) set both to 0: the exact predicate and the rounding term alone decide.
struct MANHOLE_GEOMETRY_EXPORT DegeneracyConfig {
  double absolute_tolerance_m = 1e-6;  ///< Width below which a set is a line whatever its size [m] (1 µm).
  double relative_tolerance = 1e-6;    ///< Width below which a set is a line, relative to its diameter [-].

  /// Empty when valid, else the name of the offending member and why.
  [[nodiscard]] std::string validate() const;
};

/// Orientation convention of fitted normals. The eigenvector sign is arbitrary; this makes it
/// deterministic: the normal points towards `viewpoint` (for sensor-frame data the origin, i.e. the
/// normal faces the sensor). If the viewpoint lies on the plane, the largest-magnitude component of
/// the normal is made positive (first such component on ties).
struct MANHOLE_GEOMETRY_EXPORT PlaneFitConfig {
  Eigen::Vector3d viewpoint = Eigen::Vector3d::Zero();  ///< The normal faces this point [m].
  DegeneracyConfig degeneracy{};                        ///< When a set does not span a plane.

  /// Empty when valid (finite viewpoint, valid degeneracy), else the name of the offending member and why.
  [[nodiscard]] std::string validate() const;
};

/// Checks that `points` is non-empty, finite and spans a plane (not all on one line), using CGAL's
/// exact predicates on three extreme points. Returns ok or the reason (empty_input, non_finite_input,
/// too_few_points for fewer than 3 distinct points, collinear).
[[nodiscard]] MANHOLE_GEOMETRY_EXPORT Result<bool> check_spans_plane(PointSpan points, const DegeneracyConfig& config = {});

/// Total least squares plane: the normal is the eigenvector of the smallest eigenvalue of the
/// covariance of the points (Eigen's self-adjoint solver); never a NaN normal.
[[nodiscard]] MANHOLE_GEOMETRY_EXPORT Result<PlaneFit> fit_plane(PointSpan points, const PlaneFitConfig& config = {});

/// Indices of the points within `d_thp_m` of `plane` (perpendicular distance ≤ d_thp).
[[nodiscard]] MANHOLE_GEOMETRY_EXPORT std::vector<std::size_t> inlier_indices(PointSpan points, const Plane& plane, double d_thp_m);

/// The points of `points` at perpendicular distance ≤ d_thp_m from `plane` (Algorithm 1, removeOutliers).
struct MANHOLE_GEOMETRY_EXPORT OutlierRemoval {
  Points3 inliers;                  ///< Points kept, in input order [m].
  std::vector<std::size_t> kept;    ///< Their indices in the input.
  std::size_t removed = 0;          ///< How many were farther than d_thp.
};
/// Algorithm 1, removeOutliers: keeps the points within `d_thp_m` of `plane`. Errors for a negative or
/// non-finite threshold, or non-finite input.
[[nodiscard]] MANHOLE_GEOMETRY_EXPORT Result<OutlierRemoval> remove_outliers(PointSpan points, const Plane& plane, double d_thp_m);

/// Fit, remove outliers beyond d_thp, refit on the inliers: the paper's fitPlane + removeOutliers.
struct MANHOLE_GEOMETRY_EXPORT FitWithOutliersResult {
  PlaneFit fit;                     ///< Plane refitted to the inliers.
  OutlierRemoval outliers;          ///< Which points were kept.
};
/// fit_plane, then remove_outliers at `d_thp_m` from that plane, then fit_plane again on the inliers.
/// Errors: those of fit_plane for the input (invalid_argument for an invalid config, empty_input,
/// non_finite_input, too_few_points, collinear), invalid_argument for a negative or non-finite `d_thp_m`,
/// and those of fit_plane for the inliers (e.g. too_few_points or collinear when too few remain).
[[nodiscard]] MANHOLE_GEOMETRY_EXPORT Result<FitWithOutliersResult> fit_plane_remove_outliers(PointSpan points, double d_thp_m,
                                                                      const PlaneFitConfig& config = {});

/// Seeded RANSAC (MSAC scoring) followed by a total-least-squares refit on the consensus set.
///
/// Why RANSAC and not iterative reweighting: a manhole rim seen by a LiDAR is bimodal — returns on the
/// plate plus returns through the opening on a wall metres behind. The TLS start of a reweighting scheme
/// is pulled towards the far surface and IRLS converges to that biased plane when the outlier fraction
/// is above ~30 %. RANSAC needs no starting estimate; the TLS refit then removes its sampling noise.
struct MANHOLE_GEOMETRY_EXPORT RansacConfig {
  double inlier_distance_m = 0.10;   ///< d_thp: points within this distance support a model [m].
  std::uint64_t seed = 1;            ///< Seed of the sampler (no clock, no random_device).
  int max_iterations = 1000;         ///< Upper bound on sampled triplets.
  double confidence = 0.999;         ///< Stop early when this probability of an outlier-free sample is reached.
  std::size_t min_inliers = 3;       ///< Fewer supporting points than this is no_consensus.
  PlaneFitConfig fit{};              ///< Orientation and degeneracy of the final refit.

  /// Empty when valid, else the name of the offending member and why (inlier_distance_m finite and > 0,
  /// max_iterations ≥ 1, confidence in (0, 1), min_inliers ≥ 3, a valid `fit`).
  [[nodiscard]] std::string validate() const;
};

/// Result of `fit_plane_ransac`.
struct MANHOLE_GEOMETRY_EXPORT RansacResult {
  PlaneFit fit;                     ///< TLS refit on the consensus set.
  std::vector<std::size_t> inliers; ///< Indices of the consensus set (within d_thp of the final plane).
  int iterations = 0;               ///< Triplets drawn.
};
/// Seeded RANSAC plane fit of `points` (see RansacConfig): MSAC over sampled triplets, stopping at
/// `max_iterations` or when `confidence` is reached, then TLS refits on the consensus set until it no longer
/// changes (at most 5 rounds). Errors: invalid_argument for an invalid config; empty_input,
/// non_finite_input, too_few_points (fewer than 3 points or 3 distinct points), collinear; no_consensus when
/// no non-degenerate triplet was drawn or the consensus set has fewer than `min_inliers` points.
[[nodiscard]] MANHOLE_GEOMETRY_EXPORT Result<RansacResult> fit_plane_ransac(PointSpan points, const RansacConfig& config = {});

}  // namespace manhole::geometry
