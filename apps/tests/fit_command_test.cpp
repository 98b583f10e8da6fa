// SPDX-License-Identifier: GPL-3.0-or-later
#include "fit_command.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace {
manhole::geometry::Points3 rim_with_far_points() {
  manhole::geometry::Points3 pts;
  for (int i = 0; i <= 30; ++i) {
    const double t = i / 30.0;
    pts.emplace_back(1.5, -0.3 + 0.6 * t, -0.4);
    pts.emplace_back(1.5, -0.3 + 0.6 * t, 0.4);
    pts.emplace_back(1.5, -0.3, -0.4 + 0.8 * t);
    pts.emplace_back(1.5, 0.3, -0.4 + 0.8 * t);
  }
  pts.emplace_back(1.8, 0.0, 0.0);  // seen through the opening, 0.3 m behind
  return pts;
}
}  // namespace

TEST(FitCommand, JsonHasPlaneInliersAndBox) {
  for (bool robust : {false, true}) {
    manhole::apps::FitOptions opt;
    opt.robust = robust;
    auto out = manhole::apps::run_fit(rim_with_far_points(), opt);
    ASSERT_TRUE(out.ok) << out.message;
    const auto& j = out.json;
    EXPECT_EQ(j["inliers"].get<int>(), 124);
    EXPECT_EQ(j["outliers"].get<int>(), 1);
    EXPECT_NEAR(j["plane"]["normal"][0].get<double>(), -1.0, 1e-9);
    EXPECT_NEAR(j["plane"]["offset"].get<double>(), 1.5, 1e-9);
    EXPECT_NEAR(j["box"]["extents_m"][1].get<double>(), 0.8, 1e-9);
    EXPECT_NEAR(j["box"]["extents_m"][2].get<double>(), 0.6, 1e-9);
    EXPECT_NEAR(j["box"]["center"][0].get<double>(), 1.5, 1e-9);
    // rotation columns are the box axes: column 0 is the normal.
    EXPECT_NEAR(j["box"]["rotation"][0][0].get<double>(), -1.0, 1e-9);
  }
}

TEST(FitCommand, TooFewPointsAndBadDistanceAreErrors) {
  manhole::apps::FitOptions opt;
  auto out = manhole::apps::run_fit({{0, 0, 0}, {1, 0, 0}}, opt);
  EXPECT_FALSE(out.ok);
  EXPECT_NE(out.message.find("3 needed"), std::string::npos) << out.message;
  opt.plane_distance_m = -1;
  EXPECT_FALSE(manhole::apps::run_fit(rim_with_far_points(), opt).ok);
}
