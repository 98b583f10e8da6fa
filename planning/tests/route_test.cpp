// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/planning/route.hpp>

#include "test_scenes.hpp"

#include <gtest/gtest.h>

namespace mp = manhole::planning;
using manhole::planning::test::box_scan;
using Eigen::Vector3d;

namespace {

// Two rooms, each scanned from inside only: the plate between them (x = 3.0 .. 3.1) is occupied and
// unknown in the map, so no sphere passes it, as a manhole's 0.2 m rim voxels close it for the robot.
struct TwoRooms {
  Eigen::AlignedBox3d a{Vector3d(0, 0, 0), Vector3d(3.0, 3.6, 2.5)};
  Eigen::AlignedBox3d b{Vector3d(3.1, 0, 0), Vector3d(6.1, 3.6, 2.5)};
  mp::VolumetricMap map;
  explicit TwoRooms(bool surface_voxels = true) {
    mp::MapConfig c;
    c.surface_voxels = surface_voxels;
    c.bounds_min_m = Vector3d::Constant(-0.5);
    c.bounds_max_m = Vector3d(6.6, 4.1, 3.0);
    auto m = mp::VolumetricMap::create(c);
    EXPECT_TRUE(m.ok());
    map = std::move(m).value();
    for (const auto& v : {Vector3d(1.0, 1.0, 1.2), Vector3d(2.0, 2.6, 1.2)})
      EXPECT_TRUE(map.integrate_points(v, box_scan(v, a, 360, 91, 45.0)).ok());
    for (const auto& v : {Vector3d(4.1, 1.0, 1.2), Vector3d(5.1, 2.6, 1.2)})
      EXPECT_TRUE(map.integrate_points(v, box_scan(v, b, 360, 91, 45.0)).ok());
  }
};

}  // namespace

// REQ: PLN-004
TEST(Route, ComponentsSeparateRoomsAPlateDivides) {
  TwoRooms t;
  auto comps = mp::FreeSpaceComponents::build(t.map, 0.24);
  ASSERT_TRUE(comps.ok()) << comps.message;
  const int a = comps.value().at({1.5, 1.8, 1.2}), b = comps.value().at({4.6, 1.8, 1.2});
  EXPECT_GE(a, 0);
  EXPECT_GE(b, 0);
  EXPECT_NE(a, b);
  EXPECT_EQ(comps.value().at({1.0, 2.8, 0.8}), a);
  EXPECT_EQ(comps.value().at({3.05, 1.8, 1.2}), -1);  // in the plate
  EXPECT_EQ(comps.value().at({std::nan(""), 0.0, 0.0}), -1);
  EXPECT_EQ(mp::FreeSpaceComponents::build(t.map, -1.0).status, mp::Status::invalid_argument);
}

// REQ: PLN-004
TEST(Route, PassesATraversedManholeAndOnlyThen) {
  TwoRooms t;
  auto comps = mp::FreeSpaceComponents::build(t.map, 0.24);
  ASSERT_TRUE(comps.ok());
  auto planner = mp::PointToPointPlanner::create();
  ASSERT_TRUE(planner.ok());
  const Vector3d start(0.8, 0.8, 1.2), goal(5.3, 2.9, 1.0);
  // Without a portal: no route, found at once from the components (no planner time spent).
  auto none = mp::plan_route(planner.value(), t.map, comps.value(), start, goal, {});
  ASSERT_TRUE(none.ok()) << none.message;
  EXPECT_FALSE(none.value().reachable);
  EXPECT_FALSE(none.value().joined);  // no goal in that component is reachable from here either
  EXPECT_NE(none.value().reason.find("no route"), std::string::npos) << none.value().reason;
  // Through the traversed manhole at x = 3.05 (normal either way).
  const std::vector<mp::Portal> portals = {{{{3.05, 1.8, 1.0}, {-1.0, 0.0, 0.0}, 0.6, 0.8}, 1.0}};
  auto r = mp::plan_route(planner.value(), t.map, comps.value(), start, goal, portals);
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_TRUE(r.value().reachable) << r.value().reason;
  EXPECT_EQ(r.value().portals, std::vector<std::size_t>{0});
  EXPECT_TRUE(r.value().waypoints.front().isApprox(start));
  EXPECT_TRUE(r.value().waypoints.back().isApprox(goal));
  // The portal is crossed straight: near alignment point, centre, far alignment point in a row.
  bool straight = false;
  for (std::size_t i = 1; i + 1 < r.value().waypoints.size(); ++i)
    straight = straight || (r.value().waypoints[i - 1].isApprox(Vector3d(2.05, 1.8, 1.0)) && r.value().waypoints[i].isApprox(Vector3d(3.05, 1.8, 1.0)) &&
                            r.value().waypoints[i + 1].isApprox(Vector3d(4.05, 1.8, 1.0)));
  EXPECT_TRUE(straight);
  // Every other leg stays in free space.
  for (std::size_t i = 1; i < r.value().waypoints.size(); ++i) {
    const Vector3d& p = r.value().waypoints[i - 1];
    const Vector3d& q = r.value().waypoints[i];
    const bool through = std::abs(p.x() - 3.05) < 1.01 && std::abs(q.x() - 3.05) < 1.01 && std::abs(p.y() - 1.8) < 1e-9 && std::abs(q.y() - 1.8) < 1e-9;
    if (!through) {
      EXPECT_TRUE(t.map.segment_free(p, q, 0.19)) << i;
    }
  }
  double len = 0.0;
  for (std::size_t i = 1; i < r.value().waypoints.size(); ++i) len += (r.value().waypoints[i] - r.value().waypoints[i - 1]).norm();
  EXPECT_NEAR(r.value().length_m, len, 1e-9);
  // Within one room: direct.
  auto d = mp::plan_route(planner.value(), t.map, comps.value(), start, {2.2, 2.8, 1.0}, portals);
  ASSERT_TRUE(d.ok());
  EXPECT_TRUE(d.value().reachable);
  EXPECT_TRUE(d.value().portals.empty());
  EXPECT_EQ(mp::plan_route(planner.value(), t.map, comps.value(), {std::nan(""), 0, 0}, goal, portals).status, mp::Status::invalid_argument);
}

// Generated tanks 6, 17, 28, 132, 139, 152: a manhole at floor level was traversed, and the way home
// through it was refused, "the goal (its near alignment point) is not free": 0.43 m over the floor the
// planner's sphere (0.19 + 0.05 m) meets the floor's top voxel, a whole cube up to 0.2 m, while the
// pass itself (checked with 0.19 + 0.03 m against the raw returns) had cleared it. The leg now ends
// straight above the alignment point and the route goes down to it before the pass. Whole-cube voxels
// here (surface voxels off) stand for a floor voxel without a surface.
// REQ: PLN-004
TEST(Route, AFloorLevelPortalIsReachedFromAboveItsAlignmentPoint) {
  TwoRooms t(false);
  auto comps = mp::FreeSpaceComponents::build(t.map, 0.24);
  ASSERT_TRUE(comps.ok());
  auto planner = mp::PointToPointPlanner::create();
  ASSERT_TRUE(planner.ok());
  const Vector3d start(0.8, 0.8, 1.2), goal(5.3, 2.9, 1.0);
  const std::vector<mp::Portal> portals = {{{{3.05, 1.8, 0.43}, {-1.0, 0.0, 0.0}, 0.8, 0.6}, 1.0}};
  const Vector3d entry(2.05, 1.8, 0.43);
  ASSERT_FALSE(t.map.sphere_free(entry, 0.24));
  auto refused = mp::plan_route(planner.value(), t.map, comps.value(), start, goal, portals);
  ASSERT_TRUE(refused.ok()) << refused.message;
  EXPECT_FALSE(refused.value().reachable);
  EXPECT_TRUE(refused.value().joined);  // a leg failed: another goal there may do
  EXPECT_NE(refused.value().reason.find("is not free"), std::string::npos) << refused.value().reason;
  EXPECT_NE(refused.value().reason.find("whole cube"), std::string::npos) << refused.value().reason;
  const std::vector<double> lifts{0.1, 0.2};
  auto r = mp::plan_route(planner.value(), t.map, comps.value(), start, goal, portals, {}, lifts);
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_TRUE(r.value().reachable) << r.value().reason;
  const auto& w = r.value().waypoints;
  bool down_then_through = false;
  for (std::size_t i = 3; i < w.size(); ++i)
    down_then_through = down_then_through || (w[i - 3].isApprox(Vector3d(2.05, 1.8, 0.53)) && w[i - 2].isApprox(entry) &&
                                              w[i - 1].isApprox(Vector3d(3.05, 1.8, 0.43)) && w[i].isApprox(Vector3d(4.05, 1.8, 0.43)));
  EXPECT_TRUE(down_then_through);
  // A portal in a deck is not lifted along its own axis.
  const std::vector<mp::Portal> deck = {{{{3.05, 1.8, 0.43}, {0.0, 0.0, 1.0}, 0.8, 0.6}, 1.0}};
  auto d = mp::plan_route(planner.value(), t.map, comps.value(), start, goal, deck, {}, lifts);
  ASSERT_TRUE(d.ok());
  EXPECT_FALSE(d.value().reachable);
}

// Generated tank 7 (160-tank campaign at e65428c): a pass that ended nearer than ℓ, because an obstacle
// stood by the point at ℓ, left that point unusable on the way back. The leg ends on the axis at another
// standoff. Here the portal's ℓ = 2.85 m puts its near point in room a's back wall voxel (in no free-space
// component, so the portal joined none before) and its far point 0.2 m from room b's.
// REQ: PLN-004
TEST(Route, APortalWhoseAlignmentPointIsBlockedIsReachedOnItsAxisNearer) {
  TwoRooms t(false);
  auto comps = mp::FreeSpaceComponents::build(t.map, 0.24);
  ASSERT_TRUE(comps.ok());
  auto planner = mp::PointToPointPlanner::create();
  ASSERT_TRUE(planner.ok());
  const Vector3d start(0.8, 0.8, 1.2), goal(5.3, 2.9, 1.0);
  const std::vector<mp::Portal> portals = {{{{3.05, 1.8, 1.0}, {-1.0, 0.0, 0.0}, 0.6, 0.8}, 2.85}};
  ASSERT_FALSE(t.map.sphere_free(Vector3d(0.2, 1.8, 1.0), 0.24));
  const std::vector<double> lifts{0.1, 0.2}, standoffs{1.0};
  auto refused = mp::plan_route(planner.value(), t.map, comps.value(), start, goal, portals, {}, lifts);
  ASSERT_TRUE(refused.ok());
  EXPECT_FALSE(refused.value().reachable) << refused.value().reason;
  auto r = mp::plan_route(planner.value(), t.map, comps.value(), start, goal, portals, {}, lifts, standoffs);
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_TRUE(r.value().reachable) << r.value().reason;
  const auto& w = r.value().waypoints;
  bool through = false;
  for (std::size_t i = 2; i < w.size(); ++i)
    through = through || (w[i - 2].isApprox(Vector3d(2.05, 1.8, 1.0)) && w[i - 1].isApprox(Vector3d(3.05, 1.8, 1.0)) &&
                          w[i].isApprox(Vector3d(4.05, 1.8, 1.0)));  // the far point at 2.85 m is 0.2 m from room b's wall too
  EXPECT_TRUE(through);
}

// REQ: PLN-002
TEST(PointPlanner, NoPathBetweenClosedRoomsIsAStatusAfterTheBudget) {
  TwoRooms t;
  mp::PointPlannerConfig c;
  c.max_iterations = 500;
  auto planner = mp::PointToPointPlanner::create(c);
  ASSERT_TRUE(planner.ok());
  auto p = planner.value().plan(t.map, {1.5, 1.8, 1.2}, {4.6, 1.8, 1.2});  // both free, the plate between
  EXPECT_EQ(p.status, mp::Status::no_path);
  EXPECT_NE(p.message.find("within the iteration budget (max_iterations = 500"), std::string::npos) << p.message;
}

// REQ: PLN-004
TEST(Route, ALegThatCannotBePlannedMakesTheRouteUnreachable) {
  TwoRooms t;
  auto comps = mp::FreeSpaceComponents::build(t.map, 0.24);
  ASSERT_TRUE(comps.ok());
  mp::PointPlannerConfig c;
  c.max_iterations = 1000;
  auto planner = mp::PointToPointPlanner::create(c);
  ASSERT_TRUE(planner.ok());
  const Vector3d start(0.8, 0.8, 1.2);
  const std::vector<mp::Portal> portal = {{{{3.05, 1.8, 1.0}, {-1.0, 0.0, 0.0}, 0.6, 0.8}, 1.0}};
  // A goal in the plate lies in no component: the planner is asked directly, and refuses it.
  auto plate = mp::plan_route(planner.value(), t.map, comps.value(), start, {3.05, 1.8, 1.2}, portal);
  ASSERT_TRUE(plate.ok()) << plate.message;
  EXPECT_FALSE(plate.value().reachable);
  EXPECT_EQ(plate.value().reason.rfind("direct: ", 0), 0u) << plate.value().reason;
  // 0.15 m from room b's far wall: its voxel's neighbour is in room b's component, but the robot
  // sphere at the goal meets the wall. The route through the portal fails at its last leg.
  const Vector3d near_wall(5.95, 1.8, 1.2);
  ASSERT_GE(comps.value().at(near_wall), 0);
  auto last = mp::plan_route(planner.value(), t.map, comps.value(), start, near_wall, portal);
  ASSERT_TRUE(last.ok()) << last.message;
  EXPECT_FALSE(last.value().reachable);
  EXPECT_EQ(last.value().reason.rfind("route: last leg: ", 0), 0u) << last.value().reason;
  EXPECT_TRUE(last.value().waypoints.empty());
  EXPECT_TRUE(last.value().portals.empty());
  // A portal 0.22 m from the y = 0 wall: its alignment points are in the rooms' components (their
  // voxel's centre is 0.3 m from the wall), but the robot sphere at them meets the wall, so the leg to
  // it fails.
  const std::vector<mp::Portal> low = {{{{3.05, 0.22, 1.0}, {-1.0, 0.0, 0.0}, 0.6, 0.8}, 1.0}};
  ASSERT_GE(comps.value().at({2.05, 0.22, 1.0}), 0);
  auto leg = mp::plan_route(planner.value(), t.map, comps.value(), start, {5.3, 2.9, 1.0}, low);
  ASSERT_TRUE(leg.ok()) << leg.message;
  EXPECT_FALSE(leg.value().reachable);
  EXPECT_EQ(leg.value().reason.rfind("route leg to portal 0: ", 0), 0u) << leg.value().reason;
  EXPECT_TRUE(leg.value().waypoints.empty());
}
