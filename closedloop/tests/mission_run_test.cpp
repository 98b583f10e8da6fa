// SPDX-License-Identifier: GPL-3.0-or-later
// End to end: the whole mission in the paper's straight layout (four compartments in a line, three
// manholes), real calibration, cage occluding, σ 1.5 cm; judged against the truth.
#include <manhole/closedloop/mission_run.hpp>
#include <manhole/sim/scenario.hpp>

#include "real_sensor.hpp"

#include <gtest/gtest.h>

namespace mc = manhole::closedloop;
using manhole::closedloop::test::real_sensor;

TEST(MissionRun, StraightLayoutIsCompleted) {
  auto s = manhole::sim::load_scenario("builtin:straight");
  ASSERT_TRUE(s.ok());
  auto w = manhole::sim::World::make(s.value);
  ASSERT_TRUE(w.ok());
  mc::MissionRunConfig c;
  c.seed = 1;
  auto out = mc::run_mission(std::make_shared<const manhole::sim::World>(std::move(w.value)), real_sensor(), c);
  ASSERT_TRUE(out.ok()) << out.message;
  const auto& r = out.value.report;
  std::string log;
  for (const auto& t : r.transitions) log += std::to_string(t.t_s) + ": " + t.reason + "\n";
  EXPECT_EQ(r.result, "complete") << r.reason << "\n" << log;
  EXPECT_EQ(r.compartments_visited, (std::vector<std::string>{"c1", "c2", "c3", "c4"})) << log;
  EXPECT_EQ(r.collisions, 0);
  EXPECT_GT(r.min_clearance_m, 0.0);
  int traversed = 0;
  for (const auto& m : r.manholes) {
    if (m.manhole.status != manhole::mission::ManholeStatus::traversed) continue;
    ++traversed;
    EXPECT_FALSE(m.truth_id.empty());
    EXPECT_LT(m.error_cm, 3.0) << m.truth_id;
    EXPECT_GT(m.manhole.clearance_m, 0.22) << m.truth_id;
  }
  EXPECT_EQ(traversed, 3) << log;
  EXPECT_TRUE(out.value.mission.landed());
}
