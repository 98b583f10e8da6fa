// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/planning/exploration_planner.hpp>
#include <manhole/planning/volumetric_map.hpp>
#include <manhole/sensor/ouster.hpp>
#include <manhole/sim/simulator.hpp>
#include <manhole/sim/vary.hpp>

#include "test_scenes.hpp"

#include <manhole/sim_testing/capped_memory.hpp>

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>

namespace mp = manhole::planning;
using manhole::planning::test::box_scan;
using Eigen::Vector3d;

namespace {

mp::VolumetricMap make_map(mp::MapConfig c = {}) {
  auto m = mp::VolumetricMap::create(c);
  EXPECT_TRUE(m.ok()) << m.message;
  return std::move(m).value();
}

std::string shared_dir() {
  const char* env = std::getenv("MANHOLE_SHARED_DIR");
  return env != nullptr ? env : "../shared";
}

// The simulator of a scenario, and the rays of the real OS0-64 calibration: the frame-making tests.
manhole::sim::Result<manhole::sim::Simulator> simulator_of(const manhole::sim::Scenario& scenario,
                                                           manhole::sim::Backend backend = manhole::sim::Backend::automatic) {
  auto world = manhole::sim::World::make(scenario);
  if (!world) return manhole::sim::Result<manhole::sim::Simulator>::failure(world.status, world.message);
  return manhole::sim::Simulator::create(std::make_shared<const manhole::sim::World>(std::move(world).value()), {},
                                         manhole::sim::SimulatorConfig{backend, 0});
}
auto real_geometry() {
  auto meta = manhole::sensor::load_ouster_metadata(shared_dir() + "/sensors/os0-64-rmf-owl.json");
  using R = decltype(manhole::sensor::make_geometry(meta.value()));
  if (!meta) return R::failure(meta.status, meta.message);
  return manhole::sensor::make_geometry(meta.value());
}

std::filesystem::path temp_dir() {
  auto p = std::filesystem::temp_directory_path() / ("manhole_planning_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(p);
  return p;
}

}  // namespace

TEST(MapConfig, ValidateNamesTheMember) {
  mp::MapConfig c;
  EXPECT_EQ(c.validate(), "");
  c.resolution_m = 0.01;
  EXPECT_NE(c.validate().find("resolution_m"), std::string::npos);
  c = {};
  c.max_range_m = std::nan("");
  EXPECT_NE(c.validate().find("max_range_m"), std::string::npos);
  c = {};
  c.bounds_max_m.x() = c.bounds_min_m.x();
  EXPECT_NE(c.validate().find("bounds"), std::string::npos);
  c = {};
  c.probability_miss = 0.6;
  EXPECT_NE(c.validate().find("probability_miss"), std::string::npos);
  auto m = mp::VolumetricMap::create(c);
  EXPECT_EQ(m.status, mp::Status::invalid_config);
  EXPECT_NE(m.message.find("probability_miss"), std::string::npos);
  c = {};
  c.resolution_m = 0.05;
  EXPECT_EQ(c.validate(), "");  // the finest resolution
}

// REQ: MAP-001
TEST(VolumetricMap, StatesAfterOneWall) {
  for (auto mode : {mp::Insertion::batched, mp::Insertion::point_cloud, mp::Insertion::point_cloud_discrete}) {
    SCOPED_TRACE(std::string(mp::to_string(mode)));
    mp::MapConfig c;
    c.insertion = mode;
    auto map = make_map(c);
    const Vector3d o(0.1, 0.1, 0.1);
    std::vector<Vector3d> wall;
    for (double y = -1.0; y <= 1.0; y += 0.02)
      for (double z = -1.0; z <= 1.0; z += 0.02) wall.emplace_back(2.05, y, z);
    auto st = map.integrate_points(o, wall);
    ASSERT_TRUE(st.ok()) << st.message;
    EXPECT_EQ(st.value().returns, wall.size());
    EXPECT_EQ(map.state({2.05, 0.1, 0.1}), mp::VoxelState::occupied);
    EXPECT_EQ(map.state({1.0, 0.1, 0.1}), mp::VoxelState::free);
    EXPECT_EQ(map.state({0.5, 0.3, 0.1}), mp::VoxelState::free);
    EXPECT_EQ(map.state({2.5, 0.1, 0.1}), mp::VoxelState::unknown);  // behind the wall
    EXPECT_EQ(map.state({-1.0, 0.1, 0.1}), mp::VoxelState::unknown);  // never looked at
    const auto s = map.statistics();
    EXPECT_GT(s.occupied_voxels, 90u);
    EXPECT_GT(s.free_voxels, s.occupied_voxels);
    EXPECT_NEAR(s.known_volume_m3, static_cast<double>(s.free_voxels + s.occupied_voxels) * 0.008, 1e-9);
  }
}

TEST(VolumetricMap, RangeLimits) {
  auto map = make_map();
  const Vector3d o(0.1, 0.1, 0.1);
  std::vector<Vector3d> pts = {{8.1, 0.1, 0.1}, {0.1, 0.3, 0.1}};  // past max range; closer than min range
  auto st = map.integrate_points(o, pts);
  ASSERT_TRUE(st.ok());
  EXPECT_EQ(st.value().too_close, 1u);
  EXPECT_EQ(st.value().beyond_range, 1u);
  EXPECT_EQ(st.value().occupied_updates, 0u);
  EXPECT_EQ(map.state({4.5, 0.1, 0.1}), mp::VoxelState::free);     // free up to 5 m
  EXPECT_EQ(map.state({6.0, 0.1, 0.1}), mp::VoxelState::unknown);  // past it
  EXPECT_EQ(map.state({8.1, 0.1, 0.1}), mp::VoxelState::unknown);
  EXPECT_EQ(map.state({0.1, 0.3, 0.1}), mp::VoxelState::unknown);  // the robot's own return
}

TEST(VolumetricMap, BoundsClipRays) {
  mp::MapConfig c;
  c.bounds_min_m = {-1, -1, -1};
  c.bounds_max_m = {1, 1, 1};
  auto map = make_map(c);
  std::vector<Vector3d> pts = {{3.0, 0.1, 0.1}};
  auto st = map.integrate_points({0.1, 0.1, 0.1}, pts);
  ASSERT_TRUE(st.ok());
  EXPECT_EQ(st.value().occupied_updates, 0u);
  EXPECT_EQ(map.state({0.9, 0.1, 0.1}), mp::VoxelState::free);
  EXPECT_EQ(map.state({1.1, 0.1, 0.1}), mp::VoxelState::unknown);
  EXPECT_EQ(map.state({3.0, 0.1, 0.1}), mp::VoxelState::unknown);
  EXPECT_EQ(map.statistics().occupied_voxels, 0u);
}

// REQ: MAP-001
TEST(VolumetricMap, UnknownIsNotFree) {
  auto map = make_map();
  const Vector3d p(1.0, 1.0, 1.0);
  EXPECT_FALSE(map.sphere_free(p, 0.19));
  EXPECT_FALSE(map.box_free(p, Vector3d::Constant(0.1)));
  EXPECT_FALSE(map.segment_free(p, p + Vector3d::UnitX(), 0.19));
  auto n = map.set_free_sphere(p, 0.6);
  ASSERT_TRUE(n.ok());
  EXPECT_GT(n.value(), 27u);
  EXPECT_TRUE(map.sphere_free(p, 0.19));
  EXPECT_TRUE(map.box_free(p, Vector3d::Constant(0.1)));
  EXPECT_FALSE(map.sphere_free(p, 0.7));  // reaches unknown voxels
  EXPECT_FALSE(map.sphere_free(p, -1.0));
  EXPECT_FALSE(map.sphere_free({std::nan(""), 0, 0}, 0.1));
  EXPECT_EQ(map.set_free_sphere({std::nan(""), 0, 0}, 0.1).status, mp::Status::invalid_argument);
}

// REQ: MAP-002
TEST(VolumetricMap, SegmentThroughAnOccupiedVoxelIsRefused) {
  auto map = make_map();
  const Eigen::AlignedBox3d room(Vector3d(0, 0, 0), Vector3d(3, 3, 2.5));
  ASSERT_TRUE(map.integrate_points({1.5, 1.5, 1.25}, box_scan({1.5, 1.5, 1.25}, room)).ok());
  EXPECT_TRUE(map.segment_free({1.0, 1.0, 1.0}, {2.0, 2.0, 1.5}, 0.19));
  // An obstacle return in the middle of the room.
  std::vector<Vector3d> pt = {{1.5, 1.1, 1.25}};
  ASSERT_TRUE(map.integrate_points({1.5, 0.5, 1.25}, pt).ok());
  ASSERT_EQ(map.state({1.5, 1.1, 1.25}), mp::VoxelState::occupied);
  EXPECT_FALSE(map.segment_free({1.0, 1.1, 1.25}, {2.0, 1.1, 1.25}, 0.0));
  EXPECT_FALSE(map.segment_free({1.0, 1.35, 1.25}, {2.0, 1.35, 1.25}, 0.19));  // 0.15 m from its voxel
  EXPECT_TRUE(map.segment_free({1.0, 1.45, 1.25}, {2.0, 1.45, 1.25}, 0.19));   // 0.25 m from it
  EXPECT_TRUE(map.segment_free({1.0, 1.9, 1.25}, {2.0, 1.9, 1.25}, 0.19));     // 0.5 m away
}

TEST(VolumetricMap, RayCastCountsUnknownUntilTheFirstOccupiedVoxel) {
  auto map = make_map();
  std::vector<Vector3d> wall;
  for (double y = -0.5; y <= 0.5; y += 0.05)
    for (double z = -0.5; z <= 0.5; z += 0.05) wall.emplace_back(1.05, y, z);
  ASSERT_TRUE(map.integrate_points({0.1, 0.1, 0.1}, wall).ok());
  const auto along = map.cast({0.1, 0.1, 0.1}, Vector3d::UnitX(), 3.0);
  EXPECT_TRUE(along.hit);
  EXPECT_EQ(along.unknown, 0);
  EXPECT_GE(along.free, 4);
  const auto away = map.cast({0.1, 0.1, 0.1}, -Vector3d::UnitX(), 1.0);
  EXPECT_FALSE(away.hit);
  EXPECT_GE(away.unknown, 5);
  EXPECT_LE(away.unknown, 6);
}

TEST(VolumetricMap, SnapshotAgreesWithTheOctree) {
  auto map = make_map();
  const Eigen::AlignedBox3d room(Vector3d(0, 0, 0), Vector3d(3, 3.6, 2.5));
  ASSERT_TRUE(map.integrate_points({1.0, 1.8, 1.2}, box_scan({1.0, 1.8, 1.2}, room)).ok());
  const Eigen::AlignedBox3d region(Vector3d(-0.5, -0.5, -0.5), Vector3d(3.5, 4.0, 3.0));
  const auto grid = map.snapshot(region);
  ASSERT_GT(grid.dims().prod(), 0);
  int differ = 0, occupied = 0;
  for (int z = 0; z < grid.dims().z(); ++z)
    for (int y = 0; y < grid.dims().y(); ++y)
      for (int x = 0; x < grid.dims().x(); ++x) {
        const Eigen::Vector3i i = grid.first() + Eigen::Vector3i(x, y, z);
        const Vector3d c = mp::voxel_center(i, grid.resolution_m());
        differ += grid.state_at(i) != map.state(c);
        occupied += grid.state_at(i) == mp::VoxelState::occupied;
      }
  EXPECT_EQ(differ, 0);
  EXPECT_GT(occupied, 500);
  for (const Vector3d& p : {Vector3d(1.0, 1.8, 1.2), Vector3d(2.5, 0.4, 2.1)}) {
    EXPECT_EQ(grid.sphere_free(p, 0.19), map.sphere_free(p, 0.19));
    EXPECT_EQ(grid.segment_free(p, Vector3d(1.5, 2.0, 1.0), 0.19), map.segment_free(p, Vector3d(1.5, 2.0, 1.0), 0.19));
  }
  const auto a = grid.cast({1.0, 1.8, 1.2}, Vector3d(1, 0.3, 0.1), 3.5), b = map.cast({1.0, 1.8, 1.2}, Vector3d(1, 0.3, 0.1), 3.5);
  EXPECT_EQ(a.unknown, b.unknown);
  EXPECT_EQ(a.free, b.free);
  EXPECT_EQ(a.hit, b.hit);
}

// REQ: MAP-001 PERF-002
TEST(VolumetricMap, IntegratesARealCalibrationFrame) {
  auto scenario = manhole::sim::load_scenario("builtin:single-manhole");
  ASSERT_TRUE(scenario.ok()) << scenario.message;
  auto sim = simulator_of(scenario.value());
  ASSERT_TRUE(sim.ok()) << sim.message;
  auto geometry = real_geometry();
  ASSERT_TRUE(geometry.ok()) << geometry.message;
  const Eigen::Isometry3d pose = sim.value().world().start_pose();
  auto frame = sim.value().simulate(geometry.value(), pose, {});
  ASSERT_TRUE(frame.ok()) << frame.message;
  std::set<std::tuple<int, int, int>> occupied[3];
  int k = 0;
  for (auto mode : {mp::Insertion::batched, mp::Insertion::point_cloud, mp::Insertion::point_cloud_discrete}) {
    mp::MapConfig c;
    c.insertion = mode;
    auto map = make_map(c);
    auto st = map.integrate(frame.value());
    ASSERT_TRUE(st.ok()) << st.message;
    EXPECT_GT(st.value().returns, 20000u);
    // The wall with the manhole 2 m ahead (x = 4, inner surface 3.995) is occupied, the air between free.
    EXPECT_EQ(map.state({3.99, 1.0, 1.2}), mp::VoxelState::occupied);
    EXPECT_EQ(map.state({3.0, 1.0, 1.2}), mp::VoxelState::free);
    for (const auto& p : map.occupied_centers()) {
      const Eigen::Vector3i i = mp::voxel_index(p, 0.2);
      occupied[k].insert({i.x(), i.y(), i.z()});
    }
    ++k;
  }
  // The three insertions agree on what is occupied (the batched one traces one ray per end voxel).
  for (int j = 1; j < 3; ++j) {
    std::size_t common = 0;
    for (const auto& v : occupied[0]) common += occupied[j].count(v);
    EXPECT_GT(static_cast<double>(common), 0.97 * static_cast<double>(occupied[0].size())) << j;
  }
}

// REQ: MAP-003
// The tank of `straight` seed 27 --vary (docs/verification.md): four vertical stiffeners 0.19 m deep on
// c1's +x wall, the plate it shares with c2. Ten frames each (a hovering robot) from ten seeded poses in
// c1, of the real OS0-64 beam pattern; afterwards no voxel of the plate's layer may be free: a free
// voxel in a plate is a hole the exploration gain looks through for ever (that mission never finished
// exploring c1). The plate crosses its voxel layer 4.7 cm in, so those voxels are partly air. Two ways
// made holes, both fixed in Insertion::batched: a ray traced to the end voxel's centre instead of the
// return (10 holes with the poses this test drew first), and rays grazing the plate through that air on
// their way to a return a few centimetres on (pose seeds 27, 5 and 12: 10, 1 and 4 holes; of 13 pose
// seeds, 6 left some).
TEST(VolumetricMap, ThePlateBehindSeed27sStiffenersGetsNoHoles) {
  auto base = manhole::sim::load_scenario("builtin:straight");
  ASSERT_TRUE(base.ok()) << base.message;
  auto varied = manhole::sim::vary_scenario(base.value(), 27);
  ASSERT_TRUE(varied.ok()) << varied.message;
  const auto scenario = varied.value().scenario;
  auto geometry = real_geometry();
  ASSERT_TRUE(geometry.ok()) << geometry.message;
  const manhole::sim::CompartmentSpec* c1 = nullptr;
  for (const auto& c : scenario.compartments)
    if (c.id == "c1") c1 = &c;
  ASSERT_NE(c1, nullptr);
  const double wall_x = c1->max_m.x();
  // Both ray casters' frames (the aarch64 build has only CGAL's).
  for (const auto backend : {manhole::sim::Backend::embree, manhole::sim::Backend::cgal}) {
    if (!manhole::sim::backend_available(backend)) continue;
    SCOPED_TRACE(std::string(manhole::sim::to_string(backend)));
    auto sim = simulator_of(scenario, backend);
    ASSERT_TRUE(sim.ok()) << sim.message;
    // Three sets of ten poses: seed 27's, and seeds 5 and 12, which also left holes of the second kind.
    for (const std::uint64_t pose_seed : {27u, 5u, 12u}) {
      SCOPED_TRACE("pose seed " + std::to_string(pose_seed));
      auto map = make_map();  // the default insertion, Insertion::batched
      std::mt19937_64 rng(pose_seed);
      std::uniform_real_distribution<double> ux(c1->min_m.x() + 0.5, c1->max_m.x() - 0.5), uy(c1->min_m.y() + 0.5, c1->max_m.y() - 0.5),
          uz(c1->min_m.z() + 0.5, c1->max_m.z() - 0.5), yaw(-3.14159, 3.14159);
      for (int k = 0; k < 10; ++k) {
        Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
        // One draw per statement: the order in which a call's arguments are evaluated is unspecified
        // (GCC takes Vector3d(ux(rng), uy(rng), uz(rng)) right to left on x86-64, left to right on
        // aarch64), and other poses are another test.
        const double x = ux(rng);
        const double y = uy(rng);
        const double z = uz(rng);
        const double a = yaw(rng);
        pose.translation() = Vector3d(x, y, z);
        pose.linear() = Eigen::AngleAxisd(a, Vector3d::UnitZ()).toRotationMatrix();
        for (int r = 0; r < 10; ++r) {
          auto frame = sim.value().simulate(geometry.value(), pose, {}, static_cast<std::uint64_t>(k * 100 + r));
          ASSERT_TRUE(frame.ok()) << frame.message;
          ASSERT_TRUE(map.integrate(frame.value()).ok());
        }
      }
      int free = 0, occupied = 0, layer = 0;
      std::string where;
      const Eigen::Vector3i lo = mp::voxel_index(Vector3d(wall_x + 0.001, c1->min_m.y() + 0.2, c1->min_m.z() + 0.2), 0.2);
      const Eigen::Vector3i hi = mp::voxel_index(Vector3d(wall_x + 0.001, c1->max_m.y() - 0.2, c1->max_m.z() - 0.2), 0.2);
      for (int j = lo.y(); j <= hi.y(); ++j)
        for (int k = lo.z(); k <= hi.z(); ++k) {
          const Vector3d centre = 0.2 * Vector3d(lo.x() + 0.5, j + 0.5, k + 0.5);
          // Skip the manhole's column of voxels: free space through the opening is right.
          bool opening = false;
          for (const auto& m : scenario.manholes)
            opening = opening || ((m.center_m - centre).cwiseAbs().array() < Eigen::Array3d(0.5, 0.6, 0.7)).all();
          if (opening) continue;
          ++layer;
          occupied += map.state(centre) == mp::VoxelState::occupied ? 1 : 0;
          if (map.state(centre) == mp::VoxelState::free) {
            ++free;
            if (where.size() < 300) where += " (" + std::to_string(centre.y()).substr(0, 4) + ", " + std::to_string(centre.z()).substr(0, 4) + ")";
          }
        }
      EXPECT_GT(layer, 100);
      EXPECT_EQ(free, 0) << "free voxels of " << layer << " in the plate at y, z =" << where;
      EXPECT_GT(occupied, layer * 3 / 4) << "of " << layer << ": the plate is seen, not left unknown";
    }
  }
}

#if !defined(__SANITIZE_ADDRESS__)
// Out of memory inside integrate() is a status, never an exception out of the library: in a child
// process whose address space is capped 64 MB above what it uses, the per-frame mark grid of a 5 cm map
// reaching 50 m (1000^3 bytes inside these bounds) cannot be had.
[[noreturn]] void integrate_with_capped_memory() {
  mp::MapConfig c;
  c.resolution_m = 0.05;
  c.max_range_m = 50.0;
  c.bounds_min_m = Vector3d::Constant(-25.0);
  c.bounds_max_m = Vector3d::Constant(25.0);
  auto map = mp::VolumetricMap::create(c);
  if (!map) std::_Exit(3);
  const std::vector<Vector3d> points{Vector3d(1.0, 0.0, 0.0), Vector3d(0.0, 2.0, 0.0)};
  if (!manhole::sim_testing::cap_address_space(64ul << 20)) std::_Exit(5);
  auto r = map.value().integrate_points(Vector3d::Zero(), points);
  std::_Exit(r.status == mp::Status::internal_error && r.message.find("out of memory") != std::string::npos ? 0 : 6);
}

// REQ: PLN-005
TEST(VolumetricMapDeathTest, OutOfMemoryIsAStatusNotATermination) {
  if (manhole::sim_testing::under_emulation()) {
    GTEST_SKIP() << "under emulation (qemu-user): RLIMIT_AS would cap the emulator's own reservation of the "
                    "guest address space, not the map's allocations; run natively (on the board)";
  }
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(integrate_with_capped_memory(), ::testing::ExitedWithCode(0), "");
}
#endif

TEST(VolumetricMap, RefusesABadFrame) {
  auto map = make_map();
  manhole::sensor::Frame f;
  f.rows = 2;
  f.cols = 2;
  f.range_m.assign(3, 1.0f);  // wrong size
  auto st = map.integrate(f);
  EXPECT_EQ(st.status, mp::Status::invalid_frame);
  EXPECT_FALSE(st.message.empty());
  EXPECT_EQ(map.integrate_points({std::nan(""), 0, 0}, {}).status, mp::Status::invalid_argument);
  // Non-finite returns are skipped, not integrated.
  std::vector<Vector3d> pts = {{std::nan(""), 0, 0}, {1.05, 0.05, 0.05}};
  auto ok = map.integrate_points({0.05, 0.05, 0.05}, pts);
  ASSERT_TRUE(ok.ok());
  EXPECT_EQ(ok.value().returns, 1u);
}

TEST(VolumetricMap, WritesBtPlyAndPng) {
  auto map = make_map();
  const Eigen::AlignedBox3d room(Vector3d(0, 0, 0), Vector3d(3, 3, 2.5));
  ASSERT_TRUE(map.integrate_points({1.5, 1.5, 1.2}, box_scan({1.5, 1.5, 1.2}, room)).ok());
  const auto dir = temp_dir();
  ASSERT_TRUE(map.write_bt((dir / "m.bt").string()).ok());
  ASSERT_TRUE(map.write_occupied_ply((dir / "m.ply").string()).ok());
  std::vector<Vector3d> path = {{1.5, 1.5, 1.2}, {2.0, 1.0, 1.2}};
  ASSERT_TRUE(map.write_top_down_png((dir / "m.png").string(), 0.0, 2.5, path, path).ok());
  std::ifstream bt(dir / "m.bt", std::ios::binary);
  std::string head(30, '\0');
  bt.read(head.data(), 30);
  EXPECT_EQ(head.rfind("# Octomap OcTree binary file", 0), 0u);
  std::ifstream ply(dir / "m.ply");
  std::string line;
  std::getline(ply, line);
  EXPECT_EQ(line, "ply");
  std::size_t vertices = 0;
  while (std::getline(ply, line))
    if (line.rfind("element vertex ", 0) == 0) vertices = std::stoul(line.substr(15));
  EXPECT_EQ(vertices, map.occupied_centers().size());
  EXPECT_GT(std::filesystem::file_size(dir / "m.png"), 100u);
  EXPECT_EQ(map.write_bt("/nonexistent-dir/m.bt").status, mp::Status::io_error);
  EXPECT_EQ(map.write_occupied_ply("/nonexistent-dir/m.ply").status, mp::Status::io_error);
  EXPECT_EQ(map.write_top_down_png("/nonexistent-dir/m.png", 0, 1).status, mp::Status::io_error);
  EXPECT_EQ(map.write_top_down_png((dir / "x.png").string(), 2, 1).status, mp::Status::invalid_argument);
  std::filesystem::remove_all(dir);
}

TEST(VolumetricMap, GainFallsAsTheMapFills) {
  auto map = make_map();
  auto planner = mp::ExplorationPlanner::create();
  ASSERT_TRUE(planner.ok());
  const Eigen::AlignedBox3d room(Vector3d(0, 0, 0), Vector3d(3, 3.6, 2.5));
  const Vector3d p(1.5, 1.8, 1.2);
  const auto g0 = planner.value().gain_at(map, p);
  ASSERT_TRUE(map.integrate_points({0.8, 0.8, 1.0}, box_scan({0.8, 0.8, 1.0}, room, 90, 30, 45)).ok());
  const auto g1 = planner.value().gain_at(map, p);
  ASSERT_TRUE(map.integrate_points({2.2, 2.8, 1.4}, box_scan({2.2, 2.8, 1.4}, room, 360, 90, 45)).ok());
  const auto g2 = planner.value().gain_at(map, p);
  EXPECT_GT(g0.gain, g1.gain);
  EXPECT_GT(g1.gain, g2.gain);
  EXPECT_NEAR(g0.unknown_fraction, 1.0, 1e-12);
  EXPECT_LT(g2.unknown_fraction, g1.unknown_fraction);
}

TEST(OccupancyGrid, ClearanceAcceleratorGivesTheSameAnswers) {
  auto map = make_map();
  const Eigen::AlignedBox3d room(Vector3d(0, 0, 0), Vector3d(3, 3.6, 2.5));
  ASSERT_TRUE(map.integrate_points({1.0, 1.8, 1.2}, box_scan({1.0, 1.8, 1.2}, room)).ok());
  ASSERT_TRUE(map.integrate_points({2.2, 1.0, 1.0}, box_scan({2.2, 1.0, 1.0}, room, 120, 30, 40)).ok());
  const Eigen::AlignedBox3d region(Vector3d(-0.5, -0.5, -0.5), Vector3d(3.5, 4.0, 3.0));
  auto plain = map.snapshot(region);
  auto fast = map.snapshot(region);
  fast.prepare_clearance(0.31);
  std::mt19937_64 rng(3);
  auto u = [&] { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
  int free_count = 0;
  for (int i = 0; i < 20000; ++i) {
    const Vector3d p(-0.2 + 3.4 * u(), -0.2 + 4.0 * u(), -0.2 + 2.9 * u()), q(-0.2 + 3.4 * u(), -0.2 + 4.0 * u(), -0.2 + 2.9 * u());
    const double r = 0.31 * u();
    ASSERT_EQ(fast.sphere_free(p, r), plain.sphere_free(p, r)) << p.transpose() << " r " << r;
    ASSERT_EQ(fast.sphere_free(p, 0.4), plain.sphere_free(p, 0.4));  // above the prepared radius: exact path
    if (i % 10 == 0) {
      ASSERT_EQ(fast.segment_free(p, q, 0.29), plain.segment_free(p, q, 0.29));
    }
    free_count += plain.sphere_free(p, r);
  }
  EXPECT_GT(free_count, 5000);  // the test sees both answers
}
