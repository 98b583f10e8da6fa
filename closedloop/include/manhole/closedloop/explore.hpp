// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// The closed-loop exploration of one compartment in simulation: the simulated LiDAR at 10 Hz on the
/// vehicle → the volumetric map → the exploration planner → the vehicle → the next frame, until the
/// planner declares the compartment explored (or a time limit). The detector and the tracker run on
/// every frame; manholes seen at least twice become keep-out rectangles for the planner, so the
/// exploration never passes one. This is the only code that joins sim/ with planning/ and detection/.

#include <manhole/closedloop/export.hpp>
#include <manhole/closedloop/vehicle.hpp>
#include <manhole/detection/detector.hpp>
#include <manhole/detection/tracker.hpp>
#include <manhole/geometry/status.hpp>
#include <manhole/planning/exploration_planner.hpp>
#include <manhole/planning/volumetric_map.hpp>
#include <manhole/sensor/sensor_geometry.hpp>
#include <manhole/sim/sensor_config.hpp>
#include <manhole/sim/world.hpp>

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace manhole::closedloop {

enum class Status {
  ok,
  invalid_config,    ///< A config member is out of range (named).
  invalid_argument,  ///< No world or geometry, or a start the robot does not fit in (inside a wall).
  sim_error,         ///< The simulator refused a frame (its message).
};
[[nodiscard]] MANHOLE_CLOSEDLOOP_EXPORT std::string_view to_string(Status status) noexcept;
template <class T>
using Result = geometry::Result<T, Status>;

/// Everything the loop owns: clock, seeds, vehicle, sensor model.
struct MANHOLE_CLOSEDLOOP_EXPORT ExploreConfig {
  std::uint64_t seed = 1;            ///< Seeds the planner, the range noise and the drift.
  /// SLAM drift: the estimate moves away from the truth by this fraction of the distance flown, in a
  /// direction that wanders (random walk of 0.3 rad per √m); 0 = perfect localisation.
  double drift_fraction = 0.0;
  double time_limit_s = 900.0;       ///< Simulated time after which the run stops as `time_limit` [s].
  double control_period_s = 0.02;    ///< Vehicle and follower step (50 Hz) [s].
  int control_steps_per_frame = 5;   ///< LiDAR frames at 1 / (5 · 0.02 s) = 10 Hz.
  /// The robot stands in this sphere at take-off: marked free (its sensor cannot see within 0.3 m) [m].
  double start_free_radius_m = 0.5;
  /// Consecutive `explored` planner answers (with new frames between them) that end the run: one
  /// iteration's random graph can miss a small frontier.
  int completion_rounds = 2;
  /// Hover this long after a planner failure (frames keep coming) before the next iteration [s].
  double hover_after_failure_s = 0.5;
  int max_consecutive_failures = 40;  ///< Then the run ends as `failed`.
  int keep_out_min_detections = 2;    ///< Tracker sets with this many members become keep-outs.
  int cage_struts = 4;                ///< Ray-cast cage around the sensor (0 = none): the robot's own occlusion.
  bool detect = true;                 ///< Run the detector and tracker on every frame.
  planning::MapConfig map;            ///< Bounds are replaced by the world's envelope + 0.5 m.
  planning::PlannerConfig planner;    ///< robot_radius_m is set from the vehicle.
  VehicleConfig vehicle;
  sim::SensorConfig sensor;           ///< Its seed is replaced by `seed`.
  detection::DetectorConfig detector;
  /// Empty when valid; otherwise names the member (the sub-configs' own messages included).
  [[nodiscard]] std::string validate() const;
};

/// One control step of the true trajectory.
struct MANHOLE_CLOSEDLOOP_EXPORT TrajectoryRow {
  double t_s = 0.0;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  ///< True position, world [m].
  double yaw_rad = 0.0;
  std::string phase = "explore";
};

/// A manhole the tracker confirmed, with its error against the truth.
struct MANHOLE_CLOSEDLOOP_EXPORT ConfirmedManhole {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();
  std::size_t detections = 0;
  std::string truth_id;        ///< Nearest true opening ("" if none within 0.5 m).
  double error_m = 0.0;        ///< Distance to its rim centre as seen from the start compartment [m].
};

/// Wall-area coverage of one compartment.
struct MANHOLE_CLOSEDLOOP_EXPORT Coverage {
  std::size_t samples = 0;     ///< Points on the compartment's inner wall surfaces (5 cm grid).
  std::size_t covered = 0;     ///< Those with an occupied voxel at or just either side of them.
  double fraction = 0.0;
  /// Per face, by the inward normal: walls facing +x, −x, +y, −y, the floor (facing +z), the ceiling.
  std::array<double, 6> face_fraction{};
};

struct MANHOLE_CLOSEDLOOP_EXPORT ExploreReport {
  std::string result;          ///< "explored", "time_limit" or "failed".
  std::string reason;          ///< The last decision, in words.
  std::string start_compartment;
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;    ///< Measured (reported only).
  double path_length_m = 0.0;  ///< True distance flown.
  int planner_iterations = 0;
  int planner_failures = 0;
  int frames = 0;
  double explored_volume_m3 = 0.0;     ///< Known (free + occupied) volume of the whole map.
  double compartment_known_fraction = 0.0;  ///< Known share of the start compartment's voxels.
  double min_clearance_m = 0.0;        ///< Closest approach of the robot's centre to any true surface, minus its radius [m].
  int collisions = 0;                  ///< Times the robot sphere went from clear to touching a surface.
  bool left_start_compartment = false; ///< The true position was ever in another compartment.
  Eigen::Vector3d final_drift_m = Eigen::Vector3d::Zero();
  Coverage wall_coverage;
  std::vector<double> integrate_ms, plan_ms, simulate_ms, detect_ms;  ///< Per frame / per iteration.
  std::vector<double> plan_graph_ms, plan_gain_ms;  ///< The planner's graph building and gain evaluation, per iteration.
  std::vector<double> plan_vertices;                ///< Graph size per iteration.
  std::vector<std::string> decisions;  ///< Every planner outcome and phase change, timestamped.
  std::vector<ConfirmedManhole> manholes;
};

struct MANHOLE_CLOSEDLOOP_EXPORT ExploreOutput {
  ExploreReport report;
  std::vector<TrajectoryRow> trajectory;
  planning::VolumetricMap map;
};

/// Called about once per simulated second: (sim time, planner iterations, known volume).
using Progress = std::function<void(double t_s, int iterations, double known_m3)>;

/// Flies one exploration of the start compartment. Errors: invalid_config, invalid_argument (null
/// world or geometry; a start where the robot sphere meets a surface), sim_error.
[[nodiscard]] MANHOLE_CLOSEDLOOP_EXPORT Result<ExploreOutput> run_exploration(std::shared_ptr<const sim::World> world,
                                                    std::shared_ptr<const sensor::SensorGeometry> geometry,
                                                    const ExploreConfig& config, const Progress& progress = {});

/// Coverage of compartment `id`'s wall surfaces by occupied voxels (samples every `spacing_m`).
[[nodiscard]] MANHOLE_CLOSEDLOOP_EXPORT Coverage wall_coverage(const planning::VolumetricMap& map, const sim::World& world, const std::string& id,
                                     double spacing_m = 0.05);

}  // namespace manhole::closedloop
