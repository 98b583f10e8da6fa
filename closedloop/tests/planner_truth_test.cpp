// SPDX-License-Identifier: GPL-3.0-or-later
// The planner against the true world: maps built from simulated frames of the real calibration in the
// `realistic` tank (stiffeners, a pipe, a girder, a recess) and in `straight`; every edge of every
// iteration's graph keeps the robot sphere off every true surface (CGAL surface distance, 1 cm steps).
#include <manhole/planning/exploration_planner.hpp>
#include <manhole/sensor/ouster.hpp>
#include <manhole/sim/scenario.hpp>
#include <manhole/sim/simulator.hpp>
#include <manhole/sim/surface_distance.hpp>

#include "real_sensor.hpp"

#include <gtest/gtest.h>

#include <cstdlib>

namespace mp = manhole::planning;
namespace sim = manhole::sim;
using Eigen::Vector3d;

namespace {

using manhole::closedloop::test::real_sensor;

void check_edges_against_truth(const std::string& scenario, const std::vector<Vector3d>& views) {
  SCOPED_TRACE(scenario);
  auto sc = sim::load_scenario("builtin:" + scenario);
  ASSERT_TRUE(sc.ok());
  auto w = sim::World::make(sc.value());
  ASSERT_TRUE(w.ok());
  auto world = std::make_shared<const sim::World>(std::move(w).value());
  auto simulator = sim::Simulator::create(world);
  ASSERT_TRUE(simulator.ok());
  auto truth = sim::SurfaceDistance::create(world->mesh());
  ASSERT_TRUE(truth.ok());
  const auto geometry = real_sensor();
  mp::MapConfig mc;
  mc.bounds_min_m = {-0.5, -0.5, -0.5};
  mc.bounds_max_m = {12.5, 4.1, 5.5};
  auto map = mp::VolumetricMap::create(mc);
  ASSERT_TRUE(map.ok());
  ASSERT_TRUE(map.value().set_free_sphere(views.front(), 0.4).ok());
  std::uint64_t k = 0;
  for (const auto& v : views) {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.translation() = v;
    auto f = simulator.value().simulate(geometry, pose, {}, k++);
    ASSERT_TRUE(f.ok());
    ASSERT_TRUE(map.value().integrate(f.value()).ok());
  }
  auto planner = mp::ExplorationPlanner::create();
  ASSERT_TRUE(planner.ok());
  const double r = planner.value().config().robot_radius_m;
  std::size_t edges = 0;
  double worst = 1e9;
  for (int it = 0; it < 3; ++it) {
    auto plan = planner.value().plan(map.value(), {views.front(), 0.0});
    ASSERT_TRUE(plan.ok()) << plan.message;
    for (const auto& [a, b] : plan.value().graph_edges) {
      const Vector3d pa = plan.value().graph[a].position_m, pb = plan.value().graph[b].position_m;
      const int n = std::max(1, static_cast<int>((pb - pa).norm() / 0.01));
      for (int s = 0; s <= n; ++s) worst = std::min(worst, truth.value().query(pa + (pb - pa) * (double(s) / n)).distance_m);
      ++edges;
      // And no edge leaves the compartment the robot is in.
      EXPECT_EQ(world->compartment_id_at(pa), world->compartment_id_at(views.front()));
      EXPECT_EQ(world->compartment_id_at(pb), world->compartment_id_at(views.front()));
    }
  }
  EXPECT_GT(edges, 300u);
  EXPECT_GE(worst, r) << "an edge passes " << worst << " m from a true surface";
}

}  // namespace

TEST(PlannerTruth, EdgesKeepTheRobotOffEveryTrueSurface) {
  check_edges_against_truth("realistic", {Vector3d(1.0, 1.8, 1.2), Vector3d(2.0, 1.0, 1.0), Vector3d(1.5, 2.8, 1.6)});
  check_edges_against_truth("straight", {Vector3d(1.0, 1.8, 1.2), Vector3d(2.2, 2.6, 0.8)});
}

TEST(SurfaceDistance, DistanceToTheWallsOfACompartment) {
  auto sc = sim::load_scenario("builtin:single-manhole");
  ASSERT_TRUE(sc.ok());
  auto w = sim::World::make(sc.value());
  ASSERT_TRUE(w.ok());
  auto d = sim::SurfaceDistance::create(w.value().mesh());
  ASSERT_TRUE(d.ok());
  // c1 is [0,4] x [0,4] x [0,3] with 1 cm plates: the inner surfaces are 5 mm inside.
  EXPECT_NEAR(d.value().query({2.0, 2.0, 1.2}).distance_m, 1.195, 1e-9);     // the floor is nearest
  EXPECT_NEAR(d.value().query({0.5, 1.0, 1.5}).distance_m, 0.495, 1e-9);     // the x = 0 wall
  const auto rim = d.value().query({4.0, 2.0, 1.2});                         // centre of the manhole: its rim
  EXPECT_NEAR(rim.distance_m, 0.3, 1e-9);
  EXPECT_EQ(w.value().mesh().surfaces[rim.surface].kind, sim::SurfaceKind::manhole_rim);
  EXPECT_TRUE(std::isinf(d.value().query({std::nan(""), 0, 0}).distance_m));
  EXPECT_TRUE(std::isinf(sim::SurfaceDistance::create(sim::TriangleMesh{}).value().query({0, 0, 0}).distance_m));
}
