// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// `manhole mission`: the whole mission (explore, align, re-detect, traverse, land) in closed loop.
#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>

namespace manhole::apps {

struct MissionOptions {
  std::string scenario = "builtin:straight";
  std::uint64_t seed = 1;
  std::string sensor_path;     ///< Empty = the real calibration if found, else the nominal OS0-64.
  double drift = 0.0;
  double max_sim_time_s = 1800.0;
  std::string manhole_sizes;   ///< "WxH,WxH" [m]; empty = the detector's default catalogue.
  bool vary = false;           ///< Fly sim::vary_scenario(scenario, seed) instead of the scenario itself.
  bool vary_stiffeners = true; ///< With `vary`: draw stiffener layouts (VaryConfig::draw_stiffeners).
  double flight_time_s = 0.0;  ///< MissionConfig::flight_time_s (0: no budget) [s].
  bool land_in_place = false;  ///< MissionConfig::return_home off: the paper's ending.
  bool depth_cameras = true;   ///< MissionRunConfig::depth_cameras.
  double map_resolution_m = 0.0;  ///< MapConfig::resolution_m (0: the default, 0.2 m).
  std::string report_path, trajectory_path, map_png_path, map_bt_path;
  bool progress = true;
};

struct MissionOutcome {
  int exit_code = 1;
  std::string message;
  std::string summary;
  nlohmann::json report;
};

[[nodiscard]] MissionOutcome run_mission_command(const MissionOptions& options);

}  // namespace manhole::apps
