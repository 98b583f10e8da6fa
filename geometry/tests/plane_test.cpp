// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/geometry/plane.hpp>

#include "test_util.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace mg = manhole::geometry;
using mg::test::rectangle_rim;

// REQ: GEO-001
TEST(FitPlane, ExactPlaneRecoversNormalOffsetAndZeroResidual) {
  // Plane x = 1.5 (a wall 1.5 m in front of the sensor): normal must face the origin, i.e. -x.
  auto pts = rectangle_rim(0.6, 0.8, 40);
  for (auto& p : pts) p.x() += 1.5;
  auto fit = mg::fit_plane(pts);
  ASSERT_TRUE(fit.ok()) << fit.message;
  EXPECT_NEAR(fit->plane.normal.x(), -1.0, 1e-12);
  EXPECT_NEAR(fit->plane.offset, 1.5, 1e-12);
  EXPECT_NEAR(fit->rms_m, 0.0, 1e-12);
  EXPECT_EQ(fit->point_count, 40u);
  EXPECT_NEAR(fit->centroid.x(), 1.5, 1e-12);
}

TEST(FitPlane, NoisyRimResidualMatchesNoise) {
  auto pts = rectangle_rim(0.6, 0.8, 2000, 0.015, 3);
  auto fit = mg::fit_plane(pts);
  ASSERT_TRUE(fit.ok());
  EXPECT_NEAR(fit->rms_m, 0.015, 0.0015);
  EXPECT_LT(std::acos(std::abs(fit->plane.normal.x())), 0.01);  // < 0.6 deg
}

// REQ: GEO-001
TEST(FitPlane, NormalFacesViewpoint) {
  auto pts = rectangle_rim(0.6, 0.8, 40);
  mg::PlaneFitConfig cfg;
  cfg.viewpoint = Eigen::Vector3d(5.0, 0, 0);
  auto fit = mg::fit_plane(pts, cfg);
  ASSERT_TRUE(fit.ok());
  EXPECT_GT(fit->plane.normal.x(), 0.99);
  cfg.viewpoint = Eigen::Vector3d(-5.0, 0, 0);
  fit = mg::fit_plane(pts, cfg);
  EXPECT_LT(fit->plane.normal.x(), -0.99);
}

TEST(FitPlane, ViewpointOnPlaneUsesLargestComponentPositive) {
  auto pts = rectangle_rim(0.6, 0.8, 40);  // plane x = 0 contains the origin viewpoint
  auto fit = mg::fit_plane(pts);
  ASSERT_TRUE(fit.ok());
  EXPECT_NEAR(fit->plane.normal.x(), 1.0, 1e-12);
}

TEST(FitPlane, InvalidConfigIsReportedByName) {
  mg::PlaneFitConfig cfg;
  cfg.degeneracy.relative_tolerance = -1;
  auto fit = mg::fit_plane(rectangle_rim(0.6, 0.8, 10), cfg);
  EXPECT_EQ(fit.status, mg::Status::invalid_argument);
  EXPECT_NE(fit.message.find("relative_tolerance"), std::string::npos) << fit.message;
}

TEST(SpansPlane, NearCollinearWithinToleranceIsCollinear) {
  mg::Points3 pts{{0, 0, 0}, {1, 0, 0}, {2, 1e-12, 0}, {3, 0, 0}};
  auto r = mg::check_spans_plane(pts);
  EXPECT_EQ(r.status, mg::Status::collinear) << r.message;
  // ...but a 1 mm wide strip is a plane (the tolerance is relative, 1e-9 of the size).
  pts[2].y() = 1e-3;
  EXPECT_TRUE(mg::check_spans_plane(pts).ok());
}

TEST(SpansPlane, ToleranceIsConfigurable) {
  mg::Points3 pts{{0, 0, 0}, {1, 0, 0}, {2, 1e-3, 0}};
  mg::DegeneracyConfig cfg;
  cfg.absolute_tolerance_m = 0.01;
  EXPECT_EQ(mg::check_spans_plane(pts, cfg).status, mg::Status::collinear);
}

// REQ: GEO-003
TEST(RemoveOutliers, KeepsPointsWithinDthpInclusive) {
  mg::Plane plane{Eigen::Vector3d::UnitX(), 0.0};
  mg::Points3 pts{{0.05, 0, 0}, {-0.1, 1, 0}, {0.1000001, 0, 1}, {2.0, 0, 0}};
  auto r = mg::remove_outliers(pts, plane, 0.1);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->kept, (std::vector<std::size_t>{0, 1}));
  EXPECT_EQ(r->removed, 2u);
  EXPECT_EQ(r->inliers.size(), 2u);
}

TEST(RemoveOutliers, UnnormalisedPlaneIsNormalised) {
  mg::Plane plane{Eigen::Vector3d(2, 0, 0), -2.0};  // 2x - 2 = 0, i.e. x = 1
  mg::Points3 pts{{1.05, 0, 0}, {1.2, 0, 0}};
  auto r = mg::remove_outliers(pts, plane, 0.1);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->kept, (std::vector<std::size_t>{0}));
}

TEST(RemoveOutliers, BadThresholdOrPlaneIsAnError) {
  mg::Points3 pts{{0, 0, 0}};
  EXPECT_EQ(mg::remove_outliers(pts, {}, -0.1).status, mg::Status::invalid_argument);
  EXPECT_EQ(mg::remove_outliers(pts, {}, std::nan("")).status, mg::Status::invalid_argument);
  EXPECT_EQ(mg::remove_outliers(pts, mg::Plane{Eigen::Vector3d::Zero(), 0}, 0.1).status, mg::Status::invalid_argument);
}

// A rim on the plate at x = 1.5 plus returns through the opening on a wall at x = 4.0.
static mg::Points3 rim_with_background(double outlier_fraction, std::uint64_t seed, double behind_m = 2.5) {
  auto pts = rectangle_rim(0.6, 0.8, 200, 0.01, seed);
  for (auto& p : pts) p.x() += 1.5;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  const int n_out = static_cast<int>(outlier_fraction * 200 / (1 - outlier_fraction));
  for (int i = 0; i < n_out; ++i) pts.emplace_back(1.5 + behind_m + 0.01 * u(rng), u(rng), 1.3 * u(rng));
  return pts;
}

TEST(FitPlaneRemoveOutliers, PaperStepsWithFewOutliers) {
  // 1 % of the returns 0.5 m behind the plate: TLS is tilted a little, d_thp removes them, the refit is exact.
  auto pts = rim_with_background(0.01, 11, 0.5);
  auto r = mg::fit_plane_remove_outliers(pts, 0.1);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_LT(std::acos(std::abs(r->fit.plane.normal.x())), 0.02);
  EXPECT_NEAR(-r->fit.plane.offset / r->fit.plane.normal.x(), 1.5, 0.01);
  EXPECT_EQ(r->outliers.kept.size(), 200u);
}

// REQ: GEO-002
TEST(FitPlaneRansac, RecoversRimPlaneWithManyOutliers) {
  auto pts = rim_with_background(0.4, 5);
  mg::RansacConfig cfg;
  cfg.inlier_distance_m = 0.05;
  auto r = mg::fit_plane_ransac(pts, cfg);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r->inliers.size(), 200u);
  EXPECT_LT(std::acos(std::abs(r->fit.plane.normal.x())), 0.02);
  EXPECT_NEAR(r->fit.plane.normal.x(), -1.0, 1e-3);  // faces the sensor at the origin
  // Plain TLS fails here: the spread between the two surfaces exceeds the rim's in-plane spread, so
  // the smallest-variance direction is no longer the plate normal.
  auto naive = mg::fit_plane(pts);
  ASSERT_TRUE(naive.ok());
  EXPECT_LT(std::abs(naive->plane.normal.x()), 0.9);
}

TEST(FitPlane, FivePercentOfReturnsThroughTheOpeningAlreadyBreakTls) {
  // Why the detector uses RANSAC (docs/degeneracy.md): 5 % of returns 2.5 m behind the plate add more
  // variance along the normal than a 0.6 x 0.8 m rim has across its short side.
  auto pts = rim_with_background(0.05, 11, 2.5);
  auto tls = mg::fit_plane(pts);
  ASSERT_TRUE(tls.ok());
  EXPECT_LT(std::abs(tls->plane.normal.x()), 0.9);
  auto ransac = mg::fit_plane_ransac(pts);
  ASSERT_TRUE(ransac.ok());
  EXPECT_GT(std::abs(ransac->fit.plane.normal.x()), 0.9999);
}

// REQ: GEO-002
TEST(FitPlaneRansac, SameSeedSameResultDifferentSeedStillCorrect) {
  auto pts = rim_with_background(0.3, 9);
  mg::RansacConfig cfg;
  auto a = mg::fit_plane_ransac(pts, cfg);
  auto b = mg::fit_plane_ransac(pts, cfg);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->inliers, b->inliers);
  EXPECT_EQ(a->fit.plane.normal, b->fit.plane.normal);
  EXPECT_EQ(a->iterations, b->iterations);
  cfg.seed = 12345;
  auto c = mg::fit_plane_ransac(pts, cfg);
  ASSERT_TRUE(c.ok());
  EXPECT_NEAR(c->fit.plane.normal.x(), a->fit.plane.normal.x(), 1e-6);
}

TEST(FitPlaneRansac, ConfigValidationNamesTheMember) {
  mg::RansacConfig cfg;
  cfg.max_iterations = 0;
  EXPECT_NE(cfg.validate().find("max_iterations"), std::string::npos);
  cfg = {};
  cfg.confidence = 1.0;
  EXPECT_NE(cfg.validate().find("confidence"), std::string::npos);
  cfg = {};
  cfg.inlier_distance_m = 0;
  auto r = mg::fit_plane_ransac(rectangle_rim(0.6, 0.8, 10), cfg);
  EXPECT_EQ(r.status, mg::Status::invalid_argument);
  EXPECT_NE(r.message.find("inlier_distance_m"), std::string::npos);
}

TEST(FitPlaneRansac, MinInliersNotReachedIsNoConsensus) {
  auto pts = rectangle_rim(0.6, 0.8, 20);
  mg::RansacConfig cfg;
  cfg.min_inliers = 21;
  EXPECT_EQ(mg::fit_plane_ransac(pts, cfg).status, mg::Status::no_consensus);
}
