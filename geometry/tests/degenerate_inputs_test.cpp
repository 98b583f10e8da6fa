// SPDX-License-Identifier: GPL-3.0-or-later
// The table of degenerate inputs: every geometry entry point returns a status, never NaN, never throws.
#include <manhole/geometry/clearance.hpp>
#include <manhole/geometry/oriented_box.hpp>
#include <manhole/geometry/plane.hpp>

#include "test_util.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <set>
#include <string>
#include <string_view>

namespace mg = manhole::geometry;
using Eigen::Vector3d;

namespace {

struct Case {
  std::string name;
  mg::Points3 points;
  mg::Status plane;  // expected from fit_plane / planar_min_box / pca_box / check_spans_plane
  mg::Status obb;    // expected from oriented_box_3d
};

std::vector<Case> cases() {
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<Case> c;
  c.push_back({"empty", {}, mg::Status::empty_input, mg::Status::empty_input});
  c.push_back({"one_point", {{1, 2, 3}}, mg::Status::too_few_points, mg::Status::too_few_points});
  c.push_back({"two_points", {{0, 0, 0}, {1, 0, 0}}, mg::Status::too_few_points, mg::Status::too_few_points});
  c.push_back({"duplicates_of_one", mg::Points3(50, Vector3d(0.5, 0.5, 0.5)), mg::Status::too_few_points,
               mg::Status::too_few_points});
  c.push_back({"duplicates_of_two", {{0, 0, 0}, {1, 1, 1}, {0, 0, 0}, {1, 1, 1}, {1, 1, 1}}, mg::Status::too_few_points,
               mg::Status::too_few_points});
  mg::Points3 line;
  for (int i = 0; i < 20; ++i) line.emplace_back(0.1 * i, 0.2 * i, -0.3 * i);
  c.push_back({"collinear", line, mg::Status::collinear, mg::Status::collinear});
  mg::Points3 line_big = line;
  for (auto& p : line_big) p += Vector3d(1e9, -1e9, 1e9);
  c.push_back({"collinear_at_1e9", line_big, mg::Status::collinear, mg::Status::collinear});
  c.push_back({"nan", {{0, 0, 0}, {1, 0, 0}, {0, nan, 0}, {0, 0, 1}}, mg::Status::non_finite_input,
               mg::Status::non_finite_input});
  c.push_back({"inf", {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, inf}}, mg::Status::non_finite_input,
               mg::Status::non_finite_input});
  c.push_back({"minus_inf", {{-inf, 0, 0}, {1, 0, 0}, {0, 1, 0}}, mg::Status::non_finite_input,
               mg::Status::non_finite_input});
  c.push_back({"triangle", {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, mg::Status::ok, mg::Status::too_few_points});
  c.push_back({"planar_rim", mg::test::rectangle_rim(0.6, 0.8, 40), mg::Status::ok, mg::Status::coplanar});
  return c;
}

void expect_finite_plane(const mg::PlaneFit& f) {
  EXPECT_TRUE(f.plane.normal.allFinite());
  EXPECT_NEAR(f.plane.normal.norm(), 1.0, 1e-12);
  EXPECT_TRUE(std::isfinite(f.plane.offset));
  EXPECT_TRUE(std::isfinite(f.rms_m));
}

}  // namespace

// REQ: GEO-005
TEST(DegenerateInputs, EveryEntryPointReturnsTheExpectedStatus) {
  for (const auto& c : cases()) {
    SCOPED_TRACE(c.name);
    auto spans = mg::check_spans_plane(c.points);
    EXPECT_EQ(spans.status, c.plane) << spans.message;
    auto fit = mg::fit_plane(c.points);
    EXPECT_EQ(fit.status, c.plane) << fit.message;
    if (fit.ok()) {
      expect_finite_plane(*fit);
    } else {
      EXPECT_FALSE(fit.message.empty());
    }
    auto box = mg::planar_min_box(c.points);
    EXPECT_EQ(box.status, c.plane) << box.message;
    EXPECT_EQ(mg::pca_box(c.points).status, c.plane);
    auto tls = mg::fit_plane_remove_outliers(c.points, 0.1);
    EXPECT_EQ(tls.status, c.plane) << tls.message;
    auto ransac = mg::fit_plane_ransac(c.points);
    if (c.plane == mg::Status::ok) {
      EXPECT_TRUE(ransac.ok()) << ransac.message;
    } else {
      EXPECT_FALSE(ransac.ok());
      EXPECT_FALSE(ransac.message.empty());
    }
    auto obb = mg::oriented_box_3d(c.points);
    EXPECT_EQ(obb.status, c.obb) << obb.message;
    auto clr = mg::path_clearance(mg::Points3{{0, 0, 0}, {1, 1, 1}}, c.points);
    if (c.points.empty()) {
      EXPECT_EQ(clr.status, mg::Status::empty_input);
    } else if (c.plane == mg::Status::non_finite_input) {
      EXPECT_EQ(clr.status, mg::Status::non_finite_input);
    } else {
      EXPECT_TRUE(clr.ok() && std::isfinite(clr->distance_m));
    }
  }
}

TEST(DegenerateInputs, HugeCoordinatesKeepPrecision) {
  // A 0.6 x 0.8 rim 1e9 m from the origin: the fit and box work relative to the set, not the origin.
  auto pts = mg::test::rectangle_rim(0.6, 0.8, 80);
  for (auto& p : pts) p += Vector3d(1e9, 1e9, -1e9);
  auto box = mg::planar_min_box(pts);
  ASSERT_TRUE(box.ok()) << box.message;
  EXPECT_NEAR(std::abs(box->box.axis(0).x()), 1.0, 1e-9);
  EXPECT_NEAR(box->box.extents_m[1], 0.8, 1e-6);
  EXPECT_NEAR(box->box.extents_m[2], 0.6, 1e-6);
  EXPECT_NEAR(box->fit.rms_m, 0.0, 1e-6);
  auto obb_pts = pts;
  obb_pts.push_back(Vector3d(1e9 + 0.1, 1e9, -1e9));
  auto obb = mg::oriented_box_3d(obb_pts);
  ASSERT_TRUE(obb.ok()) << obb.message;
  EXPECT_NEAR(obb->extents_m[1], 0.8, 1e-3);
}

TEST(DegenerateInputs, TinyButValidTriangleAt1e9IsBelowRoundingAndCollinear) {
  // At 1e9 m, a 10 micrometre wide set is below the coordinates' own rounding noise (64 ulp = 1.4e-5 m),
  // even with both tolerances 0: the rounding term alone refuses it.
  mg::PlaneFitConfig exact;
  exact.degeneracy = {0.0, 0.0};
  mg::Points3 pts{{1e9, 0, 0}, {1e9 + 1, 0, 0}, {1e9 + 0.5, 1e-5, 0}};
  EXPECT_EQ(mg::fit_plane(pts).status, mg::Status::collinear);
  EXPECT_EQ(mg::fit_plane(pts, exact).status, mg::Status::collinear);
  // Near the origin the same shape is a fine plane (10 µm > the default 1 µm and 1e-6 of 1 m).
  mg::Points3 near{{0, 0, 0}, {1, 0, 0}, {0.5, 1e-5, 0}};
  EXPECT_TRUE(mg::fit_plane(near).ok());
}

TEST(DegenerateInputs, OneMillionPoints) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.005);
  mg::Points3 pts;
  pts.reserve(1'000'000);
  for (int i = 0; i < 1'000'000; ++i) pts.emplace_back(2.0 + noise(rng), 0.3 * u(rng), 0.4 * u(rng));
  auto fit = mg::fit_plane(pts);
  ASSERT_TRUE(fit.ok());
  EXPECT_NEAR(fit->rms_m, 0.005, 2e-4);
  EXPECT_EQ(fit->point_count, 1'000'000u);
  auto box = mg::planar_min_box(pts);
  ASSERT_TRUE(box.ok());
  EXPECT_NEAR(box->box.extents_m[1], 0.8, 1e-3);
  EXPECT_NEAR(box->box.extents_m[2], 0.6, 1e-3);
  auto clr = mg::path_clearance(mg::Points3{{0, 0, 0}, {1, 0, 0}}, pts);
  ASSERT_TRUE(clr.ok());
  EXPECT_NEAR(clr->distance_m, 1.0, 0.05);
}

TEST(Status, NamesAreStableAndDistinct) {
  const mg::Status all[] = {mg::Status::ok, mg::Status::empty_input, mg::Status::non_finite_input,
                            mg::Status::too_few_points, mg::Status::collinear, mg::Status::coplanar,
                            mg::Status::invalid_argument, mg::Status::no_consensus};
  std::set<std::string_view> names;
  for (auto s : all) names.insert(mg::to_string(s));
  EXPECT_EQ(names.size(), std::size(all));
  EXPECT_EQ(mg::to_string(mg::Status::too_few_points), "too_few_points");
  EXPECT_EQ(mg::to_string(mg::Status::ok), "ok");
}

TEST(AllFinite, DetectsEachKindOfNonFinite) {
  EXPECT_TRUE(mg::all_finite({}));
  EXPECT_TRUE(mg::all_finite(mg::Points3{{1, 2, 3}, {-1e308, 0, 0}}));
  EXPECT_FALSE(mg::all_finite(mg::Points3{{1, 2, 3}, {0, 0, std::numeric_limits<double>::quiet_NaN()}}));
  EXPECT_FALSE(mg::all_finite(mg::Points3{{-std::numeric_limits<double>::infinity(), 0, 0}}));
}

namespace {

/// 50 points on a 3.7 m line through (1.234567, -0.5, 2.0) along (0.6, 0.48, 0.64), each coordinate
/// rounded to 6 decimals as a text file would hold them: about 1 µm wide, not exactly collinear.
mg::Points3 rounded_line() {
  mg::Points3 pts;
  const Vector3d a(1.234567, -0.5, 2.0), d(0.6, 0.48, 0.64);
  for (int i = 0; i < 50; ++i) {
    Vector3d p = a + (3.7 * i / 49.0) * d;
    for (int k = 0; k < 3; ++k) p[k] = std::round(p[k] * 1e6) / 1e6;
    pts.push_back(p);
  }
  return pts;
}

}  // namespace

// The default tolerances are at a sensor's precision (1 µm, 1e-6 of the length), not at double's: a line
// written with 6 decimals is refused; before, the rounding decided its "plane normal".
// REQ: GEO-005
TEST(DegenerateInputs, LineRoundedToSixDecimalsIsCollinear) {
  const auto pts = rounded_line();
  // The exact predicate alone does not see it: the rounding broke exact collinearity.
  EXPECT_EQ(mg::check_spans_plane(pts, mg::DegeneracyConfig{0.0, 0.0}).status, mg::Status::ok);
  EXPECT_EQ(mg::check_spans_plane(pts).status, mg::Status::collinear);
  EXPECT_EQ(mg::fit_plane(pts).status, mg::Status::collinear);
  EXPECT_EQ(mg::fit_plane_ransac(pts).status, mg::Status::collinear);
  EXPECT_EQ(mg::planar_min_box(pts).status, mg::Status::collinear);
  const auto r = mg::fit_plane(pts);
  EXPECT_NE(r.message.find("line"), std::string::npos) << r.message;
}

// REQ: GEO-005
TEST(DegenerateInputs, DefaultTolerancesAreOneMicrometreAndOnePpm) {
  const mg::DegeneracyConfig d;
  EXPECT_EQ(d.absolute_tolerance_m, 1e-6);
  EXPECT_EQ(d.relative_tolerance, 1e-6);
  // 2 µm wide over 1 m: a plane; 0.9 µm: a line. 10 m long and 5 µm wide (5e-7 relative): a line.
  EXPECT_TRUE(mg::fit_plane(mg::Points3{{0, 0, 0}, {1, 0, 0}, {0.5, 2e-6, 0}}).ok());
  EXPECT_EQ(mg::fit_plane(mg::Points3{{0, 0, 0}, {1, 0, 0}, {0.5, 0.9e-6, 0}}).status, mg::Status::collinear);
  EXPECT_EQ(mg::fit_plane(mg::Points3{{0, 0, 0}, {10, 0, 0}, {5, 5e-6, 0}}).status, mg::Status::collinear);
  // Exact inputs keep the exact predicate: with both tolerances 0 only CGAL's collinear (and the
  // coordinates' own rounding) decide, so a synthetic 1e-9 wide triangle is a plane.
  mg::PlaneFitConfig exact;
  exact.degeneracy = {0.0, 0.0};
  EXPECT_TRUE(mg::fit_plane(mg::Points3{{0, 0, 0}, {1, 0, 0}, {0.5, 1e-9, 0}}, exact).ok());
  EXPECT_EQ(mg::fit_plane(mg::Points3{{0, 0, 0}, {1, 1, 1}, {3, 3, 3}}, exact).status, mg::Status::collinear);
}
