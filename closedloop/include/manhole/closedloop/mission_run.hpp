// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// The whole mission in closed loop (simulation only): the simulated LiDAR at 10 Hz on the vehicle →
/// mission::Mission (map, exploration, detection, alignment, re-detection, traversal) → the vehicle,
/// until the mission lands or the time limit; judged against the scenario's truth.

#include <manhole/closedloop/explore.hpp>
#include <manhole/closedloop/export.hpp>
#include <manhole/mission/mission.hpp>
#include <manhole/sensor/pinhole.hpp>
#include <manhole/sim/surface_distance.hpp>

#include <map>
#include <span>
#include <string>
#include <vector>

namespace manhole::closedloop {

struct MANHOLE_CLOSEDLOOP_EXPORT MissionRunConfig {
  std::uint64_t seed = 1;
  double drift_fraction = 0.0;         ///< As ExploreConfig.
  double time_limit_s = 1800.0;        ///< Simulated [s].
  double control_period_s = 0.02;
  int control_steps_per_frame = 5;     ///< 10 Hz frames.
  int cage_struts = 4;
  mission::MissionConfig mission;      ///< Map bounds are set to the world's envelope + 0.5 m.
  /// The robot also carries two small depth cameras, one looking straight up and one straight down
  /// (`camera` intrinsics, the LiDAR's range noise), whose frames go into the map only
  /// (mission::StepInput::map_frames). A level OS0's beams reach ±45°: the column over a deck manhole
  /// is never seen by it from below (docs/safety.md), so without them the mission refuses every deck
  /// manhole `blocked: beyond not observed`. Off: the paper's robot, LiDAR only.
  bool depth_cameras = true;
  /// The depth cameras: 64 x 48 px, 70° x 55° field of view (ranges along the ray).
  sensor::PinholeIntrinsics camera{64, 48, 45.7, 46.1, 31.5, 23.5, true};
  VehicleConfig vehicle;
  sim::SensorConfig sensor;            ///< Its seed is replaced by `seed`.
  [[nodiscard]] std::string validate() const;
};

/// A manhole of the mission with its truth.
struct MANHOLE_CLOSEDLOOP_EXPORT MissionManholeReport {
  mission::MissionManhole manhole;
  std::string truth_id;        ///< Nearest true opening within 0.5 m ("" when none: a false detection).
  double error_cm = 0.0;       ///< Centre error against the truth's plate centre [cm].
  double angle_error_deg = 0.0;  ///< Normal error, modulo the flip [deg].
};

struct MANHOLE_CLOSEDLOOP_EXPORT MissionReport {
  std::string result;          ///< "complete", "incomplete" or "failed".
  std::string reason;
  /// The safety monitor (docs/safety.md): each new commanded path re-checked at the moment it was
  /// commanded against the mission's own map (SAF-001, robot radius without margin, the current
  /// target's plate exempt only while traversing it). A violation ends the run `failed`.
  int invariant_violations = 0;
  std::vector<std::string> violations;     ///< One line each: time, phase, the check's reason.
  std::size_t refused_paths = 0;           ///< Paths the mission itself refused before commanding them.
  /// Landed within mission.home_tolerance_m of the start (true distance; false when it landed elsewhere,
  /// did not land, or return_home is off).
  bool home_reached = false;
  double home_distance_m = 0.0;            ///< True distance from the start where the run ended [m].
  std::vector<std::string> compartments_visited;  ///< Truth ids, in the order first entered.
  std::vector<MissionManholeReport> manholes;
  std::vector<mission::Transition> transitions;
  int collisions = 0;
  double min_clearance_m = 0.0;
  double path_length_m = 0.0;
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
  std::map<std::string, double> phase_time_s;   ///< Simulated time per phase.
  std::vector<double> step_ms, simulate_ms;     ///< Mission step (map, detection, planning) and simulation per frame.
  Eigen::Vector3d final_drift_m = Eigen::Vector3d::Zero();
};

struct MANHOLE_CLOSEDLOOP_EXPORT MissionOutput {
  MissionReport report;
  std::vector<TrajectoryRow> trajectory;   ///< phase ∈ explore, align, verify, traverse, land.
  mission::Mission mission;                ///< At the end: its map, tracker, transitions.
};

/// The smallest true clearance of a robot sphere of `radius_m` swept along the polyline `path_m`: the
/// surface distance of its centre less the radius, by sphere tracing (steps of the clearance just
/// measured, at least 5 mm), stopping at the first point below 0 [m]. `where_m` gets that point (or the
/// nearest one). The closed loop's truth monitor (SAF-001): a commanded path, moved back by the drift,
/// must not meet the structure. +inf for fewer than two points.
[[nodiscard]] MANHOLE_CLOSEDLOOP_EXPORT double true_path_clearance(const sim::SurfaceDistance& distance, std::span<const Eigen::Vector3d> path_m,
                                                                   double radius_m, Eigen::Vector3d* where_m = nullptr);

[[nodiscard]] MANHOLE_CLOSEDLOOP_EXPORT Result<MissionOutput> run_mission(std::shared_ptr<const sim::World> world,
                                                std::shared_ptr<const sensor::SensorGeometry> geometry,
                                                const MissionRunConfig& config, const Progress& progress = {});

}  // namespace manhole::closedloop
