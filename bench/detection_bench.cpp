// SPDX-License-Identifier: GPL-3.0-or-later
// Latency of detect() (whole call and each stage) on 512/1024/2048 x 64 frames of the real OS0-64
// calibration, with a manhole in view (single-manhole, 2 m, frontal) and without (a manhole-free
// compartment with stiffeners: builtin:manhole-free), one thread. The floor: one streaming pass over the frame's ranges.
// Stage times are the detector's own StageTimings, averaged over the iterations (counters *_ms).

#include <manhole/detection/allocator.hpp>
#include <manhole/detection/detector.hpp>
#include <manhole/geometry/plane.hpp>
#include <manhole/geometry/statistics.hpp>
#include <manhole/sensor/ouster.hpp>
#include <manhole/sim/simulator.hpp>
#include <manhole/sim_testing/sim_frames.hpp>

#include "../detection/src/prepare.hpp"  // internal: the per-pixel pass, exported for tests and this benchmark

#include <benchmark/benchmark.h>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <cstdlib>
#include <vector>
#include <iostream>
#include <map>
#include <tuple>
#include <memory>
#include <string>

using namespace manhole;

namespace {



[[noreturn]] void die(const std::string& m) {
  std::cerr << "detection_bench: " << m << "\n";
  std::exit(1);
}

/// The frame for (columns, with manhole), simulated once (the tests' set-up, sim/testing/), at the world's start.
// The benchmarks' frame at `columns`: the single-manhole scenario from its start (the manhole 2 m ahead),
// or, with `ahead_cm`, the sensor that far in front of the manhole (150: issue 11's frame, 1.5 m).
const sensor::Frame& frame(int columns, bool manhole, int ahead_cm = 0) {
  static std::map<std::tuple<int, bool, int>, sensor::Frame> cache;
  auto key = std::make_tuple(columns, manhole, ahead_cm);
  if (auto it = cache.find(key); it != cache.end()) return it->second;
  try {
    const auto w = sim_testing::SimWorld::from(manhole ? "builtin:single-manhole" : "builtin:manhole-free");
    Eigen::Isometry3d pose = w.world->start_pose();
    if (ahead_cm > 0) pose.translation().x() = 4.0 - ahead_cm / 100.0;  // the manhole's wall is x = 4
    return cache.emplace(key, w.frame(sim_testing::real_geometry(columns), pose, sim::SensorConfig{})).first->second;
  } catch (const std::exception& e) {
    die(e.what());
  }
}

// The per-call distribution the target is stated in (median <= 1 ms, p99 <= 2 ms at 1024 x 64): each
// iteration is 1000 detect() calls timed one by one; counters are the median, p99 and max of the calls
// of the last iteration, in ms of wall-clock time. First with glibc's default allocator settings, then
// (the process stays so: every later benchmark too) with keep_heap_for_realtime() (allocator.hpp).
void latency_distribution(benchmark::State& state, bool keep_heap) {
  if (keep_heap && !detection::keep_heap_for_realtime()) state.SkipWithError("not glibc");
  const int columns = static_cast<int>(state.range(0));
  const auto& f = frame(columns, true);
  auto d = detection::Detector::create();
  if (!d) die(d.message);
  std::vector<double> ms(1000);
  for (auto _ : state) {
    for (auto& m : ms) {
      const auto t0 = std::chrono::steady_clock::now();
      auto r = d.value().detect(f);
      benchmark::DoNotOptimize(r);
      m = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    }
  }
  // geometry/statistics.hpp: the project's one median and (nearest-rank) percentile.
  state.counters["max_ms"] = *std::max_element(ms.begin(), ms.end());
  state.counters["p99_ms"] = manhole::geometry::percentile(ms, 0.99);
  state.counters["median_ms"] = manhole::geometry::median(ms);
  state.SetLabel("1000 calls per iteration, 64x" + std::to_string(columns) + " manhole");
}
void BM_DetectLatencyGlibcDefaults(benchmark::State& state) { latency_distribution(state, false); }
void BM_DetectLatencyKeepHeap(benchmark::State& state) { latency_distribution(state, true); }
BENCHMARK(BM_DetectLatencyGlibcDefaults)->Arg(512)->Arg(1024)->Arg(2048)->ArgName("cols")->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DetectLatencyKeepHeap)->Arg(512)->Arg(1024)->Arg(2048)->ArgName("cols")->Iterations(1)->Unit(benchmark::kMillisecond);

// The published detector's method, written here from its description (../shared/reference/
// published-implementations.md; none of its code) so that our time has a peer measured in the same run
// on the same machine: range image clipped at 5 m, min/max stretch to 8 bits, Canny (20, 60, 3x3),
// findContours(RETR_CCOMP, CHAIN_APPROX_NONE), top-level contours with area > perimeter, the 3x3
// correction (a neighbour replaces the pixel only if > 0.3 m away and > 0.4 m nearer), a RANSAC plane
// (d_thp 0.1 m; our geometry::fit_plane_ransac at 0.99 confidence stands in for PCL's), the inliers'
// axis-aligned extents in the plane's frame (no minimal box), the size gate [0, 0.3, 0.6]-[0.6, 0.9, 1.2] m
// and the normal's pitch < 0.6 rad. No seam, no deck, no through-opening check, no edge refinement.
struct PeerScratch {
  cv::Mat range, image, edges;
  std::vector<std::vector<cv::Point>> contours;
  std::vector<cv::Vec4i> hierarchy;
  manhole::geometry::Points3 rim, inliers;
};
int peer_detect(const sensor::Frame& f, PeerScratch& s) {
  const int H = f.rows, W = f.cols;
  s.range.create(H, W, CV_32F);
  float lo = std::numeric_limits<float>::infinity(), hi = 0.0f;
  for (int i = 0; i < H * W; ++i) {
    float r = f.valid[static_cast<std::size_t>(i)] ? std::min(f.range_m[static_cast<std::size_t>(i)], 5.0f) : 0.0f;
    s.range.ptr<float>()[i] = r;
    if (r > 0.0f) {
      lo = std::min(lo, r);
      hi = std::max(hi, r);
    }
  }
  if (!(hi > lo)) return 0;
  s.range.convertTo(s.image, CV_8U, 255.0 / (hi - lo), -255.0 * lo / (hi - lo));
  cv::Canny(s.image, s.edges, 20.0, 60.0, 3, false);
  s.contours.clear();
  s.hierarchy.clear();
  cv::findContours(s.edges, s.contours, s.hierarchy, cv::RETR_CCOMP, cv::CHAIN_APPROX_NONE);
  int found = 0;
  for (std::size_t ci = 0; ci < s.contours.size(); ++ci) {
    if (s.hierarchy[ci][3] >= 0) continue;  // top level only
    const auto& c = s.contours[ci];
    if (!(cv::contourArea(c) > cv::arcLength(c, true))) continue;
    s.rim.clear();
    for (const auto& p : c) {
      auto at = [&](int y, int x) { return static_cast<std::size_t>(y) * static_cast<std::size_t>(W) + static_cast<std::size_t>(x); };
      std::size_t best = at(p.y, p.x);
      float br = f.valid[best] ? f.range_m[best] : 0.0f;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int y = p.y + dy, x = p.x + dx;
          if (y < 0 || y >= H || x < 0 || x >= W) continue;
          const std::size_t i = at(y, x);
          const float r = f.valid[i] ? f.range_m[i] : 0.0f;
          if (r > 0.3f && (br <= 0.0f || r < br - 0.4f)) {
            best = i;
            br = r;
          }
        }
      if (br > 0.0f) s.rim.push_back(f.xyz[best].cast<double>());
    }
    if (s.rim.size() < 3) continue;
    manhole::geometry::RansacConfig rc;
    rc.inlier_distance_m = 0.1;
    rc.max_iterations = 1000;
    rc.confidence = 0.99;
    rc.seed = ci + 1;
    auto plane = manhole::geometry::fit_plane_ransac(s.rim, rc);
    if (!plane) continue;
    const Eigen::Vector3d n = plane.value().fit.plane.normal;
    if (std::abs(std::asin(std::clamp(n.z(), -1.0, 1.0))) >= 0.6) continue;  // walls only
    // Rotate the inliers so that the normal is x; the extents along x, y, z of the rotated points.
    const Eigen::Matrix3d R = Eigen::Quaterniond::FromTwoVectors(n, Eigen::Vector3d::UnitX()).toRotationMatrix();
    Eigen::Vector3d mn = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), mx = -mn;
    for (std::size_t k : plane.value().inliers) {
      const Eigen::Vector3d q = R * s.rim[k];
      mn = mn.cwiseMin(q);
      mx = mx.cwiseMax(q);
    }
    const Eigen::Vector3d e = mx - mn;
    if (e.x() >= 0.0 && e.x() <= 0.6 && e.y() >= 0.3 && e.y() <= 0.9 && e.z() >= 0.6 && e.z() <= 1.2) ++found;
  }
  return found;
}

// Ours and the peer's method, per call, in one benchmark: counters median_ms (ours), peer_median_ms and
// ratio = ours / peer (the goal of issue 11 §1: <= 0.5). 1000 calls each, interleaved in blocks of 100,
// so that a change in the machine's speed during the run hits both.
void BM_DetectAgainstThePublishedMethod(benchmark::State& state) {
  const int columns = static_cast<int>(state.range(0));
  // OpenCV's own threads: its default (its parallel back end on every core), or 1 (the call's thread only).
  cv::setNumThreads(static_cast<int>(state.range(1)));
  const int ahead_cm = static_cast<int>(state.range(2));
  const auto& f = frame(columns, true, ahead_cm);
  auto d = detection::Detector::create();
  if (!d) die(d.message);
  PeerScratch peer;
  std::vector<double> ours, theirs;
  std::array<std::vector<double>, 4> stages;  // ours: prepare, edges (derivatives + Canny + closing), contours, candidates
  int peer_found = 0;
  std::size_t our_found = 0;
  for (auto _ : state) {
    ours.clear();
    theirs.clear();
    for (auto& st : stages) st.clear();
    for (int block = 0; block < 10; ++block) {
      for (int k = 0; k < 100; ++k) {
        const auto t0 = std::chrono::steady_clock::now();
        auto r = d.value().detect(f);
        ours.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
        our_found = r ? r.value().detections.size() : 0;
        if (r) {
          const auto& tm = r.value().timings;
          stages[0].push_back(tm.prepare_ms);
          stages[1].push_back(tm.canny_ms);
          stages[2].push_back(tm.contours_ms);
          stages[3].push_back(tm.candidates_ms);
        }
        benchmark::DoNotOptimize(r);
      }
      for (int k = 0; k < 100; ++k) {
        const auto t0 = std::chrono::steady_clock::now();
        peer_found = peer_detect(f, peer);
        theirs.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
        benchmark::DoNotOptimize(peer_found);
      }
    }
  }
  state.counters["median_ms"] = manhole::geometry::median(ours);
  state.counters["peer_median_ms"] = manhole::geometry::median(theirs);
  state.counters["ratio"] = manhole::geometry::median(ours) / manhole::geometry::median(theirs);
  const char* stage_names[] = {"prepare_ms", "edges_ms", "contours_ms", "candidates_ms"};
  for (std::size_t k = 0; k < stages.size(); ++k)
    if (!stages[k].empty()) state.counters[stage_names[k]] = manhole::geometry::median(stages[k]);
  state.counters["detections"] = static_cast<double>(our_found);
  state.counters["peer_detections"] = peer_found;
  state.SetLabel("64x" + std::to_string(columns) + " manhole " + (ahead_cm > 0 ? std::to_string(ahead_cm) : std::string("200")) +
                 " cm ahead, 2 x 1000 calls, OpenCV threads " +
                 (state.range(1) < 0 ? std::string("default") : std::to_string(state.range(1))));
  cv::setNumThreads(-1);
}
BENCHMARK(BM_DetectAgainstThePublishedMethod)
    ->ArgsProduct({{1024}, {-1, 1}, {0, 150}})
    ->ArgNames({"cols", "cv_threads", "ahead_cm"})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

// The floor: read every range once (the least any detector must do with the frame).
void BM_FloorSumRanges(benchmark::State& state) {
  const auto& f = frame(static_cast<int>(state.range(0)), true);
  for (auto _ : state) {
    float sum = 0.0f;
    for (float r : f.range_m) sum += r;
    benchmark::DoNotOptimize(sum);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(f.range_m.size() * sizeof(float)));
}
BENCHMARK(BM_FloorSumRanges)->Arg(512)->Arg(1024)->Arg(2048)->ArgName("cols")->Unit(benchmark::kMillisecond);

// The detector's range → 8-bit table at its defaults (1 mm bins to 20 m, image range 0.3-20 m; the last
// entry 255 = no return), for the benchmarks that run its pass without a Detector.
std::vector<std::uint8_t> detector_lut() {
  std::vector<std::uint8_t> lut(20003);
  for (std::size_t i = 0; i + 1 < lut.size(); ++i)
    lut[i] = detection::range_to_u8(static_cast<float>(std::max(1e-9, static_cast<double>(i) / 1000.0)), 0.3, 20.0);
  lut.back() = 255;
  return lut;
}

// The per-pixel pass alone (flags, checks, the 8-bit image with its seam pad) on the single-manhole frame,
// in both vector widths: 0 = automatic (eight lanes with AVX2 where the processor has it), 1 = baseline
// (four lanes: SSE2, NEON). Counter pixels_per_s. The same output either way (detection_tests).
void BM_PreparePass(benchmark::State& state) {
  const auto& f = frame(static_cast<int>(state.range(0)), true);
  const auto width = state.range(1) == 0 ? detection::detail::PassWidth::automatic : detection::detail::PassWidth::baseline;
  const auto lut = detector_lut();
  const int pad = f.cols / 4;
  std::vector<std::uint8_t> image(static_cast<std::size_t>(f.rows) * static_cast<std::size_t>(f.cols + pad)), usable(f.size());
  for (auto _ : state) {
    const auto p = detection::detail::prepare_rows(f, nullptr, lut.data(), lut.size(), 1000.0f, pad, image.data(),
                                                   static_cast<std::size_t>(f.cols + pad), usable.data(), 0, f.rows, width);
    benchmark::DoNotOptimize(p);
    benchmark::ClobberMemory();
  }
  state.counters["pixels_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * static_cast<double>(f.size()), benchmark::Counter::kIsRate);
  state.SetLabel(state.range(1) == 0 ? (detection::detail::prepare_has_wide_pass() ? "automatic (AVX2)" : "automatic (= baseline here)")
                                     : "baseline (four lanes)");
}
BENCHMARK(BM_PreparePass)->ArgsProduct({{1024}, {0, 1}})->ArgNames({"cols", "baseline"})->Unit(benchmark::kMicrosecond);

// OpenCV's Canny on the detector's 8-bit image of the single-manhole frame (64 x 1280 with the seam
// pad), as the published method calls it (on the image: 0) and as ours does (on the 3x3 derivatives,
// computed apart: 1, the derivatives not timed), with OpenCV's default threads (-1) or one (1).
void BM_OpenCvCanny(benchmark::State& state) {
  const auto& f = frame(1024, true);
  const auto lut = detector_lut();
  const int pad = f.cols / 4;
  cv::Mat image(f.rows, f.cols + pad, CV_8UC1), dx, dy, edges;
  std::vector<std::uint8_t> usable(f.size());
  if (!detection::detail::prepare_rows(f, nullptr, lut.data(), lut.size(), 1000.0f, pad, image.data, image.step[0], usable.data(), 0,
                                       f.rows)
           .ok)
    die("prepare_rows: a bad pixel");
  cv::setNumThreads(static_cast<int>(state.range(1)));
  cv::spatialGradient(image, dx, dy, 3, cv::BORDER_REPLICATE);
  const bool derivatives = state.range(0) != 0;
  for (auto _ : state) {
    if (derivatives) cv::Canny(dx, dy, edges, 20.0, 60.0, false);
    else cv::Canny(image, edges, 20.0, 60.0, 3, false);
    benchmark::ClobberMemory();
  }
  cv::setNumThreads(-1);
  state.SetLabel(std::string(derivatives ? "on the derivatives" : "on the 8-bit image") + ", OpenCV threads " +
                 (state.range(1) < 0 ? std::string("default") : std::to_string(state.range(1))));
}
BENCHMARK(BM_OpenCvCanny)->ArgsProduct({{0, 1}, {-1, 1}})->ArgNames({"derivatives", "cv_threads"})->Unit(benchmark::kMicrosecond);

// Stage times (after the latency benchmarks: with the heap kept).
void BM_Detect(benchmark::State& state) {
  const int columns = static_cast<int>(state.range(0));
  const bool manhole = state.range(1) != 0;
  const auto& f = frame(columns, manhole);
  auto d = detection::Detector::create();
  if (!d) die(d.message);
  double prepare = 0, canny = 0, contours = 0, candidates = 0;
  std::size_t detections = 0, cands = 0;
  for (auto _ : state) {
    auto r = d.value().detect(f);
    benchmark::DoNotOptimize(r);
    prepare += r.value().timings.prepare_ms;
    canny += r.value().timings.canny_ms;
    contours += r.value().timings.contours_ms;
    candidates += r.value().timings.candidates_ms;
    detections = r.value().detections.size();
    cands = r.value().candidates.size();
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["prepare_ms"] = prepare / n;
  state.counters["canny_ms"] = canny / n;
  state.counters["contours_ms"] = contours / n;
  state.counters["candidates_ms"] = candidates / n;
  state.counters["detections"] = static_cast<double>(detections);
  state.counters["candidates"] = static_cast<double>(cands);
  state.SetLabel(std::to_string(f.rows) + "x" + std::to_string(columns) + (manhole ? " manhole" : " no manhole"));
}
BENCHMARK(BM_Detect)
    ->ArgsProduct({{512, 1024, 2048}, {1, 0}})
    ->ArgNames({"cols", "manhole"})
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
