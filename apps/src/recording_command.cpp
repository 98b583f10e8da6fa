// SPDX-License-Identifier: GPL-3.0-or-later
#include "recording_command.hpp"
#include "json_text.hpp"

#include <manhole/detection/config_yaml.hpp>
#include <manhole/detection/detector.hpp>
#include <manhole/detection/tracker.hpp>
#include <manhole/geometry/statistics.hpp>
#include <manhole/io/pcd.hpp>
#include <manhole/io/range_png.hpp>
#include <manhole/version.hpp>

#include <sched.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <thread>

#ifndef MANHOLE_BUILD_TYPE
#define MANHOLE_BUILD_TYPE "unknown"
#endif

namespace manhole::apps {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

CommandOutcome failure(int code, std::string message) { return CommandOutcome::failure(code, std::move(message)); }


std::string numbered(const std::string& path, int k) {
  const std::filesystem::path p(path);
  std::ostringstream name;
  name << p.stem().string() << "-" << std::setw(6) << std::setfill('0') << k << p.extension().string();
  return (p.parent_path() / name.str()).string();
}

struct Opened {
  int exit_code = 0;
  std::string message;
  sensor::OusterMetadata metadata;
  std::optional<io::OusterPcapReader> reader;  ///< Set when exit_code is 0.
};

Opened open_recording(const std::string& pcap_path, const std::string& sensor_path) {
  Opened o;
  if (pcap_path.empty()) {
    o.exit_code = 1;
    o.message = "--pcap is required";
    return o;
  }
  if (sensor_path.empty()) {
    o.exit_code = 1;
    o.message = "--sensor is required with --pcap (the recording's metadata JSON)";
    return o;
  }
  auto meta = sensor::load_ouster_metadata(sensor_path);
  if (!meta) {
    o.exit_code = meta.status == sensor::Status::io_error ? 2 : 1;
    o.message = "--sensor: " + meta.message;
    return o;
  }
  auto r = io::OusterPcapReader::open(pcap_path, meta.value());
  if (!r) {
    o.exit_code = r.status == io::Status::io_error ? 2 : 1;
    o.message = "--pcap: " + r.message;
    return o;
  }
  o.metadata = std::move(meta).value();
  o.reader.emplace(std::move(r).value());
  return o;
}

std::string stats_text(const io::PcapStats& s) {
  std::ostringstream os;
  os << s.frames << " frames (" << s.frames_incomplete << " incomplete), " << s.lidar_packets << " lidar packets";
  if (s.wrong_size > 0) os << ", " << s.wrong_size << " of the wrong size";
  if (s.other_port > 0) os << ", " << s.other_port << " on other ports";
  if (s.truncated) os << ", the file is truncated (" << s.last_error << ")";
  return os.str();
}

json stats_json(const io::PcapStats& s) {
  return {{"records", s.records},
          {"lidar_packets", s.lidar_packets},
          {"other_port", s.other_port},
          {"not_udp", s.not_udp},
          {"malformed", s.malformed},
          {"wrong_size", s.wrong_size},
          {"fragments", s.fragments},
          {"reassembled", s.reassembled},
          {"fragments_dropped", s.fragments_dropped},
          {"frames", s.frames},
          {"frames_incomplete", s.frames_incomplete},
          {"missing_columns", s.missing_columns},
          {"invalid_columns", s.invalid_columns},
          {"bad_measurement_id", s.bad_measurement_id},
          {"other_frame_columns", s.other_frame_columns},
          {"frame_id_jumps", s.frame_id_jumps},
          {"truncated", s.truncated}};
}

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line, hardware, part;
  while (std::getline(in, line)) {
    const auto colon = line.find(':');
    if (colon == std::string::npos) continue;
    std::string key = line.substr(0, colon);
    key.erase(key.find_last_not_of(" \t") + 1);
    std::string value = line.substr(colon + 1);
    value.erase(0, value.find_first_not_of(" \t"));
    if (key == "model name") return value;  // x86
    if (key == "Hardware") hardware = value;  // some ARM kernels
    if (key == "CPU part" && part.empty()) part = value;  // ARM: 0xd09 = Cortex-A73, 0xd03 = Cortex-A53
  }
  if (!hardware.empty()) return hardware;
  if (!part.empty()) return "ARM CPU part " + part;
  return "unknown";
}

}  // namespace

json platform_json() {
  return {{"cpu_model", cpu_model()},
          {"cores", std::thread::hardware_concurrency()},
          {"build_type", MANHOLE_BUILD_TYPE},
          {"library_version", manhole::version_string()}};
}

RecordedFrame read_recorded_frame(const std::string& pcap_path, const std::string& sensor_path, int index) {
  RecordedFrame out;
  if (index < 0) {
    out.message = "--frame: must be >= 0, not " + std::to_string(index);
    return out;
  }
  Opened rec = open_recording(pcap_path, sensor_path);
  if (rec.exit_code != 0) {
    out.exit_code = rec.exit_code;
    out.message = rec.message;
    return out;
  }
  for (int k = 0;; ++k) {
    auto s = rec.reader->next();
    if (!s) {
      out.message = pcap_path + ": " + s.message;
      return out;
    }
    if (!s.value()) {
      out.message = pcap_path + ": no frame " + std::to_string(index) + " (the recording has " + std::to_string(k) +
                    (k == 1 ? " frame: " : " frames: ") + stats_text(rec.reader->stats()) + ")";
      return out;
    }
    if (k == index) {
      out.exit_code = 0;
      out.scan = std::move(*s.value());
      out.metadata = std::move(rec.metadata);
      return out;
    }
  }
}

CommandOutcome run_convert(const ConvertOptions& o) {
  if (o.out_path.empty()) return failure(1, "--out is required");
  if (o.frame < 0) return failure(1, "--frame: must be >= 0, not " + std::to_string(o.frame));
  Opened rec = open_recording(o.pcap_path, o.sensor_path);
  if (rec.exit_code != 0) return failure(rec.exit_code, rec.message);
  int written = 0;
  for (int k = 0;; ++k) {
    auto s = rec.reader->next();
    if (!s) return failure(1, o.pcap_path + ": " + s.message);
    if (!s.value()) break;
    if (!o.all && k != o.frame) continue;
    const std::string pcd = o.all ? numbered(o.out_path, k) : o.out_path;
    auto saved = io::save_pcd(pcd, s.value()->frame);
    if (!saved) return failure(saved.status == io::Status::io_error ? 2 : 1, pcd + ": " + saved.message);
    if (!o.range_png_path.empty()) {
      const std::string png = o.all ? numbered(o.range_png_path, k) : o.range_png_path;
      auto p = io::save_range_png(png, s.value()->frame);
      if (!p) return failure(p.status == io::Status::io_error ? 2 : 1, png + ": " + p.message);
    }
    ++written;
    if (!o.all) break;
  }
  if (written == 0) {
    return failure(1, o.pcap_path + ": no frame " + std::to_string(o.frame) + " (" + stats_text(rec.reader->stats()) + ")");
  }
  CommandOutcome out;
  out.exit_code = 0;
  out.summary = "convert: " + std::to_string(written) + (written == 1 ? " frame" : " frames") + " -> " +
                (o.all ? numbered(o.out_path, 0) + " ..." : o.out_path) + " (" + stats_text(rec.reader->stats()) + ")";
  return out;
}

CommandOutcome run_replay(const ReplayOptions& o) {
  if (o.report_path.empty()) return failure(1, "--report is required");
  if (!(o.rate_hz >= 0.0) || !std::isfinite(o.rate_hz)) return failure(1, "--rate: must be >= 0 (0 = as fast as possible)");
  if (o.passes < 1) return failure(1, "--passes: must be >= 1");
  detection::DetectorConfig config;
  if (!o.config_path.empty()) {
    auto loaded = detection::load_detector_config(o.config_path);
    if (!loaded) return failure(loaded.status == detection::Status::io_error ? 2 : 1, "--config: " + loaded.message);
    config = std::move(loaded).value();
  }
  auto detector = detection::Detector::create(config);
  if (!detector) return failure(1, "--config: " + detector.message);
  detection::Tracker tracker;

  // One core: the flight software's situation (and the one a latency figure means).
  int cpu = o.cpu;
  cpu_set_t allowed;
  CPU_ZERO(&allowed);
  if (sched_getaffinity(0, sizeof(allowed), &allowed) == 0 && cpu < 0) {
    for (int c = 0; c < CPU_SETSIZE; ++c) {
      if (CPU_ISSET(c, &allowed)) {
        cpu = c;
        break;
      }
    }
  }
  bool pinned = false;
  if (cpu >= 0) {
    cpu_set_t one;
    CPU_ZERO(&one);
    CPU_SET(cpu, &one);
    pinned = sched_setaffinity(0, sizeof(one), &one) == 0;
    if (!pinned && o.cpu >= 0) return failure(1, "--cpu " + std::to_string(o.cpu) + ": cannot pin to it");
  }

  std::vector<double> latency;
  std::vector<double> detections_per_frame;
  std::map<std::string, int> failures;
  int frames = 0, incomplete = 0, confirmed = 0;
  io::PcapStats stats;
  const auto period = o.rate_hz > 0 ? std::chrono::duration<double>(1.0 / o.rate_hz) : std::chrono::duration<double>(0);
  auto next_release = Clock::now();
  sensor::OusterMetadata meta;
  for (int pass = 0; pass < o.passes; ++pass) {
    Opened rec = open_recording(o.pcap_path, o.sensor_path);
    if (rec.exit_code != 0) return failure(rec.exit_code, rec.message);
    meta = rec.metadata;
    for (;;) {
      auto s = rec.reader->next();
      if (!s) return failure(1, o.pcap_path + ": " + s.message);
      if (!s.value()) break;
      if (o.rate_hz > 0) {
        std::this_thread::sleep_until(next_release);
        next_release += std::chrono::duration_cast<Clock::duration>(period);
      }
      ++frames;
      if (!s.value()->complete) ++incomplete;
      const auto t0 = Clock::now();
      auto r = detector.value().detect(s.value()->frame);
      if (r && o.track) {
        for (const auto& d : r.value().detections)
          if (auto a = tracker.add(d); a && a.value().confirmed_now) ++confirmed;
      }
      const auto t1 = Clock::now();
      latency.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
      if (!r) {
        ++failures[std::string(detection::to_string(r.status)) + ": " + r.message];
        detections_per_frame.push_back(0);
      } else {
        detections_per_frame.push_back(static_cast<double>(r.value().detections.size()));
      }
      if (o.progress && frames % 10 == 0) std::cerr << "\rreplay: " << frames << " frames" << std::flush;
    }
    stats = rec.reader->stats();
  }
  if (o.progress) std::cerr << "\rreplay: " << frames << " frames\n";
  if (frames == 0) return failure(1, o.pcap_path + ": no frame to replay (" + stats_text(stats) + ")");

  std::vector<double> sorted = latency;
  auto pct = [&](double q) { return geometry::percentile(sorted, q); };
  const int miss10 = static_cast<int>(std::count_if(latency.begin(), latency.end(), [](double v) { return v > 100.0; }));
  const int miss20 = static_cast<int>(std::count_if(latency.begin(), latency.end(), [](double v) { return v > 50.0; }));
  double det_sum = 0;
  for (double d : detections_per_frame) det_sum += d;
  json fails = json::object();
  for (const auto& [why, n] : failures) fails[why] = n;
  json doc = {{"recording", o.pcap_path},
              {"sensor", o.sensor_path},
              {"profile", meta.udp_profile_lidar},
              {"frame_size", {meta.pixels_per_column, meta.columns_per_frame}},
              {"rate_hz", json_number(o.rate_hz)},
              {"passes", o.passes},
              {"track", o.track},
              {"pinned_cpu", pinned ? json(cpu) : json(nullptr)},
              {"frames", frames},
              {"frames_incomplete", incomplete},
              {"latency_ms",
               {{"min", json_number(*std::min_element(latency.begin(), latency.end()))},
                {"p50", json_number(pct(0.5))},
                {"p95", json_number(pct(0.95))},
                {"p99", json_number(pct(0.99))},
                {"max", json_number(*std::max_element(latency.begin(), latency.end()))}}},
              {"deadline_misses", {{"10hz_100ms", miss10}, {"20hz_50ms", miss20}}},
              {"detections_per_frame",
               {{"mean", json_number(det_sum / frames)},
                {"max", static_cast<int>(*std::max_element(detections_per_frame.begin(), detections_per_frame.end()))}}},
              {"confirmed_manholes", o.track ? json(confirmed) : json(nullptr)},
              {"failures", fails},
              {"last_pass_reader", stats_json(stats)},
              {"platform", platform_json()}};
  std::ofstream f(o.report_path);
  f << json_text(doc);
  f.close();
  if (!f) return failure(2, o.report_path + ": cannot write");
  std::ostringstream os;
  os << std::fixed << std::setprecision(3) << "replay: " << frames << " frames, latency p50 " << pct(0.5) << " ms, p99 "
     << pct(0.99) << " ms, " << miss10 << " misses at 10 Hz -> " << o.report_path;
  CommandOutcome out;
  out.exit_code = 0;
  out.summary = os.str();
  return out;
}

}  // namespace manhole::apps
