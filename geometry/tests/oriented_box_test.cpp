// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/geometry/oriented_box.hpp>
#include <manhole/geometry/pose.hpp>

#include "test_util.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace mg = manhole::geometry;
using mg::test::rectangle_rim;
using Eigen::Vector3d;

static void expect_rigid(const Eigen::Matrix3d& r) {
  EXPECT_NEAR((r.transpose() * r - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-9);
  EXPECT_NEAR(r.determinant(), 1.0, 1e-9);
}

TEST(PlanarMinBox, AxisAlignedRimGivesExactExtentsAndAxes) {
  auto pts = rectangle_rim(0.6, 0.8, 56);  // plane x = 0, width along y, height along z
  for (auto& p : pts) p += Vector3d(1.5, 0.2, 1.0);
  auto r = mg::planar_min_box(pts);
  ASSERT_TRUE(r.ok()) << r.message;
  const auto& b = r->box;
  EXPECT_NEAR(b.extents_m[0], 0.0, 1e-12);
  EXPECT_NEAR(b.extents_m[1], 0.8, 1e-9);
  EXPECT_NEAR(b.extents_m[2], 0.6, 1e-9);
  EXPECT_TRUE(b.center.isApprox(Vector3d(1.5, 0.2, 1.0), 1e-9));
  EXPECT_TRUE(b.axis(0).isApprox(Vector3d(-1, 0, 0), 1e-12));  // faces the sensor at the origin
  EXPECT_NEAR(std::abs(b.axis(1).z()), 1.0, 1e-9);            // long side vertical
  EXPECT_GT(b.axis(1).z(), 0.0);  // perpendicular to the reference y (-y world): the +z tie rule applies
  expect_rigid(b.rotation);
  // Edge points are collinear only up to the rounding of the projection, so a few may be hull vertices.
  EXPECT_GE(r->hull_vertices, 4u);
  EXPECT_LE(r->hull_vertices, 56u);
}

// REQ: GEO-004
TEST(PlanarMinBox, RotatedInPlaneRectangleIsFoundNotTheAxisAlignedOne) {
  // A 0.8 x 0.6 rectangle rotated 30 deg in its plane: an axis-aligned box would be 0.99 x 0.92.
  auto pts = rectangle_rim(0.6, 0.8, 80);
  const Eigen::Isometry3d spin(Eigen::AngleAxisd(std::numbers::pi / 6, Vector3d::UnitX()));
  pts = mg::test::transformed(pts, spin);
  auto r = mg::planar_min_box(pts);
  ASSERT_TRUE(r.ok());
  EXPECT_NEAR(r->box.extents_m[1], 0.8, 1e-9);
  EXPECT_NEAR(r->box.extents_m[2], 0.6, 1e-9);
  EXPECT_NEAR(mg::angle_mod_flip_rad(r->box.axis(1), spin.linear() * Vector3d::UnitZ()), 0.0, 1e-9);
}

TEST(PlanarMinBox, ThicknessIsExtentAlongNormalAndBoxContainsAllPoints) {
  auto pts = rectangle_rim(0.6, 0.8, 400, 0.01, 4);
  pts = mg::test::transformed(pts, mg::test::some_pose());
  auto r = mg::planar_min_box(pts);
  ASSERT_TRUE(r.ok());
  EXPECT_GT(r->box.extents_m[0], 0.03);
  EXPECT_LT(r->box.extents_m[0], 0.1);
  for (const auto& p : pts) EXPECT_TRUE(r->box.contains(p, 1e-9));
  expect_rigid(r->box.rotation);
}

TEST(PlanarMinBox, NoLargerThanPcaBox) {
  auto pts = rectangle_rim(0.6, 0.8, 300, 0.01, 8);
  const Eigen::Isometry3d spin(Eigen::AngleAxisd(0.4, Vector3d::UnitX()));
  pts = mg::test::transformed(pts, spin);
  auto mb = mg::planar_min_box(pts);
  auto pb = mg::pca_box(pts);
  ASSERT_TRUE(mb.ok() && pb.ok());
  EXPECT_LE(mb->box.face_area_m2(), pb->face_area_m2() * (1 + 1e-12));
  expect_rigid(pb->rotation);
}

TEST(PlanarMinBoxInPlane, UsesTheGivenPlane) {
  auto pts = rectangle_rim(0.6, 0.8, 40);
  mg::Plane tilted{Vector3d(1, 0, 1).normalized(), 0.0};
  auto r = mg::planar_min_box_in_plane(pts, tilted);
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r->box.axis(0).isApprox(tilted.normal, 1e-12) || r->box.axis(0).isApprox(-tilted.normal, 1e-12));
  EXPECT_GT(r->box.extents_m[0], 0.5);  // the rim's height shows up as thickness in a 45 deg plane
  EXPECT_EQ(mg::planar_min_box_in_plane(pts, mg::Plane{Vector3d::Zero(), 0}).status, mg::Status::invalid_argument);
}

TEST(PlanarMinBox, DeckManholeIsNotSpecial) {
  // Horizontal rim (normal z), 1.2 x 0.6, as a deck manhole seen from below.
  auto pts = rectangle_rim(0.6, 1.2, 60);
  const Eigen::Isometry3d to_deck = Eigen::Translation3d(0, 0, 2.5) * Eigen::AngleAxisd(std::numbers::pi / 2, Vector3d::UnitY());
  pts = mg::test::transformed(pts, to_deck);
  auto r = mg::planar_min_box(pts);
  ASSERT_TRUE(r.ok());
  EXPECT_NEAR(r->box.extents_m[1], 1.2, 1e-9);
  EXPECT_NEAR(r->box.extents_m[2], 0.6, 1e-9);
  EXPECT_NEAR(r->box.axis(0).z(), -1.0, 1e-12);  // faces the sensor below
  expect_rigid(r->box.rotation);
}

TEST(OrientedBox3d, SolidBoxExtentsAreRecovered) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  mg::Points3 pts;
  for (int i = 0; i < 2000; ++i) pts.emplace_back(0.2 * u(rng), 1.0 * u(rng), 0.6 * u(rng));
  for (int sx : {-1, 1})
    for (int sy : {-1, 1})
      for (int sz : {-1, 1}) pts.emplace_back(0.1 * sx, 0.5 * sy, 0.3 * sz);
  pts = mg::test::transformed(pts, mg::test::some_pose());
  auto r = mg::oriented_box_3d(pts);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_NEAR(r->extents_m[0], 0.2, 0.01);
  EXPECT_NEAR(r->extents_m[1], 1.0, 0.01);
  EXPECT_NEAR(r->extents_m[2], 0.6, 0.01);
  expect_rigid(r->rotation);
  for (const auto& p : pts) EXPECT_TRUE(r->contains(p, 1e-9));
  EXPECT_TRUE(r->center.isApprox(mg::test::some_pose().translation(), 1e-3));
}

TEST(OrientedBox3d, SeededIsRepeatable) {
  auto pts = rectangle_rim(0.6, 0.8, 300, 0.02, 2);
  auto a = mg::oriented_box_3d(pts, {.seed = 5});
  auto b = mg::oriented_box_3d(pts, {.seed = 5});
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->rotation, b->rotation);
  EXPECT_EQ(a->extents_m, b->extents_m);
}

TEST(OrientedBox3d, ComparedWithPlanarBoxOnARim) {
  // On a noisy rim both boxes agree on the face to within the noise; the planar one is never larger.
  auto pts = rectangle_rim(0.6, 0.8, 300, 0.01, 6);
  pts = mg::test::transformed(pts, mg::test::some_pose());
  auto planar = mg::planar_min_box(pts);
  auto obb = mg::oriented_box_3d(pts);
  ASSERT_TRUE(planar.ok() && obb.ok());
  EXPECT_NEAR(obb->extents_m[1], planar->box.extents_m[1], 0.05);
  EXPECT_NEAR(obb->extents_m[2], planar->box.extents_m[2], 0.05);
  EXPECT_LT(mg::angle_mod_flip_rad(obb->axis(0), planar->box.axis(0)), 0.05);
}

TEST(OrientedBox3d, CoplanarSetIsReportedNotCrashed) {
  auto pts = rectangle_rim(0.6, 0.8, 40);
  EXPECT_EQ(mg::oriented_box_3d(pts).status, mg::Status::coplanar);
  mg::Points3 three{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  EXPECT_EQ(mg::oriented_box_3d(three).status, mg::Status::too_few_points);
}
