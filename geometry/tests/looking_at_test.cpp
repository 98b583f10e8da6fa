// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/geometry/rigid_pose.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

namespace mg = manhole::geometry;
using Eigen::Vector3d;

namespace {

void expect_rigid_without_nan(const Eigen::Isometry3d& pose) {
  EXPECT_TRUE(pose.matrix().allFinite()) << pose.matrix();
  EXPECT_EQ(mg::check_rigid_pose(pose), mg::PoseProblem::none) << pose.matrix();
}

TEST(LookingAt, XPointsAtTheTargetWithoutRoll) {
  const Vector3d p(1.0, -2.0, 0.5);
  for (const Vector3d& t : {Vector3d(4.0, 2.0, 1.7), Vector3d(-3.0, -1.0, -2.0), Vector3d(1.0, 5.0, 0.5),
                            Vector3d(0.0, -2.0, 3.0), Vector3d(1.0 + 1e-9, -2.0, -4.0)}) {
    const auto pose = mg::looking_at(p, t);
    expect_rigid_without_nan(pose);
    EXPECT_TRUE(pose.translation().isApprox(p, 0.0)) << pose.translation().transpose();
    const Vector3d x = pose.linear().col(0), y = pose.linear().col(1), z = pose.linear().col(2);
    EXPECT_LT((x - (t - p).normalized()).norm(), 1e-12) << t.transpose();
    EXPECT_NEAR(y.z(), 0.0, 1e-12) << "no roll: y stays horizontal";
    EXPECT_GE(z.z(), 0.0) << "z as close to up as x allows";
    // z up as much as possible: z is world up projected off x, normalised.
    const Vector3d up_off_x = (Vector3d::UnitZ() - x.z() * x).normalized();
    EXPECT_LT((z - up_off_x).norm(), 1e-9) << t.transpose();
  }
}

TEST(LookingAt, LevelOnlyYaws) {
  const Vector3d p(0.5, 0.5, 1.0);
  const Vector3d t(2.5, 2.5, 3.0);
  const auto pose = mg::looking_at(p, t, mg::LookPitch::level);
  expect_rigid_without_nan(pose);
  EXPECT_LT((pose.linear().col(2) - Vector3d::UnitZ()).norm(), 1e-15);
  EXPECT_LT((pose.linear().col(0) - Vector3d(1.0, 1.0, 0.0).normalized()).norm(), 1e-15);
  // The same yaw as the pitched pose: the level pose is the aimed one with the pitch removed.
  const auto aimed = mg::looking_at(p, t);
  const Vector3d ax = aimed.linear().col(0);
  EXPECT_LT((Vector3d(ax.x(), ax.y(), 0.0).normalized() - pose.linear().col(0)).norm(), 1e-12);
}

TEST(LookingAt, StraightAboveOrBelowFallsBackToYawZero) {
  const Vector3d p(1.0, 2.0, 3.0);
  const auto above = mg::looking_at(p, p + Vector3d(0.0, 0.0, 2.0));
  expect_rigid_without_nan(above);
  EXPECT_LT((above.linear().col(0) - Vector3d::UnitZ()).norm(), 1e-15);
  EXPECT_LT((above.linear().col(1) - Vector3d::UnitY()).norm(), 1e-15);
  EXPECT_LT((above.linear().col(2) + Vector3d::UnitX()).norm(), 1e-15);

  const auto below = mg::looking_at(p, p - Vector3d(0.0, 0.0, 2.0));
  expect_rigid_without_nan(below);
  EXPECT_LT((below.linear().col(0) + Vector3d::UnitZ()).norm(), 1e-15);
  EXPECT_LT((below.linear().col(1) - Vector3d::UnitY()).norm(), 1e-15);
  EXPECT_LT((below.linear().col(2) - Vector3d::UnitX()).norm(), 1e-15);

  // A −0 horizontal difference must not turn the fallback into a yaw of −π.
  const auto negative_zero = mg::looking_at(Vector3d(0.0, 0.0, 0.0), Vector3d(-0.0, -0.0, 1.0));
  EXPECT_LT((negative_zero.linear().col(1) - Vector3d::UnitY()).norm(), 1e-15);
  // Level: straight above is the identity rotation.
  EXPECT_TRUE(mg::looking_at(p, p + Vector3d::UnitZ(), mg::LookPitch::level).linear().isIdentity(0.0));
}

TEST(LookingAt, TargetAtThePositionOrNonFiniteGivesTheIdentityRotation) {
  const Vector3d p(1.0, 2.0, 3.0);
  for (auto mode : {mg::LookPitch::toward_target, mg::LookPitch::level}) {
    const auto same = mg::looking_at(p, p, mode);
    EXPECT_TRUE(same.linear().isIdentity(0.0)) << same.matrix();
    EXPECT_TRUE(same.translation().isApprox(p, 0.0));
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const auto bad = mg::looking_at(p, Vector3d(nan, 0.0, 0.0), mode);
    EXPECT_TRUE(bad.linear().isIdentity(0.0)) << bad.matrix();
    const auto far = mg::looking_at(p, Vector3d(std::numeric_limits<double>::infinity(), 0.0, 0.0), mode);
    EXPECT_TRUE(far.linear().isIdentity(0.0)) << far.matrix();
  }
}

TEST(LookingAt, MatchesTheRotationOfYawAndPitch) {
  // Rz(yaw) Ry(pitch): the convention of the ablation study's aimed sensor.
  const Vector3d p(0.0, 0.0, 0.0);
  const double yaw = 0.7, pitch = -0.4;  // pitch < 0: looking up
  const Vector3d t(std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw), -std::sin(pitch));
  const Eigen::Matrix3d expected =
      (Eigen::AngleAxisd(yaw, Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Vector3d::UnitY())).toRotationMatrix();
  EXPECT_LT((mg::looking_at(p, 3.0 * t).linear() - expected).norm(), 1e-12);
}

}  // namespace

TEST(HeadingRad, YawOfTheHorizontalPartOrTheFallback) {
  using manhole::geometry::heading_rad;
  EXPECT_DOUBLE_EQ(heading_rad({1.0, 1.0, 5.0}), std::atan2(1.0, 1.0));
  EXPECT_DOUBLE_EQ(heading_rad({-1.0, 0.0, 0.0}), std::atan2(0.0, -1.0));
  EXPECT_DOUBLE_EQ(heading_rad({0.0, 0.0, 2.0}, 0.7), 0.7);   // straight up: the fallback
  EXPECT_DOUBLE_EQ(heading_rad({1e-7, 0.0, 0.0}, -0.3), -0.3);  // shorter than 1 µm
  EXPECT_DOUBLE_EQ(heading_rad({std::nan(""), 1.0, 0.0}, 0.2), 0.2);
  EXPECT_DOUBLE_EQ(heading_rad({0.0, -0.0, 0.0}), 0.0);  // never −π from a −0
}
