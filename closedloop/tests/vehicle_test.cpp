// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/closedloop/vehicle.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

namespace mc = manhole::closedloop;
using Eigen::Vector3d;

TEST(Vehicle, FollowsAPathWithinItsLimitsAndStopsAtTheEnd) {
  mc::VehicleConfig c;
  mc::Vehicle v(c, {Vector3d(0, 0, 1), Vector3d::Zero(), 0.0});
  std::vector<manhole::planning::Waypoint> path = {
      {Vector3d(0, 0, 1), 0.0}, {Vector3d(2, 0, 1), 0.0}, {Vector3d(2, 1.5, 1.5), std::numbers::pi / 2}};
  v.set_path(path);
  EXPECT_FALSE(v.idle());
  const double dt = 0.02;
  Vector3d prev_v = Vector3d::Zero();
  double prev_yaw = 0.0, max_cross = 0.0;
  int steps = 0;
  while (!v.idle() && steps < 5000) {
    v.step(dt);
    const auto& s = v.state();
    EXPECT_LE(s.velocity_mps.norm(), c.max_speed_mps + 1e-9);
    EXPECT_LE((s.velocity_mps - prev_v).norm(), c.max_accel_mps2 * dt + 1e-9);
    double dyaw = std::remainder(s.yaw_rad - prev_yaw, 2 * std::numbers::pi);
    EXPECT_LE(std::abs(dyaw), c.max_yaw_rate_deg_s * std::numbers::pi / 180 * dt + 1e-9);
    // Distance from the polyline.
    auto seg = [](const Vector3d& p, const Vector3d& a, const Vector3d& b) {
      const double t = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
      return (a + t * (b - a) - p).norm();
    };
    max_cross = std::max(max_cross, std::min(seg(s.position_m, path[0].position_m, path[1].position_m),
                                             seg(s.position_m, path[1].position_m, path[2].position_m)));
    prev_v = s.velocity_mps;
    prev_yaw = s.yaw_rad;
    ++steps;
  }
  EXPECT_TRUE(v.idle());
  EXPECT_LT((v.state().position_m - path.back().position_m).norm(), c.arrive_tolerance_m);
  EXPECT_LT(max_cross, 0.05);  // stays on the checked segments (brakes for the corner)
  EXPECT_NEAR(v.state().yaw_rad, std::numbers::pi / 2, 0.05);
  // 3.8 m at 0.5 m/s with two stops: between 7.6 s and 20 s.
  EXPECT_GT(steps * dt, 7.6);
  EXPECT_LT(steps * dt, 20.0);
}

TEST(Vehicle, FollowsInTheEstimateFrame) {
  mc::Vehicle v({}, {Vector3d(0, 0, 1), Vector3d::Zero(), 0.0});
  std::vector<manhole::planning::Waypoint> path = {{Vector3d(0, 0, 1), 0.0}, {Vector3d(1, 0, 1), 0.0}};
  v.set_path(path);
  const Vector3d offset(0.0, 0.2, 0.0);  // the estimate is 0.2 m left of the truth
  for (int i = 0; i < 2000 && !v.idle(); ++i) v.step(0.02, offset);
  EXPECT_TRUE(v.idle());
  EXPECT_LT((v.state().position_m + offset - path.back().position_m).norm(), 0.05);
}

TEST(VehicleConfig, ValidateNamesTheMember) {
  mc::VehicleConfig c;
  EXPECT_EQ(c.validate(), "");
  c.max_speed_mps = -1;
  EXPECT_NE(c.validate().find("max_speed_mps"), std::string::npos);
}

// The yaw is wrapped in O(1) (issue 26): the old wrap() subtracted 2π in a loop, which never ends for
// |yaw| ≳ 1e16 (a step of 2π no longer changes the double) and took ~1e299 steps at 1e300. A vehicle
// whose state holds such a yaw, with and without a path, steps and ends with a finite yaw in [-π, π].
TEST(Vehicle, AHugeYawIsWrappedInOneStep) {
  for (const double yaw : {1e17, -1e17, 1e300, -1e300, 7.0 * std::numbers::pi}) {
    SCOPED_TRACE(yaw);
    for (const bool with_path : {false, true}) {
      mc::Vehicle v({}, {Vector3d(0, 0, 1), Vector3d::Zero(), yaw});
      const std::vector<manhole::planning::Waypoint> path = {{Vector3d(0, 0, 1), 1e300}, {Vector3d(0.5, 0, 1), -1e17}};
      if (with_path) v.set_path(path);
      for (int i = 0; i < 3; ++i) v.step(0.02);
      EXPECT_TRUE(std::isfinite(v.state().yaw_rad));
      EXPECT_LE(std::abs(v.state().yaw_rad), std::numbers::pi);
      EXPECT_TRUE(v.state().position_m.allFinite());
    }
  }
}

// A non-finite yaw (in the state or a waypoint) is not flown: the vehicle keeps its heading (0 if it
// had none) and still follows the positions.
TEST(Vehicle, ANonFiniteYawIsNotFlown) {
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  for (const double yaw : {nan, inf, -inf}) {
    SCOPED_TRACE(yaw);
    mc::Vehicle v({}, {Vector3d(0, 0, 1), Vector3d::Zero(), yaw});
    v.step(0.02);
    EXPECT_EQ(v.state().yaw_rad, 0.0);
    mc::Vehicle w({}, {Vector3d(0, 0, 1), Vector3d::Zero(), 0.5});
    const std::vector<manhole::planning::Waypoint> path = {{Vector3d(0, 0, 1), yaw}, {Vector3d(0.5, 0, 1), yaw}};
    w.set_path(path);
    for (int i = 0; i < 2000 && !w.idle(); ++i) w.step(0.02);
    EXPECT_TRUE(w.idle());
    EXPECT_EQ(w.state().yaw_rad, 0.5);
    EXPECT_LT((w.state().position_m - path.back().position_m).norm(), 0.05);
  }
}
