// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// `manhole detect`: Algorithm 1 on one organized PCD frame, the detections and every candidate as JSON,
// optionally the overlay PNG; --repeat N times the same frame for latency statistics.

#include <manhole/detection/detector.hpp>
#include <manhole/io/pcd.hpp>
#include <manhole/sensor/frame.hpp>

#include <nlohmann/json.hpp>

#include <memory>
#include <string>
#include <vector>

namespace manhole::apps {

struct DetectOptions {
  std::string cloud_path;     ///< Organized PCD (HEIGHT > 1), sensor-frame points, pose in VIEWPOINT.
  std::string pcap_path;      ///< Or an Ouster pcap recording (with sensor_path its metadata).
  int pcap_frame = 0;         ///< The recording's frame to detect in (0-based).
  std::string sensor_path;    ///< Ouster metadata JSON giving the rays; empty = the cloud alone (range = |xyz|).
  std::string config_path;    ///< Detector YAML (keys: DetectorConfig's members); empty = the defaults.
  std::string mask_path;      ///< Occlusion mask PNG of the frame's size, non-zero = the robot; empty = none.
  std::string json_path;      ///< Output JSON.
  std::string overlay_path;   ///< Output overlay PNG; empty = none.
  int repeat = 1;             ///< Runs of the detector on the frame (one Detector), for latency statistics; >= 1.
  int threads = 0;            ///< OpenCV's threads (cv::setNumThreads) for Canny's parallel body: 0 = OpenCV's
                              ///< default (every core), 1 = one core as flight software pins it; 1-256.
  bool print_config = false;  ///< Only write the effective configuration as YAML to stdout.
};

struct DetectOutcome {
  bool ok = false;
  int exit_code = 1;     ///< 0 ok, 1 bad input, 2 a file that cannot be read or written.
  std::string message;   ///< Why not, one line.
  std::string output;    ///< What goes to stdout on success: the one-line summary, or the YAML with print_config.
};

/// Latency statistics of repeated runs [ms]. `median` is the middle value (mean of the two middle ones
/// for an even count); `p99` is the nearest-rank 99th percentile: the ceil(0.99 · N)-th smallest value.
struct LatencySummary {
  double min_ms = 0.0;
  double median_ms = 0.0;
  double p99_ms = 0.0;
  double max_ms = 0.0;
};

/// Summary of `samples_ms` (all zero when empty).
[[nodiscard]] LatencySummary summarize_latency(std::vector<double> samples_ms);

/// The nearest-rank percentile of `samples` (p in (0, 100]): the ceil(p/100 · N)-th smallest value; 0 when empty.
[[nodiscard]] double nearest_rank_percentile(std::vector<double> samples, double p);

/// (The frame the detector sees from a PCD, with or without Ouster metadata, is io::frame_for_detection,
/// io/detector_frame.hpp.)

/// The configuration as JSON: one member per to_yaml key, same names and values (no mask; its
/// presence is "occlusion_mask_pixels", the count of masked pixels).
[[nodiscard]] nlohmann::json config_to_json(const detection::DetectorConfig& config);

/// The document written by `manhole detect` for one result (see README "manhole detect"). `latencies_ms`
/// has one entry per run: one gives "latency_ms" as a number, more an object {min, median, p99, max}
/// and stage medians. Non-finite numbers are written as null.
[[nodiscard]] nlohmann::json detection_json(const sensor::Frame& frame, const detection::DetectionResult& result,
                                            const detection::DetectorConfig& config,
                                            const std::vector<double>& latencies_ms,
                                            const std::vector<detection::StageTimings>& timings);

/// Loads everything, detects, writes the files.
[[nodiscard]] DetectOutcome run_detect(const DetectOptions& options);

}  // namespace manhole::apps
