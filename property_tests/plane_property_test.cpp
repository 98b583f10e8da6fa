// SPDX-License-Identifier: GPL-3.0-or-later
// Properties of the plane fit (fit_plane), outlier removal (remove_outliers) and the seeded RANSAC
// (fit_plane_ransac) on random near-planar rims.
#include "generators.hpp"

#include <manhole/geometry/plane.hpp>

#include <gtest/gtest.h>

#include <rapidcheck/gtest.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace manhole::property_tests {
namespace {

using geometry::PlaneFit;
using geometry::PlaneFitConfig;

// Tolerances. The rims are 0.3..3 m across with at most 5 mm of noise and sit up to ~350 m from the
// origin after two rigid transforms. TLS is perturbed by rounding of order ε·κ with κ (largest over
// the gap of the smallest covariance eigenvalues) bounded by the generator, so directions agree to
// ~1e-14 (measured: 1.2e-14 over 2000 cases) and positions and offsets to ~1e-14 of (set size +
// |coordinates|). 1e-10 leaves four orders of margin.
constexpr double kDirTol = 1e-10;
constexpr double kRelTol = 1e-10;

double position_tol(PointSpan a, PointSpan b) {
  return kRelTol * (set_size_m(a) + std::max(max_abs_coordinate_m(a), max_abs_coordinate_m(b)));
}

void log_fit(const char* what, const PlaneFit& f) {
  RC_LOG() << what << ": n=" << f.plane.normal.transpose() << " offset=" << f.plane.offset << " rms=" << f.rms_m
           << " centroid=" << f.centroid.transpose() << " count=" << f.point_count << "\n";
}

/// Asserts that two fits of (what should be) the same plane agree, normal sign included.
void assert_same_fit(const PlaneFit& a, const PlaneFit& b, double pos_tol, double size_m) {
  log_fit("a", a);
  log_fit("b", b);
  RC_ASSERT((a.plane.normal - b.plane.normal).norm() <= kDirTol);
  RC_ASSERT(std::abs(a.plane.offset - b.plane.offset) <= pos_tol);
  RC_ASSERT((a.centroid - b.centroid).norm() <= pos_tol);
  RC_ASSERT(std::abs(a.rms_m - b.rms_m) <= kRelTol * size_m);
}

// fit(T·P, viewpoint T·v) = T·fit(P, v): n' = R n, δ' = δ − n'·t, centroid' = T centroid, rms' = rms.
// REQ: GEO-001
RC_GTEST_PROP(FitPlaneProperty, equivariant_under_rigid_transforms, ()) {
  const SceneSpec spec = *gen_scene();
  const PoseSpec tspec = *gen_pose();
  const Scene scene = make_scene(spec);
  const Eigen::Isometry3d t = to_isometry(tspec);
  const Points3 moved = transformed(t, scene.points);

  PlaneFitConfig config;
  config.viewpoint = scene.viewpoint;
  const auto fit = geometry::fit_plane(scene.points, config);
  RC_ASSERT(fit.ok());
  config.viewpoint = t * scene.viewpoint;
  const auto fit_moved = geometry::fit_plane(moved, config);
  RC_ASSERT(fit_moved.ok());

  PlaneFit expected = *fit;
  expected.plane.normal = t.linear() * fit->plane.normal;
  expected.plane.offset = fit->plane.offset - expected.plane.normal.dot(t.translation());
  expected.centroid = t * fit->centroid;
  assert_same_fit(*fit_moved, expected, position_tol(scene.points, moved), set_size_m(scene.points));
  RC_ASSERT(fit_moved->point_count == scene.points.size());
}

// The normal faces the viewpoint and is a unit vector; the offset puts the centroid on the plane.
RC_GTEST_PROP(FitPlaneProperty, normal_is_unit_and_faces_the_viewpoint, ()) {
  const Scene scene = make_scene(*gen_scene());
  PlaneFitConfig config;
  config.viewpoint = scene.viewpoint;
  const auto fit = geometry::fit_plane(scene.points, config);
  RC_ASSERT(fit.ok());
  log_fit("fit", *fit);
  RC_ASSERT(std::abs(fit->plane.normal.norm() - 1.0) <= 1e-12);
  RC_ASSERT(fit->plane.signed_distance(scene.viewpoint) > 0.0);
  RC_ASSERT(std::abs(fit->plane.signed_distance(fit->centroid)) <= position_tol(scene.points, scene.points));
}

// TLS is a function of the multiset of points: reordering changes nothing; duplicating *every* point
// leaves mean and covariance (hence plane and rms) unchanged. (Duplicating a subset re-weights TLS and
// legitimately moves the plane, so it is not a property of fit_plane.)
RC_GTEST_PROP(FitPlaneProperty, invariant_under_permutation_and_duplicating_every_point, ()) {
  const Scene scene = make_scene(*gen_scene());
  const auto shuffle_seed = *rc::gen::arbitrary<std::uint32_t>();
  PlaneFitConfig config;
  config.viewpoint = scene.viewpoint;
  const auto fit = geometry::fit_plane(scene.points, config);
  RC_ASSERT(fit.ok());

  Points3 shuffled = scene.points;
  std::mt19937 rng(shuffle_seed);
  std::shuffle(shuffled.begin(), shuffled.end(), rng);
  const auto fit_shuffled = geometry::fit_plane(shuffled, config);
  RC_ASSERT(fit_shuffled.ok());
  const double tol = position_tol(scene.points, scene.points);
  assert_same_fit(*fit_shuffled, *fit, tol, set_size_m(scene.points));

  Points3 doubled = shuffled;
  doubled.insert(doubled.end(), scene.points.begin(), scene.points.end());
  const auto fit_doubled = geometry::fit_plane(doubled, config);
  RC_ASSERT(fit_doubled.ok());
  assert_same_fit(*fit_doubled, *fit, tol, set_size_m(scene.points));
  RC_ASSERT(fit_doubled->point_count == 2 * scene.points.size());
}

// TLS optimality: no plane has a smaller RMS perpendicular residual. Checked against 20 planes through
// random points near the centroid with normals tilted by up to ~30°, and the reported rms_m against
// the residuals recomputed here.
RC_GTEST_PROP(FitPlaneProperty, rms_is_minimal_over_all_planes, ()) {
  const Scene scene = make_scene(*gen_scene());
  const auto seed = *rc::gen::arbitrary<std::uint32_t>();
  PlaneFitConfig config;
  config.viewpoint = scene.viewpoint;
  const auto fit = geometry::fit_plane(scene.points, config);
  RC_ASSERT(fit.ok());
  const auto rms_of = [&](const Eigen::Vector3d& n, const Eigen::Vector3d& through) {
    double sq = 0.0;
    for (const auto& p : scene.points) sq += std::pow(n.dot(p - through), 2);
    return std::sqrt(sq / static_cast<double>(scene.points.size()));
  };
  const double size = set_size_m(scene.points);
  RC_ASSERT(std::abs(rms_of(fit->plane.normal, fit->centroid) - fit->rms_m) <= kRelTol * size);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  for (int k = 0; k < 20; ++k) {
    const Eigen::Vector3d tilt(gauss(rng), gauss(rng), gauss(rng));
    const Eigen::Vector3d n = (fit->plane.normal + 0.3 * tilt).normalized();
    const Eigen::Vector3d through = fit->centroid + 0.01 * size * Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng));
    const double other = rms_of(n, through);
    RC_LOG() << "k=" << k << " rms(other)=" << other << " rms(fit)=" << fit->rms_m << "\n";
    RC_ASSERT(fit->rms_m <= other + kRelTol * size);
  }
}

// remove_outliers keeps exactly the points within d_thp of the plane, in input order, whatever the
// scale of the plane's (non-unit) normal. Points within 1e-12 m of the threshold may go either way
// (the library divides by |n|, the test too, in a different order).
// REQ: GEO-003
RC_GTEST_PROP(RemoveOutliersProperty, keeps_exactly_the_points_within_d_thp, ()) {
  const Scene scene = make_scene(*gen_scene());
  const int d_thp_um = *rc::gen::inRange(0, 20001);
  const int scale_exp = *rc::gen::inRange(-3, 4);
  const int outlier_count = *rc::gen::inRange(0, 50);
  const auto seed = *rc::gen::arbitrary<std::uint32_t>();
  const double d_thp = 1e-6 * d_thp_um;

  // Add outliers up to 5 cm off the rim plane, so both sides of d_thp are populated.
  Points3 points = scene.points;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> off(-0.05, 0.05);
  std::uniform_int_distribution<std::size_t> pick(0, points.size() - 1);
  const Eigen::Vector3d rim_normal = scene.base.linear().col(2);
  for (int k = 0; k < outlier_count; ++k) points.push_back(points[pick(rng)] + off(rng) * rim_normal);

  const auto fit = geometry::fit_plane(scene.points);
  RC_ASSERT(fit.ok());
  geometry::Plane plane = fit->plane;
  const double scale = std::pow(10.0, scale_exp);
  plane.normal *= scale;
  plane.offset *= scale;
  const auto removal = geometry::remove_outliers(points, plane, d_thp);
  RC_ASSERT(removal.ok());
  RC_ASSERT(removal->kept.size() == removal->inliers.size());
  RC_ASSERT(removal->kept.size() + removal->removed == points.size());
  RC_ASSERT(std::is_sorted(removal->kept.begin(), removal->kept.end()));
  RC_ASSERT(std::adjacent_find(removal->kept.begin(), removal->kept.end()) == removal->kept.end());
  std::vector<bool> kept(points.size(), false);
  for (std::size_t i = 0; i < removal->kept.size(); ++i) {
    RC_ASSERT(removal->kept[i] < points.size());
    RC_ASSERT(removal->inliers[i] == points[removal->kept[i]]);
    kept[removal->kept[i]] = true;
  }
  const double boundary_tol = 1e-12;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double d = std::abs(plane.normal.dot(points[i]) + plane.offset) / plane.normal.norm();
    RC_LOG() << "point " << i << " distance " << d << " kept " << kept[i] << "\n";
    if (d <= d_thp - boundary_tol) RC_ASSERT(kept[i]);
    if (d > d_thp + boundary_tol) RC_ASSERT(!kept[i]);
  }
}

// RANSAC is deterministic for a given seed, and its reported inliers are exactly the points within
// d_thp of the plane it returns (as documented), at least min_inliers of them. The rim is
// contaminated with up to 30 % far-wall points 1..5 m behind the plate (the bimodal case).
RC_GTEST_PROP(RansacProperty, deterministic_and_inliers_match_final_plane, ()) {
  const Scene scene = make_scene(*gen_scene(10, 300));
  const int outlier_percent = *rc::gen::inRange(0, 31);
  const auto seed = *rc::gen::arbitrary<std::uint32_t>();
  const auto ransac_seed = *rc::gen::arbitrary<std::uint64_t>();

  Points3 points = scene.points;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> depth(1.0, 5.0), lateral(-1.0, 1.0);
  const Eigen::Vector3d n = scene.base.linear().col(2);
  const Eigen::Vector3d u = scene.base.linear().col(0), v = scene.base.linear().col(1);
  const auto outliers = static_cast<std::size_t>(outlier_percent) * points.size() / 100;
  for (std::size_t k = 0; k < outliers; ++k) {
    points.push_back(scene.base.translation() - depth(rng) * n + lateral(rng) * u + lateral(rng) * v);
  }
  std::shuffle(points.begin(), points.end(), rng);

  geometry::RansacConfig config;
  config.seed = ransac_seed;
  config.inlier_distance_m = 0.02;
  config.fit.viewpoint = scene.viewpoint;
  const auto a = geometry::fit_plane_ransac(points, config);
  const auto b = geometry::fit_plane_ransac(points, config);
  RC_ASSERT(a.status == b.status);
  if (!a.ok()) {
    RC_LOG() << "status " << to_string(a.status) << ": " << a.message << "\n";
    RC_ASSERT(a.status == geometry::Status::no_consensus);
    return;
  }
  RC_ASSERT(a->fit.plane.normal == b->fit.plane.normal);
  RC_ASSERT(a->fit.plane.offset == b->fit.plane.offset);
  RC_ASSERT(a->inliers == b->inliers);
  RC_ASSERT(a->iterations == b->iterations);
  RC_ASSERT(a->inliers.size() >= config.min_inliers);
  RC_ASSERT(a->inliers == geometry::inlier_indices(points, a->fit.plane, config.inlier_distance_m));
}

}  // namespace
}  // namespace manhole::property_tests
