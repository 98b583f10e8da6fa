// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// `manhole ablation`: the paper's ablation studies (Section V-A) on simulated frames, reproducible and
// quantitative. Study 1 (viewing angle): detection rate over azimuth x elevation x distance relative to a
// manhole. Study 2 (occlusion): the robot, with its cage, on a grid of positions in front of the manhole
// and turned through 360 degrees of yaw. Every frame's seed is a function of (seed, cell, frame) only, so
// the results do not depend on the number of jobs. See docs/ablation.md.

#include <manhole/detection/detector.hpp>
#include <manhole/sensor/sensor_geometry.hpp>
#include <manhole/sim/sensor_config.hpp>
#include <manhole/sim/world.hpp>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace manhole::apps {

/// What both studies need: the world, the manhole, the sensor and the detector.
struct AblationSetup {
  std::string scenario = "builtin:single-manhole";  ///< builtin:NAME or a scenario file.
  std::string manhole_id;                           ///< Empty = the scenario's first manhole.
  std::string sensor_path;                          ///< Ouster metadata; empty = the default (see ablation.cpp).
  int columns = 1024;                               ///< 512, 1024 or 2048.
  std::string detector_config_path;                 ///< Detector YAML; empty = defaults.
  double noise_sigma_m = 0.015;                     ///< Range noise [m] (uniform model).
  sim::SensorModel sensor_model = sim::SensorModel::uniform;  ///< uniform (σ = noise_sigma_m) or calibrated.
  std::uint64_t seed = 1;                           ///< Base seed of every frame's noise.
  int frames = 20;                                  ///< Seeded noisy frames per cell or pose.
  int jobs = 0;                                     ///< Worker threads; 0 = every core.
  bool progress = true;                             ///< Progress bar on stderr.
  double match_radius_m = 0.25;                     ///< A detection within this of the truth counts [m].
};

/// One cell of the viewing-angle study.
struct ViewingCell {
  double azimuth_deg = 0.0;     ///< Viewing direction from the manhole normal, about its height axis [deg].
  double elevation_deg = 0.0;   ///< Towards its height axis [deg].
  double distance_m = 0.0;      ///< Sensor to manhole centre [m].
  int frames = 0;               ///< Frames simulated (0: the viewpoint is outside the compartment).
  int detected = 0;             ///< Frames in which the manhole was detected.
  double mean_position_error_m = 0.0;   ///< Over detected frames (NaN when none).
  double mean_normal_error_deg = 0.0;   ///< Over detected frames (NaN when none).
  double rate() const { return frames > 0 ? static_cast<double>(detected) / frames : 0.0; }
};

struct ViewingAngleOptions {
  double azimuth_min_deg = -70.0, azimuth_max_deg = 0.0, azimuth_step_deg = 10.0;
  double elevation_min_deg = 0.0, elevation_max_deg = 40.0, elevation_step_deg = 10.0;
  double distance_min_m = 0.5, distance_max_m = 5.0, distance_step_m = 0.5;
  bool aim_sensor = true;  ///< Pitch the sensor to point at the manhole (hand-held, as the paper's study 1);
                           ///< false: level, as mounted on the robot.
};

/// One pose of the occlusion study.
struct OcclusionPose {
  double distance_m = 0.0;    ///< In front of the manhole, along its normal [m].
  double lateral_m = 0.0;     ///< Along its width axis [m].
  double yaw_deg = 0.0;       ///< Robot heading relative to facing the manhole [deg] (0 = facing it).
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  ///< World [m].
  int frames = 0;
  int detected = 0;
  double mean_position_error_m = 0.0;
  double mean_normal_error_deg = 0.0;
};

struct OcclusionOptions {
  double distance_min_m = 0.5, distance_max_m = 3.0, distance_step_m = 0.5;
  double lateral_max_m = 1.0, lateral_step_m = 0.5;   ///< Offsets −max .. +max.
  double yaw_step_deg = 15.0;
  int cage_struts = 4;                ///< The robot's cage (sim::cage_frame_model); 0 = none.
  double cage_radius_m = 0.25;
  double cage_strut_radius_m = 0.012;
  std::string mask_path;              ///< Or an occlusion mask PNG (also given to the detector).
};

/// A range of robot yaw in which the occlusion study loses the manhole [deg]: counter-clockwise from
/// from_deg to to_deg. Merged sectors have from_deg in [0, 360) and to_deg in (0, 360]; a sector that
/// crosses 0° has to_deg < from_deg (345 -> 15 is 30° wide). width_deg is the angle covered (360 = all).
struct YawSector {
  double from_deg = 0.0;
  double to_deg = 0.0;
  double width_deg = 0.0;
};

/// Joins lost yaw sectors that touch or overlap on the circle, including across 0°/360° (the sector of
/// yaw 350 and that of yaw 0 are one). Input: [from_deg, to_deg] with to_deg > from_deg, any turn
/// (-5 .. 5 is 355 -> 5); the output is sorted by from_deg.
std::vector<YawSector> merge_yaw_sectors(const std::vector<YawSector>& lost);

struct AblationOutcome {
  bool ok = false;
  int exit_code = 1;
  std::string message;             ///< Why not, one line.
  std::vector<std::string> files;  ///< What was written.
  std::string summary;             ///< One line for stdout.
};

/// Study 1: writes viewing_angle.csv, viewing_angle_heatmap.png and summary.json into out_dir.
AblationOutcome run_viewing_angle_study(const AblationSetup& setup, const ViewingAngleOptions& options,
                                        const std::string& out_dir, std::vector<ViewingCell>* cells = nullptr);

/// Study 2: writes occlusion.csv, occlusion_topdown.png, occlusion_range_*.png and summary.json.
AblationOutcome run_occlusion_study(const AblationSetup& setup, const OcclusionOptions& options,
                                    const std::string& out_dir, std::vector<OcclusionPose>* poses = nullptr);

}  // namespace manhole::apps
