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

}  // namespace
}  // namespace manhole::apps
