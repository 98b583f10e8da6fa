// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/geometry/plane.hpp>
#include <manhole/geometry/random.hpp>

#include "internal.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>

namespace manhole::geometry {

namespace {
using Epick = CGAL::Exact_predicates_inexact_constructions_kernel;

Epick::Point_3 to_cgal(const Eigen::Vector3d& p) { return {p.x(), p.y(), p.z()}; }

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

// Distance of p from the line through a and b (a != b).
double distance_to_line(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d d = b - a;
  return (p - a).cross(d).norm() / d.norm();
}
}  // namespace

namespace internal {

double max_abs_coordinate(PointSpan points) {
  double m = 0.0;
  for (const auto& p : points) m = std::max(m, p.cwiseAbs().maxCoeff());
  return m;
}

double collinear_tolerance_m(const DegeneracyConfig& config, double diameter_m, double max_abs_coordinate) {
  constexpr double rounding = 64.0 * std::numeric_limits<double>::epsilon();
  return std::max({config.absolute_tolerance_m, config.relative_tolerance * diameter_m, rounding * max_abs_coordinate});
}

Moments moments(PointSpan points) {
  Moments m;
  const Eigen::Vector3d ref = points.front();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const auto& p : points) sum += p - ref;
  const double n = static_cast<double>(points.size());
  const Eigen::Vector3d local_mean = sum / n;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : points) {
    const Eigen::Vector3d d = p - ref - local_mean;
    cov.noalias() += d * d.transpose();
  }
  cov /= n;
  m.mean = ref + local_mean;
  m.covariance = cov;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(cov);
  m.eigenvalues = solver.eigenvalues();
  m.eigenvectors = solver.eigenvectors();
  return m;
}

Eigen::Vector3d orient_normal(Eigen::Vector3d normal, const Eigen::Vector3d& centroid, const Eigen::Vector3d& viewpoint) {
  normal.normalize();
  const Eigen::Vector3d to_view = viewpoint - centroid;
  const double s = normal.dot(to_view);
  // A viewpoint (numerically) on the plane cannot orient the normal: fall back to the component rule.
  const double on_plane_tol = 1e-12 * std::max(1.0, to_view.norm());
  if (std::abs(s) > on_plane_tol) {
    if (s < 0) normal = -normal;
    return normal;
  }
  Eigen::Index k = 0;
  normal.cwiseAbs().maxCoeff(&k);
  if (normal[k] < 0) normal = -normal;
  return normal;
}

}  // namespace internal

std::string DegeneracyConfig::validate() const {
  if (!(std::isfinite(absolute_tolerance_m) && absolute_tolerance_m >= 0.0))
    return "absolute_tolerance_m must be finite and >= 0 (got " + fmt(absolute_tolerance_m) + ")";
  if (!(std::isfinite(relative_tolerance) && relative_tolerance >= 0.0 && relative_tolerance < 1.0))
    return "relative_tolerance must be in [0, 1) (got " + fmt(relative_tolerance) + ")";
  return {};
}

std::string PlaneFitConfig::validate() const {
  if (!viewpoint.allFinite()) return "viewpoint must be finite";
  if (auto e = degeneracy.validate(); !e.empty()) return "degeneracy." + e;
  return {};
}

std::string RansacConfig::validate() const {
  if (!(std::isfinite(inlier_distance_m) && inlier_distance_m > 0.0))
    return "inlier_distance_m must be finite and > 0 (got " + fmt(inlier_distance_m) + ")";
  if (max_iterations < 1) return "max_iterations must be >= 1 (got " + std::to_string(max_iterations) + ")";
  if (!(confidence > 0.0 && confidence < 1.0)) return "confidence must be in (0, 1) (got " + fmt(confidence) + ")";
  if (min_inliers < 3) return "min_inliers must be >= 3 (got " + std::to_string(min_inliers) + ")";
  if (auto e = fit.validate(); !e.empty()) return "fit." + e;
  return {};
}

Result<bool> check_spans_plane(PointSpan points, const DegeneracyConfig& config) {
  if (auto e = config.validate(); !e.empty()) return Result<bool>::failure(Status::invalid_argument, "degeneracy config: " + e);
  if (auto bad = internal::check_input<bool>(points, 1, "plane")) return *bad;

  // Extreme points: a is the farthest from the first point, b the farthest from a (|ab| is at least
  // half the diameter), c the farthest from line ab. Double arithmetic chooses them; the decision is
  // made by CGAL's exact predicate plus the documented tolerance.
  const Eigen::Vector3d& p0 = points.front();
  std::size_t ia = 0;
  double best = -1.0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double d = (points[i] - p0).squaredNorm();
    if (d > best) { best = d; ia = i; }
  }
  std::size_t ib = ia;
  best = -1.0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double d = (points[i] - points[ia]).squaredNorm();
    if (d > best) { best = d; ib = i; }
  }
  const Eigen::Vector3d& a = points[ia];
  const Eigen::Vector3d& b = points[ib];
  if (a == b) {
    return Result<bool>::failure(Status::too_few_points,
                                 "plane: all " + std::to_string(points.size()) + " points coincide (1 distinct point, 3 needed)");
  }
  std::size_t ic = points.size();
  double far = -1.0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (points[i] == a || points[i] == b) continue;
    const double d = distance_to_line(points[i], a, b);
    if (d > far) { far = d; ic = i; }
  }
  if (ic == points.size()) {
    return Result<bool>::failure(Status::too_few_points, "plane: only 2 distinct points among " +
                                                             std::to_string(points.size()) + ", 3 needed");
  }
  const Eigen::Vector3d& c = points[ic];
  const double diameter = (b - a).norm();
  const double tol = internal::collinear_tolerance_m(config, diameter, internal::max_abs_coordinate(points));
  if (CGAL::collinear(to_cgal(a), to_cgal(b), to_cgal(c))) {
    return Result<bool>::failure(Status::collinear, "plane: all points are exactly collinear (CGAL::collinear)");
  }
  if (far <= tol) {
    return Result<bool>::failure(Status::collinear, "plane: points lie within " + fmt(far) +
                                                        " m of a line (tolerance " + fmt(tol) + " m)");
  }
  return Result<bool>::success(true);
}

Result<PlaneFit> fit_plane(PointSpan points, const PlaneFitConfig& config) {
  if (auto e = config.validate(); !e.empty()) return Result<PlaneFit>::failure(Status::invalid_argument, "plane fit config: " + e);
  if (auto spans = check_spans_plane(points, config.degeneracy); !spans) {
    return Result<PlaneFit>::failure(spans.status, spans.message);
  }
  const internal::Moments m = internal::moments(points);
  PlaneFit fit;
  fit.centroid = m.mean;
  fit.plane.normal = internal::orient_normal(m.eigenvectors.col(0), m.mean, config.viewpoint);
  fit.plane.offset = -fit.plane.normal.dot(m.mean);
  double sq = 0.0;
  for (const auto& p : points) {
    const double d = fit.plane.normal.dot(p - m.mean);
    sq += d * d;
  }
  fit.rms_m = std::sqrt(sq / static_cast<double>(points.size()));
  fit.point_count = points.size();
  if (!fit.plane.normal.allFinite()) {
    // Unreachable for finite, non-collinear input; kept as a guard so no NaN normal ever leaves.
    return Result<PlaneFit>::failure(Status::non_finite_input, "plane: the eigen solver returned a non-finite normal");
  }
  return Result<PlaneFit>::success(fit);
}

std::vector<std::size_t> inlier_indices(PointSpan points, const Plane& plane, double d_thp_m) {
  std::vector<std::size_t> idx;
  idx.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (std::abs(plane.signed_distance(points[i])) <= d_thp_m) idx.push_back(i);
  }
  return idx;
}

Result<OutlierRemoval> remove_outliers(PointSpan points, const Plane& plane, double d_thp_m) {
  if (!(std::isfinite(d_thp_m) && d_thp_m >= 0.0)) {
    return Result<OutlierRemoval>::failure(Status::invalid_argument, "remove_outliers: d_thp must be finite and >= 0 (got " + fmt(d_thp_m) + ")");
  }
  if (!plane.normal.allFinite() || !std::isfinite(plane.offset) || plane.normal.norm() == 0.0) {
    return Result<OutlierRemoval>::failure(Status::invalid_argument, "remove_outliers: plane is not finite or has a zero normal");
  }
  if (!all_finite(points)) return Result<OutlierRemoval>::failure(Status::non_finite_input, "remove_outliers: a point has a NaN or infinite coordinate");
  Plane unit = plane;
  const double norm = plane.normal.norm();
  unit.normal /= norm;
  unit.offset /= norm;
  OutlierRemoval out;
  out.kept = inlier_indices(points, unit, d_thp_m);
  out.inliers.reserve(out.kept.size());
  for (auto i : out.kept) out.inliers.push_back(points[i]);
  out.removed = points.size() - out.kept.size();
  return Result<OutlierRemoval>::success(std::move(out));
}

Result<FitWithOutliersResult> fit_plane_remove_outliers(PointSpan points, double d_thp_m, const PlaneFitConfig& config) {
  using R = Result<FitWithOutliersResult>;
  auto first = fit_plane(points, config);
  if (!first) return R::failure(first.status, first.message);
  auto removal = remove_outliers(points, first->plane, d_thp_m);
  if (!removal) return R::failure(removal.status, removal.message);
  auto refit = fit_plane(removal->inliers, config);
  if (!refit) {
    return R::failure(refit.status, "after removing " + std::to_string(removal->removed) + " outliers beyond d_thp = " +
                                        fmt(d_thp_m) + " m: " + refit.message);
  }
  return R::success(FitWithOutliersResult{*refit, std::move(removal).value()});
}

Result<RansacResult> fit_plane_ransac(PointSpan points, const RansacConfig& config) {
  using R = Result<RansacResult>;
  if (auto e = config.validate(); !e.empty()) return R::failure(Status::invalid_argument, "ransac config: " + e);
  if (auto bad = internal::check_input<RansacResult>(points, 3, "ransac")) return *bad;
  if (auto spans = check_spans_plane(points, config.fit.degeneracy); !spans) return R::failure(spans.status, spans.message);

  const std::size_t n = points.size();
  const double t = config.inlier_distance_m;
  const double t2 = t * t;
  // mt19937_64's words are fixed by the standard; uniform_index's mapping to [0, n) by random.hpp, so
  // the same seed draws the same triplets with any standard library (std::uniform_int_distribution
  // drew {13, 0, 4} with libstdc++ and {0, 8, 2} with libc++ for seed 5, n = 20).
  std::mt19937_64 rng(config.seed);
  const auto pick = [&rng, n] { return static_cast<std::size_t>(uniform_index(rng, n)); };

  double best_cost = std::numeric_limits<double>::infinity();
  Plane best_plane;
  bool have_model = false;
  int iterations = 0;
  long long needed = config.max_iterations;
  for (int it = 0; it < config.max_iterations && it < needed; ++it) {
    ++iterations;
    const std::size_t i0 = pick(), i1 = pick(), i2 = pick();
    if (i0 == i1 || i1 == i2 || i0 == i2) continue;
    const Eigen::Vector3d e1 = points[i1] - points[i0];
    const Eigen::Vector3d e2 = points[i2] - points[i0];
    Eigen::Vector3d nrm = e1.cross(e2);
    const double len = nrm.norm();
    // A sample whose triangle is a sliver spans no reliable plane.
    if (!(len > 1e-12 * e1.norm() * e2.norm()) || !(len > 0.0)) continue;
    nrm /= len;
    Plane model{nrm, -nrm.dot(points[i0])};
    double cost = 0.0;
    std::size_t support = 0;
    for (const auto& p : points) {
      const double d = model.signed_distance(p);
      const double d2 = d * d;
      if (d2 <= t2) { cost += d2; ++support; } else { cost += t2; }
    }
    if (cost < best_cost) {
      best_cost = cost;
      best_plane = model;
      have_model = true;
      const double w = static_cast<double>(support) / static_cast<double>(n);
      const double p_good = w * w * w;
      if (p_good >= 1.0) {
        needed = it + 1;
      } else if (p_good > 0.0) {
        const double k = std::log(1.0 - config.confidence) / std::log(1.0 - p_good);
        needed = std::min<long long>(config.max_iterations, static_cast<long long>(std::ceil(k)));
      }
    }
  }
  if (!have_model) return R::failure(Status::no_consensus, "ransac: no non-degenerate sample in " + std::to_string(iterations) + " iterations");

  // TLS refit on the consensus set, repeated while the consensus set changes (at most a few rounds).
  RansacResult out;
  out.iterations = iterations;
  std::vector<std::size_t> inl = inlier_indices(points, best_plane, t);
  for (int round = 0; round < 5; ++round) {
    if (inl.size() < config.min_inliers) {
      return R::failure(Status::no_consensus, "ransac: best plane has " + std::to_string(inl.size()) +
                                                  " inliers within " + fmt(t) + " m, need " + std::to_string(config.min_inliers));
    }
    Points3 sub;
    sub.reserve(inl.size());
    for (auto i : inl) sub.push_back(points[i]);
    auto refit = fit_plane(sub, config.fit);
    if (!refit) return R::failure(refit.status, "ransac consensus set: " + refit.message);
    out.fit = *refit;
    auto next = inlier_indices(points, out.fit.plane, t);
    const bool same = next == inl;
    inl = std::move(next);
    if (same) break;
  }
  if (inl.size() < config.min_inliers) {
    return R::failure(Status::no_consensus, "ransac: refitted plane has " + std::to_string(inl.size()) + " inliers");
  }
  out.inliers = std::move(inl);
  return R::success(std::move(out));
}

}  // namespace manhole::geometry
