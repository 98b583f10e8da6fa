// SPDX-License-Identifier: GPL-3.0-or-later
// `manhole campaign`'s pieces: seed lists, shards (given or from the batch engine's environment), the
// Clopper-Pearson bound and the summary.
#include "campaign_command.hpp"

#include <gtest/gtest.h>

#include <cstdlib>

namespace manhole::apps {
namespace {

TEST(CampaignSeeds, RangesListsAndErrors) {
  std::string why;
  EXPECT_EQ(parse_seed_list("1-3", why), (std::vector<std::uint64_t>{1, 2, 3}));
  EXPECT_EQ(parse_seed_list("5,1-2,2,18446744073709551615", why),
            (std::vector<std::uint64_t>{5, 1, 2, 18446744073709551615ull}));
  for (const char* bad : {"", "3-1", "a", "1-", "-4", "1,,2", "0-2000000"}) {
    why.clear();
    EXPECT_TRUE(parse_seed_list(bad, why).empty()) << bad;
    EXPECT_FALSE(why.empty()) << bad;
  }
}

// REQ: CMP-002
TEST(CampaignShard, GivenOrFromSlurmOrKubernetes) {
  int i = -1, n = -1;
  std::string why;
  ASSERT_TRUE(parse_shard("2/5", i, n, why)) << why;
  EXPECT_EQ(i, 2);
  EXPECT_EQ(n, 5);
  EXPECT_FALSE(parse_shard("5/5", i, n, why));
  EXPECT_FALSE(parse_shard("1/0", i, n, why));
  EXPECT_FALSE(parse_shard("x", i, n, why));
  ::unsetenv("SLURM_ARRAY_TASK_ID");
  ::unsetenv("JOB_COMPLETION_INDEX");
  EXPECT_FALSE(parse_shard("auto", i, n, why));
  EXPECT_NE(why.find("SLURM_ARRAY_TASK_ID"), std::string::npos);
  ::setenv("SLURM_ARRAY_TASK_ID", "7", 1);
  ::setenv("SLURM_ARRAY_TASK_MIN", "4", 1);
  ::setenv("SLURM_ARRAY_TASK_COUNT", "4", 1);
  ASSERT_TRUE(parse_shard("auto", i, n, why)) << why;
  EXPECT_EQ(i, 3);
  EXPECT_EQ(n, 4);
  ::unsetenv("SLURM_ARRAY_TASK_ID");
  ::unsetenv("SLURM_ARRAY_TASK_MIN");
  ::unsetenv("SLURM_ARRAY_TASK_COUNT");
  ::setenv("JOB_COMPLETION_INDEX", "0", 1);
  ::setenv("MANHOLE_SHARD_COUNT", "3", 1);
  ASSERT_TRUE(parse_shard("auto", i, n, why)) << why;
  EXPECT_EQ(i, 0);
  EXPECT_EQ(n, 3);
  ::unsetenv("JOB_COMPLETION_INDEX");
  ::unsetenv("MANHOLE_SHARD_COUNT");
}

// REQ: CMP-001
TEST(CampaignSummary, ClopperPearsonLowerBoundKnownValues) {
  // Two-sided 95 %: the 2.5 % quantile of Beta(x, n - x + 1).
  EXPECT_NEAR(clopper_pearson_lower(10, 10), 0.69150289, 1e-7);  // (0.025)^(1/10)
  EXPECT_NEAR(clopper_pearson_lower(5, 10), 0.18708603, 1e-7);
  EXPECT_NEAR(clopper_pearson_lower(200, 200), 0.98172466, 1e-7);  // (0.025)^(1/200)
  EXPECT_EQ(clopper_pearson_lower(0, 10), 0.0);
  EXPECT_EQ(clopper_pearson_lower(0, 0), 0.0);
}

TEST(CampaignSummary, CountsFailuresWithTheSeedsToReplay) {
  std::vector<nlohmann::json> runs{
      {{"scenario", "builtin:straight"}, {"seed", 1}, {"drift", 0.0}, {"result", "complete"}, {"collisions", 0}, {"min_clearance_m", 0.3}, {"sim_time_s", 80.0}},
      {{"scenario", "builtin:straight"}, {"seed", 2}, {"drift", 0.0}, {"result", "incomplete"}, {"reason", "time limit"}, {"collisions", 1}, {"min_clearance_m", -0.01}, {"sim_time_s", 1800.0}},
      {{"scenario", "builtin:straight"}, {"seed", 3}, {"drift", 0.0}, {"result", "incomplete"}, {"reason", "time limit"}, {"collisions", 0}, {"min_clearance_m", 0.2}, {"sim_time_s", 1800.0}}};
  const auto s = campaign_summary(runs);
  EXPECT_EQ(s["runs"], 3);
  EXPECT_EQ(s["successes"], 1);
  EXPECT_EQ(s["collisions"], 1);
  EXPECT_EQ(s["runs_with_collision"], 1);
  EXPECT_DOUBLE_EQ(s["worst_clearance_m"].get<double>(), -0.01);
  EXPECT_DOUBLE_EQ(s["mission_time_s"]["max"].get<double>(), 1800.0);
  const auto& f = s["failures"]["incomplete: time limit"];
  EXPECT_EQ(f["count"], 2);
  EXPECT_EQ(f["runs"][1]["seed"], 3);
  EXPECT_NE(f["runs"][0]["replay"].get<std::string>().find("--seed 2"), std::string::npos);
}

TEST(CampaignGenerated, CompartmentRanges) {
  int lo = 0, hi = 0;
  std::string why;
  ASSERT_TRUE(parse_compartment_range("4-30", lo, hi, why)) << why;
  EXPECT_EQ(lo, 4);
  EXPECT_EQ(hi, 30);
  ASSERT_TRUE(parse_compartment_range("12", lo, hi, why)) << why;
  EXPECT_EQ(lo, 12);
  EXPECT_EQ(hi, 12);
  for (const char* bad : {"", "3-8", "8-31", "9-8", "a", "4-", "-4", "4-5-6"}) {
    why.clear();
    EXPECT_FALSE(parse_compartment_range(bad, lo, hi, why)) << bad;
    EXPECT_NE(why.find("--generated"), std::string::npos) << bad;
  }
}

TEST(CampaignGenerated, VisitedCountedAgainstReachable) {
  nlohmann::json r{{"compartments_visited", {"c1", "c2", "c4"}}};
  add_reachability(r, {"c1", "c2", "c3"});
  EXPECT_EQ(r["reachable_visited"], 2);
  EXPECT_EQ(r["all_reachable_visited"], false);
  EXPECT_EQ(r["visited_unreachable"], 1);  // c4: the rule and the mission disagree
  EXPECT_EQ(r["reachable_compartments"].size(), 3u);
  nlohmann::json none{{"result", "failed"}};  // a mission that did not start visited nothing
  add_reachability(none, {"c1"});
  EXPECT_EQ(none["reachable_visited"], 0);
  EXPECT_EQ(none["all_reachable_visited"], false);
}

TEST(CampaignGenerated, SummaryCountsReachableAndReplaysWithTheGenerator) {
  std::vector<nlohmann::json> runs{
      {{"scenario", "generated:4-8"}, {"seed", 3}, {"drift", 0.0}, {"result", "complete"}, {"compartments_visited", {"c1", "c2"}},
       {"generated", {{"seed", 3}, {"compartments", 5}, {"file", "scenarios/generated-4-8-seed-3.yaml"}}}},
      {{"scenario", "generated:4-8"}, {"seed", 4}, {"drift", 0.0}, {"result", "incomplete"}, {"reason", "time limit"},
       {"compartments_visited", {"c1"}}, {"generated", {{"seed", 4}, {"compartments", 7}, {"file", "scenarios/generated-4-8-seed-4.yaml"}}}},
      {{"scenario", "builtin:straight"}, {"seed", 1}, {"drift", 0.0}, {"result", "complete"}}};
  add_reachability(runs[0], {"c1", "c2"});
  add_reachability(runs[1], {"c1", "c2", "c3"});
  const auto s = campaign_summary(runs);
  EXPECT_EQ(s["reachable"]["compartments"], 5);
  EXPECT_EQ(s["reachable"]["visited"], 3);
  EXPECT_EQ(s["reachable"]["runs"], 2);
  EXPECT_EQ(s["reachable"]["runs_all_visited"], 1);
  EXPECT_EQ(s["reachable"]["visited_unreachable"], 0);
  EXPECT_EQ(s["scenarios"]["generated:4-8"]["reachable"]["runs"], 2);
  EXPECT_FALSE(s["scenarios"]["builtin:straight"].contains("reachable"));
  const auto replay = s["failures"]["incomplete: time limit"]["runs"][0]["replay"].get<std::string>();
  EXPECT_NE(replay.find("manhole generate --seed 4 --compartments 7 --out tank.yaml && manhole mission --scenario tank.yaml --seed 4"),
            std::string::npos)
      << replay;
}

TEST(CampaignGenerated, RefusedWithVaryOrABadRange) {
  CampaignOptions o;
  o.out_dir = "unused";
  o.generated = "4-40";
  EXPECT_NE(run_campaign(o).message.find("--generated: '4-40'"), std::string::npos);
  o.generated = "4-8";
  o.vary = true;
  EXPECT_NE(run_campaign(o).message.find("--generated and --vary"), std::string::npos);
}

}  // namespace
}  // namespace manhole::apps

// The safety case's counts (docs/safety.md): monitor violations, true manholes called false (a false
// detection with no truth is not counted), homes reached among the runs that did not fail (with the runs
// not home and the bound), and the manholes traversed (from glimpses, without a truth, the worst estimate).
// REQ: CMP-001 SAF-001 SAF-003
TEST(CampaignSummary, CountsViolationsTrueManholesCalledFalseAndHomes) {
  using nlohmann::json;
  std::vector<json> runs = {
      {{"scenario", "builtin:straight"}, {"seed", 1}, {"result", "complete"}, {"home_reached", true}, {"invariant_violations", 0},
       {"manholes", json::array({{{"truth", "m1"}, {"status", "traversed"}, {"error_cm", 0.5}},
                                 {{"truth", ""}, {"status", "false_manhole"}},
                                 {{"truth", ""}, {"status", "traversed"}, {"from_glimpse", true}, {"error_cm", 9.0}}})}},
      {{"scenario", "builtin:straight"}, {"seed", 2}, {"result", "incomplete"}, {"home_reached", false}, {"invariant_violations", 0},
       {"manholes", json::array({{{"truth", "m2"}, {"status", "false_manhole"}},
                                 {{"truth", "m3"}, {"status", "traversed"}, {"from_glimpse", true}, {"error_cm", 12.5}},
                                 {{"truth", "m4"}, {"status", "unverified"}, {"error_cm", 40.0}}})}},
      {{"scenario", "builtin:straight"}, {"seed", 3}, {"result", "failed"}, {"home_reached", false}, {"invariant_violations", 2},
       {"manholes", json::array()}}};
  const auto s = manhole::apps::campaign_summary(runs);
  EXPECT_EQ(s["safety"]["invariant_violations"], 2);
  EXPECT_EQ(s["safety"]["runs_with_violation"], 1);
  EXPECT_EQ(s["safety"]["true_manholes_called_false"], 1);
  EXPECT_EQ(s["safety"]["false_true_runs"][0]["seed"], 2);
  EXPECT_EQ(s["safety"]["false_true_runs"][0]["truth"], "m2");
  EXPECT_EQ(s["safety"]["runs_failed"], 1);
  EXPECT_EQ(s["safety"]["runs_not_failed"], 2);
  EXPECT_EQ(s["safety"]["home_reached"], 1);
  EXPECT_NEAR(s["safety"]["home_reached_ci95_lower"].get<double>(), 0.0126, 1e-4);  // 1 of 2
  ASSERT_EQ(s["safety"]["not_home_runs"].size(), 1U);
  EXPECT_EQ(s["safety"]["not_home_runs"][0]["seed"], 2);
  EXPECT_EQ(s["traversed"]["manholes"], 3);
  EXPECT_EQ(s["traversed"]["from_glimpse"], 2);
  EXPECT_EQ(s["traversed"]["from_glimpse_without_truth"], 1);
  EXPECT_DOUBLE_EQ(s["traversed"]["worst_error_cm"].get<double>(), 12.5);  // not the unverified one's
  EXPECT_EQ(s["traversed"]["worst_error_at"]["seed"], 2);
  EXPECT_EQ(s["traversed"]["worst_error_at"]["truth"], "m3");
}
