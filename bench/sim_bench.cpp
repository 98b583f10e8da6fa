// SPDX-License-Identifier: GPL-3.0-or-later
/// \file
/// Google Benchmark programs for manhole::sim: one simulated frame (ray cast + measurement model +
/// sensor::Frame) of the real OS0-64 calibration (../shared/sensors/os0-64-rmf-owl.json, rescaled to
/// 512 / 1024 / 2048 columns x 64 rows) in the `straight` and `realistic` built-in scenarios, for each
/// ray-casting backend of this build and 1 or 2 threads. The sensor is at the scenario start, turned
/// 20° in yaw, with the default SensorConfig (σ = 1.5 cm). Results: docs/simulator.md.
///
/// The budget is 10 ms per 1024 x 64 frame on the development machine (2 cores).
/// Time is wall time per frame [ms], CPU the CPU time of all threads per frame. Counters: rays_per_s, valid (fraction of pixels with a return) and the
/// mesh size, so that the JSON says what was measured.

#include <manhole/sim/scenario.hpp>
#include <manhole/sim/simulator.hpp>
#include <manhole/sim/world.hpp>
#include <manhole/sim_testing/sim_frames.hpp>

#include <benchmark/benchmark.h>

#include <Eigen/Geometry>

#include <cstdlib>
#include <iostream>
#include <map>
#include <memory>
#include <numbers>
#include <string>

namespace {

namespace sim = manhole::sim;
namespace sensor = manhole::sensor;

/// The real calibration at `columns` (the tests' set-up, sim/testing/), loaded once per column count.
std::shared_ptr<const sensor::SensorGeometry> geometry(int columns) {
  static std::map<int, std::shared_ptr<const sensor::SensorGeometry>> cache;
  if (auto it = cache.find(columns); it != cache.end()) return it->second;
  try {
    return cache[columns] = manhole::sim_testing::real_geometry(columns);
  } catch (const std::exception& e) {
    std::cerr << "sim_bench: " << e.what() << " (set MANHOLE_SHARED_DIR)\n";
    std::exit(2);
  }
}

std::shared_ptr<const sim::World> world(const std::string& name) {
  static std::map<std::string, std::shared_ptr<const sim::World>> cache;
  if (auto it = cache.find(name); it != cache.end()) return it->second;
  auto s = sim::load_scenario("builtin:" + name);
  auto w = sim::World::make(s.value());
  if (!s || !w) {
    std::cerr << "sim_bench: " << s.message << w.message << "\n";
    std::exit(2);
  }
  return cache[name] = std::make_shared<const sim::World>(std::move(w).value());
}

void simulate_frame(benchmark::State& state, std::string scenario, int columns, sim::Backend backend, int threads) {
  const auto w = world(scenario);
  const auto g = geometry(columns);
  auto simulator = sim::Simulator::create(w, {}, sim::SimulatorConfig{backend, threads});
  if (!simulator) {
    state.SkipWithError(simulator.message.c_str());
    return;
  }
  Eigen::Isometry3d pose = w->start_pose();
  pose.rotate(Eigen::AngleAxisd(20.0 * std::numbers::pi / 180.0, Eigen::Vector3d::UnitZ()));
  const sim::SensorConfig config;
  std::uint64_t frame_index = 0;
  double valid = 0.0;
  for (auto _ : state) {
    auto frame = simulator->simulate(g, pose, config, frame_index++);
    benchmark::DoNotOptimize(frame.value().range_m.data());
    if (!frame) {
      state.SkipWithError(frame.message.c_str());
      return;
    }
    std::size_t n = 0;
    for (auto v : frame.value().valid) n += v;
    valid = static_cast<double>(n) / static_cast<double>(frame.value().size());
  }
  const double rays = static_cast<double>(g->rays.size());
  state.counters["rays_per_s"] = benchmark::Counter(rays, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["valid"] = valid;
  state.counters["triangles"] = static_cast<double>(w->mesh().triangles.size());
}

void build_world(benchmark::State& state, std::string scenario, sim::Backend backend) {
  const auto w = world(scenario);
  for (auto _ : state) {
    auto caster = sim::RayCaster::create(w->mesh(), backend);
    benchmark::DoNotOptimize(caster.ok());
  }
  state.counters["triangles"] = static_cast<double>(w->mesh().triangles.size());
}

const bool registered = [] {
  for (sim::Backend backend : {sim::Backend::cgal, sim::Backend::embree}) {
    if (!sim::backend_available(backend)) continue;
    const std::string b(sim::to_string(backend));
    for (const std::string scenario : {"straight", "realistic"}) {
      benchmark::RegisterBenchmark(("build_index/" + scenario + "/" + b).c_str(), build_world, scenario, backend)
          ->Unit(benchmark::kMillisecond);
      for (int columns : {512, 1024, 2048})
        for (int threads : {1, 2})
          benchmark::RegisterBenchmark(
              ("simulate/" + scenario + "/" + std::to_string(columns) + "x64/" + b + "/threads:" + std::to_string(threads))
                  .c_str(),
              simulate_frame, scenario, columns, backend, threads)
              ->Unit(benchmark::kMillisecond)
              ->MeasureProcessCPUTime()  // CPU of all the simulator's threads, not only the caller's
              ->UseRealTime();
    }
  }
  return true;
}();

}  // namespace

BENCHMARK_MAIN();
