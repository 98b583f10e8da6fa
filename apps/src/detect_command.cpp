// SPDX-License-Identifier: GPL-3.0-or-later
#include "detect_command.hpp"
#include "json_text.hpp"
#include "recording_command.hpp"

#include <manhole/detection/config_members.hpp>
#include <manhole/detection/config_yaml.hpp>
#include <manhole/overlay/overlay.hpp>
#include <manhole/geometry/statistics.hpp>
#include <manhole/io/detector_frame.hpp>
#include <manhole/io/occlusion_mask.hpp>
#include <manhole/sensor/ouster.hpp>

#include <Eigen/Geometry>
#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <string_view>
#include <utility>

namespace manhole::apps {
namespace {

using nlohmann::json;

DetectOutcome failure(int exit_code, std::string message) {
  DetectOutcome out;
  out.exit_code = exit_code;
  out.message = std::move(message);
  return out;
}

json quat_wxyz(const Eigen::Quaterniond& q) {
  return json::array({json_number(q.w()), json_number(q.x()), json_number(q.y()), json_number(q.z())});
}


bool write_bytes(const std::string& path, std::string_view bytes) {
  std::ofstream f(path, std::ios::binary);
  if (!f) return false;
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  f.close();
  return static_cast<bool>(f);
}

json stages_json(const detection::StageTimings& t) {
  return {{"prepare", json_number(t.prepare_ms)},
          {"canny", json_number(t.canny_ms)},
          {"contours", json_number(t.contours_ms)},
          {"candidates", json_number(t.candidates_ms)},
          {"total", json_number(t.total_ms)}};
}

double median_of(std::vector<double> v) { return summarize_latency(std::move(v)).median_ms; }

}  // namespace

double nearest_rank_percentile(std::vector<double> samples, double p) {
  if (samples.empty()) return 0.0;
  return geometry::percentile(samples, p / 100.0);  // the project's one definition (nearest rank)
}

LatencySummary summarize_latency(std::vector<double> samples_ms) {
  LatencySummary s;
  if (samples_ms.empty()) return s;
  const auto [lo, hi] = std::minmax_element(samples_ms.begin(), samples_ms.end());
  s.min_ms = *lo;
  s.max_ms = *hi;
  s.p99_ms = geometry::percentile(samples_ms, 0.99);
  s.median_ms = geometry::median(samples_ms);
  return s;
}

json config_to_json(const detection::DetectorConfig& c) {
  json sizes = json::array();
  for (const auto& s : c.sizes) sizes.push_back(json::array({json_number(s.width_m), json_number(s.height_m)}));
  const auto masked = std::count_if(c.occlusion_mask.begin(), c.occlusion_mask.end(), [](auto v) { return v != 0; });
  // From the one table of members (detection/config_members.hpp): the same keys as to_yaml.
  json j = json::object();
  for (const auto& m : detection::kConfigMembers) {
    const std::string key(m.name);
    switch (m.kind) {
      case detection::MemberKind::real: j[key] = json_number(c.*m.real); break;
      case detection::MemberKind::integer: j[key] = c.*m.integer; break;
      case detection::MemberKind::boolean: j[key] = c.*m.boolean; break;
      case detection::MemberKind::seed: j[key] = c.seed; break;
      case detection::MemberKind::wrap: j[key] = std::string(detection::to_string(c.wrap)); break;
      case detection::MemberKind::sizes: j[key] = sizes; break;
    }
  }
  j["occlusion_mask_pixels"] = masked;
  return j;
}

json detection_json(const sensor::Frame& frame, const detection::DetectionResult& result,
                    const detection::DetectorConfig& config, const std::vector<double>& latencies_ms,
                    const std::vector<detection::StageTimings>& timings) {
  json detections = json::array();
  for (const auto& d : result.detections) {
    detections.push_back({{"position", json_vector(d.position_m)},
                          {"normal", json_vector(d.normal)},
                          {"orientation", quat_wxyz(d.orientation)},
                          {"width_m", json_number(d.width_m)},
                          {"height_m", json_number(d.height_m)},
                          {"matched_width_m", json_number(d.matched_width_m)},
                          {"matched_height_m", json_number(d.matched_height_m)},
                          {"inliers", d.inliers},
                          {"plane_rms_m", json_number(d.plane_rms_m)},
                          {"confidence", json_number(d.confidence)},
                          {"open_fraction", json_number(d.open_fraction)},
                          {"range_m", json_number(d.range_m)},
                          {"candidate", d.candidate_index}});
  }
  json candidates = json::array();
  for (const auto& c : result.candidates) {
    candidates.push_back({{"accepted", c.accepted()},
                          {"reason", std::string(detection::to_string(c.reason))},
                          {"detail", c.detail},
                          {"hole", c.hole},
                          {"contour_pixels", c.contour_pixels},
                          {"rim_points", c.rim_points},
                          {"inliers", c.inliers},
                          {"plane_rms_m", json_number(c.plane_rms_m)},
                          {"size_m", json::array({json_number(c.size_m.x()), json_number(c.size_m.y())})},
                          {"raw_size_m", json::array({json_number(c.raw_size_m.x()), json_number(c.raw_size_m.y())})},
                          {"edge_pairs", c.edge_pairs},
                          {"open_fraction", json_number(c.open_fraction)},
                          {"inside_pixels", c.inside_pixels},
                          {"rows", json::array({c.row_min, c.row_max})},
                          {"cols", json::array({c.col_min, c.col_max})}});
  }
  json doc = json::object();
  doc["detections"] = std::move(detections);
  doc["candidates"] = std::move(candidates);
  doc["runs"] = latencies_ms.size();
  doc["opencv_threads"] = cv::getNumThreads();
  if (latencies_ms.size() == 1) {
    doc["latency_ms"] = json_number(latencies_ms.front());
    doc["stages_ms"] = stages_json(timings.back());
  } else {
    const auto s = summarize_latency(latencies_ms);
    doc["latency_ms"] = {{"min", json_number(s.min_ms)},
                         {"median", json_number(s.median_ms)},
                         {"p99", json_number(s.p99_ms)},
                         {"max", json_number(s.max_ms)}};
    std::vector<double> prepare, canny, contours, cands, total;
    for (const auto& t : timings) {
      prepare.push_back(t.prepare_ms);
      canny.push_back(t.canny_ms);
      contours.push_back(t.contours_ms);
      cands.push_back(t.candidates_ms);
      total.push_back(t.total_ms);
    }
    detection::StageTimings med;
    med.prepare_ms = median_of(prepare);
    med.canny_ms = median_of(canny);
    med.contours_ms = median_of(contours);
    med.candidates_ms = median_of(cands);
    med.total_ms = median_of(total);
    doc["stages_ms"] = stages_json(med);
  }
  const auto returns = std::count_if(frame.valid.begin(), frame.valid.end(), [](auto v) { return v != 0; });
  Eigen::Quaterniond q(frame.pose.linear());
  q.normalize();
  if (q.w() < 0.0) q.coeffs() *= -1.0;
  doc["frame"] = {{"rows", frame.rows},
                  {"cols", frame.cols},
                  {"returns", returns},
                  {"valid_pixels", result.valid_pixels},
                  {"filled_pixels", result.filled_pixels},
                  {"wrapped", result.wrapped},
                  {"timestamp_ns", frame.timestamp_ns},
                  {"geometry", frame.geometry ? json(frame.geometry->name) : json(nullptr)},
                  {"pose", {{"position", json_vector(frame.pose.translation())}, {"orientation", quat_wxyz(q)}}}};
  doc["config"] = config_to_json(config);
  return doc;
}

DetectOutcome run_detect(const DetectOptions& o) {
  detection::DetectorConfig config;
  if (!o.config_path.empty()) {
    auto loaded = detection::load_detector_config(o.config_path);
    if (!loaded) return failure(loaded.status == detection::Status::io_error ? 2 : 1, "--config: " + loaded.message);
    config = std::move(loaded).value();
  }
  if (o.print_config) {
    DetectOutcome out;
    out.ok = true;
    out.exit_code = 0;
    out.output = detection::to_yaml(config);
    return out;
  }
  if (o.cloud_path.empty() == o.pcap_path.empty())
    return failure(1, "one of --cloud or --pcap is required (or --print-config)");
  if (o.json_path.empty()) return failure(1, "--json is required");
  if (o.repeat < 1) return failure(1, "--repeat: must be >= 1, not " + std::to_string(o.repeat));
  if (o.threads < 0 || o.threads > 256) return failure(1, "--threads: must be 1-256, not " + std::to_string(o.threads));

  sensor::Result<sensor::Frame> frame = sensor::Result<sensor::Frame>::failure(sensor::Status::invalid_argument, "no frame");
  int rows = 0, cols = 0;
  if (!o.pcap_path.empty()) {
    auto rec = read_recorded_frame(o.pcap_path, o.sensor_path, o.pcap_frame);
    if (rec.exit_code != 0) return failure(rec.exit_code, rec.message);
    rows = rec.scan.frame.rows;
    cols = rec.scan.frame.cols;
    frame = sensor::Result<sensor::Frame>::success(std::move(rec.scan.frame));
  } else {
    auto cloud = io::load_pcd(o.cloud_path);
    if (!cloud) return failure(cloud.status == io::Status::io_error ? 2 : 1, cloud.message);
    rows = cloud.value().frame.rows;
    cols = cloud.value().frame.cols;
    if (rows <= 1)
      return failure(1, o.cloud_path + ": the detector needs an organized cloud (HEIGHT > 1); this one is HEIGHT " +
                            std::to_string(rows) + ", WIDTH " + std::to_string(cols));

    std::shared_ptr<const sensor::SensorGeometry> geometry;
    if (!o.sensor_path.empty()) {
      auto meta = sensor::load_ouster_metadata(o.sensor_path);
      if (!meta) return failure(meta.status == sensor::Status::io_error ? 2 : 1, "--sensor: " + meta.message);
      auto made = io::geometry_for_cloud(meta.value(), rows, cols);  // the beams must match; columns resampled
      if (!made) return failure(1, "--sensor " + o.sensor_path + ": " + made.message + " (" + o.cloud_path + ")");
      geometry = std::move(made).value();
    }
    frame = io::frame_for_detection(cloud.value(), geometry);
    if (!frame)
      return failure(1, o.cloud_path + (geometry ? " with --sensor " + o.sensor_path : std::string()) + ": " + frame.message);
  }

  if (!o.mask_path.empty()) {
    // The same reader as `manhole simulate --mask`, so one mask file serves both (any PNG layout, 8 or
    // 16 bits: a non-zero colour sample = occluded; see io/occlusion_mask.hpp).
    auto mask = io::load_occlusion_mask(o.mask_path, rows, cols);
    if (!mask) return failure(mask.status == io::Status::io_error ? 2 : 1, "--mask: " + mask.message);
    config.occlusion_mask = std::move(mask.value().occluded);
  }

  // Process-wide: OpenCV's pool serves every later call. The library never sets it (docs/detector.md).
  if (o.threads > 0) cv::setNumThreads(o.threads);
  auto created = detection::Detector::create(config);
  if (!created) return failure(1, "--config: " + created.message);
  detection::Detector detector = std::move(created).value();

  std::vector<double> latencies_ms;
  std::vector<detection::StageTimings> timings;
  detection::DetectionResult result;
  for (int run = 0; run < o.repeat; ++run) {
    const auto t0 = std::chrono::steady_clock::now();
    auto r = detector.detect(frame.value());
    const auto t1 = std::chrono::steady_clock::now();
    if (!r) return failure(1, o.cloud_path + ": " + r.message);
    latencies_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    timings.push_back(r.value().timings);
    result = std::move(r).value();
  }

  // Overlay first, JSON last: a JSON file on disk means every requested output was written.
  if (!o.overlay_path.empty()) {
    auto png = overlay::encode_overlay_png(frame.value(), result, detector.config());
    if (!png) return failure(png.status == detection::Status::io_error ? 2 : 1, "--overlay: " + png.message);
    if (!write_bytes(o.overlay_path, png.value())) return failure(2, o.overlay_path + ": cannot write");
  }
  const json doc = detection_json(frame.value(), result, detector.config(), latencies_ms, timings);
  if (!write_bytes(o.json_path, json_text(doc))) return failure(2, o.json_path + ": cannot write");

  std::ostringstream os;
  os << std::fixed << std::setprecision(2) << "detect: " << result.detections.size()
     << (result.detections.size() == 1 ? " manhole" : " manholes");
  if (!result.detections.empty()) {
    os << " (";
    for (std::size_t i = 0; i < result.detections.size(); ++i) {
      const auto& d = result.detections[i];
      os << (i > 0 ? "; " : "") << d.width_m << " x " << d.height_m << " m at " << d.range_m << " m";
    }
    os << ")";
  }
  os << ", " << result.candidates.size() << (result.candidates.size() == 1 ? " candidate, " : " candidates, ");
  if (o.repeat == 1) os << latencies_ms.front() << " ms";
  else os << summarize_latency(latencies_ms).median_ms << " ms median of " << o.repeat << " runs";
  os << " -> " << o.json_path;
  if (!o.overlay_path.empty()) os << " and " << o.overlay_path;
  DetectOutcome out;
  out.ok = true;
  out.exit_code = 0;
  out.output = os.str() + "\n";
  return out;
}

}  // namespace manhole::apps
