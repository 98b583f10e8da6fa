// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/planning/exploration_planner.hpp>
#include <manhole/planning/seen_free.hpp>

#include "test_scenes.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace mp = manhole::planning;
using manhole::planning::test::box_scan;
using manhole::planning::test::wall_distance;
using Eigen::Vector3d;

namespace {

const Eigen::AlignedBox3d room(Vector3d(0, 0, 0), Vector3d(3.0, 3.6, 2.5));

mp::VolumetricMap room_map(const std::vector<Vector3d>& views, int n_az = 180, int n_el = 46, double el_deg = 45.0) {
  mp::MapConfig c;
  c.bounds_min_m = {-0.6, -0.6, -0.6};
  c.bounds_max_m = {3.6, 4.2, 3.1};
  auto m = mp::VolumetricMap::create(c);
  EXPECT_TRUE(m.ok());
  for (const auto& v : views) EXPECT_TRUE(m.value().integrate_points(v, box_scan(v, room, n_az, n_el, el_deg)).ok());
  // The robot stands in free space (its sensor's minimum range cannot see it), as the closed loop says at take-off.
  if (!views.empty()) {
    EXPECT_TRUE(m.value().set_free_sphere(views.front(), 0.5).ok());
  }
  return std::move(m).value();
}

mp::ExplorationPlanner planner(mp::PlannerConfig c = {}) {
  auto p = mp::ExplorationPlanner::create(c);
  EXPECT_TRUE(p.ok()) << p.message;
  return std::move(p).value();
}

// Distance from segment a-b to the walls of `room`, sampled every cm (the walls are planes: the minimum
// over a segment is at an end, but sampling keeps the test independent of that argument).
double segment_wall_distance(const Vector3d& a, const Vector3d& b) {
  double d = 1e9;
  const int n = std::max(1, static_cast<int>((b - a).norm() / 0.01));
  for (int k = 0; k <= n; ++k) d = std::min(d, wall_distance(a + (b - a) * (double(k) / n), room));
  return d;
}

}  // namespace

TEST(PlannerConfig, ValidateNamesTheMember) {
  mp::PlannerConfig c;
  EXPECT_EQ(c.validate(), "");
  c.edge_max_m = 0.1;
  EXPECT_NE(c.validate().find("edge_max_m"), std::string::npos);
  c = {};
  c.robot_radius_m = 0;
  EXPECT_NE(c.validate().find("robot_radius_m"), std::string::npos);
  c = {};
  c.frontier_unknown_fraction = 1.5;
  EXPECT_NE(c.validate().find("frontier_unknown_fraction"), std::string::npos);
  c = {};
  c.max_vertices = 1;
  auto p = mp::ExplorationPlanner::create(c);
  EXPECT_EQ(p.status, mp::Status::invalid_config);
  EXPECT_NE(p.message.find("max_vertices"), std::string::npos);
}

TEST(ExplorationPlanner, StartInUnknownSpaceIsAStatus) {
  mp::VolumetricMap map;
  auto p = planner();
  auto r = p.plan(map, {Vector3d(1, 1, 1), 0.0});
  EXPECT_EQ(r.status, mp::Status::start_not_free);
  EXPECT_NE(r.message.find("unknown"), std::string::npos);
  EXPECT_EQ(p.plan(map, {Vector3d(std::nan(""), 1, 1), 0.0}).status, mp::Status::invalid_argument);
}

// REQ: PLN-001
TEST(ExplorationPlanner, PlansIntoTheUnknownAndNeverThroughOccupiedVoxels) {
  // Seen from one corner only: the rest of the room is partly unknown.
  auto map = room_map({Vector3d(0.8, 0.8, 1.2)}, 90, 24, 40.0);
  auto p = planner();
  const Vector3d start(0.8, 0.8, 1.2);
  auto r = p.plan(map, {start, 0.0});
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_FALSE(r.value().explored);
  ASSERT_GE(r.value().path.size(), 2u);
  EXPECT_EQ(r.value().path.front().position_m, start);
  EXPECT_LE(r.value().path_length_m, p.config().max_path_length_m + 1e-9);
  EXPECT_GT(r.value().vertices, 20u);
  EXPECT_GT(r.value().frontier_vertices, 0u);
  const double rc = p.check_radius_m();
  for (const auto& [a, b] : r.value().graph_edges) {
    const Vector3d pa = r.value().graph[a].position_m, pb = r.value().graph[b].position_m;
    EXPECT_TRUE(map.segment_free(pa, pb, a == 0 || b == 0 ? 0.0 : rc));  // the robot's own edges: its radius ladder
    // Against the true room: the robot sphere never touches a wall.
    EXPECT_GE(segment_wall_distance(pa, pb), p.config().robot_radius_m) << pa.transpose() << " -> " << pb.transpose();
    const double len = (pa - pb).norm();
    EXPECT_GE(len, p.config().edge_min_m - 1e-9);
    EXPECT_LE(len, p.config().edge_max_m + 1e-9);
  }
  for (std::size_t i = 1; i < r.value().path.size(); ++i)
    EXPECT_TRUE(map.segment_free(r.value().path[i - 1].position_m, r.value().path[i].position_m, p.config().robot_radius_m));
  for (const auto& v : r.value().graph) {
    EXPECT_GE(v.unknown_fraction, 0.0);
    EXPECT_LE(v.unknown_fraction, 1.0);
  }
}

TEST(ExplorationPlanner, ARobotPushedNearAWallBacksAway) {
  auto map = room_map({Vector3d(1.5, 1.8, 1.2), Vector3d(0.6, 1.8, 1.2)}, 180, 46, 45.0);
  auto p = planner();
  // 0.21 m from the wall at x = 0, in the free voxel [0.2, 0.4]: the robot sphere (0.19 m) comes within
  // 2 cm of the wall, inside its voxel's occupied part (the surface's margin is 3 cm; surface voxels).
  const Vector3d start(0.21, 1.8, 1.2);
  ASSERT_FALSE(map.sphere_free(start, p.config().robot_radius_m));
  auto r = p.plan(map, {start, 0.0});
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_FALSE(r.value().path.empty());
  EXPECT_GT(r.value().path.back().position_m.x(), start.x() + 0.1);
  for (std::size_t i = 2; i < r.value().path.size(); ++i)
    EXPECT_TRUE(map.segment_free(r.value().path[i - 1].position_m, r.value().path[i].position_m, p.check_radius_m()));
  // A centre in an occupied voxel's occupied part is a status: 2 cm from the wall, within the surface's
  // margin; a whole cube without surface voxels. 0.1 m from the wall, in the voxel's observed front
  // part, the robot may back away.
  EXPECT_EQ(p.plan(map, {Vector3d(0.02, 1.8, 1.2), 0.0}).status, mp::Status::start_not_free);
  EXPECT_EQ(p.plan(map, {Vector3d(0.1, 1.8, 1.2), 0.0}).status, mp::Status::ok);
}

// Issue 26's review finding and generated tanks 21 and 4: the ladder's reduced root radius held for
// the root's whole first edges (up to edge_max_m long), and a path that flew along the wall at that
// radius was refused by path_seen_free, which lets a start inside the sphere only back away. The root's
// edges now follow that rule, so every path from a start near a wall passes it.
// REQ: SAF-001
TEST(ExplorationPlanner, FromAStartNearAWallEveryPathIsSeenFree) {
  auto map = room_map({Vector3d(1.5, 1.8, 1.2), Vector3d(0.6, 1.8, 1.2), Vector3d(1.5, 0.6, 1.2)}, 180, 46, 45.0);
  int planned = 0;
  for (const Vector3d& start : {Vector3d(0.21, 1.8, 1.2), Vector3d(1.5, 0.2, 1.0), Vector3d(0.25, 0.25, 1.2)}) {
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
      SCOPED_TRACE(testing::Message() << start.transpose() << " seed " << seed);
      mp::PlannerConfig c;
      c.seed = seed;
      auto p = planner(c);
      ASSERT_FALSE(map.sphere_free(start, p.check_radius_m()));
      auto r = p.plan(map, {start, 0.0});
      ASSERT_TRUE(r.ok()) << r.message;
      if (r.value().path.size() < 2) continue;
      ++planned;
      std::vector<Vector3d> pts;
      for (const auto& w : r.value().path) pts.push_back(w.position_m);
      auto seen = mp::path_seen_free(map, pts, p.check_radius_m());
      ASSERT_TRUE(seen.ok()) << seen.message;
      EXPECT_TRUE(seen.value().free) << seen.value().reason;
    }
  }
  EXPECT_GE(planned, 10);
}

// REQ: PLN-001
TEST(ExplorationPlanner, SameSeedSamePath) {
  auto map = room_map({Vector3d(0.8, 0.8, 1.2)}, 90, 24, 40.0);
  mp::PlannerConfig c;
  auto a = planner(c), b = planner(c);
  c.seed = 2;
  auto other = planner(c);
  const mp::RobotState s{Vector3d(0.8, 0.8, 1.2), 0.3};
  for (int it = 0; it < 2; ++it) {
    auto ra = a.plan(map, s), rb = b.plan(map, s), ro = other.plan(map, s);
    ASSERT_TRUE(ra.ok() && rb.ok() && ro.ok());
    ASSERT_EQ(ra.value().path.size(), rb.value().path.size());
    for (std::size_t i = 0; i < ra.value().path.size(); ++i) {
      EXPECT_EQ(ra.value().path[i].position_m, rb.value().path[i].position_m);
      EXPECT_EQ(ra.value().path[i].yaw_rad, rb.value().path[i].yaw_rad);
    }
    EXPECT_EQ(ra.value().vertices, rb.value().vertices);
    bool same_graph = ra.value().graph.size() == ro.value().graph.size();
    for (std::size_t i = 1; same_graph && i < ra.value().graph.size(); ++i)
      same_graph = ra.value().graph[i].position_m == ro.value().graph[i].position_m;
    EXPECT_FALSE(same_graph);  // another seed samples other vertices
  }
}

// REQ: PLN-001
TEST(ExplorationPlanner, AClosedEmptyRoomReachesCompletion) {
  // Seen from a grid of positions with the gain's own field of view: nothing left to see.
  std::vector<Vector3d> views;
  for (double x : {0.6, 1.5, 2.4})
    for (double y : {0.6, 1.8, 3.0})
      for (double z : {0.6, 1.25, 1.9}) views.emplace_back(x, y, z);
  auto map = room_map(views, 360, 91, 45.0);
  auto p = planner();
  auto r = p.plan(map, {Vector3d(1.5, 1.8, 1.25), 0.0});
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_TRUE(r.value().explored) << r.value().reason;
  EXPECT_TRUE(r.value().path.empty());
  EXPECT_EQ(r.value().frontier_vertices, 0u);
  EXPECT_NE(r.value().reason.find("exploration complete"), std::string::npos);
  // The room's 3.0 x 3.6 x 2.5 m = 27 m³ is known, and some of its walls' voxels outside it.
  EXPECT_GT(r.value().explored_volume_m3, 27.0);
  EXPECT_LT(r.value().explored_volume_m3, 45.0);
  EXPECT_GT(r.value().vertices, 100u);
}

TEST(ExplorationPlanner, KeepOutOpeningsAreNotCrossed) {
  auto p = planner();
  mp::KeepOut k;
  k.center_m = {3.0, 1.8, 1.0};
  k.normal = Vector3d::UnitX();
  k.width_axis = Vector3d::UnitY();
  std::vector<mp::KeepOut> keep = {k};
  EXPECT_FALSE(p.clear_of_keep_out({2.0, 1.8, 1.0}, {4.0, 1.8, 1.0}, keep));  // straight through
  EXPECT_FALSE(p.clear_of_keep_out({2.0, 1.8, 1.0}, {2.9, 1.8, 1.0}, keep));  // up to it
  EXPECT_TRUE(p.clear_of_keep_out({2.0, 1.8, 1.0}, {2.0, 0.2, 1.0}, keep));   // along the wall, 1 m off
  EXPECT_TRUE(p.clear_of_keep_out({2.0, 1.8, 1.0}, {4.0, 1.8, 1.0}, {}));
  // A planning iteration with the keep-out: no vertex or edge near the opening.
  auto map = room_map({Vector3d(1.5, 1.8, 1.2)}, 180, 40, 45.0);
  ASSERT_TRUE(map.set_free_sphere({3.0, 1.8, 1.0}, 0.5).ok());  // pretend the opening's voxels are free
  auto r = p.plan(map, {Vector3d(1.5, 1.8, 1.2), 0.0}, keep);
  ASSERT_TRUE(r.ok()) << r.message;
  for (const auto& [a, b] : r.value().graph_edges)
    EXPECT_TRUE(p.clear_of_keep_out(r.value().graph[a].position_m, r.value().graph[b].position_m, keep));
}

// REQ: PLN-001
TEST(ExplorationPlanner, FarSamplesArePulledInToTheLongestEdge) {
  auto map = room_map({Vector3d(0.8, 0.8, 1.2), Vector3d(2.2, 2.8, 1.2)}, 180, 46, 45.0);
  mp::PlannerConfig c;
  c.edge_max_m = 0.5;  // most samples of the 3 x 3.6 m room are farther than this from the graph
  c.max_vertices = 60;
  auto p = planner(c);
  auto r = p.plan(map, {Vector3d(0.8, 0.8, 1.2), 0.0});
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_GT(r.value().vertices, 10u);
  for (const auto& [a, b] : r.value().graph_edges) {
    const double len = (r.value().graph[a].position_m - r.value().graph[b].position_m).norm();
    EXPECT_LE(len, c.edge_max_m + 1e-9);
    EXPECT_GE(len, c.edge_min_m - 1e-9);
  }
  for (std::size_t i = 1; i < r.value().path.size(); ++i)
    EXPECT_LE((r.value().path[i].position_m - r.value().path[i - 1].position_m).norm(), c.edge_max_m + 1e-9);
}

// REQ: PLN-001
TEST(ExplorationPlanner, NoSampleJoiningTheRobotIsNoVertex) {
  // Only a 0.3 m ball around the robot is known free: every free sample lies closer to it than the
  // shortest edge, so the graph is the robot alone, which says nothing about the rest of the volume.
  mp::MapConfig mc;
  mc.bounds_min_m = Vector3d::Constant(-2.0);
  mc.bounds_max_m = Vector3d::Constant(2.0);
  auto m = mp::VolumetricMap::create(mc);
  ASSERT_TRUE(m.ok());
  ASSERT_TRUE(m.value().set_free_sphere(Vector3d::Zero(), 0.3).ok());
  mp::PlannerConfig c;
  c.edge_min_m = 1.0;
  c.max_samples = 300;
  auto p = planner(c);
  auto r = p.plan(m.value(), {Vector3d::Zero(), 0.0});
  EXPECT_EQ(r.status, mp::Status::no_vertex);
  EXPECT_NE(r.message.find("none of 300 samples"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("robot sphere free"), std::string::npos) << r.message;
}

TEST(ExplorationPlanner, GainOnASnapshotIsTheGainOnTheMap) {
  auto map = room_map({Vector3d(0.8, 0.8, 1.2)}, 90, 24, 40.0);
  auto p = planner();
  const auto grid = map.snapshot(map.bounds());
  for (const Vector3d& q : {Vector3d(0.8, 0.8, 1.2), Vector3d(1.9, 2.5, 1.0)}) {
    const auto a = p.gain_at(map, q), b = p.gain_at(grid, q);
    EXPECT_EQ(a.unknown, b.unknown) << q.transpose();
    EXPECT_EQ(a.gain, b.gain);
    EXPECT_EQ(a.unknown_fraction, b.unknown_fraction);
  }
  // A planner moved into another keeps the moved one's configuration.
  mp::PlannerConfig c;
  c.edge_max_m = 1.5;
  auto q = planner();
  q = planner(c);
  EXPECT_EQ(q.config().edge_max_m, 1.5);
}
