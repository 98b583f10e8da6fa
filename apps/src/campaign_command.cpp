// SPDX-License-Identifier: GPL-3.0-or-later
#include "campaign_command.hpp"
#include "json_text.hpp"

#include <manhole/geometry/statistics.hpp>
#include <manhole/sensor/file.hpp>
#include <manhole/sim/generate.hpp>
#include <manhole/sim/scenario.hpp>

#include <boost/math/distributions/beta.hpp>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

extern char** environ;

namespace manhole::apps {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

CampaignOutcome failure(int code, std::string m) { return CommandOutcome::failure(code, std::move(m)); }

bool parse_u64(std::string_view s, std::uint64_t& v) {
  if (s.empty()) return false;
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  return ec == std::errc() && p == s.data() + s.size();
}

std::string slug(const std::string& scenario) {
  std::string s;
  for (char c : scenario) s += std::isalnum(static_cast<unsigned char>(c)) ? c : '-';
  return s;
}

std::string run_name(const std::string& scenario, std::uint64_t seed) { return slug(scenario) + "-seed-" + std::to_string(seed); }

// Wall-clock members of a mission report: kept apart, so that what is compared repeats exactly.
constexpr std::array<const char*, 2> kWallClock{"wall_time_s", "timings_ms"};

bool write_text(const fs::path& p, const std::string& text) {
  std::ofstream f(p, std::ios::binary);
  f << text;
  f.close();
  return static_cast<bool>(f);
}

struct Run {
  std::string scenario;
  std::uint64_t seed = 0;
  int compartments = 0;  ///< K of a generated tank (0: the scenario is builtin:NAME or a file).
};

/// The robot radius the campaign judges reachability with (the mission's default, RMF-Owl) [m].
constexpr double kRobotRadiusM = 0.19;

std::string self_exe() {
  std::error_code ec;
  auto p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("manhole") : p.string();
}

// Starts `manhole mission` for one run; its report and stderr go to files in `tmp`.
pid_t start_mission(const CampaignOptions& o, const std::string& exe, const Run& r, const std::string& scenario, const fs::path& report,
                    const fs::path& err) {
  std::ostringstream drift, limit;
  drift << std::setprecision(17) << o.drift;
  limit << std::setprecision(17) << o.max_sim_time_s;
  std::vector<std::string> args{exe, "mission", "--scenario", scenario, "--seed", std::to_string(r.seed), "--drift", drift.str(),
                                "--max-sim-time-s", limit.str(), "--report", report.string(), "--quiet"};
  if (o.vary) args.emplace_back("--vary");
  if (o.vary && !o.vary_stiffeners) args.emplace_back("--no-stiffeners");
  if (o.flight_time_s > 0.0) {
    std::ostringstream ft;
    ft << std::setprecision(17) << o.flight_time_s;
    args.emplace_back("--flight-time-s");
    args.push_back(ft.str());
  }
  if (o.land_in_place) args.emplace_back("--land-in-place");
  if (o.map_resolution_m > 0.0) {
    std::ostringstream mr;
    mr << std::setprecision(17) << o.map_resolution_m;
    args.emplace_back("--map-resolution-m");
    args.push_back(mr.str());
  }
  if (!o.sensor_path.empty()) {
    args.emplace_back("--sensor");
    args.push_back(o.sensor_path);
  }
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, exe.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  return rc == 0 ? pid : -1;
}

json read_json(const fs::path& p, std::string& why) {
  auto text = sensor::read_file(p.string(), std::size_t{64} << 20);
  if (!text) {
    why = text.message;
    return nullptr;
  }
  auto j = json::parse(text.value(), nullptr, false);
  if (j.is_discarded()) why = p.string() + ": not JSON";
  return j;
}

void sort_runs(std::vector<json>& runs) {
  std::sort(runs.begin(), runs.end(), [](const json& a, const json& b) {
    const auto sa = a.value("scenario", std::string()), sb = b.value("scenario", std::string());
    if (sa != sb) return sa < sb;
    return a.value("seed", std::uint64_t{0}) < b.value("seed", std::uint64_t{0});
  });
}

std::string replay_command(const json& r) {
  std::ostringstream os;
  if (r.contains("generated") && r["generated"].is_object()) {
    const auto seed = r["generated"].value("seed", std::uint64_t{0});
    os << "manhole generate --seed " << seed << " --compartments " << r["generated"].value("compartments", 0)
       << " --out tank.yaml && manhole mission --scenario tank.yaml --seed " << r.value("seed", std::uint64_t{0});
  } else {
    os << "manhole mission --scenario " << r.value("scenario", std::string()) << " --seed " << r.value("seed", std::uint64_t{0});
  }
  os << (r.value("vary", false) ? " --vary" : "");
  // A variation drawn without stiffeners says so in its report (variation.stiffeners.drawn).
  const auto drawn = r.contains("variation") && r["variation"].is_object() && r["variation"].contains("stiffeners") &&
                             r["variation"]["stiffeners"].is_object()
                         ? r["variation"]["stiffeners"].value("drawn", true)
                         : true;
  if (r.value("vary", false) && !drawn) os << " --no-stiffeners";
  if (r.value("flight_time_s", 0.0) > 0.0) os << " --flight-time-s " << r.value("flight_time_s", 0.0);
  if (!r.value("return_home", true)) os << " --land-in-place";
  if (r.value("map_resolution_m", 0.0) > 0.0) os << " --map-resolution-m " << r.value("map_resolution_m", 0.0);
  os << " --drift " << r.value("drift", 0.0) << " --report run.json";
  return os.str();
}

}  // namespace

std::vector<std::uint64_t> parse_seed_list(const std::string& text, std::string& why) {
  std::vector<std::uint64_t> out;
  std::set<std::uint64_t> seen;
  std::stringstream ss(text);
  std::string part;
  while (std::getline(ss, part, ',')) {
    const auto dash = part.find('-');
    std::uint64_t a = 0, b = 0;
    if (dash == std::string::npos) {
      if (!parse_u64(part, a)) {
        why = "--seeds: '" + part + "' is not a seed (A, A-B, or a comma-separated list of them)";
        return {};
      }
      b = a;
    } else if (!parse_u64(std::string_view(part).substr(0, dash), a) || !parse_u64(std::string_view(part).substr(dash + 1), b) || b < a) {
      why = "--seeds: '" + part + "' is not a range A-B with A <= B";
      return {};
    }
    if (b - a >= 1'000'000 || out.size() + (b - a) >= 1'000'000) {
      why = "--seeds: more than 1000000 seeds";
      return {};
    }
    for (std::uint64_t s = a;; ++s) {
      if (seen.insert(s).second) out.push_back(s);
      if (s == b) break;
    }
  }
  if (out.empty()) why = "--seeds: no seed given";
  return out;
}

bool parse_shard(const std::string& text, int& index, int& count, std::string& why) {
  auto env_int = [](const char* name, long& v) {
    const char* s = std::getenv(name);
    if (s == nullptr || *s == '\0') return false;
    char* end = nullptr;
    v = std::strtol(s, &end, 10);
    return end != nullptr && *end == '\0';
  };
  long i = 0, n = 0, lo = 0;
  if (text == "auto") {
    if (env_int("SLURM_ARRAY_TASK_ID", i) && env_int("SLURM_ARRAY_TASK_COUNT", n)) {
      if (env_int("SLURM_ARRAY_TASK_MIN", lo)) i -= lo;
    } else if (env_int("JOB_COMPLETION_INDEX", i) && env_int("MANHOLE_SHARD_COUNT", n)) {
    } else {
      why = "--shard auto: neither SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT nor JOB_COMPLETION_INDEX and MANHOLE_SHARD_COUNT are set";
      return false;
    }
  } else {
    const auto slash = text.find('/');
    std::uint64_t a = 0, b = 0;
    if (slash == std::string::npos || !parse_u64(std::string_view(text).substr(0, slash), a) ||
        !parse_u64(std::string_view(text).substr(slash + 1), b)) {
      why = "--shard: '" + text + "' is not i/n or auto";
      return false;
    }
    i = static_cast<long>(std::min<std::uint64_t>(a, 1u << 30));
    n = static_cast<long>(std::min<std::uint64_t>(b, 1u << 30));
  }
  if (n < 1 || i < 0 || i >= n) {
    why = "--shard: index " + std::to_string(i) + " of " + std::to_string(n) + " shards is out of range (0 <= i < n)";
    return false;
  }
  index = static_cast<int>(i);
  count = static_cast<int>(n);
  return true;
}

bool parse_compartment_range(const std::string& text, int& k_min, int& k_max, std::string& why) {
  const auto dash = text.find('-');
  std::uint64_t a = 0, b = 0;
  const bool ok = dash == std::string::npos ? parse_u64(text, a) && (b = a, true)
                                            : parse_u64(std::string_view(text).substr(0, dash), a) && parse_u64(std::string_view(text).substr(dash + 1), b);
  if (!ok || a > b || a < 4 || b > 30) {
    why = "--generated: '" + text + "' is not K or K_MIN-K_MAX with 4 <= K_MIN <= K_MAX <= 30";
    return false;
  }
  k_min = static_cast<int>(a);
  k_max = static_cast<int>(b);
  return true;
}

void add_reachability(json& report, const std::vector<std::string>& reachable) {
  std::set<std::string> visited;
  if (report.contains("compartments_visited") && report["compartments_visited"].is_array())
    for (const auto& v : report["compartments_visited"])
      if (v.is_string()) visited.insert(v.get<std::string>());
  int seen = 0;
  for (const auto& id : reachable) seen += visited.count(id) ? 1 : 0;
  report["reachable_compartments"] = reachable;
  report["reachable_visited"] = seen;
  report["all_reachable_visited"] = seen == static_cast<int>(reachable.size());
  report["visited_unreachable"] = static_cast<int>(visited.size()) - seen;
}

double clopper_pearson_lower(int successes, int runs) {
  if (runs <= 0 || successes <= 0) return 0.0;
  const boost::math::beta_distribution<double> b(successes, runs - successes + 1);
  return boost::math::quantile(b, 0.025);
}

json campaign_summary(const std::vector<json>& runs) {
  int ok = 0, collisions = 0, with_collision = 0;
  // The safety case (docs/safety.md): monitor violations, true manholes called false, home again.
  int violations = 0, with_violation = 0, false_true = 0, not_failed = 0, home = 0, failed_runs = 0;
  std::vector<json> false_runs, not_home_runs;
  // The manholes flown through: how many, how many were first seen as glimpses (and of those, how many
  // had no true manhole at their place), and the worst estimate against the truth.
  int traversed = 0, traversed_from_glimpse = 0, glimpse_without_truth = 0;
  double worst_error_cm = -1.0;
  json worst_error_at = nullptr;
  double worst = std::numeric_limits<double>::infinity();
  std::vector<double> times;
  std::map<std::string, std::vector<json>> failures;
  std::map<std::string, std::pair<int, int>> per_scenario;
  struct Reach {
    int compartments = 0, visited = 0, runs = 0, runs_all_visited = 0, visited_unreachable = 0;
    void add(const json& r) {
      compartments += static_cast<int>(r["reachable_compartments"].size());
      visited += r.value("reachable_visited", 0);
      ++runs;
      runs_all_visited += r.value("all_reachable_visited", false) ? 1 : 0;
      visited_unreachable += r.value("visited_unreachable", 0);
    }
    json to_json() const {
      return {{"compartments", compartments}, {"visited", visited}, {"runs", runs}, {"runs_all_visited", runs_all_visited},
              {"visited_unreachable", visited_unreachable}};
    }
  };
  Reach reach;
  std::map<std::string, Reach> reach_per_scenario;
  for (const auto& r : runs) {
    if (r.contains("reachable_compartments") && r["reachable_compartments"].is_array()) {
      reach.add(r);
      reach_per_scenario[r.value("scenario", std::string())].add(r);
    }
    const bool complete = r.value("result", std::string()) == "complete";
    const int v = r.value("invariant_violations", 0);
    violations += v;
    with_violation += v > 0 ? 1 : 0;
    if (r.value("result", std::string()) == "failed") {
      ++failed_runs;
    } else {
      ++not_failed;
      if (r.value("home_reached", false)) ++home;
      else not_home_runs.push_back({{"scenario", r.value("scenario", std::string())}, {"seed", r.value("seed", std::uint64_t{0})},
                                    {"result", r.value("result", std::string())}, {"replay", replay_command(r)}});
    }
    if (r.contains("manholes") && r["manholes"].is_array())
      for (const auto& m : r["manholes"])
        if (m.value("status", std::string()) == "false_manhole" && !m.value("truth", std::string()).empty()) {
          ++false_true;
          false_runs.push_back({{"scenario", r.value("scenario", std::string())}, {"seed", r.value("seed", std::uint64_t{0})},
                                {"truth", m.value("truth", std::string())}, {"replay", replay_command(r)}});
        }
    if (r.contains("manholes") && r["manholes"].is_array())
      for (const auto& m : r["manholes"]) {
        if (!m.is_object() || m.value("status", std::string()) != "traversed") continue;
        ++traversed;
        const std::string truth = m.value("truth", std::string());
        if (m.value("from_glimpse", false)) {
          ++traversed_from_glimpse;
          glimpse_without_truth += truth.empty() ? 1 : 0;
        }
        if (m.contains("error_cm") && m["error_cm"].is_number() && m["error_cm"].get<double>() > worst_error_cm) {
          worst_error_cm = m["error_cm"].get<double>();
          worst_error_at = {{"scenario", r.value("scenario", std::string())}, {"seed", r.value("seed", std::uint64_t{0})}, {"truth", truth}};
        }
      }
    ok += complete ? 1 : 0;
    const int c = r.value("collisions", 0);
    collisions += c;
    with_collision += c > 0 ? 1 : 0;
    if (r.contains("min_clearance_m") && r["min_clearance_m"].is_number()) worst = std::min(worst, r["min_clearance_m"].get<double>());
    if (r.contains("sim_time_s") && r["sim_time_s"].is_number()) times.push_back(r["sim_time_s"].get<double>());
    auto& s = per_scenario[r.value("scenario", std::string())];
    ++s.second;
    s.first += complete ? 1 : 0;
    if (!complete) {
      const std::string why = r.value("result", std::string("?")) + ": " + r.value("reason", std::string());
      failures[why].push_back({{"scenario", r.value("scenario", std::string())}, {"seed", r.value("seed", std::uint64_t{0})},
                               {"replay", replay_command(r)}});
    }
  }
  json f = json::object();
  for (auto& [why, list] : failures) f[why] = {{"count", list.size()}, {"runs", list}};
  json sc = json::object();
  for (const auto& [name, s] : per_scenario) {
    sc[name] = {{"runs", s.second}, {"successes", s.first}, {"success_rate", static_cast<double>(s.first) / s.second},
                {"success_rate_ci95_lower", clopper_pearson_lower(s.first, s.second)}};
    if (auto it = reach_per_scenario.find(name); it != reach_per_scenario.end()) sc[name]["reachable"] = it->second.to_json();
  }
  const int n = static_cast<int>(runs.size());
  json t = json::object();
  if (!times.empty()) {
    t["p50"] = geometry::percentile(times, 0.5);
    t["p95"] = geometry::percentile(times, 0.95);
    t["max"] = *std::max_element(times.begin(), times.end());
  }
  json out = {{"runs", n},
          {"successes", ok},
          {"success_rate", n > 0 ? static_cast<double>(ok) / n : 0.0},
          {"success_rate_ci95_lower", clopper_pearson_lower(ok, n)},
          {"collisions", collisions},
          {"runs_with_collision", with_collision},
          {"worst_clearance_m", std::isfinite(worst) ? json(worst) : json(nullptr)},
          {"mission_time_s", t},
          {"scenarios", sc},
          {"failures", f},
          {"safety", {{"invariant_violations", violations}, {"runs_with_violation", with_violation},
                      {"true_manholes_called_false", false_true}, {"false_true_runs", false_runs},
                      {"runs_failed", failed_runs}, {"runs_not_failed", not_failed}, {"home_reached", home},
                      {"home_reached_ci95_lower", clopper_pearson_lower(home, not_failed)}, {"not_home_runs", not_home_runs}}},
          {"traversed", {{"manholes", traversed}, {"from_glimpse", traversed_from_glimpse}, {"from_glimpse_without_truth", glimpse_without_truth},
                         {"worst_error_cm", worst_error_cm >= 0.0 ? json(worst_error_cm) : json(nullptr)}, {"worst_error_at", worst_error_at}}}};
  if (reach.runs > 0) {
    out["reachable"] = reach.to_json();
    out["reachable"]["runs_all_visited_ci95_lower"] = clopper_pearson_lower(reach.runs_all_visited, reach.runs);
  }
  return out;
}

CampaignOutcome run_campaign(const CampaignOptions& o) {
  if (o.scenarios.empty() && o.generated.empty()) return failure(1, "--scenario or --generated: at least one is needed");
  int k_min = 0, k_max = 0;
  if (!o.generated.empty()) {
    std::string why_k;
    if (!parse_compartment_range(o.generated, k_min, k_max, why_k)) return failure(1, why_k);
    if (o.vary) return failure(1, "--generated and --vary: choose one (a generated tank is already a different tank per seed)");
  }
  if (o.out_dir.empty()) return failure(1, "--out is required");
  if (o.jobs < 1 || o.jobs > 256) return failure(1, "--jobs: must be in 1..256");
  if (!(o.drift >= 0.0) || !(o.drift <= 0.5)) return failure(1, "--drift: must be in [0, 0.5]");
  std::string why;
  const auto seeds = parse_seed_list(o.seeds, why);
  if (seeds.empty()) return failure(1, why);
  int shard = 0, shards = 1;
  if (!parse_shard(o.shard, shard, shards, why)) return failure(1, why);
  std::vector<Run> all;
  for (const auto& s : o.scenarios)
    for (auto seed : seeds) all.push_back({s, seed, 0});
  if (!o.generated.empty())
    for (auto seed : seeds) all.push_back({"generated:" + o.generated, seed, sim::generated_compartment_count(seed, k_min, k_max)});
  std::vector<Run> mine;
  for (std::size_t k = 0; k < all.size(); ++k)
    if (static_cast<int>(k % static_cast<std::size_t>(shards)) == shard) mine.push_back(all[k]);

  const fs::path out(o.out_dir);
  std::error_code ec;
  fs::create_directories(out / "runs", ec);
  fs::create_directories(out / "timing", ec);
  fs::create_directories(out / "tmp", ec);
  if (!o.generated.empty()) fs::create_directories(out / "scenarios", ec);
  if (ec) return failure(2, o.out_dir + ": cannot create: " + ec.message());
  // Reachability, to judge "every reachable compartment visited": for a scenario flown as it is (loaded
  // once here; a varied tank is another tank) and for each generated tank (written below).
  std::map<std::string, std::vector<std::string>> reachable_of_scenario;
  if (!o.vary)
    for (const auto& spec : o.scenarios)
      if (auto sc = sim::load_scenario(spec); sc) reachable_of_scenario[spec] = sim::reachable_compartments(sc.value(), kRobotRadiusM);
  std::vector<std::vector<std::string>> reachable_of_run(mine.size());
  const std::string exe = o.manhole_binary.empty() ? self_exe() : o.manhole_binary;

  const auto t0 = std::chrono::steady_clock::now();
  std::map<pid_t, std::size_t> running;
  std::size_t next = 0, done = 0, failed = 0;
  std::vector<double> wall(mine.size(), 0.0);
  std::vector<std::chrono::steady_clock::time_point> started(mine.size());
  auto progress = [&]() {
    if (!o.progress) return;
    const int width = 30;
    const auto filled = mine.empty() ? width : static_cast<int>(width * done / mine.size());
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double eta = done > 0 ? el / static_cast<double>(done) * static_cast<double>(mine.size() - done) : 0.0;
    std::fprintf(stderr, "\rcampaign [%s%s] %zu/%zu runs, %zu not complete, %.0f s, ETA %.0f s ", std::string(static_cast<std::size_t>(filled), '#').c_str(),
                 std::string(static_cast<std::size_t>(width - filled), ' ').c_str(), done, mine.size(), failed, el, eta);
  };
  auto finish = [&](std::size_t k, int status) -> std::string {
    const auto& r = mine[k];
    const std::string name = run_name(r.scenario, r.seed);
    const fs::path tmp_report = out / "tmp" / (name + ".json"), tmp_err = out / "tmp" / (name + ".err");
    json report;
    std::string why_read;
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0) report = read_json(tmp_report, why_read);
    if (report.is_null() || !report.is_object()) {
      std::string err_line;
      std::ifstream ef(tmp_err);
      std::getline(ef, err_line);
      report = {{"scenario", r.scenario}, {"seed", r.seed}, {"vary", o.vary}, {"drift", o.drift}, {"result", "failed"},
                {"reason", "manhole mission " + (WIFEXITED(status) ? "exited " + std::to_string(WEXITSTATUS(status)) : std::string("was killed")) +
                               (err_line.empty() ? "" : ": " + err_line) + (why_read.empty() ? "" : " (" + why_read + ")")}};
    }
    if (r.compartments > 0) {
      report["scenario"] = r.scenario;  // not the file's path: the same in every shard's output
      report["generated"] = {{"seed", r.seed}, {"compartments", r.compartments}, {"file", "scenarios/" + name + ".yaml"}};
      add_reachability(report, reachable_of_run[k]);
    } else if (auto it = reachable_of_scenario.find(r.scenario); it != reachable_of_scenario.end()) {
      add_reachability(report, it->second);
    }
    json timing = {{"scenario", r.scenario}, {"seed", r.seed}, {"campaign_wall_s", wall[k]}};
    for (const char* key : kWallClock) {
      if (report.contains(key)) {
        timing[key] = report[key];
        report.erase(key);
      }
    }
    if (report.value("result", std::string()) != "complete") ++failed;
    if (!write_text(out / "runs" / (name + ".json"), json_text(report))) return (out / "runs" / (name + ".json")).string() + ": cannot write";
    if (!write_text(out / "timing" / (name + ".json"), json_text(timing))) return "timing: cannot write";
    fs::remove(tmp_report, ec);
    fs::remove(tmp_err, ec);
    return {};
  };
  while (next < mine.size() || !running.empty()) {
    while (next < mine.size() && static_cast<int>(running.size()) < o.jobs) {
      const auto& r = mine[next];
      const std::string name = run_name(r.scenario, r.seed);
      std::string scenario = r.scenario;
      if (r.compartments > 0) {
        sim::TankGeneratorConfig g;
        g.seed = r.seed;
        g.compartments = r.compartments;
        const auto yaml = sim::generate_tank_yaml(g);
        const auto tank = sim::generate_tank(g);
        if (!yaml || !tank) return failure(2, yaml ? tank.message : yaml.message);
        const fs::path file = out / "scenarios" / (name + ".yaml");
        if (!write_text(file, yaml.value())) return failure(2, file.string() + ": cannot write");
        reachable_of_run[next] = sim::reachable_compartments(tank.value(), kRobotRadiusM);
        scenario = file.string();
      }
      started[next] = std::chrono::steady_clock::now();
      const pid_t pid = start_mission(o, exe, r, scenario, out / "tmp" / (name + ".json"), out / "tmp" / (name + ".err"));
      if (pid < 0) return failure(2, exe + ": cannot start a mission process");
      running[pid] = next++;
    }
    int status = 0;
    const pid_t pid = waitpid(-1, &status, 0);
    if (pid < 0) break;
    auto it = running.find(pid);
    if (it == running.end()) continue;
    const std::size_t k = it->second;
    running.erase(it);
    wall[k] = std::chrono::duration<double>(std::chrono::steady_clock::now() - started[k]).count();
    if (auto e = finish(k, status); !e.empty()) return failure(2, e);
    ++done;
    progress();
  }
  if (o.progress) std::fprintf(stderr, "\n");
  fs::remove(out / "tmp", ec);

  // The summary of this output's runs (all of them for an unsharded campaign; merge the shards otherwise).
  std::vector<json> runs;
  for (const auto& r : mine) {
    std::string w;
    runs.push_back(read_json(out / "runs" / (run_name(r.scenario, r.seed) + ".json"), w));
  }
  sort_runs(runs);
  const json summary = campaign_summary(runs);
  if (!write_text(out / "summary.json", json_text(summary))) return failure(2, (out / "summary.json").string() + ": cannot write");
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const json timing = {{"wall_s", total}, {"jobs", o.jobs}, {"shard", std::to_string(shard) + "/" + std::to_string(shards)},
                       {"runs", mine.size()}, {"mean_run_wall_s", mine.empty() ? 0.0 : [&] { double s = 0; for (double w : wall) s += w; return s / static_cast<double>(wall.size()); }()}};
  write_text(out / "timing.json", json_text(timing));
  std::ostringstream os;
  os << std::fixed << std::setprecision(3) << "campaign: " << summary["successes"].get<int>() << " of " << summary["runs"].get<int>()
     << " complete (95 % lower bound " << summary["success_rate_ci95_lower"].get<double>() << "), " << summary["collisions"].get<int>()
     << " collisions, shard " << shard << "/" << shards << ", " << std::setprecision(1) << total << " s -> " << (out / "summary.json").string();
  CampaignOutcome r;
  r.exit_code = 0;
  r.summary = os.str();
  return r;
}

CampaignOutcome merge_campaigns(const std::vector<std::string>& inputs, const std::string& out_dir) {
  if (inputs.empty()) return failure(1, "campaign merge: no input directory");
  if (out_dir.empty()) return failure(1, "campaign merge: --out is required");
  std::map<std::string, std::pair<json, std::string>> runs;  // name → report, its text
  for (const auto& in : inputs) {
    const fs::path dir = fs::path(in) / "runs";
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) return failure(1, "campaign merge: " + in + " has no runs/ directory");
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(dir, ec))
      if (e.path().extension() == ".json") files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const auto& f : files) {
      std::string why;
      json j = read_json(f, why);
      if (j.is_discarded() || !j.is_object()) return failure(1, "campaign merge: " + f.string() + ": " + why);
      const std::string text = json_text(j);
      const std::string name = f.filename().string();
      auto [it, fresh] = runs.emplace(name, std::make_pair(j, text));
      if (!fresh && it->second.second != text) return failure(1, "campaign merge: " + name + " differs between inputs");
    }
  }
  const fs::path out(out_dir);
  std::error_code ec;
  fs::create_directories(out / "runs", ec);
  if (ec) return failure(2, out_dir + ": cannot create: " + ec.message());
  std::vector<json> list;
  for (const auto& [name, v] : runs) {
    if (!write_text(out / "runs" / name, v.second)) return failure(2, (out / "runs" / name).string() + ": cannot write");
    list.push_back(v.first);
  }
  sort_runs(list);
  const json summary = campaign_summary(list);
  if (!write_text(out / "summary.json", json_text(summary))) return failure(2, "summary.json: cannot write");
  CampaignOutcome r;
  r.exit_code = 0;
  r.summary = "campaign merge: " + std::to_string(list.size()) + " runs from " + std::to_string(inputs.size()) + " outputs -> " +
              (out / "summary.json").string();
  return r;
}

}  // namespace manhole::apps
