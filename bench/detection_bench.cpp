// SPDX-License-Identifier: GPL-3.0-or-later
// Latency of detect() (whole call and each stage) on 512/1024/2048 x 64 frames of the real OS0-64
// calibration, with a manhole in view (single-manhole, 2 m, frontal) and without (a manhole-free
// compartment with stiffeners: builtin:manhole-free), one thread. The floor: one streaming pass over the frame's ranges.
// Stage times are the detector's own StageTimings, averaged over the iterations (counters *_ms).

#include <manhole/detection/allocator.hpp>
#include <manhole/detection/detector.hpp>
#include <manhole/geometry/statistics.hpp>
#include <manhole/sensor/ouster.hpp>
#include <manhole/sim/scenario.hpp>
#include <manhole/sim/simulator.hpp>
#include <manhole/sim/world.hpp>

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <vector>
#include <iostream>
#include <map>
#include <memory>
#include <string>

using namespace manhole;

namespace {



[[noreturn]] void die(const std::string& m) {
  std::cerr << "detection_bench: " << m << "\n";
  std::exit(1);
}

/// The frame for (columns, with manhole), simulated once.
const sensor::Frame& frame(int columns, bool manhole) {
  static std::map<std::pair<int, bool>, sensor::Frame> cache;
  auto key = std::make_pair(columns, manhole);
  if (auto it = cache.find(key); it != cache.end()) return it->second;
  const std::string shared = std::getenv("MANHOLE_SHARED_DIR") ? std::getenv("MANHOLE_SHARED_DIR") : MANHOLE_BENCH_SHARED_DIR;
  auto meta = sensor::load_ouster_metadata(shared + "/sensors/os0-64-rmf-owl.json");
  if (!meta) die(meta.message);
  auto m = sensor::with_columns(meta.value, columns);
  if (!m) die(m.message);
  auto g = sensor::make_geometry(m.value);
  if (!g) die(g.message);
  auto sc = manhole ? sim::load_scenario("builtin:single-manhole") : sim::load_scenario("builtin:manhole-free");
  if (!sc) die(sc.message);
  auto w = sim::World::make(sc.value);
  if (!w) die(w.message);
  auto world = std::make_shared<const sim::World>(std::move(w.value));
  auto s = sim::Simulator::create(world);
  if (!s) die(s.message);
  auto f = s.value.simulate(g.value, world->start_pose(), sim::SensorConfig{}, 0);
  if (!f) die(f.message);
  return cache.emplace(key, std::move(f.value)).first->second;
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
      auto r = d.value.detect(f);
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
    auto r = d.value.detect(f);
    benchmark::DoNotOptimize(r);
    prepare += r.value.timings.prepare_ms;
    canny += r.value.timings.canny_ms;
    contours += r.value.timings.contours_ms;
    candidates += r.value.timings.candidates_ms;
    detections = r.value.detections.size();
    cands = r.value.candidates.size();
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
