// SPDX-License-Identifier: GPL-3.0-or-later
// libFuzzer target for manhole::detection::Detector::detect on arbitrary range images. Any bytes give a
// frame (header below), and detecting on it gives a result or an error with a message, never a crash;
// a result is self-consistent, and (for frames up to 64 x 1024 pixels, to bound the time per input) the
// same Detector gives the same result again (its buffers reused), the overlay of it encodes, and the same
// frame with the seam forced adjacent (WrapMode::wrap) passes the same checks.
//
// Input: u16 LE rows (1 + v % 128), u16 LE cols (1 + v % 1024), one flag byte, then the ranges (row-major; short input padded with zeros = no return, or tiled):
//   bits 0-1  wrap mode: 0 automatic, 1 wrap, 2 no_wrap, 3 automatic
//   bit 2     0: a SensorGeometry of uniform rays (frame_from_ranges); 1: organized points only
//             (frame_from_organized_points: the same rays' points, range = |xyz|, no geometry)
//   bit 3     ranges as 0: float32 LE [m] (NaN, inf, negative allowed); 1: uint16 LE [mm] (0 = none)
//   bit 4     0: pad with zeros; 1: repeat the given ranges over the whole image
//   bit 5     an occlusion mask (the bottom quarter of the rows and every 97th pixel)
//   bit 6     the other paths: refine_edges, require_open_behind and close_edge_gaps off
//   bit 7     rays over a half turn (no seam) instead of 360°
// Rays: row r at elevation 45° − 90°·r/(rows − 1) (0° for one row), column c at azimuth 180° − 360°·c/cols
// (or 90° − 180°·c/cols for a half turn), all from the sensor origin: for 64 rows, exactly the nominal
// OS0-64 (sensor::nominal_os0_64), so a simulated frame's ranges are a realistic seed. The pose is a
// fixed rigid motion. At most 1024 columns: under the fuzzer's comparison tracing and ASan a tiled
// 128 x 3585 frame took 70 s (over libFuzzer's 10 s timeout); frames of 2048 columns are the unit tests'.

#include <manhole/detection/detector.hpp>
#include <manhole/overlay/overlay.hpp>
#include <manhole/sensor/frame.hpp>

#include "fuzz_check.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <numbers>
#include <vector>

namespace {

namespace det = manhole::detection;
namespace sensor = manhole::sensor;

std::uint16_t u16(const std::uint8_t* p) { return static_cast<std::uint16_t>(p[0] | (p[1] << 8)); }

std::shared_ptr<sensor::SensorGeometry> uniform_rays(int rows, int cols, bool full_turn) {
  auto g = std::make_shared<sensor::SensorGeometry>();
  g->name = "fuzz uniform";
  g->rows = rows;
  g->cols = cols;
  g->wraps_horizontally = full_turn;
  g->rays.resize(static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols));
  const double pi = std::numbers::pi;
  for (int r = 0; r < rows; ++r) {
    const double el = (rows > 1 ? 45.0 - 90.0 * r / (rows - 1) : 0.0) * pi / 180.0;
    for (int c = 0; c < cols; ++c) {
      const double az = full_turn ? pi - 2.0 * pi * c / cols : pi / 2.0 - pi * c / cols;
      auto& ray = g->rays[g->index(r, c)];
      ray.origin.setZero();
      ray.direction = Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    }
  }
  return g;
}

bool same_detections(const det::DetectionResult& a, const det::DetectionResult& b) {
  if (a.detections.size() != b.detections.size() || a.candidates.size() != b.candidates.size()) return false;
  for (std::size_t i = 0; i < a.candidates.size(); ++i)
    if (a.candidates[i].reason != b.candidates[i].reason) return false;
  for (std::size_t i = 0; i < a.detections.size(); ++i) {
    const auto& x = a.detections[i];
    const auto& y = b.detections[i];
    if (std::memcmp(x.position_m.data(), y.position_m.data(), sizeof(double) * 3) != 0) return false;
    if (std::memcmp(x.normal.data(), y.normal.data(), sizeof(double) * 3) != 0) return false;
    if (x.width_m != y.width_m || x.height_m != y.height_m || x.inliers != y.inliers) return false;
  }
  return a.valid_pixels == b.valid_pixels && a.wrapped == b.wrapped;
}

void check_result(const sensor::Frame& frame, const det::DetectionResult& r) {
  const std::size_t n = frame.size();
  MANHOLE_FUZZ_CHECK(r.valid_pixels >= 1 && static_cast<std::size_t>(r.valid_pixels) <= n);
  std::size_t accepted = 0;
  for (const auto& c : r.candidates) {
    accepted += c.accepted() ? 1 : 0;
    MANHOLE_FUZZ_CHECK(c.row_min >= 0 && c.row_min <= c.row_max && c.row_max < frame.rows);
    MANHOLE_FUZZ_CHECK(c.col_min >= 0 && c.col_min <= c.col_max && c.col_max < 2 * frame.cols);
    MANHOLE_FUZZ_CHECK(c.contour_pixels >= 0 && c.rim_points >= 0 && c.inliers >= 0 && c.inliers <= c.rim_points);
    for (const auto p : c.pixels) MANHOLE_FUZZ_CHECK(p < n);
    if (!c.accepted()) MANHOLE_FUZZ_CHECK(!c.detail.empty());  // a rejection says what failed
  }
  MANHOLE_FUZZ_CHECK(accepted == r.detections.size());
  for (const auto& d : r.detections) {
    MANHOLE_FUZZ_CHECK(d.position_m.allFinite() && d.normal.allFinite());
    MANHOLE_FUZZ_CHECK(std::abs(d.normal.norm() - 1.0) < 1e-6);
    MANHOLE_FUZZ_CHECK(std::abs(d.orientation.norm() - 1.0) < 1e-6 && d.orientation.w() >= 0.0);
    MANHOLE_FUZZ_CHECK(std::isfinite(d.width_m) && d.width_m > 0.0 && std::isfinite(d.height_m) && d.height_m > 0.0);
    MANHOLE_FUZZ_CHECK(d.confidence >= 0.0 && d.confidence <= 1.0);
    MANHOLE_FUZZ_CHECK(d.candidate_index >= 0 && static_cast<std::size_t>(d.candidate_index) < r.candidates.size());
    MANHOLE_FUZZ_CHECK(r.candidates[static_cast<std::size_t>(d.candidate_index)].accepted());
  }
  const auto& t = r.timings;
  MANHOLE_FUZZ_CHECK(t.prepare_ms >= 0.0 && t.canny_ms >= 0.0 && t.contours_ms >= 0.0 && t.candidates_ms >= 0.0 &&
                     t.total_ms >= 0.0);
}

/// Frames above this many pixels (a 64 x 1024 OS0-64 frame) get one detect() and the result checks only:
/// with hundreds of contours one call takes ~0.1 s optimised and ~30x that under the sanitizers, and
/// libFuzzer's timeout is per input.
constexpr std::size_t heavy_pixels = 65536;

/// Runs the detector; false if the frame was refused.
bool run(const sensor::Frame& frame, const det::DetectorConfig& config) {
  auto detector = det::Detector::create(config);
  MANHOLE_FUZZ_CHECK(detector.ok());
  const auto first = detector.value().detect(frame);
  if (!first.ok()) {
    MANHOLE_FUZZ_CHECK(!first.message.empty());
    MANHOLE_FUZZ_CHECK(first.status == det::Status::invalid_frame || first.status == det::Status::size_mismatch);
    return false;
  }
  check_result(frame, first.value());
  // MANHOLE_FUZZ_VERBOSE=1: what each input gave (to see that a seed reaches the later stages).
  static const bool verbose = std::getenv("MANHOLE_FUZZ_VERBOSE") != nullptr;
  if (verbose)
    std::fprintf(stderr, "  %d x %d, wrap %d: %zu candidates, %zu detections, %.1f ms (candidates %.1f ms)\n",
                 frame.rows, frame.cols, static_cast<int>(config.wrap), first.value().candidates.size(),
                 first.value().detections.size(), first.value().timings.total_ms, first.value().timings.candidates_ms);
  if (frame.size() > heavy_pixels) return true;
  const auto second = detector.value().detect(frame);
  MANHOLE_FUZZ_CHECK(second.ok());
  MANHOLE_FUZZ_CHECK(same_detections(first.value(), second.value()));
  manhole::overlay::OverlayOptions overlay;
  overlay.row_scale = 1;  // the pictures are never looked at; keep each run cheap
  const auto png = manhole::overlay::encode_overlay_png(frame, first.value(), detector.value().config(), overlay);
  if (!png.ok()) std::fprintf(stderr, "overlay: %s\n", png.message.c_str());
  MANHOLE_FUZZ_CHECK(png.ok() && !png.value().empty());
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 5) return 0;
  const int rows = 1 + u16(data) % 128;
  const int cols = 1 + u16(data + 2) % 1024;
  const std::uint8_t flags = data[4];
  const std::uint8_t* payload = data + 5;
  const std::size_t payload_size = size - 5;
  const bool as_mm = (flags & 8) != 0;
  const std::size_t value_size = as_mm ? 2 : 4;
  const std::size_t given = payload_size / value_size;
  const std::size_t n = static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols);

  std::vector<float> ranges(n, 0.0f);
  for (std::size_t i = 0; i < n; ++i) {
    if (given == 0) break;
    if (i >= given && (flags & 16) == 0) break;
    const std::uint8_t* p = payload + (i % given) * value_size;
    if (as_mm) {
      ranges[i] = static_cast<float>(u16(p)) / 1000.0f;
    } else {
      std::memcpy(&ranges[i], p, sizeof(float));
    }
  }

  const bool full_turn = (flags & 128) == 0;
  auto geometry = uniform_rays(rows, cols, full_turn);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::AngleAxisd(0.5, Eigen::Vector3d(0.2, -0.3, 1.0).normalized()).toRotationMatrix();
  pose.translation() = Eigen::Vector3d(1.0, 2.0, -3.0);

  // Built by one of the two makers below (a Result has no empty state).
  auto frame = sensor::Result<sensor::Frame>::failure(sensor::Status::invalid_argument, "no frame");
  if ((flags & 4) == 0) {
    frame = sensor::frame_from_ranges(geometry, ranges, pose, 42);
  } else {
    std::vector<Eigen::Vector3f> xyz(n);
    for (std::size_t i = 0; i < n; ++i) {
      // Negative ranges give points behind the ray: valid returns of an organized cloud.
      xyz[i] = (geometry->rays[i].direction * static_cast<double>(ranges[i])).cast<float>();
      if (!std::isfinite(ranges[i]) || ranges[i] == 0.0f) xyz[i].setConstant(std::numeric_limits<float>::quiet_NaN());
    }
    frame = sensor::frame_from_organized_points(rows, cols, std::move(xyz), pose, 42);
  }
  MANHOLE_FUZZ_CHECK(frame.ok());

  det::DetectorConfig config;
  switch (flags & 3) {
    case 1: config.wrap = det::WrapMode::wrap; break;
    case 2: config.wrap = det::WrapMode::no_wrap; break;
    default: config.wrap = det::WrapMode::automatic; break;
  }
  if ((flags & 32) != 0) {
    // The robot below the sensor: the bottom quarter of the rows, and one pixel of every 97 elsewhere.
    config.occlusion_mask.assign(n, 0);
    const std::size_t first_masked = static_cast<std::size_t>(rows - (rows + 3) / 4) * static_cast<std::size_t>(cols);
    for (std::size_t i = 0; i < n; ++i) config.occlusion_mask[i] = i >= first_masked || i % 97 == 3 ? 1 : 0;
  }
  if ((flags & 64) != 0) {
    config.refine_edges = false;
    config.require_open_behind = false;
    config.close_edge_gaps = false;
  }
  const bool ran = run(frame.value(), config);
  if (ran && config.wrap != det::WrapMode::wrap && frame.value().size() <= heavy_pixels) {
    config.wrap = det::WrapMode::wrap;
    run(frame.value(), config);
  }
  return 0;
}
