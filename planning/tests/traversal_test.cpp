// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/planning/seen_free.hpp>
#include <manhole/planning/traversal.hpp>

#include "test_scenes.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <thread>

namespace mp = manhole::planning;
using manhole::planning::test::box_scan;
using Eigen::Vector3d;

namespace {

// A 3 x 3 x 2.5 m room seen from two points, free around the robot.
mp::VolumetricMap room(const Eigen::AlignedBox3d& box, const std::vector<Vector3d>& views) {
  mp::MapConfig c;
  c.bounds_min_m = box.min() - Vector3d::Constant(0.5);
  c.bounds_max_m = box.max() + Vector3d::Constant(0.5);
  auto m = mp::VolumetricMap::create(c);
  EXPECT_TRUE(m.ok());
  for (const auto& v : views) EXPECT_TRUE(m.value().integrate_points(v, box_scan(v, box, 360, 91, 45.0)).ok());
  return std::move(m).value();
}

// The rim of a w x h opening in the plane x = x0, sampled every 2 cm (what the LiDAR returns there).
std::vector<Vector3d> rim(double x0, const Vector3d& c, double w, double h) {
  std::vector<Vector3d> p;
  for (double t = -0.5; t <= 0.5; t += 0.02 / std::max(w, h)) {
    p.emplace_back(x0, c.y() + t * w, c.z() - 0.5 * h);
    p.emplace_back(x0, c.y() + t * w, c.z() + 0.5 * h);
    p.emplace_back(x0, c.y() - 0.5 * w, c.z() + t * h);
    p.emplace_back(x0, c.y() + 0.5 * w, c.z() + t * h);
  }
  return p;
}

}  // namespace

// REQ: PLN-002
TEST(Alignment, PointsOnTheNormalLine) {
  mp::Opening o;
  o.center_m = {3.0, 1.8, 1.0};
  o.normal = {-2.0, 0.0, 0.0};  // not unit, either sign
  auto p = mp::alignment_points(o, 1.0);
  ASSERT_TRUE(p.ok());
  EXPECT_TRUE(p.value().p0.isApprox(Vector3d(4.0, 1.8, 1.0)));
  EXPECT_TRUE(p.value().p1.isApprox(Vector3d(2.0, 1.8, 1.0)));
  o.normal = Vector3d::Zero();
  EXPECT_EQ(mp::alignment_points(o, 1.0).status, mp::Status::invalid_argument);
  o.normal = Vector3d::UnitX();
  EXPECT_EQ(mp::alignment_points(o, 0.0).status, mp::Status::invalid_argument);
  EXPECT_EQ(mp::alignment_points(o, std::nan("")).status, mp::Status::invalid_argument);
}

TEST(Alignment, PlansToTheNearerReachablePointAroundAnObstacle) {
  const Eigen::AlignedBox3d box(Vector3d(0, 0, 0), Vector3d(3.0, 3.6, 2.5));
  auto map = room(box, {Vector3d(0.8, 0.8, 1.2), Vector3d(1.5, 2.8, 1.2), Vector3d(2.2, 1.8, 1.2)});
  auto planner = mp::PointToPointPlanner::create();
  ASSERT_TRUE(planner.ok());
  mp::Opening o;  // a manhole in the x = 3 wall: p1 would be in the next (unknown) compartment
  o.center_m = {3.0, 1.8, 1.0};
  o.normal = Vector3d::UnitX();
  auto a = mp::plan_alignment(planner.value(), map, {0.8, 0.8, 1.2}, o, 1.0);
  ASSERT_TRUE(a.ok()) << a.message;
  ASSERT_TRUE(a.value().reachable) << a.value().reason;
  EXPECT_EQ(a.value().target, 0);
  EXPECT_TRUE(a.value().path.waypoints.back().isApprox(Vector3d(2.0, 1.8, 1.0)));
  const double r = planner.value().config().robot_radius_m + planner.value().config().safety_margin_m;
  for (std::size_t i = 1; i < a.value().path.waypoints.size(); ++i)
    EXPECT_TRUE(map.segment_free(a.value().path.waypoints[i - 1], a.value().path.waypoints[i], r));
  // Around an obstacle between start and goal: an occupied pillar in the middle of the room.
  std::vector<Vector3d> pillar;
  for (double z = 0.1; z < 2.4; z += 0.05)
    for (double y = 1.3; y <= 2.3; y += 0.05) pillar.emplace_back(1.4, y, z);
  for (int k = 0; k < 4; ++k) ASSERT_TRUE(map.integrate_points({0.5, 1.8, 1.2}, pillar).ok());
  auto b = mp::plan_alignment(planner.value(), map, {0.6, 1.8, 1.0}, o, 1.0);
  ASSERT_TRUE(b.ok()) << b.message;
  ASSERT_TRUE(b.value().reachable) << b.value().reason;
  EXPECT_GE(b.value().path.waypoints.size(), 3u);  // not the straight line
  for (std::size_t i = 1; i < b.value().path.waypoints.size(); ++i)
    EXPECT_TRUE(map.segment_free(b.value().path.waypoints[i - 1], b.value().path.waypoints[i], r));
  // The same seed gives the same path.
  auto again = mp::PointToPointPlanner::create();
  auto c = mp::plan_alignment(again.value(), map, {0.6, 1.8, 1.0}, o, 1.0);
  ASSERT_TRUE(c.ok() && c.value().reachable);
  ASSERT_EQ(c.value().path.waypoints.size(), b.value().path.waypoints.size());
  for (std::size_t i = 0; i < c.value().path.waypoints.size(); ++i) EXPECT_EQ(c.value().path.waypoints[i], b.value().path.waypoints[i]);
}

// REQ: PLN-002
TEST(Alignment, NeitherPointReachableIsUnreachable) {
  const Eigen::AlignedBox3d box(Vector3d(0, 0, 0), Vector3d(3.0, 3.6, 2.5));
  auto map = room(box, {Vector3d(1.0, 1.8, 1.2)});
  auto planner = mp::PointToPointPlanner::create();
  mp::Opening o;  // both alignment points outside the known room
  o.center_m = {8.0, 1.8, 1.0};
  o.normal = Vector3d::UnitX();
  auto a = mp::plan_alignment(planner.value(), map, {1.0, 1.8, 1.2}, o, 1.0);
  ASSERT_TRUE(a.ok()) << a.message;
  EXPECT_FALSE(a.value().reachable);
  EXPECT_NE(a.value().reason.find("unreachable"), std::string::npos);
  EXPECT_NE(a.value().reason.find("not free"), std::string::npos);
}

// REQ: PLN-003
TEST(Traversal, AManholeWideEnoughIsClearANarrowOneIsBlocked) {
  mp::Opening o;
  o.center_m = {3.0, 1.8, 1.0};
  o.normal = Vector3d::UnitX();
  const Vector3d start(2.0, 1.8, 1.0);
  auto wide = mp::check_traversal(start, o, 1.0, rim(3.0, o.center_m, 0.6, 0.8));
  ASSERT_TRUE(wide.ok()) << wide.message;
  EXPECT_TRUE(wide.value().clear) << wide.value().reason;
  EXPECT_NEAR(wide.value().sweep.clearance.distance_m, 0.3, 0.011);
  ASSERT_EQ(wide.value().path.size(), 3u);
  EXPECT_TRUE(wide.value().path.back().isApprox(Vector3d(4.0, 1.8, 1.0)));  // beyond, on the far side
  // 0.4 m wide: 0.2 m from the centre line < 0.19 + 0.03.
  auto narrow = mp::check_traversal(start, o, 1.0, rim(3.0, o.center_m, 0.4, 0.8));
  ASSERT_TRUE(narrow.ok());
  EXPECT_FALSE(narrow.value().clear);
  EXPECT_NEAR(narrow.value().sweep.clearance.distance_m, 0.2, 0.011);
  EXPECT_NE(narrow.value().reason.find("blocked: clearance 0.2"), std::string::npos) << narrow.value().reason;
  // From the far side the path goes the other way.
  auto back = mp::check_traversal({4.0, 1.8, 1.0}, o, 1.0, rim(3.0, o.center_m, 0.6, 0.8));
  ASSERT_TRUE(back.ok());
  EXPECT_TRUE(back.value().path.back().isApprox(Vector3d(2.0, 1.8, 1.0)));
  // Bad input is a status.
  EXPECT_EQ(mp::check_traversal({3.0, 1.0, 1.0}, o, 1.0, rim(3.0, o.center_m, 0.6, 0.8)).status, mp::Status::invalid_argument);
  EXPECT_EQ(mp::check_traversal(start, o, 1.0, {}).status, mp::Status::invalid_argument);
  EXPECT_EQ(mp::check_traversal(start, o, 1.0, rim(3.0, o.center_m, 0.6, 0.8), -1.0).status, mp::Status::invalid_argument);
}

TEST(PointPlannerConfig, ValidateNamesTheMember) {
  mp::PointPlannerConfig c;
  EXPECT_EQ(c.validate(), "");
  c.max_iterations = 0;
  EXPECT_NE(c.validate().find("max_iterations"), std::string::npos);
  EXPECT_EQ(mp::PointToPointPlanner::create(c).status, mp::Status::invalid_config);
}

TEST(ViewPoses, AWallManholeIsViewedFromItsAlignmentPoint) {
  mp::Opening o{{3.0, 1.8, 1.0}, {1.0, 0.0, 0.0}, 0.6, 0.8};
  mp::ViewConfig c;
  auto v = mp::view_poses(o, 0, c);
  ASSERT_TRUE(v.ok()) << v.message;
  const std::size_t per_point = 1 + c.axis_lifts_m.size();
  ASSERT_EQ(v.value().size(), per_point * (1 + c.axis_standoffs_m.size()));  // every one keeps this rim in view
  EXPECT_TRUE(v.value()[0].on_axis);
  EXPECT_TRUE(v.value()[0].position_m.isApprox(Vector3d(2.0, 1.8, 1.0)));
  EXPECT_TRUE(v.value()[0].approach_m.isApprox(v.value()[0].position_m));
  EXPECT_NEAR(v.value()[0].yaw_rad, 0.0, 1e-12);  // facing +x, the opening
  // Then straight above and below it, off the axis, with the alignment point as the approach (a
  // floor-level manhole's alignment point may have no room for the aligner's sphere).
  for (std::size_t k = 0; k < c.axis_lifts_m.size(); ++k) {
    const auto& p = v.value()[k + 1];
    EXPECT_FALSE(p.on_axis);
    EXPECT_TRUE(p.position_m.isApprox(Vector3d(2.0, 1.8, 1.0 + c.axis_lifts_m[k])));
    EXPECT_TRUE(p.approach_m.isApprox(Vector3d(2.0, 1.8, 1.0)));
    EXPECT_TRUE(mp::opening_in_view(o, p.position_m, c));
    EXPECT_NEAR(p.range_m, (o.center_m - p.position_m).norm(), 1e-12);
  }
  // Then on the axis nearer and farther, each followed by its points above and below (a pass that ended
  // nearer than ℓ leaves the point at ℓ unusable on the way back when an obstacle stands by it).
  for (std::size_t k = 0; k < c.axis_standoffs_m.size(); ++k) {
    const auto& a = v.value()[per_point * (k + 1)];
    EXPECT_TRUE(a.on_axis);
    EXPECT_TRUE(a.position_m.isApprox(Vector3d(3.0 - c.axis_standoffs_m[k], 1.8, 1.0)));
    EXPECT_TRUE(a.approach_m.isApprox(a.position_m));
    EXPECT_NEAR(a.range_m, c.axis_standoffs_m[k], 1e-12);
    EXPECT_TRUE(v.value()[per_point * (k + 1) + 1].approach_m.isApprox(a.position_m));
  }
  auto w = mp::view_poses(o, 1, c);
  ASSERT_TRUE(w.ok());
  EXPECT_NEAR(std::abs(w.value()[0].yaw_rad), M_PI, 1e-12);
  // The rim (±0.4 m at 1 m: ±21.8°) leaves a ±15° sensor's beams: viewed from farther, off the axis.
  c.min_elevation_deg = -15.0;
  c.max_elevation_deg = 15.0;
  c.fov_margin_deg = 1.0;
  EXPECT_FALSE(mp::opening_in_view(o, Vector3d(2.0, 1.8, 1.0), c));
  auto narrow = mp::view_poses(o, 0, c);
  ASSERT_TRUE(narrow.ok());
  ASSERT_FALSE(narrow.value().empty());
  for (const auto& p : narrow.value()) {
    EXPECT_FALSE(p.on_axis);
    EXPECT_TRUE(mp::opening_in_view(o, p.position_m, c));
    EXPECT_LT(p.position_m.x(), 3.0);  // on the p0 side
  }
}

TEST(ViewPoses, ADeckManholeIsViewedFromTheSideWithTheWholeRimInTheBeams) {
  const mp::Opening o{{4.5, 2.4, 2.5}, {0.0, 0.0, 1.0}, 0.6, 0.8};
  const mp::ViewConfig c;  // OS0: ±45°, 5° margin
  // Straight below on the axis the opening is at 90° elevation: out of view.
  EXPECT_FALSE(mp::opening_in_view(o, Vector3d(4.5, 2.4, 1.5), c));
  auto v = mp::view_poses(o, 0, c);
  ASSERT_TRUE(v.ok()) << v.message;
  ASSERT_EQ(v.value().size(), c.view_ranges_m.size() * static_cast<std::size_t>(c.azimuths));
  for (const auto& p : v.value()) {
    EXPECT_FALSE(p.on_axis);
    EXPECT_TRUE(mp::opening_in_view(o, p.position_m, c));
    EXPECT_LT(p.position_m.z(), 2.5);                      // below the deck
    EXPECT_TRUE(p.approach_m.isApprox(Vector3d(4.5, 2.4, 1.5)));
    EXPECT_NEAR((p.position_m - o.center_m).norm(), p.range_m, 1e-9);
    EXPECT_GT(p.elevation_deg, 20.0);                      // as steep as the beams allow
    EXPECT_LT(p.elevation_deg, 40.0);
    const Vector3d d = o.center_m - p.position_m;
    EXPECT_NEAR(p.yaw_rad, std::atan2(d.y(), d.x()), 1e-9);
  }
  // From above the deck, looking down.
  auto up = mp::view_poses(o, 1, c);
  ASSERT_TRUE(up.ok());
  for (const auto& p : up.value()) EXPECT_GT(p.position_m.z(), 2.5);
  EXPECT_EQ(mp::view_poses(o, 2, c).status, mp::Status::invalid_argument);
  mp::ViewConfig bad;
  bad.view_ranges_m.clear();
  EXPECT_EQ(mp::view_poses(o, 0, bad).status, mp::Status::invalid_config);
  bad = {};
  bad.max_elevation_deg = std::nan("");
  EXPECT_FALSE(bad.validate().empty());
}

// REQ: SAF-003
// Generated tank 42 (3cf7170): a 1.2 x 0.6 m deck manhole 0.68 m from a wall had one clean side view,
// 20° up, for the rim was taken as the circle of its larger side (0.6 m) where its short side reaches
// 0.3 m towards a pose across it. With its width axis known the rim is its rectangle: steeper poses across
// the short side keep it in the beams, and a corner (0.67 m out) counts where the circle had none.
TEST(ViewPoses, ADeckManholesRimIsItsRectangleWhereItsOrientationIsKnown) {
  mp::Opening o{{0.0, 0.0, 2.5}, {0.0, 0.0, 1.0}, 1.2, 0.6};  // 1.2 m along x, 0.6 m along y
  const mp::ViewConfig c;                                   // ±45°, 5° margin: the rim within ±40°
  const Vector3d across(0.0, -1.0, 2.0);                    // 0.5 m below, 1 m off across the short side
  EXPECT_FALSE(mp::opening_in_view(o, across, c));          // the circle's point 0.4 m away: 51° up
  o.width_axis = Vector3d(1.0, 0.0, 0.0);
  EXPECT_TRUE(mp::opening_in_view(o, across, c));           // the near edge 0.7 m away: 35.5° up
  // Either sign, and an axis a little out of the plane, are the same rectangle; one along the normal is
  // no orientation.
  mp::Opening flipped = o;
  flipped.width_axis = Vector3d(-2.0, 0.0, 0.3);
  EXPECT_TRUE(mp::opening_in_view(flipped, across, c));
  mp::Opening along_normal = o;
  along_normal.width_axis = Vector3d(0.0, 0.0, 1.0);
  EXPECT_FALSE(mp::opening_in_view(along_normal, across, c));
  // Across the long side the rectangle asks what the circle asked (its near edge 0.6 m out).
  const Vector3d along(-1.0, 0.0, 2.0);
  EXPECT_FALSE(mp::opening_in_view(o, along, c));
  mp::Opening circle = o;
  circle.width_axis = Vector3d::Zero();
  EXPECT_EQ(mp::opening_in_view(circle, along, c), mp::opening_in_view(o, along, c));
  // Towards a corner: the circle reaches 0.6 m, the corner (0.6, 0.3) 0.67 m.
  const Vector3d diag = Vector3d(0.6, 0.3, 0.0).normalized();
  for (double d = 0.9; d < 2.0; d += 0.01) {
    const Vector3d p = Vector3d(0.0, 0.0, 2.0) + d * diag;
    if (mp::opening_in_view(o, p, c)) {
      EXPECT_TRUE(mp::opening_in_view(circle, p, c)) << d;
    }
  }
  EXPECT_FALSE(mp::opening_in_view(o, Vector3d(0.0, 0.0, 2.0) + 1.25 * diag, c));
  EXPECT_TRUE(mp::opening_in_view(circle, Vector3d(0.0, 0.0, 2.0) + 1.25 * diag, c));
  // The view poses across the short side are steeper than the circle allowed, each with its rim in view.
  auto rect = mp::view_poses(o, 0, c);
  auto round = mp::view_poses(circle, 0, c);
  ASSERT_TRUE(rect.ok() && round.ok());
  ASSERT_FALSE(rect.value().empty());
  double steepest_rect = 0.0, steepest_round = 0.0;
  for (const auto& p : rect.value()) {
    EXPECT_TRUE(mp::opening_in_view(o, p.position_m, c));
    steepest_rect = std::max(steepest_rect, p.elevation_deg);
  }
  for (const auto& p : round.value()) steepest_round = std::max(steepest_round, p.elevation_deg);
  EXPECT_GT(steepest_rect, steepest_round + 5.0);
  o.width_axis = Vector3d(std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0);  // not finite: the circle
  EXPECT_FALSE(mp::opening_in_view(o, across, c));
}

TEST(Traversal, FromTheSideThePathGoesOntoTheAxisFirst) {
  const mp::Opening o{{4.5, 2.4, 2.5}, {0.0, 0.0, 1.0}, 0.6, 0.8};
  std::vector<Vector3d> deck;  // the deck plate around the opening
  for (double x = 3.5; x <= 5.5; x += 0.02)
    for (double y = 1.4; y <= 3.4; y += 0.02)
      if (std::abs(x - 4.5) > 0.3 || std::abs(y - 2.4) > 0.4) deck.emplace_back(x, y, 2.5);
  const Vector3d view(4.5, 0.67, 1.5), approach(4.5, 2.4, 1.5);
  auto t = mp::check_traversal(view, o, 1.0, deck, 0.19, 0.03, approach);
  ASSERT_TRUE(t.ok()) << t.message;
  ASSERT_EQ(t.value().path.size(), 4u);
  EXPECT_TRUE(t.value().path[1].isApprox(approach));
  EXPECT_TRUE(t.value().path[3].isApprox(Vector3d(4.5, 2.4, 3.5)));  // ℓ above: the side is the approach's
  EXPECT_TRUE(t.value().clear) << t.value().reason;
  // Straight from the view pose the diagonal would cut the rim.
  auto diagonal = mp::check_traversal(view, o, 1.0, deck, 0.19, 0.03);
  ASSERT_TRUE(diagonal.ok());
  EXPECT_FALSE(diagonal.value().clear);
}

namespace {

// The room of Alignment.PlansToTheNearerReachablePointAroundAnObstacle with its pillar at x = 1.4.
mp::VolumetricMap room_with_pillar() {
  const Eigen::AlignedBox3d box(Vector3d(0, 0, 0), Vector3d(3.0, 3.6, 2.5));
  auto map = room(box, {Vector3d(0.8, 0.8, 1.2), Vector3d(1.5, 2.8, 1.2), Vector3d(2.2, 1.8, 1.2)});
  std::vector<Vector3d> pillar;
  for (double z = 0.1; z < 2.4; z += 0.05)
    for (double y = 1.3; y <= 2.3; y += 0.05) pillar.emplace_back(1.4, y, z);
  for (int k = 0; k < 4; ++k) EXPECT_TRUE(map.integrate_points({0.5, 1.8, 1.2}, pillar).ok());
  return map;
}

}  // namespace

// REQ: PLN-002
TEST(Alignment, TheFartherPointIsTakenWhenTheNearerIsInAnObstacle) {
  auto map = room_with_pillar();
  auto planner = mp::PointToPointPlanner::create();
  ASSERT_TRUE(planner.ok());
  mp::Opening o;  // p0 = (1.4, 1.8, 1.2) is inside the pillar, p1 = (2.4, 1.8, 1.2) behind it
  o.center_m = {1.9, 1.8, 1.2};
  o.normal = Vector3d::UnitX();
  auto a = mp::plan_alignment(planner.value(), map, {0.6, 1.8, 1.0}, o, 0.5);
  ASSERT_TRUE(a.ok()) << a.message;
  ASSERT_TRUE(a.value().reachable) << a.value().reason;
  EXPECT_EQ(a.value().target, 1);
  EXPECT_NE(a.value().reason.find("the nearer was not reachable: p0:"), std::string::npos) << a.value().reason;
  EXPECT_TRUE(a.value().path.waypoints.back().isApprox(Vector3d(2.4, 1.8, 1.2)));
}

// REQ: PLN-002
TEST(PointPlanner, RrtStarAndShortRangesGiveFreeShortcutPaths) {
  auto map = room_with_pillar();
  const Vector3d start(0.6, 1.8, 1.0), goal(2.2, 1.8, 1.2);  // the pillar in between
  mp::PointPlannerConfig star;
  star.algorithm = mp::PointAlgorithm::rrt_star;
  star.max_iterations = 2000;
  mp::PointPlannerConfig short_steps;
  short_steps.range_m = 0.25;  // many small RRTConnect steps for the shortcutting to remove
  for (const auto& c : {star, short_steps}) {
    SCOPED_TRACE(mp::to_string(c.algorithm));
    auto planner = mp::PointToPointPlanner::create(c);
    ASSERT_TRUE(planner.ok()) << planner.message;
    auto p = planner.value().plan(map, start, goal);
    ASSERT_TRUE(p.ok()) << p.message;
    ASSERT_GE(p.value().waypoints.size(), 3u);  // not the straight line
    EXPECT_EQ(p.value().waypoints.front(), start);
    EXPECT_EQ(p.value().waypoints.back(), goal);
    EXPECT_LE(p.value().waypoints.size(), p.value().raw_waypoints);
    if (c.range_m < 0.5) {
      EXPECT_LT(p.value().waypoints.size(), p.value().raw_waypoints);  // the short steps were shortcut
    }
    const double r = c.robot_radius_m + c.safety_margin_m;
    double len = 0.0;
    for (std::size_t i = 1; i < p.value().waypoints.size(); ++i) {
      EXPECT_TRUE(map.segment_free(p.value().waypoints[i - 1], p.value().waypoints[i], r)) << i;
      len += (p.value().waypoints[i] - p.value().waypoints[i - 1]).norm();
    }
    EXPECT_NEAR(p.value().length_m, len, 1e-9);
  }
  // A planner moved into another keeps the moved one's configuration.
  auto moved = mp::PointToPointPlanner::create();
  ASSERT_TRUE(moved.ok());
  moved.value() = std::move(mp::PointToPointPlanner::create(star)).value();
  EXPECT_EQ(moved.value().config().algorithm, mp::PointAlgorithm::rrt_star);
}

// Generated tanks 21 and 4 (160-tank campaign): a robot hovering 0.2 m from a wall, inside its
// 0.24 m check sphere, was given paths checked with the ladder's reduced start radius over their
// whole first segment; path_seen_free (SAF-001) lets a start that close only back away, and refused
// every one: 6 route attempts to a traversed manhole's view poses, all lost to the same voxel beside
// the start. One rule now: a motion from the start may not come closer than the start is to any voxel
// its sphere meets.
// REQ: SAF-001
TEST(PointPlanner, FromAStartNearAWallEveryPathIsSeenFree) {
  const Eigen::AlignedBox3d box(Vector3d(0, 0, 0), Vector3d(3, 3, 2.5));
  const auto map = room(box, {Vector3d(1.5, 1.5, 1.2), Vector3d(2.4, 0.6, 1.2)});
  const Vector3d start(2.4, 0.18, 1.2);  // 0.18 m from the y = 0 wall
  for (const auto algorithm : {mp::PointAlgorithm::rrt_connect, mp::PointAlgorithm::rrt_star}) {
    SCOPED_TRACE(mp::to_string(algorithm));
    mp::PointPlannerConfig c;
    c.algorithm = algorithm;
    c.max_iterations = 3000;
    const double r = c.robot_radius_m + c.safety_margin_m;
    ASSERT_FALSE(map.sphere_free(start, r));
    auto planner = mp::PointToPointPlanner::create(c);
    ASSERT_TRUE(planner.ok()) << planner.message;
    // Goals along the wall, a little farther from it than the start: the straight line comes closer to
    // the wall's voxels ahead than the start is to any.
    for (const Vector3d& goal : {Vector3d(0.9, 0.3, 1.2), Vector3d(1.4, 0.35, 1.0), Vector3d(0.6, 0.5, 1.5)}) {
      SCOPED_TRACE(goal.transpose());
      ASSERT_TRUE(map.sphere_free(goal, r));
      auto p = planner.value().plan(map, start, goal);
      ASSERT_TRUE(p.ok()) << p.message;
      auto seen = mp::path_seen_free(map, p.value().waypoints, r);
      ASSERT_TRUE(seen.ok()) << seen.message;
      EXPECT_TRUE(seen.value().free) << seen.value().reason << " (" << p.value().waypoints.size() << " waypoints)";
      EXPECT_GE(p.value().waypoints.size(), 3u);  // not the straight line along the wall
    }
  }
}

namespace {

// Plans start → goal with a fresh planner of `c`, optionally while another thread keeps a core busy
// (started before the plan, stopped and joined after it).
mp::Result<mp::PointPath> plan_once(const mp::VolumetricMap& map, const mp::PointPlannerConfig& c, const Vector3d& start,
                                    const Vector3d& goal, bool busy) {
  auto planner = mp::PointToPointPlanner::create(c);
  EXPECT_TRUE(planner.ok()) << planner.message;
  std::atomic<bool> stop{false};
  std::atomic<std::uint64_t> spins{0};
  std::thread load;
  if (busy)
    load = std::thread([&stop, &spins] {
      while (!stop.load(std::memory_order_relaxed)) spins.fetch_add(1, std::memory_order_relaxed);
    });
  auto p = planner.value().plan(map, start, goal);
  stop = true;
  if (load.joinable()) load.join();
  return p;
}

}  // namespace

// REQ: PLN-002
// The point planner ends on an iteration budget, not on the wall clock: the same seed and map give the
// same waypoints whether or not the machine is loaded (before, RRT* ran for time_budget_s and returned
// whatever it had then, and its goal bias drew from OMPL's process-wide seed sequence).
TEST(PointPlanner, TheSamePlanWithACoreBusyGivesTheSameWaypoints) {
  auto map = room_with_pillar();
  const Vector3d start(0.6, 1.8, 1.0), goal(2.2, 1.8, 1.2);  // the pillar in between
  for (const auto algorithm : {mp::PointAlgorithm::rrt_star, mp::PointAlgorithm::rrt_connect}) {
    SCOPED_TRACE(mp::to_string(algorithm));
    mp::PointPlannerConfig c;
    c.algorithm = algorithm;
    c.max_iterations = 5000;  // RRT* runs all of them: 5000 keep the test short
    auto quiet = plan_once(map, c, start, goal, false);
    auto loaded = plan_once(map, c, start, goal, true);
    ASSERT_TRUE(quiet.ok()) << quiet.message;
    ASSERT_TRUE(loaded.ok()) << loaded.message;
    ASSERT_GE(quiet.value().waypoints.size(), 3u);  // around the pillar, not the straight line
    EXPECT_EQ(loaded.value().raw_waypoints, quiet.value().raw_waypoints);
    ASSERT_EQ(loaded.value().waypoints.size(), quiet.value().waypoints.size());
    for (std::size_t i = 0; i < quiet.value().waypoints.size(); ++i)
      EXPECT_EQ(loaded.value().waypoints[i], quiet.value().waypoints[i]) << i;
  }
}

// REQ: PLN-002
// A budget too small for the map is no_path with a message naming it (the same seed and map: the same
// answer on any machine), and a sufficient one finds the path around the pillar.
TEST(PointPlanner, ATinyIterationBudgetIsNoPathNamingTheBudget) {
  auto map = room_with_pillar();
  const Vector3d start(0.6, 1.8, 1.0), goal(2.2, 1.8, 1.2);
  for (const auto algorithm : {mp::PointAlgorithm::rrt_connect, mp::PointAlgorithm::rrt_star}) {
    SCOPED_TRACE(mp::to_string(algorithm));
    mp::PointPlannerConfig c;
    c.algorithm = algorithm;
    c.max_iterations = 5000;
    auto found = plan_once(map, c, start, goal, false);
    ASSERT_TRUE(found.ok()) << found.message;
    EXPECT_GE(found.value().iterations, 1u);
    EXPECT_LE(found.value().iterations, c.max_iterations);
    if (algorithm == mp::PointAlgorithm::rrt_star) {
      EXPECT_EQ(found.value().iterations, c.max_iterations);
    }
    c.max_iterations = 1;
    auto tiny = plan_once(map, c, start, goal, false);
    EXPECT_EQ(tiny.status, mp::Status::no_path);
    EXPECT_NE(tiny.message.find("within the iteration budget (max_iterations = 1"), std::string::npos) << tiny.message;
  }
}

// REQ: PLN-002
// The wall-clock safety net: when it fires the plan is refused with a message saying so, never a path
// cut short by the clock.
TEST(PointPlanner, TheSafetyNetTimeoutIsNoPathNeverAShorterSearch) {
  auto map = room_with_pillar();
  mp::PointPlannerConfig c;
  c.algorithm = mp::PointAlgorithm::rrt_star;
  c.max_iterations = 1'000'000;
  c.safety_timeout_s = 1e-9;  // fires at the first check
  auto p = plan_once(map, c, Vector3d(0.6, 1.8, 1.0), Vector3d(2.2, 1.8, 1.2), false);
  EXPECT_EQ(p.status, mp::Status::no_path);
  EXPECT_NE(p.message.find("the safety-net timeout fired (safety_timeout_s = 1e-09 s"), std::string::npos) << p.message;
}
