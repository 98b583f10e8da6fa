// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Ouster recordings on the command line: `manhole convert` (recorded frames → organized PCD / range PNG)
// and `manhole replay` (a recording through the detector and tracker, one core, a latency report).

#include "command_outcome.hpp"

#include <manhole/io/ouster_pcap.hpp>
#include <manhole/sensor/ouster.hpp>

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace manhole::apps {

/// Frame `index` (0-based) of a recording, read with bounded memory. exit code 2 for files that cannot
/// be read, 1 for bad input (no such frame says how many the recording has).
struct RecordedFrame {
  int exit_code = 1;
  std::string message;
  io::OusterScan scan;
  sensor::OusterMetadata metadata;
};
[[nodiscard]] RecordedFrame read_recorded_frame(const std::string& pcap_path, const std::string& sensor_path, int index);

struct ConvertOptions {
  std::string pcap_path;       ///< Ouster pcap recording.
  std::string sensor_path;     ///< Its metadata JSON.
  int frame = 0;               ///< The frame to write (0-based), unless `all`.
  bool all = false;            ///< Every frame: out_path's stem + "-NNNNNN" + extension.
  std::string out_path;        ///< Organized PCD (binary, with the `range` field [m]).
  std::string range_png_path;  ///< Also the 16-bit range image [mm] (with `all`: numbered the same way).
};

[[nodiscard]] CommandOutcome run_convert(const ConvertOptions& o);

struct ReplayOptions {
  std::string pcap_path;
  std::string sensor_path;
  std::string config_path;    ///< Detector YAML; empty = defaults.
  std::string report_path;    ///< latency.json.
  double rate_hz = 10.0;      ///< Frames are released at this rate (as the sensor sends them); 0 = as fast as possible.
  bool track = false;         ///< Also associate the detections over time (detection::Tracker).
  int passes = 1;             ///< Times through the recording (short recordings: more samples).
  int cpu = -1;               ///< Pin to this CPU; -1 = the first CPU the process may run on.
  bool progress = true;       ///< A progress line on stderr.
};

/// The platform facts a latency report carries: CPU model, core count, build type, library version.
[[nodiscard]] nlohmann::json platform_json();

[[nodiscard]] CommandOutcome run_replay(const ReplayOptions& o);

}  // namespace manhole::apps
