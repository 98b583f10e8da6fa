// SPDX-License-Identifier: GPL-3.0-or-later
// Bad parameters and bad inputs of every geometry entry point: each config member out of range, each
// non-finite, empty or degenerate input gets its status and a message naming what is wrong (GEO-010).
// The table of degenerate point sets is degenerate_inputs_test.cpp; these are the checks around it.
#include <manhole/geometry/clearance.hpp>
#include <manhole/geometry/oriented_box.hpp>
#include <manhole/geometry/plane.hpp>
#include <manhole/geometry/pose.hpp>

#include "test_util.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace mg = manhole::geometry;
using Eigen::Vector3d;

namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

bool names(const std::string& message, const std::string& what) { return message.find(what) != std::string::npos; }

// A tilted, well-conditioned planar square grid (exact enough for every fit), 5 x 5 points.
mg::Points3 square_grid() {
  mg::Points3 p;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) p.emplace_back(0.0, 0.1 * i, 0.1 * j);
  return mg::test::transformed(p, mg::test::some_pose());
}

}  // namespace

// REQ: GEO-010
TEST(GeometryConfig, DegeneracyConfigValidateNamesTheMember) {
  mg::DegeneracyConfig c;
  EXPECT_EQ(c.validate(), "");
  c.absolute_tolerance_m = 0.0;
  c.relative_tolerance = 0.0;
  EXPECT_EQ(c.validate(), "");  // exact inputs: both 0 is allowed
  for (double bad : {-1e-6, kNan, kInf}) {
    c = {};
    c.absolute_tolerance_m = bad;
    EXPECT_TRUE(names(c.validate(), "absolute_tolerance_m")) << bad << ": " << c.validate();
  }
  for (double bad : {-0.1, 1.0, kNan, kInf}) {
    c = {};
    c.relative_tolerance = bad;
    EXPECT_TRUE(names(c.validate(), "relative_tolerance")) << bad << ": " << c.validate();
  }
}

// REQ: GEO-010
TEST(GeometryConfig, PlaneFitAndRansacConfigValidateNameTheMember) {
  mg::PlaneFitConfig f;
  EXPECT_EQ(f.validate(), "");
  f.viewpoint = Vector3d(0, kNan, 0);
  EXPECT_TRUE(names(f.validate(), "viewpoint"));
  f = {};
  f.degeneracy.relative_tolerance = 2.0;
  EXPECT_EQ(f.validate().rfind("degeneracy.relative_tolerance", 0), 0u) << f.validate();

  mg::RansacConfig r;
  EXPECT_EQ(r.validate(), "");
  for (double bad : {0.0, -0.1, kNan, kInf}) {
    r = {};
    r.inlier_distance_m = bad;
    EXPECT_TRUE(names(r.validate(), "inlier_distance_m")) << bad;
  }
  r = {};
  r.max_iterations = 0;
  EXPECT_TRUE(names(r.validate(), "max_iterations"));
  for (double bad : {0.0, 1.0, kNan}) {
    r = {};
    r.confidence = bad;
    EXPECT_TRUE(names(r.validate(), "confidence")) << bad;
  }
  r = {};
  r.min_inliers = 2;
  EXPECT_TRUE(names(r.validate(), "min_inliers"));
  r = {};
  r.fit.viewpoint.x() = kInf;
  EXPECT_EQ(r.validate().rfind("fit.viewpoint", 0), 0u) << r.validate();
}

// REQ: GEO-010
TEST(GeometryInputs, AnInvalidConfigIsAStatusAtEveryEntryPoint) {
  const mg::Points3 pts = square_grid();
  mg::DegeneracyConfig bad_degeneracy;
  bad_degeneracy.absolute_tolerance_m = -1.0;
  mg::PlaneFitConfig bad_fit;
  bad_fit.degeneracy = bad_degeneracy;
  mg::RansacConfig bad_ransac;
  bad_ransac.max_iterations = -3;

  auto spans = mg::check_spans_plane(pts, bad_degeneracy);
  EXPECT_EQ(spans.status, mg::Status::invalid_argument);
  EXPECT_TRUE(names(spans.message, "absolute_tolerance_m")) << spans.message;
  auto fit = mg::fit_plane(pts, bad_fit);
  EXPECT_EQ(fit.status, mg::Status::invalid_argument);
  EXPECT_TRUE(names(fit.message, "plane fit config")) << fit.message;
  auto ransac = mg::fit_plane_ransac(pts, bad_ransac);
  EXPECT_EQ(ransac.status, mg::Status::invalid_argument);
  EXPECT_TRUE(names(ransac.message, "max_iterations")) << ransac.message;
  auto box = mg::planar_min_box_in_plane(pts, mg::Plane{}, bad_degeneracy);
  EXPECT_EQ(box.status, mg::Status::invalid_argument);
  EXPECT_TRUE(names(box.message, "degeneracy config")) << box.message;
  EXPECT_EQ(mg::planar_min_box(pts, bad_fit).status, mg::Status::invalid_argument);
  EXPECT_EQ(mg::pca_box(pts, bad_fit).status, mg::Status::invalid_argument);
  EXPECT_EQ(mg::fit_plane_remove_outliers(pts, 0.1, bad_fit).status, mg::Status::invalid_argument);
  EXPECT_EQ(mg::Obb3Config{}.validate(), "");  // every seed and hull choice is valid
  // The same calls with the defaults succeed (the failures above are the configs').
  EXPECT_TRUE(mg::check_spans_plane(pts).ok());
  EXPECT_TRUE(mg::fit_plane_ransac(pts).ok());
  EXPECT_TRUE(mg::planar_min_box(pts).ok());
}

// REQ: GEO-010
TEST(GeometryInputs, EmptyNonFiniteAndTooFewPointsAtEveryPointSetEntryPoint) {
  const mg::Points3 empty;
  const mg::Points3 with_nan = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, kNan}, {1, 1, 1}};
  const mg::Points3 with_inf = {{0, 0, 0}, {1, 0, 0}, {0, -kInf, 0}, {0, 0, 1}, {1, 1, 1}};
  const mg::Points3 two = {{0, 0, 0}, {1, 0, 0}};
  const mg::Plane plane{Vector3d::UnitZ(), 0.0};

  auto ransac = mg::fit_plane_ransac(empty);
  EXPECT_EQ(ransac.status, mg::Status::empty_input);
  EXPECT_TRUE(names(ransac.message, "ransac")) << ransac.message;
  ransac = mg::fit_plane_ransac(with_nan);
  EXPECT_EQ(ransac.status, mg::Status::non_finite_input);
  EXPECT_TRUE(names(ransac.message, "point 3")) << ransac.message;
  EXPECT_EQ(mg::fit_plane_ransac(with_inf).status, mg::Status::non_finite_input);
  ransac = mg::fit_plane_ransac(two);
  EXPECT_EQ(ransac.status, mg::Status::too_few_points);
  EXPECT_TRUE(names(ransac.message, "at least 3")) << ransac.message;

  auto box = mg::planar_min_box_in_plane(empty, plane);
  EXPECT_EQ(box.status, mg::Status::empty_input);
  EXPECT_TRUE(names(box.message, "planar box")) << box.message;
  box = mg::planar_min_box_in_plane(with_inf, plane);
  EXPECT_EQ(box.status, mg::Status::non_finite_input);
  EXPECT_TRUE(names(box.message, "point 2")) << box.message;
  EXPECT_EQ(mg::planar_min_box_in_plane(two, plane).status, mg::Status::too_few_points);

  auto obb = mg::oriented_box_3d(empty);
  EXPECT_EQ(obb.status, mg::Status::empty_input);
  EXPECT_TRUE(names(obb.message, "3-D box")) << obb.message;
  EXPECT_EQ(mg::oriented_box_3d(with_nan).status, mg::Status::non_finite_input);
  obb = mg::oriented_box_3d(mg::Points3{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
  EXPECT_EQ(obb.status, mg::Status::too_few_points);
  EXPECT_TRUE(names(obb.message, "at least 4")) << obb.message;

  auto spans = mg::check_spans_plane(with_nan);
  EXPECT_EQ(spans.status, mg::Status::non_finite_input);
  EXPECT_EQ(mg::check_spans_plane(empty).status, mg::Status::empty_input);
}

// REQ: GEO-010
TEST(GeometryInputs, RemoveOutliersChecksThresholdPlaneAndPoints) {
  const mg::Points3 pts = {{0, 0, 1.0}, {1, 0, 1.05}, {0, 1, 1.3}, {1, 1, 0.95}};
  const mg::Plane unit{Vector3d::UnitZ(), -1.0};  // z = 1
  for (double bad : {-0.1, kNan, kInf}) {
    auto r = mg::remove_outliers(pts, unit, bad);
    EXPECT_EQ(r.status, mg::Status::invalid_argument) << bad;
    EXPECT_TRUE(names(r.message, "d_thp")) << r.message;
  }
  EXPECT_EQ(mg::remove_outliers(pts, mg::Plane{Vector3d(0, kNan, 1), -1.0}, 0.1).status, mg::Status::invalid_argument);
  EXPECT_EQ(mg::remove_outliers(pts, mg::Plane{Vector3d::UnitZ(), kInf}, 0.1).status, mg::Status::invalid_argument);
  mg::Points3 bad_pts = pts;
  bad_pts.emplace_back(kNan, 0, 0);
  auto nf = mg::remove_outliers(bad_pts, unit, 0.1);
  EXPECT_EQ(nf.status, mg::Status::non_finite_input);
  EXPECT_FALSE(nf.message.empty());
  // A non-unit normal is normalised: 2z - 2 = 0 is the plane z = 1, d_thp stays in metres.
  auto scaled = mg::remove_outliers(pts, mg::Plane{Vector3d(0, 0, 2.0), -2.0}, 0.1);
  ASSERT_TRUE(scaled.ok()) << scaled.message;
  EXPECT_EQ(scaled->kept, (std::vector<std::size_t>{0, 1, 3}));
  EXPECT_EQ(scaled->removed, 1u);
  // d_thp = 0 is allowed (inclusive bound): only the point exactly on the plane stays.
  auto zero = mg::remove_outliers(pts, unit, 0.0);
  ASSERT_TRUE(zero.ok());
  EXPECT_EQ(zero->kept, (std::vector<std::size_t>{0}));
}

// REQ: GEO-010
TEST(GeometryInputs, FitWithOutliersSaysWhichStepFailed) {
  // The refit after removal fails: with d_thp = 0 (almost) no point of this bumpy ring lies exactly on
  // the first plane, and what is left does not span one.
  mg::Points3 pts;
  for (int i = 0; i < 6; ++i) pts.emplace_back(std::cos(i), std::sin(i), 0.01 * ((i % 3) - 1) + 0.003 * i);
  auto r = mg::fit_plane_remove_outliers(pts, 0.0);
  ASSERT_FALSE(r.ok());
  EXPECT_TRUE(names(r.message, "after removing")) << r.message;
  EXPECT_TRUE(names(r.message, "d_thp")) << r.message;
  // The removal step refuses the threshold before any refit.
  auto neg = mg::fit_plane_remove_outliers(pts, -1.0);
  EXPECT_EQ(neg.status, mg::Status::invalid_argument);
  EXPECT_TRUE(names(neg.message, "remove_outliers")) << neg.message;
  // The first fit's status is passed on.
  EXPECT_EQ(mg::fit_plane_remove_outliers(mg::Points3{}, 0.1).status, mg::Status::empty_input);
}

// REQ: GEO-010
TEST(GeometryInputs, RansacWithoutConsensusIsAStatus) {
  const mg::Points3 pts = square_grid();
  // A collinear set never reaches the sampler.
  mg::Points3 line;
  for (int i = 0; i < 10; ++i) line.emplace_back(0.1 * i, 0.0, 0.0);
  EXPECT_EQ(mg::fit_plane_ransac(line).status, mg::Status::collinear);
  // More inliers demanded than there are points.
  mg::RansacConfig c;
  c.min_inliers = pts.size() + 1;
  auto r = mg::fit_plane_ransac(pts, c);
  EXPECT_EQ(r.status, mg::Status::no_consensus);
  EXPECT_TRUE(names(r.message, "inliers")) << r.message;
  // One iteration over three points draws a repeated index for most seeds: no model at all. Every
  // seed gives either the plane or that status, and both occur.
  const mg::Points3 tri = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  c = {};
  c.max_iterations = 1;
  int none = 0, found = 0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    c.seed = seed;
    auto t = mg::fit_plane_ransac(tri, c);
    if (t.ok()) {
      ++found;
      EXPECT_NEAR(std::abs(t->fit.plane.normal.z()), 1.0, 1e-12);
      EXPECT_EQ(t->iterations, 1);
    } else {
      ++none;
      EXPECT_EQ(t.status, mg::Status::no_consensus);
      EXPECT_TRUE(names(t.message, "no non-degenerate sample in 1 iterations")) << t.message;
    }
  }
  EXPECT_GT(none, 0);
  EXPECT_GT(found, 0);
}

// REQ: GEO-010
TEST(GeometryInputs, PlanarBoxInAGivenPlaneChecksThePlaneAndTheProjection) {
  const mg::Points3 pts = square_grid();
  for (const mg::Plane& bad : {mg::Plane{Vector3d(kNan, 0, 1), 0.0}, mg::Plane{Vector3d::UnitZ(), kInf},
                               mg::Plane{Vector3d::Zero(), 0.0}}) {
    auto b = mg::planar_min_box_in_plane(pts, bad);
    EXPECT_EQ(b.status, mg::Status::invalid_argument);
    EXPECT_TRUE(names(b.message, "plane is not finite or has a zero normal")) << b.message;
  }
  // Coincident points project onto one point of the plane. (Points along its normal need not: the
  // in-plane axes come from a quaternion and carry its rounding.)
  const mg::Points3 coincident(4, Vector3d(0.5, -0.25, 2.0));
  auto one = mg::planar_min_box_in_plane(coincident, mg::Plane{Vector3d::UnitZ(), 0.0});
  EXPECT_EQ(one.status, mg::Status::too_few_points);
  EXPECT_TRUE(names(one.message, "single point")) << one.message;
  // A line in the plane projects onto a line.
  const mg::Points3 line = {{0, 0, 0}, {1, 1, 0}, {2, 2, 0}, {3, 3, 0.5}};
  auto two = mg::planar_min_box_in_plane(line, mg::Plane{Vector3d::UnitZ(), 0.0});
  EXPECT_EQ(two.status, mg::Status::collinear);
  EXPECT_TRUE(names(two.message, "onto a line")) << two.message;
  // A strip 1e-9 m wide over 1 m is below the 1 µm tolerance.
  const mg::Points3 strip = {{0, 0, 0}, {1, 0, 0}, {0.5, 1e-9, 0}, {0.25, -1e-9, 0}};
  auto thin = mg::planar_min_box_in_plane(strip, mg::Plane{Vector3d::UnitZ(), 0.0});
  EXPECT_EQ(thin.status, mg::Status::collinear);
  EXPECT_TRUE(names(thin.message, "strip of width")) << thin.message;
  // A non-unit normal is normalised: the box is the same as with the unit one.
  const mg::Points3 rect = {{0, 0, 1}, {0.8, 0, 1}, {0.8, 0.6, 1}, {0, 0.6, 1}, {0.4, 0.3, 1.02}};
  auto unit = mg::planar_min_box_in_plane(rect, mg::Plane{Vector3d::UnitZ(), -1.0});
  auto scaled = mg::planar_min_box_in_plane(rect, mg::Plane{Vector3d(0, 0, 4.0), -4.0});
  ASSERT_TRUE(unit.ok()) << unit.message;
  ASSERT_TRUE(scaled.ok()) << scaled.message;
  EXPECT_TRUE(scaled->box.extents_m.isApprox(unit->box.extents_m, 1e-12));
  EXPECT_NEAR(scaled->box.extents_m[1], 0.8, 1e-12);
  EXPECT_NEAR(scaled->box.extents_m[2], 0.6, 1e-12);
  EXPECT_NEAR(scaled->box.extents_m[0], 0.02, 1e-12);
  EXPECT_NEAR(scaled->fit.plane.normal.norm(), 1.0, 1e-15);
  EXPECT_NEAR(scaled->fit.plane.offset, -1.0, 1e-15);
}

// REQ: GEO-004
TEST(PcaBox, KeepsTheLongSideFirstWhenThePrincipalAxisIsTheShortSide) {
  // A dense 0.8 m line along z and a sparse 1.0 m one along y (only its two ends): the largest variance
  // is along z, the longer side of the box along y. The box still reports [thickness, long, short].
  mg::Points3 pts;
  for (int i = 0; i <= 40; ++i) pts.emplace_back(0.0, 0.0, -0.4 + 0.02 * i);
  pts.emplace_back(0.0, -0.5, 0.0);
  pts.emplace_back(0.0, 0.5, 0.0);
  auto b = mg::pca_box(pts);
  ASSERT_TRUE(b.ok()) << b.message;
  EXPECT_NEAR(b->extents_m[1], 1.0, 1e-9);
  EXPECT_NEAR(b->extents_m[2], 0.8, 1e-9);
  EXPECT_NEAR(std::abs(b->axis(1).y()), 1.0, 1e-9);
  EXPECT_NEAR(b->rotation.determinant(), 1.0, 1e-12);
  for (const auto& p : pts) EXPECT_TRUE(b->contains(p, 1e-9));
}

// REQ: GEO-010
TEST(GeometryInputs, ClearanceChecksPathPointsRadiusAndMargin) {
  const mg::Points3 path = {{0, 0, 0}, {1, 0, 0}};
  const mg::Points3 points = {{0.5, 0.3, 0.0}};
  auto e1 = mg::path_clearance(mg::Points3{}, points);
  EXPECT_EQ(e1.status, mg::Status::empty_input);
  EXPECT_TRUE(names(e1.message, "path has no vertices")) << e1.message;
  auto e2 = mg::path_clearance(path, mg::Points3{});
  EXPECT_EQ(e2.status, mg::Status::empty_input);
  EXPECT_TRUE(names(e2.message, "point set is empty")) << e2.message;
  auto n1 = mg::path_clearance(mg::Points3{{0, 0, 0}, {kNan, 0, 0}}, points);
  EXPECT_EQ(n1.status, mg::Status::non_finite_input);
  EXPECT_TRUE(names(n1.message, "path vertex")) << n1.message;
  auto n2 = mg::path_clearance(path, mg::Points3{{0, kInf, 0}});
  EXPECT_EQ(n2.status, mg::Status::non_finite_input);
  EXPECT_TRUE(names(n2.message, "a point has")) << n2.message;
  for (double bad : {-0.1, kNan, kInf}) {
    auto r = mg::sphere_sweep_clear(path, points, bad, 0.0);
    EXPECT_EQ(r.status, mg::Status::invalid_argument);
    EXPECT_TRUE(names(r.message, "radius_m")) << r.message;
    auto m = mg::sphere_sweep_clear(path, points, 0.1, bad);
    EXPECT_EQ(m.status, mg::Status::invalid_argument);
    EXPECT_TRUE(names(m.message, "margin_m")) << m.message;
  }
  // The path's errors are passed on by the sweep.
  EXPECT_EQ(mg::sphere_sweep_clear(mg::Points3{}, points, 0.1, 0.0).status, mg::Status::empty_input);
  // A path of one repeated vertex is a point: the distance is to it.
  auto point = mg::sphere_sweep_clear(mg::Points3{{0, 0, 0}, {0, 0, 0}}, mg::Points3{{0, 0.4, 0}, {0, 0, 0.5}}, 0.3, 0.05);
  ASSERT_TRUE(point.ok()) << point.message;
  EXPECT_NEAR(point->clearance.distance_m, 0.4, 1e-15);
  EXPECT_EQ(point->clearance.point_index, 0u);
  EXPECT_NEAR(point->slack_m, 0.05, 1e-15);
  EXPECT_TRUE(point->clear);
}

// REQ: GEO-010
TEST(GeometryInputs, PosesRefuseNonFiniteAndNonRigidInput) {
  EXPECT_EQ(mg::make_pose(Vector3d::Zero(), Eigen::Quaterniond(kNan, 0, 0, 1)).status, mg::Status::non_finite_input);
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  auto t = mg::make_pose(Vector3d(0, kInf, 0), r);
  EXPECT_EQ(t.status, mg::Status::non_finite_input);
  EXPECT_TRUE(names(t.message, "rotation")) << t.message;
  r(1, 1) = kNan;
  EXPECT_EQ(mg::make_pose(Vector3d::Zero(), r).status, mg::Status::non_finite_input);
  r = Eigen::Matrix3d::Identity() * 1.01;  // a scaling, not a rotation
  auto s = mg::make_pose(Vector3d::Zero(), r);
  EXPECT_EQ(s.status, mg::Status::invalid_argument);
  EXPECT_TRUE(names(s.message, "orthonormal")) << s.message;
  EXPECT_TRUE(mg::make_pose(Vector3d::Zero(), r, 0.1).ok());  // within a loose tolerance
  Eigen::Isometry3d bad = Eigen::Isometry3d::Identity();
  bad.translation().x() = kNan;
  EXPECT_FALSE(mg::is_rigid(bad));
  bad = Eigen::Isometry3d::Identity();
  bad.linear()(0, 2) = kInf;
  EXPECT_FALSE(mg::is_rigid(bad));
  auto o = mg::orientation_from_normal(Vector3d(kNan, 0, 0));
  EXPECT_EQ(o.status, mg::Status::non_finite_input);
  EXPECT_FALSE(o.message.empty());
  EXPECT_EQ(mg::pose_from_normal(Vector3d::Zero(), Vector3d::Zero()).status, mg::Status::invalid_argument);
  EXPECT_EQ(mg::pose_from_normal(Vector3d(kNan, 0, 0), Vector3d::UnitX()).status, mg::Status::non_finite_input);
  for (const Vector3d& v : {Vector3d(kNan, 0, 0), Vector3d(0, kInf, 0), Vector3d(Vector3d::Zero())}) {
    EXPECT_TRUE(std::isnan(mg::angle_rad(v, Vector3d::UnitX())));
    EXPECT_TRUE(std::isnan(mg::angle_rad(Vector3d::UnitX(), v)));
    EXPECT_TRUE(std::isnan(mg::angle_mod_flip_rad(v, Vector3d::UnitX())));
    EXPECT_TRUE(std::isnan(mg::angle_mod_flip_rad(Vector3d::UnitX(), v)));
  }
}

// REQ: GEO-010
TEST(GeometryStatus, EveryStatusHasItsNameAndAnUnknownValueIsNamedUnknown) {
  EXPECT_EQ(mg::to_string(mg::Status::empty_input), "empty_input");
  EXPECT_EQ(mg::to_string(mg::Status::non_finite_input), "non_finite_input");
  EXPECT_EQ(mg::to_string(mg::Status::collinear), "collinear");
  EXPECT_EQ(mg::to_string(mg::Status::coplanar), "coplanar");
  EXPECT_EQ(mg::to_string(mg::Status::invalid_argument), "invalid_argument");
  EXPECT_EQ(mg::to_string(mg::Status::no_consensus), "no_consensus");
  EXPECT_EQ(mg::to_string(static_cast<mg::Status>(99)), "unknown");
}
