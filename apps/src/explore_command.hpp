// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
#include <optional>
// `manhole explore`: the closed-loop exploration of a scenario's start compartment (closedloop/), with
// its report (JSON), true trajectory (CSV) and the map (.bt, PLY, top-down PNG).
#include <manhole/closedloop/explore.hpp>

#include <nlohmann/json.hpp>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace manhole::apps {

struct ExploreOptions {
  std::string scenario = "builtin:single-manhole";  ///< builtin:NAME or a scenario YAML file.
  std::uint64_t seed = 1;                            ///< Planner, range noise and drift seed.
  std::string sensor_path;   ///< Ouster metadata; empty = default_sensor_path() (data_files.hpp), else nominal OS0-64.
  double drift = 0.0;        ///< SLAM drift as a fraction of the distance flown (0.01 = 1 %).
  double time_limit_s = 900.0;  ///< Simulated seconds.
  std::string report_path;   ///< r.json (required).
  std::string trajectory_path;  ///< t.csv.
  std::string map_bt_path, map_ply_path, map_png_path;
  bool vary = false;         ///< Explore sim::vary_scenario(scenario, seed) instead of the scenario itself.
  bool vary_stiffeners = true;  ///< With `vary`: draw stiffener layouts (VaryConfig::draw_stiffeners).
  bool progress = true;      ///< A progress line on stderr.
};

struct ExploreOutcome {
  int exit_code = 1;        ///< 0 run finished (whatever its result), 1 bad input, 2 unreadable/unwritable file.
  std::string message;      ///< Why not, one line.
  std::string summary;      ///< One line for stdout.
  nlohmann::json report;    ///< What was written to the report.
};

/// The report JSON of a run (docs/planning.md lists the fields).
[[nodiscard]] nlohmann::json explore_report_json(const closedloop::ExploreReport& report, const std::string& scenario,
                                                 const std::string& sensor, std::uint64_t seed, double drift);

[[nodiscard]] ExploreOutcome run_explore(const ExploreOptions& options);

/// What a closed-loop command needs: the world and the sensor's rays, or why not.
struct FlightSetup {
  int exit_code = 1;        ///< 0 when loaded; 1 bad input; 2 an unreadable file.
  std::string message;
  std::shared_ptr<const sim::World> world;
  std::shared_ptr<const sensor::SensorGeometry> geometry;
  std::string sensor_name;  ///< The metadata file, or "builtin:nominal-os0-64".
  nlohmann::json variation; ///< With a vary seed: what sim::vary_scenario drew (null otherwise).
};
/// Checks --report and --drift, loads the scenario and the sensor (empty path: the real calibration
/// beside the source tree if present, else the nominal OS0-64). Messages name the option.
/// With `vary_seed`, the world is sim::vary_scenario(scenario, *vary_seed) (docs/verification.md), with
/// stiffener layouts drawn unless `vary_stiffeners` is false.
[[nodiscard]] FlightSetup load_flight_setup(const std::string& report_path, double drift, const std::string& scenario,
                                            const std::string& sensor_path,
                                            std::optional<std::uint64_t> vary_seed = std::nullopt, bool vary_stiffeners = true);

/// Writes the report JSON and, when `trajectory_path` is set, the true trajectory CSV
/// (t,x,y,z,yaw,phase, 9 significant digits). Empty when written; otherwise "cannot write PATH".
[[nodiscard]] std::string write_report_and_trajectory(const std::string& report_path, const nlohmann::json& report,
                                                      const std::string& trajectory_path,
                                                      const std::vector<closedloop::TrajectoryRow>& trajectory);

}  // namespace manhole::apps
