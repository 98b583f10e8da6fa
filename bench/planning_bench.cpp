// SPDX-License-Identifier: GPL-3.0-or-later
/// \file
/// Google Benchmark programs for manhole::planning (docs/planning.md, docs/benchmarks.md):
///  - integrate/RES/MODE: one 1024 x 64 frame of the real OS0-64 calibration
///    (../shared/sensors/os0-64-rmf-owl.json rescaled to 1024 columns), simulated at the start of the
///    built-in `straight` tank (σ 1.5 cm), into a fresh map at 0.2 m and 0.1 m, with each insertion mode.
///    Budget: ≤ 15 ms at 0.2 m on one core. `/whole_cubes`: the same with MapConfig::surface_voxels off (the
///    return moments and surface fits are the difference); counter surface_voxels: the surfaces the frame gives.
///  - integrate_flying/0.2m/batched{,/whole_cubes}: the steady state: each iteration integrates the next
///    of 10 frames along a 1 m flight at the start of `straight` (5 cm apart, the yaw turning) into a map
///    that already holds 20 frames of it, as a mission does at every step.
///  - sphere_queries/{octree,grid,grid_with_clearance}: 10 000 robot-sphere checks (r = 0.29 m) at seeded positions in the
///    compartment of a map built from 5 frames.
///  - gain/{octree,grid}: one vertex's volumetric gain (663 rays to 3.5 m).
///  - plan_iteration: one ExplorationPlanner iteration in the half-explored first 3.0 x 3.6 x 2.5 m
///    compartment (3 frames from its first half). Budget: ≤ 50 ms on one core. Counters: its parts.
///  - point_plan/{rrt_connect,rrt_star_0.25s,rrt_star_1s}: the alignment planner around a 2.0 m partition
///    in a mapped 5 x 4 x 2.5 m room (start behind it, goal 1 m in front of the far wall), 10 seeds.
///    Counters: path length (mean, worst) against the shortest route round the partition, OMPL's time.
///  - free_space_components/straight_tank: labelling the whole 13 x 4.6 x 3.5 m map of the straight tank
///    (half of c1 known) for the 0.24 m planning sphere, as the mission does at each selection.

#include <manhole/planning/exploration_planner.hpp>
#include <manhole/planning/route.hpp>
#include <manhole/planning/traversal.hpp>
#include <manhole/planning/volumetric_map.hpp>
#include <manhole/sim/simulator.hpp>
#include <manhole/sim_testing/sim_frames.hpp>

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <iostream>
#include <random>
#include <vector>

namespace {

namespace mp = manhole::planning;
namespace sim = manhole::sim;
namespace sensor = manhole::sensor;

struct Scene {
  std::shared_ptr<const sim::World> world;
  sim::Simulator simulator;
  std::shared_ptr<const sensor::SensorGeometry> geometry;
};

/// The tests' simulated-frame setup (sim/testing/); its failures throw: one line and exit 2.
template <class F>
auto or_exit(F&& set_up) {
  try {
    return set_up();
  } catch (const std::exception& e) {
    std::cerr << "planning_bench: " << e.what() << " (set MANHOLE_SHARED_DIR)\n";
    std::exit(2);
  }
}

const Scene& scene() {
  static Scene s = or_exit([] {
    auto w = manhole::sim_testing::SimWorld::from("builtin:straight");
    return Scene{w.world, std::move(w.simulator), manhole::sim_testing::real_geometry(1024)};
  });
  return s;
}

sensor::Frame frame_at(const Eigen::Vector3d& p, double yaw, std::uint64_t index) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  pose.translation() = p;
  auto f = scene().simulator.simulate(scene().geometry, pose, {}, index);
  if (!f) std::exit(2);
  return std::move(f).value();
}

mp::MapConfig tank_config(double res = 0.2) {
  mp::MapConfig c;
  c.resolution_m = res;
  c.bounds_min_m = {-0.5, -0.5, -0.5};
  c.bounds_max_m = {12.5, 4.1, 3.0};
  return c;
}

// The first compartment about half known: two frames integrated with the range cut at 1.6 m (counter
// known_share in plan_iteration says how much of the compartment's voxels are known).
mp::VolumetricMap half_explored() {
  auto c = tank_config();
  c.max_range_m = 1.6;
  auto m = mp::VolumetricMap::create(c);
  (void)m.value().set_free_sphere({1.0, 1.8, 1.2}, 0.5);
  const Eigen::Vector3d views[] = {{1.0, 1.8, 1.2}, {1.2, 1.2, 1.0}};
  std::uint64_t i = 0;
  for (const auto& v : views) (void)m.value().integrate(frame_at(v, 0.3 * static_cast<double>(i), i)), ++i;
  return std::move(m).value();
}

void integrate_flying(benchmark::State& state, bool surfaces) {
  std::vector<sensor::Frame> frames;
  const Eigen::Vector3d start = scene().world->start_pose().translation();
  for (int k = 0; k < 10; ++k)
    frames.push_back(frame_at(start + Eigen::Vector3d(0.05 * k, 0.02 * (k % 3), 0.0), 0.3 * k, static_cast<std::uint64_t>(k)));
  auto c = tank_config(0.2);
  c.surface_voxels = surfaces;
  auto map = mp::VolumetricMap::create(c);
  for (int pass = 0; pass < 2; ++pass)
    for (const auto& f : frames) (void)map.value().integrate(f);
  std::size_t k = 0;
  for (auto _ : state) {
    auto st = map.value().integrate(frames[k++ % frames.size()]);
    benchmark::DoNotOptimize(st.value().returns);
  }
  if (surfaces) {
    state.counters["surface_voxels"] = static_cast<double>(map.value().statistics().surface_voxels);
    state.counters["borrowed"] = static_cast<double>(map.value().statistics().borrowed_surface_voxels);
  }
}

void integrate(benchmark::State& state, double res, mp::Insertion mode, bool surfaces) {
  const auto frame = frame_at(scene().world->start_pose().translation(), 0.0, 0);
  auto c = tank_config(res);
  c.insertion = mode;
  c.surface_voxels = surfaces;
  std::size_t end_voxels = 0, free_updates = 0;
  for (auto _ : state) {
    state.PauseTiming();
    auto map = mp::VolumetricMap::create(c);
    state.ResumeTiming();
    auto st = map.value().integrate(frame);
    benchmark::DoNotOptimize(st.value().returns);
    end_voxels = st.value().end_voxels;
    free_updates = st.value().free_updates;
  }
  state.counters["end_voxels"] = static_cast<double>(end_voxels);
  state.counters["free_updates"] = static_cast<double>(free_updates);
  state.counters["returns"] = static_cast<double>(frame.size());
  if (surfaces) {  // the surfaces one frame gives (from a fresh map)
    auto map = mp::VolumetricMap::create(c);
    (void)map.value().integrate(frame);
    state.counters["surface_voxels"] = static_cast<double>(map.value().statistics().surface_voxels);
  }
}

void sphere_queries(benchmark::State& state, bool grid, bool prepared) {
  const auto map = half_explored();
  auto snap = map.snapshot(map.bounds());
  if (prepared) snap.prepare_clearance(0.31);
  std::mt19937_64 rng(7);
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 10000; ++i)
    pts.emplace_back(0.3 + 2.4 * static_cast<double>(rng() >> 11) * 0x1.0p-53, 0.3 + 3.0 * static_cast<double>(rng() >> 11) * 0x1.0p-53,
                     0.3 + 1.9 * static_cast<double>(rng() >> 11) * 0x1.0p-53);
  int free = 0;
  for (auto _ : state) {
    free = 0;
    for (const auto& p : pts) free += grid ? snap.sphere_free(p, 0.29) : map.sphere_free(p, 0.29);
    benchmark::DoNotOptimize(free);
  }
  state.counters["free_share"] = free / 10000.0;
}

void gain(benchmark::State& state, bool grid) {
  const auto map = half_explored();
  const auto snap = map.snapshot(map.bounds());
  auto planner = mp::ExplorationPlanner::create();
  mp::GraphVertex g;
  for (auto _ : state) {
    g = grid ? planner.value().gain_at(snap, {1.5, 1.8, 1.2}) : planner.value().gain_at(map, {1.5, 1.8, 1.2});
    benchmark::DoNotOptimize(g.unknown);  // (an int: libbenchmark 1.7's "+r,m" asm can corrupt a double lvalue)
  }
  state.counters["gain_m3"] = g.gain;
  state.counters["unknown"] = g.unknown;
  state.counters["unknown_fraction"] = g.unknown_fraction;
}

void plan_iteration(benchmark::State& state) {
  const auto map = half_explored();
  auto planner = mp::ExplorationPlanner::create();
  mp::PlanResult last;
  double snapshot = 0, graph = 0, gain_ms = 0, search = 0;
  int n = 0;
  for (auto _ : state) {
    auto r = planner.value().plan(map, {{1.0, 1.8, 1.2}, 0.0});
    if (!r) {
      state.SkipWithError(r.message.c_str());
      return;
    }
    snapshot += r.value().snapshot_ms;
    graph += r.value().graph_ms;
    gain_ms += r.value().gain_ms;
    search += r.value().search_ms;
    ++n;
    last = std::move(r).value();
  }
  const Eigen::AlignedBox3d c1(Eigen::Vector3d(0.005, 0.005, 0.005), Eigen::Vector3d(2.995, 3.595, 2.495));
  const auto g = map.snapshot(c1);
  double known = 0;
  for (int z = 0; z < g.dims().z(); ++z)
    for (int y = 0; y < g.dims().y(); ++y)
      for (int x = 0; x < g.dims().x(); ++x) known += g.state_at(g.first() + Eigen::Vector3i(x, y, z)) != mp::VoxelState::unknown;
  state.counters["known_share"] = known / static_cast<double>(g.dims().prod());
  state.counters["frontiers"] = static_cast<double>(last.frontier_vertices);
  state.counters["vertices"] = static_cast<double>(last.vertices);
  state.counters["edges"] = static_cast<double>(last.edges);
  state.counters["snapshot_ms"] = snapshot / n;
  state.counters["graph_ms"] = graph / n;
  state.counters["gain_ms"] = gain_ms / n;
  state.counters["search_ms"] = search / n;
}

// A 5 x 4 x 2.5 m room with a partition across half of it (1 m gaps at both ends), mapped from
// six frames of the real calibration.
struct PartitionRoom {
  mp::VolumetricMap map;
  Eigen::Vector3d start{1.0, 2.0, 1.2}, goal{4.0, 2.0, 1.2};
  double shortest_m = 0.0;  // round the partition's end, corner to corner, for a point (a lower bound)
};
const PartitionRoom& partition_room() {
  static PartitionRoom room = [] {
    const auto room_world = or_exit([] {
      return manhole::sim_testing::SimWorld::from(R"(version: 1
name: partition
compartments:
  - {id: r, min: [0, 0, 0], max: [5, 4, 2.5]}
obstacles:
  - {id: partition, min: [2.4, 1.0, 0], max: [2.6, 3.0, 2.5]}
start: [1.0, 2.0, 1.2]
)");
    });
    mp::MapConfig c;
    c.bounds_min_m = {-0.5, -0.5, -0.5};
    c.bounds_max_m = {5.5, 4.5, 3.0};
    auto m = mp::VolumetricMap::create(c);
    if (!m) std::exit(2);
    std::uint64_t i = 0;
    for (const Eigen::Vector3d& v : {Eigen::Vector3d(1.0, 2.0, 1.2), Eigen::Vector3d(1.2, 0.5, 1.2), Eigen::Vector3d(1.2, 3.5, 1.2),
                                    Eigen::Vector3d(3.8, 0.5, 1.2), Eigen::Vector3d(3.8, 3.5, 1.2), Eigen::Vector3d(4.0, 2.0, 1.2)}) {
      Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
      pose.translation() = v;
      auto f = room_world.simulator.simulate(scene().geometry, pose, {}, i++);
      if (!f || !m.value().integrate(f.value())) std::exit(2);
    }
    (void)m.value().set_free_sphere({1.0, 2.0, 1.2}, 0.5);
    PartitionRoom r{std::move(m).value()};
    const Eigen::Vector3d corner(2.5, 1.0, 1.2);
    r.shortest_m = (corner - r.start).norm() + (r.goal - corner).norm();
    return r;
  }();
  return room;
}

void point_plan(benchmark::State& state, mp::PointAlgorithm algorithm, std::uint32_t max_iterations) {
  const auto& room = partition_room();
  double sum = 0, worst = 0, ompl_ms = 0;
  int n = 0, failed = 0;
  for (auto _ : state) {
    mp::PointPlannerConfig c;
    c.algorithm = algorithm;
    c.max_iterations = max_iterations;
    c.seed = static_cast<std::uint64_t>(n + failed + 1);
    auto planner = mp::PointToPointPlanner::create(c);
    auto p = planner.value().plan(room.map, room.start, room.goal);
    if (!p) {
      if (failed++ == 0) std::cerr << "point_plan: " << p.message << "\n";
      continue;
    }
    sum += p.value().length_m;
    worst = std::max(worst, p.value().length_m);
    ompl_ms += p.value().plan_ms;
    ++n;
  }
  state.counters["length_m"] = n > 0 ? sum / n : 0.0;
  state.counters["worst_length_m"] = worst;
  state.counters["shortest_bound_m"] = room.shortest_m;
  state.counters["ompl_ms"] = n > 0 ? ompl_ms / n : 0.0;
  state.counters["failed"] = failed;
}

void free_space_components(benchmark::State& state) {
  const auto map = half_explored();
  int count = 0;
  for (auto _ : state) {
    auto c = mp::FreeSpaceComponents::build(map, 0.24);
    if (!c) {
      state.SkipWithError(c.message.c_str());
      return;
    }
    count = c.value().count();
    benchmark::DoNotOptimize(count);
  }
  state.counters["components"] = count;
}

const bool registered = [] {
  for (double res : {0.2, 0.1})
    for (auto mode : {mp::Insertion::batched, mp::Insertion::point_cloud, mp::Insertion::point_cloud_discrete})
      for (bool surfaces : {true, false})
        benchmark::RegisterBenchmark(("integrate/" + std::to_string(res).substr(0, 3) + "m/" + std::string(mp::to_string(mode)) +
                                      (surfaces ? "" : "/whole_cubes"))
                                         .c_str(),
                                     integrate, res, mode, surfaces)
            ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("integrate_flying/0.2m/batched", integrate_flying, true)->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("integrate_flying/0.2m/batched/whole_cubes", integrate_flying, false)->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("sphere_queries_10000/octree", sphere_queries, false, false)->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("sphere_queries_10000/grid", sphere_queries, true, false)->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("sphere_queries_10000/grid_with_clearance", sphere_queries, true, true)->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("gain/octree", gain, false)->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("gain/grid", gain, true)->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("plan_iteration/half_explored_compartment", plan_iteration)->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("free_space_components/straight_tank", free_space_components)->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("point_plan/rrt_connect", point_plan, mp::PointAlgorithm::rrt_connect, 50000u)
      ->Iterations(10)->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("point_plan/rrt_star_5000it", point_plan, mp::PointAlgorithm::rrt_star, 5000u)
      ->Iterations(10)->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("point_plan/rrt_star_50000it", point_plan, mp::PointAlgorithm::rrt_star, 50000u)
      ->Iterations(10)->Unit(benchmark::kMillisecond);
  return true;
}();

}  // namespace

BENCHMARK_MAIN();
