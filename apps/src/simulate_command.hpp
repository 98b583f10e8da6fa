// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// `manhole simulate`: one simulated Ouster frame in a ballast-tank scenario, written as an organized PCD
// (sensor-frame points, pose in VIEWPOINT) and optionally a 16-bit range PNG.

#include <manhole/geometry/status.hpp>

#include <Eigen/Geometry>

#include <cstdint>
#include <string>

namespace manhole::apps {

struct SimulateOptions {
  std::string scenario = "builtin:straight";  ///< builtin:NAME or a scenario YAML file.
  /// "x,y,z,roll,pitch,yaw": position [m] and roll-pitch-yaw about the fixed world x, y, z axes [deg]
  /// (R = Rz(yaw)·Ry(pitch)·Rx(roll)); empty = the scenario's start, level, facing +x.
  std::string pose;
  std::string sensor_path;          ///< Ouster metadata JSON; empty = the built-in nominal OS0-64.
  int columns = 0;                  ///< 512, 1024 or 2048; 0 = the sensor's own (1024 for the nominal one).
  std::uint64_t seed = 1;           ///< Noise and dropout seed.
  double noise_sigma_m = 0.015;     ///< Range noise σ [m].
  double dropout_probability = 0.0; ///< Random dropouts, in [0, 1].
  std::string mask_path;            ///< Occlusion mask PNG (H x W, non-zero = occluded); empty = none.
  int cage_struts = 0;              ///< Ray-cast a cage of this many vertical struts (sim::cage_frame_model); 0 = none.
  double cage_radius_m = 0.25;      ///< Radius of the circle the cage struts stand on, around the sensor [m].
  double cage_strut_radius_m = 0.006;  ///< Radius of one strut [m].
  std::string backend = "automatic";///< automatic, cgal or embree.
  int threads = 0;                  ///< Ray-casting threads; 0 = all cores.
  std::string out_path;             ///< Organized PCD to write (binary).
  std::string range_png_path;       ///< 16-bit range PNG [mm] to write; empty = none.
  std::string pcap_out_path;        ///< Also an Ouster pcap recording of the frames (needs sensor_path); empty = none.
  std::string pcap_profile;         ///< Its packet profile; empty = the metadata's. Another one also writes
                                    ///< the metadata with that profile beside it (pcap_out_path + ".json").
  int pcap_frames = 1;              ///< Frames in the recording (seeds seed, seed + 1, ...; 0.1 s apart).
};

struct SimulateOutcome {
  bool ok = false;
  int exit_code = 1;     ///< 0 ok, 1 bad input or simulation error, 2 a file that cannot be read or written.
  std::string message;   ///< Why not, one line.
  std::string summary;   ///< One line for stdout on success.
};

/// Parses "x,y,z,roll,pitch,yaw" (metres, degrees) into a pose; the message names the problem.
[[nodiscard]] geometry::Result<Eigen::Isometry3d> parse_pose_xyz_rpy_deg(const std::string& text);

/// Loads the scenario and sensor, simulates one frame, writes the files.
[[nodiscard]] SimulateOutcome run_simulate(const SimulateOptions& options);

}  // namespace manhole::apps
