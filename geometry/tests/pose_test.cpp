// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/geometry/pose.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace mg = manhole::geometry;
using Eigen::Vector3d;

// REQ: GEO-006
TEST(OrientationFromNormal, WallNormalGivesHorizontalYAndUpZ) {
  auto q = mg::orientation_from_normal(Vector3d(-1, 0, 0));
  ASSERT_TRUE(q.ok());
  const Eigen::Matrix3d r = q->toRotationMatrix();
  EXPECT_TRUE(r.col(0).isApprox(Vector3d(-1, 0, 0), 1e-12));
  EXPECT_NEAR(r.col(1).z(), 0.0, 1e-12);
  EXPECT_NEAR(r.col(2).z(), 1.0, 1e-12);
  EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
  EXPECT_GE(q->w(), 0.0);
}

// REQ: GEO-006
TEST(OrientationFromNormal, DeckNormalUsesWorldXReference) {
  auto q = mg::orientation_from_normal(Vector3d(0, 0, 1));
  ASSERT_TRUE(q.ok());
  const Eigen::Matrix3d r = q->toRotationMatrix();
  EXPECT_TRUE(r.col(0).isApprox(Vector3d(0, 0, 1), 1e-12));
  EXPECT_TRUE(r.col(1).isApprox(Vector3d(0, 1, 0), 1e-12));
  EXPECT_TRUE(r.col(2).isApprox(Vector3d(-1, 0, 0), 1e-12));
  auto down = mg::orientation_from_normal(Vector3d(0, 0, -2.5));
  ASSERT_TRUE(down.ok());
  EXPECT_TRUE(down->toRotationMatrix().col(0).isApprox(Vector3d(0, 0, -1), 1e-12));
}

TEST(OrientationFromNormal, DeterministicAndScaleInvariant) {
  const Vector3d n(0.3, -0.8, 0.2);
  auto a = mg::orientation_from_normal(n);
  auto b = mg::orientation_from_normal(4.0 * n);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_TRUE(a->coeffs().isApprox(b->coeffs(), 1e-12));
  EXPECT_EQ(a->coeffs(), mg::orientation_from_normal(n)->coeffs());
}

TEST(OrientationFromNormal, BothSidesOfThe45DegreeSwitchAreValidFrames) {
  for (double deg : {44.9, 45.0, 45.1}) {
    const double a = deg * std::numbers::pi / 180.0;
    const Vector3d n(std::cos(a), 0.1, std::sin(a));
    auto q = mg::orientation_from_normal(n);
    ASSERT_TRUE(q.ok());
    const Eigen::Matrix3d r = q->toRotationMatrix();
    EXPECT_TRUE(r.col(0).isApprox(n.normalized(), 1e-12));
    EXPECT_NEAR((r.transpose() * r - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
  }
}

TEST(OrientationFromNormal, BadNormalsAreErrors) {
  EXPECT_EQ(mg::orientation_from_normal(Vector3d::Zero()).status, mg::Status::invalid_argument);
  EXPECT_EQ(mg::orientation_from_normal(Vector3d(NAN, 0, 1)).status, mg::Status::non_finite_input);
  EXPECT_EQ(mg::orientation_from_normal(Vector3d(INFINITY, 0, 1)).status, mg::Status::non_finite_input);
}

TEST(AngleModFlip, IgnoresFlipAndStaysInRange) {
  const Vector3d a(1, 0, 0), b(std::cos(0.3), std::sin(0.3), 0);
  EXPECT_NEAR(mg::angle_mod_flip_rad(a, b), 0.3, 1e-12);
  EXPECT_NEAR(mg::angle_mod_flip_rad(a, -b), 0.3, 1e-12);
  EXPECT_NEAR(mg::angle_mod_flip_rad(a, -a), 0.0, 1e-12);
  EXPECT_NEAR(mg::angle_mod_flip_rad(a, Vector3d(0, 1, 0)), std::numbers::pi / 2, 1e-12);
  EXPECT_NEAR(mg::angle_rad(a, -b), std::numbers::pi - 0.3, 1e-12);
  // Accurate for tiny angles, where acos(dot) loses half the digits.
  EXPECT_NEAR(mg::angle_mod_flip_rad(a, Vector3d(1, 1e-9, 0)), 1e-9, 1e-18);
  EXPECT_TRUE(std::isnan(mg::angle_mod_flip_rad(a, Vector3d::Zero())));
}

TEST(FlipIntoHalfSpace, FlipsOnlyWhenOpposed) {
  const Vector3d ref(1, 0, 0);
  EXPECT_EQ(mg::flip_into_half_space(Vector3d(-1, 0.2, 0), ref), Vector3d(1, -0.2, 0));
  EXPECT_EQ(mg::flip_into_half_space(Vector3d(1, 0.2, 0), ref), Vector3d(1, 0.2, 0));
  EXPECT_EQ(mg::flip_into_half_space(Vector3d(0, 1, 0), ref), Vector3d(0, 1, 0));
}

TEST(MakePose, NormalisesQuaternionAndRejectsBadInput) {
  auto p = mg::make_pose(Vector3d(1, 2, 3), Eigen::Quaterniond(2, 0, 0, 0));
  ASSERT_TRUE(p.ok());
  EXPECT_TRUE(mg::is_rigid(*p));
  EXPECT_TRUE(p->linear().isIdentity(1e-15));
  EXPECT_EQ(mg::make_pose(Vector3d(1, 2, 3), Eigen::Quaterniond(0, 0, 0, 0)).status, mg::Status::invalid_argument);
  EXPECT_EQ(mg::make_pose(Vector3d(NAN, 2, 3), Eigen::Quaterniond::Identity()).status, mg::Status::non_finite_input);
  Eigen::Matrix3d reflection = Eigen::Matrix3d::Identity();
  reflection(2, 2) = -1;
  EXPECT_EQ(mg::make_pose(Vector3d::Zero(), reflection).status, mg::Status::invalid_argument);
  EXPECT_TRUE(mg::make_pose(Vector3d::Zero(), Eigen::Matrix3d(Eigen::AngleAxisd(1.0, Vector3d::UnitY()))).ok());
}

TEST(PoseFromNormal, PlacesFrameAtPosition) {
  auto p = mg::pose_from_normal(Vector3d(3, 1.8, 1), Vector3d(-1, 0, 0));
  ASSERT_TRUE(p.ok());
  EXPECT_TRUE((*p * Vector3d::Zero()).isApprox(Vector3d(3, 1.8, 1)));
  EXPECT_TRUE(mg::transform_direction(*p, Vector3d::UnitX()).isApprox(Vector3d(-1, 0, 0)));
}
