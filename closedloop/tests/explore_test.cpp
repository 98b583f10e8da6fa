// SPDX-License-Identifier: GPL-3.0-or-later
// End to end: the closed loop explores the built-in single-manhole compartment with the real
// calibration and the cage occluding, and is judged from the outside (true clearance, coverage).
#include <manhole/closedloop/explore.hpp>
#include <manhole/sensor/ouster.hpp>
#include <manhole/sim/scenario.hpp>

#include "real_sensor.hpp"

#include <gtest/gtest.h>

#include <cstdlib>

namespace mc = manhole::closedloop;

namespace {

std::shared_ptr<const manhole::sim::World> world(const std::string& spec) {
  auto s = manhole::sim::load_scenario(spec);
  EXPECT_TRUE(s.ok()) << s.message;
  auto w = manhole::sim::World::make(s.value());
  EXPECT_TRUE(w.ok()) << w.message;
  return std::make_shared<const manhole::sim::World>(std::move(w).value());
}

using manhole::closedloop::test::real_sensor;

}  // namespace

TEST(Explore, SingleManholeCompartmentToCompletion) {
  mc::ExploreConfig c;
  c.seed = 1;
  auto out = mc::run_exploration(world("builtin:single-manhole"), real_sensor(), c);
  ASSERT_TRUE(out.ok()) << out.message;
  const auto& r = out.value().report;
  for (const auto& d : r.decisions) std::cerr << d << "\n";
  EXPECT_EQ(r.result, "explored") << r.reason;
  EXPECT_EQ(r.collisions, 0);
  EXPECT_GT(r.min_clearance_m, 0.0);
  EXPECT_FALSE(r.left_start_compartment);
  EXPECT_GE(r.wall_coverage.fraction, 0.90);
  EXPECT_GT(r.planner_iterations, 2);
  EXPECT_GT(r.path_length_m, 1.0);
  EXPECT_EQ(out.value().trajectory.size(), static_cast<std::size_t>(std::lround(r.sim_time_s / c.control_period_s)) + 0u);
}

TEST(Explore, BadStartIsAStatus) {
  auto s = manhole::sim::load_scenario("builtin:single-manhole");
  ASSERT_TRUE(s.ok());
  s.value().start_m = {3.9, 1.0, 1.2};  // 0.095 m from the wall: inside the compartment, but the robot does not fit
  auto w = manhole::sim::World::make(s.value());
  ASSERT_TRUE(w.ok()) << w.message;
  auto out = mc::run_exploration(std::make_shared<const manhole::sim::World>(std::move(w).value()), real_sensor(), {});
  EXPECT_EQ(out.status, mc::Status::invalid_argument);
  EXPECT_NE(out.message.find("does not fit"), std::string::npos);
  mc::ExploreConfig bad;
  bad.drift_fraction = -1;
  EXPECT_EQ(mc::run_exploration(nullptr, nullptr, bad).status, mc::Status::invalid_config);
  EXPECT_EQ(mc::run_exploration(nullptr, nullptr, {}).status, mc::Status::invalid_argument);
}
