// SPDX-License-Identifier: GPL-3.0-or-later
// The triangulated world covers exactly the analytic surfaces, and the ground truth is right.
#include <manhole/sim/world.hpp>

#include "test_util.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace manhole::sim {
namespace {

/// Area of the polygonal rounded rectangle the triangulation uses (corner_segments per quarter).
double opening_area(double w, double h, double r) {
  const double polygon_quarter = 0.5 * corner_segments * r * r * std::sin(0.5 * std::numbers::pi / corner_segments);
  return w * h - 4.0 * (r * r - polygon_quarter);
}

double free_surface_area(const World& w, std::size_t i) {
  const Eigen::Vector3d e = w.free_box(i).sizes();
  return 2.0 * (e.x() * e.y() + e.y() * e.z() + e.z() * e.x());
}

TEST(World, WallAreaIsTheBoxesMinusTheOpenings) {
  for (const auto& name : builtin_scenario_names()) {
    auto w = test::builtin_world(name);
    double expected = 0.0;
    for (std::size_t i = 0; i < w->scenario().compartments.size(); ++i) expected += free_surface_area(*w, i);
    for (const auto& o : w->openings())
      expected -= (o.blind ? 1.0 : 2.0) * opening_area(o.width_m, o.height_m, o.corner_radius_m);
    EXPECT_NEAR(w->mesh().area(SurfaceKind::wall), expected, 1e-9) << name;
  }
}

TEST(World, OpeningSidesAndRecessBack) {
  auto w = test::builtin_world("realistic");
  const double t = w->scenario().plate_thickness_m;
  double rim = 0.0, side = 0.0, back = 0.0;
  for (const auto& o : w->openings()) {
    // Perimeter of the polygonal rounded rectangle.
    const double r = o.corner_radius_m;
    const double perimeter = 2.0 * (o.width_m + o.height_m - 4.0 * r) +
                             4.0 * corner_segments * 2.0 * r * std::sin(0.25 * std::numbers::pi / corner_segments);
    if (o.blind) {
      side += perimeter * o.depth_m;
      back += opening_area(o.width_m, o.height_m, r);
    } else {
      rim += perimeter * t;
    }
  }
  EXPECT_NEAR(w->mesh().area(SurfaceKind::manhole_rim), rim, 1e-9);
  EXPECT_NEAR(w->mesh().area(SurfaceKind::recess_side), side, 1e-9);
  EXPECT_NEAR(w->mesh().area(SurfaceKind::recess_back), back, 1e-9);
  double boxes = 0.0;
  for (const auto& o : w->scenario().obstacles) {
    const Eigen::Vector3d e = o.max_m - o.min_m;
    boxes += 2.0 * (e.x() * e.y() + e.y() * e.z() + e.z() * e.x());
  }
  EXPECT_NEAR(w->mesh().area(SurfaceKind::obstacle), boxes, 1e-9);
}

TEST(World, RotatedDeckManholeKeepsItsArea) {
  auto w = test::world_from_yaml(
      "version: 1\nplate_thickness_m: 0.01\ncompartments:\n"
      "  - {id: low, min: [0, 0, 0], max: [3, 3, 2.5]}\n  - {id: high, min: [0, 0, 2.5], max: [3, 3, 5]}\n"
      "manholes:\n  - {id: deck, between: [low, high], center: [1.5, 1.5, 2.5], width_m: 0.6, height_m: 0.8,"
      " corner_radius_m: 0.1, rotation_deg: 30}\n"
      "start: [1, 1, 1]\n");
  double expected = free_surface_area(*w, 0) + free_surface_area(*w, 1) - 2.0 * opening_area(0.6, 0.8, 0.1);
  EXPECT_NEAR(w->mesh().area(SurfaceKind::wall), expected, 1e-9);
  ASSERT_EQ(w->openings().size(), 1u);
  const auto& o = w->openings()[0];
  EXPECT_TRUE(o.normal.isApprox(Eigen::Vector3d::UnitZ(), 1e-12));
  const double c = std::cos(std::numbers::pi / 6), s = std::sin(std::numbers::pi / 6);
  EXPECT_TRUE(o.width_axis.isApprox(Eigen::Vector3d(c, s, 0), 1e-12));   // x turned 30° about +z
  EXPECT_TRUE(o.height_axis.isApprox(Eigen::Vector3d(-s, c, 0), 1e-12));
}

TEST(World, GroundTruthOfStraight) {
  auto w = test::builtin_world("straight");
  ASSERT_EQ(w->openings().size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    const auto& o = w->openings()[i];
    EXPECT_FALSE(o.blind);
    EXPECT_TRUE(o.center_m.isApprox(Eigen::Vector3d(3.0 * static_cast<double>(i + 1), 1.8, 1.0), 1e-12));
    EXPECT_TRUE(o.normal.isApprox(Eigen::Vector3d::UnitX(), 1e-12));
    EXPECT_TRUE(o.height_axis.isApprox(Eigen::Vector3d::UnitZ(), 1e-12));  // vertical plate: height is vertical
    EXPECT_NEAR(o.pose().linear().determinant(), 1.0, 1e-12);
    EXPECT_TRUE(o.rim_center_seen_from(o.from_compartment).isApprox(o.center_m - Eigen::Vector3d(0.005, 0, 0), 1e-12));
  }
  EXPECT_EQ(w->compartment_id_at({1.0, 1.0, 1.0}), "c1");
  EXPECT_EQ(w->compartment_id_at({4.0, 1.0, 1.0}), "c2");
  EXPECT_EQ(w->compartment_id_at({3.0, 1.8, 1.0}), "");  // in the plate, inside the opening
  EXPECT_EQ(w->compartment_id_at({13.0, 1.0, 1.0}), "");
}

TEST(World, RecessTruth) {
  auto w = test::builtin_world("realistic");
  const auto& o = w->openings().back();
  ASSERT_TRUE(o.blind);
  EXPECT_EQ(o.from_compartment, "c1");
  EXPECT_TRUE(o.normal.isApprox(Eigen::Vector3d::UnitY(), 1e-12));
  EXPECT_DOUBLE_EQ(o.depth_m, 0.15);
  EXPECT_TRUE(o.rim_center_seen_from("c1").isApprox(Eigen::Vector3d(1.5, 0.006, 1.0), 1e-12));
}

}  // namespace
}  // namespace manhole::sim

namespace manhole::sim {
namespace {

// free_box of a compartment index the world does not have is a value (the empty box), not std::out_of_range.
// REQ: SIM-004
TEST(World, FreeBoxOfAnUnknownCompartmentIsEmptyNotAThrow) {
  auto w = test::builtin_world("straight");
  const std::size_t n = w->scenario().compartments.size();
  ASSERT_GT(n, 0u);
  EXPECT_FALSE(w->free_box(n - 1).isEmpty());
  Eigen::AlignedBox3d box;
  EXPECT_NO_THROW(box = w->free_box(n));
  EXPECT_TRUE(box.isEmpty());
  EXPECT_FALSE(box.contains(w->scenario().start_m));
  EXPECT_NO_THROW(box = w->free_box(static_cast<std::size_t>(-1)));
  EXPECT_TRUE(box.isEmpty());
}

}  // namespace
}  // namespace manhole::sim
