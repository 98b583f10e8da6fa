// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// `manhole campaign`: Monte-Carlo missions (the closed loop of `manhole mission`) over scenarios x
// seeds, one report per run and a summary; sharded for batch engines (Slurm job arrays, Kubernetes
// Indexed Jobs) and merged. Every run is a child process (`manhole mission`), so runs share no state
// and the result of a seed does not depend on --jobs or the shard split.

#include "command_outcome.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace manhole::apps {

struct CampaignOptions {
  std::vector<std::string> scenarios;  ///< builtin:NAME or YAML files; at least one.
  std::string seeds = "1-10";          ///< "A-B" or "A,B,C" (or both, comma-separated).
  double drift = 0.0;                  ///< As `manhole mission --drift`.
  bool vary = false;                   ///< As `manhole mission --vary`: each seed a different tank.
  bool vary_stiffeners = true;         ///< false: as `manhole mission --vary --no-stiffeners`.
  /// "K_MIN-K_MAX" (or "K"): also fly generated tanks, one per seed: run `seed` flies
  /// sim::generate_tank(seed, K = sim::generated_compartment_count(seed, K_MIN, K_MAX)), written to
  /// OUT/scenarios/, reported as scenario "generated:K_MIN-K_MAX". Empty: none. Not with `vary`.
  std::string generated;
  std::string sensor_path;             ///< As `manhole mission --sensor`.
  int jobs = 1;                        ///< Missions run at once (child processes).
  std::string shard = "0/1";           ///< "i/n": runs k with k mod n == i; "auto": from the batch engine.
  std::string out_dir;                 ///< runs/, timing/, summary.json, timing.json.
  double max_sim_time_s = 1800.0;
  double flight_time_s = 0.0;          ///< As `manhole mission --flight-time-s` (0: none).
  bool land_in_place = false;          ///< As `manhole mission --land-in-place`.
  double map_resolution_m = 0.0;       ///< As `manhole mission --map-resolution-m` (0: its default).
  std::string manhole_binary;          ///< The `manhole` executable to run missions with (default: this one).
  bool progress = true;
};

using CampaignOutcome = CommandOutcome;

/// The seeds of "1-5,9,12-13" in order, without duplicates; empty with `why` on a bad list.
[[nodiscard]] std::vector<std::uint64_t> parse_seed_list(const std::string& text, std::string& why);

/// "i/n", or "auto": SLURM_ARRAY_TASK_ID (minus SLURM_ARRAY_TASK_MIN) of SLURM_ARRAY_TASK_COUNT, else
/// Kubernetes' JOB_COMPLETION_INDEX of MANHOLE_SHARD_COUNT. False with `why` when neither is set.
[[nodiscard]] bool parse_shard(const std::string& text, int& index, int& count, std::string& why);

/// "4-30" or "12" → [k_min, k_max] within the generator's 4..30; false with `why` otherwise.
[[nodiscard]] bool parse_compartment_range(const std::string& text, int& k_min, int& k_max, std::string& why);

/// Adds to a mission report the compartments a 0.19 m robot can reach (sim::reachable_compartments, ids
/// in file order) and how many of them its "compartments_visited" holds: reachable_compartments,
/// reachable_visited, all_reachable_visited, and visited_unreachable (visited ids that are not
/// reachable: the rule and the mission disagree; 0 when all is well).
void add_reachability(nlohmann::json& report, const std::vector<std::string>& reachable);

/// The two-sided 95 % Clopper-Pearson interval's lower bound of `successes` out of `runs` (0 for none).
[[nodiscard]] double clopper_pearson_lower(int successes, int runs);

/// summary.json of the run reports (sorted by scenario, then seed; wall-clock fields already removed).
/// Runs with reachability (add_reachability) are summed in "reachable": compartments, visited, runs,
/// runs_all_visited and visited_unreachable, overall and per scenario.
[[nodiscard]] nlohmann::json campaign_summary(const std::vector<nlohmann::json>& runs);

[[nodiscard]] CampaignOutcome run_campaign(const CampaignOptions& options);

/// Merges the runs/ of several shard outputs into `out_dir` (runs/, summary.json): a run present in
/// two inputs must be the same report. The summary equals the unsharded campaign's, byte for byte.
[[nodiscard]] CampaignOutcome merge_campaigns(const std::vector<std::string>& inputs, const std::string& out_dir);

}  // namespace manhole::apps
