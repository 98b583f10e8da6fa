// SPDX-License-Identifier: GPL-3.0-or-later
// Bad configurations and bad arguments of the planning module (PLN-005): every config member out of
// range is invalid_config with its name in the message, and every non-finite or out-of-range argument a
// status (or the documented "not free" / empty answer), never an exception.
#include <manhole/planning/exploration_planner.hpp>
#include <manhole/planning/occupancy_grid.hpp>
#include <manhole/planning/route.hpp>
#include <manhole/planning/traversal.hpp>
#include <manhole/planning/volumetric_map.hpp>

#include "test_scenes.hpp"
#include "../src/voxel_queries.hpp"  // internal: the query templates, tested with a counting Lookup

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

namespace mp = manhole::planning;
using manhole::planning::test::box_scan;
using Eigen::Vector3d;

namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

bool names(const std::string& message, const std::string& what) { return message.find(what) != std::string::npos; }

// One bad value of one member: `set` changes a default config, `member` must be named by validate().
template <class Config>
struct Bad {
  std::string member;
  std::function<void(Config&)> set;
};

template <class Config>
void expect_each_named(const std::vector<Bad<Config>>& cases) {
  EXPECT_EQ(Config{}.validate(), "");
  for (const auto& b : cases) {
    Config c;
    b.set(c);
    const std::string why = c.validate();
    EXPECT_TRUE(names(why, b.member)) << b.member << ": \"" << why << "\"";
  }
}

// A 3 x 3.6 x 2.5 m room scanned from two points, with the robot's own sphere free.
mp::VolumetricMap scanned_room() {
  const Eigen::AlignedBox3d room(Vector3d(0, 0, 0), Vector3d(3.0, 3.6, 2.5));
  mp::MapConfig c;
  c.bounds_min_m = Vector3d::Constant(-0.5);
  c.bounds_max_m = Vector3d(3.5, 4.1, 3.0);
  auto m = mp::VolumetricMap::create(c);
  EXPECT_TRUE(m.ok()) << m.message;
  for (const Vector3d& v : {Vector3d(1.0, 1.0, 1.2), Vector3d(2.0, 2.6, 1.2)})
    EXPECT_TRUE(m.value().integrate_points(v, box_scan(v, room, 180, 46, 45.0)).ok());
  EXPECT_TRUE(m.value().set_free_sphere(Vector3d(1.0, 1.0, 1.2), 0.5).ok());
  return std::move(m).value();
}

}  // namespace

// REQ: PLN-005
TEST(PlanningConfig, EveryMapConfigMemberIsNamed) {
  using C = mp::MapConfig;
  expect_each_named<C>({
      {"resolution_m", [](C& c) { c.resolution_m = kNan; }},
      {"resolution_m", [](C& c) { c.resolution_m = 0.04; }},
      {"resolution_m", [](C& c) { c.resolution_m = 1.5; }},
      {"max_range_m", [](C& c) { c.max_range_m = 0.0; }},
      {"max_range_m", [](C& c) { c.max_range_m = kInf; }},
      {"min_range_m", [](C& c) { c.min_range_m = kNan; }},
      {"min_range_m", [](C& c) { c.min_range_m = -0.1; }},
      {"min_range_m", [](C& c) { c.min_range_m = c.max_range_m; }},
      {"bounds_min_m / bounds_max_m: must be finite", [](C& c) { c.bounds_min_m.y() = kNan; }},
      {"bounds_min_m / bounds_max_m: must be finite", [](C& c) { c.bounds_max_m.z() = kInf; }},
      {"every side must be at least one voxel", [](C& c) { c.bounds_max_m.y() = c.bounds_min_m.y() + 0.1; }},
      {"every side must be at least one voxel", [](C& c) { c.bounds_max_m.z() = c.bounds_min_m.z() - 1.0; }},
      {"beyond OctoMap's key range", [](C& c) { c.bounds_min_m.x() = -7000.0; }},
      {"beyond OctoMap's key range", [](C& c) { c.bounds_max_m.z() = 6001.0; }},
      {"probability_hit", [](C& c) { c.probability_hit = 0.5; }},
      {"probability_hit", [](C& c) { c.probability_hit = 1.0; }},
      {"probability_hit", [](C& c) { c.probability_hit = kNan; }},
      {"probability_miss", [](C& c) { c.probability_miss = 0.0; }},
      {"probability_miss", [](C& c) { c.probability_miss = 0.5; }},
      {"clamping_min", [](C& c) { c.clamping_min = 0.0; }},
      {"clamping_min", [](C& c) { c.clamping_min = kNan; }},
      {"clamping_max", [](C& c) { c.clamping_max = 1.0; }},
      {"clamping_max", [](C& c) { c.clamping_max = c.clamping_min; }},
      {"occupied_threshold", [](C& c) { c.occupied_threshold = kNan; }},
      {"occupied_threshold", [](C& c) { c.occupied_threshold = c.clamping_min; }},
      {"occupied_threshold", [](C& c) { c.occupied_threshold = c.clamping_max; }},
      {"insertion", [](C& c) { c.insertion = static_cast<mp::Insertion>(7); }},
  });
}

// REQ: PLN-005
TEST(PlanningConfig, EveryPlannerConfigMemberIsNamed) {
  using C = mp::PlannerConfig;
  expect_each_named<C>({
      {"local_box_half_m", [](C& c) { c.local_box_half_m.x() = kNan; }},
      {"local_box_half_m", [](C& c) { c.local_box_half_m.z() = 0.0; }},
      {"edge_min_m", [](C& c) { c.edge_min_m = -0.1; }},
      {"edge_min_m", [](C& c) { c.edge_min_m = kNan; }},
      {"edge_max_m", [](C& c) { c.edge_max_m = kInf; }},
      {"edge_max_m", [](C& c) { c.edge_max_m = c.edge_min_m; }},
      {"rrg_radius_m", [](C& c) { c.rrg_radius_m = -1.0; }},
      {"rrg_radius_m", [](C& c) { c.rrg_radius_m = kNan; }},
      {"max_rrg_neighbours", [](C& c) { c.max_rrg_neighbours = -1; }},
      {"max_vertices", [](C& c) { c.max_vertices = 1; }},
      {"max_vertices", [](C& c) { c.max_vertices = 100001; }},
      {"max_samples", [](C& c) { c.max_samples = 0; }},
      {"max_samples", [](C& c) { c.max_samples = 10000001; }},
      {"robot_radius_m", [](C& c) { c.robot_radius_m = kNan; }},
      {"safety_margin_m", [](C& c) { c.safety_margin_m = -0.01; }},
      {"safety_margin_m", [](C& c) { c.safety_margin_m = kInf; }},
      {"gain_range_m", [](C& c) { c.gain_range_m = 0.0; }},
      {"gain_azimuth_step_deg", [](C& c) { c.gain_azimuth_step_deg = 0.0; }},
      {"gain_azimuth_step_deg", [](C& c) { c.gain_azimuth_step_deg = 361.0; }},
      {"gain_elevation_step_deg", [](C& c) { c.gain_elevation_step_deg = kNan; }},
      {"gain_elevation_step_deg", [](C& c) { c.gain_elevation_step_deg = 181.0; }},
      {"gain_elevation_half_fov_deg", [](C& c) { c.gain_elevation_half_fov_deg = kNan; }},
      {"gain_elevation_half_fov_deg", [](C& c) { c.gain_elevation_half_fov_deg = -1.0; }},
      {"gain_elevation_half_fov_deg", [](C& c) { c.gain_elevation_half_fov_deg = 91.0; }},
      {"distance_decay_per_m", [](C& c) { c.distance_decay_per_m = -0.01; }},
      {"distance_decay_per_m", [](C& c) { c.distance_decay_per_m = kNan; }},
      {"frontier_unknown_fraction", [](C& c) { c.frontier_unknown_fraction = kNan; }},
      {"frontier_unknown_fraction", [](C& c) { c.frontier_unknown_fraction = 0.0; }},
      {"frontier_unknown_fraction", [](C& c) { c.frontier_unknown_fraction = 1.0; }},
      {"frontier_min_unknown", [](C& c) { c.frontier_min_unknown = -1; }},
      {"max_path_length_m", [](C& c) { c.max_path_length_m = 0.0; }},
      {"keep_out_margin_m", [](C& c) { c.keep_out_margin_m = -0.1; }},
      {"keep_out_margin_m", [](C& c) { c.keep_out_margin_m = kNan; }},
  });
}

// REQ: PLN-005
TEST(PlanningConfig, EveryPointPlannerAndViewConfigMemberIsNamed) {
  using P = mp::PointPlannerConfig;
  expect_each_named<P>({
      {"robot_radius_m", [](P& c) { c.robot_radius_m = 0.0; }},
      {"robot_radius_m", [](P& c) { c.robot_radius_m = kNan; }},
      {"safety_margin_m", [](P& c) { c.safety_margin_m = -0.1; }},
      {"safety_margin_m", [](P& c) { c.safety_margin_m = kNan; }},
      {"max_iterations", [](P& c) { c.max_iterations = 0; }},
      {"max_iterations", [](P& c) { c.max_iterations = 1'000'001; }},
      {"safety_timeout_s", [](P& c) { c.safety_timeout_s = kNan; }},
      {"safety_timeout_s", [](P& c) { c.safety_timeout_s = 0.0; }},
      {"safety_timeout_s", [](P& c) { c.safety_timeout_s = 601.0; }},
      {"range_m", [](P& c) { c.range_m = -1.0; }},
      {"region_margin_m", [](P& c) { c.region_margin_m = -1.0; }},
      {"region_margin_m", [](P& c) { c.region_margin_m = kInf; }},
      {"shortcut_rounds", [](P& c) { c.shortcut_rounds = -1; }},
      {"shortcut_rounds", [](P& c) { c.shortcut_rounds = 101; }},
      {"algorithm", [](P& c) { c.algorithm = static_cast<mp::PointAlgorithm>(5); }},
  });
  using V = mp::ViewConfig;
  expect_each_named<V>({
      {"standoff_m", [](V& c) { c.standoff_m = 0.0; }},
      {"standoff_m", [](V& c) { c.standoff_m = kNan; }},
      {"min_elevation_deg", [](V& c) { c.min_elevation_deg = kNan; }},
      {"min_elevation_deg", [](V& c) { c.min_elevation_deg = -91.0; }},
      {"min_elevation_deg", [](V& c) { c.min_elevation_deg = 0.0; }},
      {"max_elevation_deg", [](V& c) { c.max_elevation_deg = 0.0; }},
      {"max_elevation_deg", [](V& c) { c.max_elevation_deg = 91.0; }},
      {"fov_margin_deg", [](V& c) { c.fov_margin_deg = kNan; }},
      {"fov_margin_deg", [](V& c) { c.fov_margin_deg = -1.0; }},
      {"fov_margin_deg", [](V& c) { c.fov_margin_deg = 45.0; }},  // nothing left below the top beam
      {"fov_margin_deg", [](V& c) {
         c.min_elevation_deg = -10.0;  // the bottom beam's limit would reach 0
         c.fov_margin_deg = 10.0;
       }},
      {"view_ranges_m: needs at least one range", [](V& c) { c.view_ranges_m.clear(); }},
      {"view_ranges_m[]", [](V& c) { c.view_ranges_m = {2.0, 0.0}; }},
      {"view_ranges_m[]", [](V& c) { c.view_ranges_m = {21.0}; }},
      {"view_ranges_m[]", [](V& c) { c.view_ranges_m = {kNan}; }},
      {"azimuths", [](V& c) { c.azimuths = 0; }},
      {"azimuths", [](V& c) { c.azimuths = 361; }},
      {"axis_lifts_m[]", [](V& c) { c.axis_lifts_m = {0.1, 0.0}; }},
      {"axis_lifts_m[]", [](V& c) { c.axis_lifts_m = {1.5}; }},
      {"axis_lifts_m[]", [](V& c) { c.axis_lifts_m = {kNan}; }},
      {"axis_standoffs_m[]", [](V& c) { c.axis_standoffs_m = {0.0}; }},
      {"axis_standoffs_m[]", [](V& c) { c.axis_standoffs_m = {kNan}; }},
  });
}

// REQ: PLN-005
TEST(PlanningStatus, EveryEnumHasItsNameAndAnUnknownValueIsNamedUnknown) {
  EXPECT_EQ(mp::to_string(mp::Status::ok), "ok");
  EXPECT_EQ(mp::to_string(mp::Status::invalid_config), "invalid_config");
  EXPECT_EQ(mp::to_string(mp::Status::invalid_frame), "invalid_frame");
  EXPECT_EQ(mp::to_string(mp::Status::invalid_argument), "invalid_argument");
  EXPECT_EQ(mp::to_string(mp::Status::start_not_free), "start_not_free");
  EXPECT_EQ(mp::to_string(mp::Status::no_vertex), "no_vertex");
  EXPECT_EQ(mp::to_string(mp::Status::no_path), "no_path");
  EXPECT_EQ(mp::to_string(mp::Status::io_error), "io_error");
  EXPECT_EQ(mp::to_string(static_cast<mp::Status>(42)), "unknown");
  EXPECT_EQ(mp::to_string(mp::VoxelState::unknown), "unknown");
  EXPECT_EQ(mp::to_string(mp::VoxelState::free), "free");
  EXPECT_EQ(mp::to_string(mp::VoxelState::occupied), "occupied");
  EXPECT_EQ(mp::to_string(static_cast<mp::VoxelState>(9)), "unknown");
  EXPECT_EQ(mp::to_string(mp::Insertion::batched), "batched");
  EXPECT_EQ(mp::to_string(mp::Insertion::point_cloud), "point_cloud");
  EXPECT_EQ(mp::to_string(mp::Insertion::point_cloud_discrete), "point_cloud_discrete");
  EXPECT_EQ(mp::to_string(static_cast<mp::Insertion>(9)), "unknown");
  EXPECT_EQ(mp::to_string(mp::PointAlgorithm::rrt_connect), "rrt_connect");
  EXPECT_EQ(mp::to_string(mp::PointAlgorithm::rrt_star), "rrt_star");
  EXPECT_EQ(mp::to_string(static_cast<mp::PointAlgorithm>(9)), "unknown");
}

// REQ: PLN-005
TEST(PlanningInputs, TheMapRefusesBadArguments) {
  mp::VolumetricMap map;
  for (double r : {-0.1, kNan, kInf}) {
    auto s = map.set_free_sphere(Vector3d(1, 1, 1), r);
    EXPECT_EQ(s.status, mp::Status::invalid_argument) << r;
    EXPECT_TRUE(names(s.message, "set_free_sphere")) << s.message;
  }
  EXPECT_EQ(map.state(Vector3d(kNan, 0, 0)), mp::VoxelState::unknown);
  EXPECT_FALSE(map.box_free(Vector3d(1, 1, 1), Vector3d(-0.1, 0.1, 0.1)));
  EXPECT_FALSE(map.box_free(Vector3d(kNan, 1, 1), Vector3d::Constant(0.1)));
  EXPECT_FALSE(map.segment_free(Vector3d(1, 1, 1), Vector3d(kInf, 1, 1), 0.1));
  EXPECT_FALSE(map.segment_free(Vector3d(1, 1, 1), Vector3d(2, 1, 1), -0.1));
  for (const auto& ray : {map.cast(Vector3d(kNan, 0, 0), Vector3d::UnitX(), 1.0), map.cast(Vector3d::Zero(), Vector3d::Zero(), 1.0),
                          map.cast(Vector3d::Zero(), Vector3d::UnitX(), -1.0), map.cast(Vector3d::Zero(), Vector3d::UnitX(), kNan)}) {
    EXPECT_EQ(ray.unknown + ray.free, 0);
    EXPECT_FALSE(ray.hit);
    EXPECT_FALSE(ray.left_bounds);
  }
  // A ray that starts outside the bounds has left them at once.
  EXPECT_TRUE(map.cast(Vector3d(100, 0, 0), Vector3d::UnitX(), 1.0).left_bounds);
  // Returns seen from an origin whose reach misses the bounds are counted, and change nothing.
  const std::vector<Vector3d> pts = {{100.5, 0, 0}, {kNan, 0, 0}, {101.0, 0.5, 0}};
  auto far = map.integrate_points(Vector3d(100, 0, 0), pts);
  ASSERT_TRUE(far.ok()) << far.message;
  EXPECT_EQ(far->returns, 2u);
  EXPECT_EQ(far->beyond_range, 2u);
  EXPECT_EQ(map.statistics().free_voxels + map.statistics().occupied_voxels, 0u);
  // Snapshots of nothing are empty grids that answer unknown.
  for (const Eigen::AlignedBox3d& region : {Eigen::AlignedBox3d(),  // empty box
                                            Eigen::AlignedBox3d(Vector3d(kNan, 0, 0), Vector3d(1, 1, 1)),
                                            Eigen::AlignedBox3d(Vector3d(50, 50, 50), Vector3d(60, 60, 60))}) {
    const auto g = map.snapshot(region);
    EXPECT_EQ(g.dims().prod(), 0);
    EXPECT_EQ(g.state(Vector3d(55, 55, 55)), mp::VoxelState::unknown);
  }
}

// REQ: PLN-005
// Huge finite coordinates (a pose gone wrong that is not a NaN) lie in no map. voxel_index clamps them
// to ±kMaxVoxelIndex (before: a cast of 5e300 to int, undefined behaviour, INT_MIN on x86), and every
// query of the octree map and of a snapshot grid answers unknown / not free. Before the fix a sphere
// there was "free": its one voxel (at INT_MIN) was farther than the radius, so none was looked up.
TEST(PlanningInputs, HugeFiniteCoordinatesAreUnknownAndNotFree) {
  constexpr int L = mp::kMaxVoxelIndex;
  EXPECT_EQ(mp::voxel_index(Vector3d(1e300, -1e300, 1e19), 0.2), Eigen::Vector3i(L, -L, L));
  EXPECT_EQ(mp::voxel_index(Vector3d(-1e19, 0.3, kNan), 0.2), Eigen::Vector3i(-L, 1, -L));
  EXPECT_EQ(mp::voxel_index(Vector3d(0.3, 1e300, 0.0), 0.0), Eigen::Vector3i(L, L, -L));  // 0/0 is NaN
  auto map = scanned_room();
  const Vector3d inside(1.0, 1.0, 1.2);
  ASSERT_EQ(map.state(inside), mp::VoxelState::free);
  ASSERT_TRUE(map.sphere_free(inside, 0.3));
  const mp::OccupancyGrid grid = map.snapshot(map.bounds());
  mp::OccupancyGrid accelerated = map.snapshot(map.bounds());
  accelerated.prepare_clearance(0.3);
  ASSERT_TRUE(grid.sphere_free(inside, 0.3));
  ASSERT_TRUE(accelerated.sphere_free(inside, 0.3));
  for (const Vector3d& p : {Vector3d(1e300, 1.0, 1.2), Vector3d(1.0, -1e300, 1.2), Vector3d(1.0, 1.0, 1e19),
                            Vector3d(-1e19, 1e300, -1e300), Vector3d(1e300, 1e300, 1e300)}) {
    SCOPED_TRACE(::testing::Message() << p.transpose());
    EXPECT_EQ(map.state(p), mp::VoxelState::unknown);
    EXPECT_FALSE(map.sphere_free(p, 0.3));
    EXPECT_FALSE(map.sphere_free(p, 0.0));
    EXPECT_FALSE(map.box_free(p, Vector3d::Constant(0.1)));
    EXPECT_FALSE(map.segment_free(inside, p, 0.2));
    EXPECT_FALSE(map.segment_free(p, inside, 0.2));
    EXPECT_FALSE(map.segment_free(p, p, 0.2));
    for (const Vector3d& d : {Vector3d(-1, 0, 0), Vector3d(1, 1, 1)}) {
      const auto ray = map.cast(p, d, 10.0);
      EXPECT_TRUE(ray.left_bounds);
      EXPECT_EQ(ray.free + ray.unknown, 0);
      EXPECT_FALSE(ray.hit);
    }
    for (const mp::OccupancyGrid* g : {&grid, static_cast<const mp::OccupancyGrid*>(&accelerated)}) {
      EXPECT_EQ(g->state(p), mp::VoxelState::unknown);
      EXPECT_EQ(g->linear(mp::voxel_index(p, g->resolution_m())), -1);
      EXPECT_FALSE(g->sphere_free(p, 0.3));
      EXPECT_FALSE(g->sphere_free(p, 0.0));
      EXPECT_FALSE(g->box_free(p, Vector3d::Constant(0.1)));
      EXPECT_FALSE(g->segment_free(inside, p, 0.2));
      EXPECT_FALSE(g->segment_free(p, inside, 0.2));
      const auto ray = g->cast(p, Vector3d(-1, 0, 0), 10.0);
      EXPECT_TRUE(ray.left_bounds);
      EXPECT_EQ(ray.free + ray.unknown, 0);
    }
    // The take-off sphere about a huge centre is refused (SAF-001: a free sphere is what the robot
    // stands in, never a place 1e300 m away).
    EXPECT_EQ(map.set_free_sphere(p, 0.5).status, mp::Status::invalid_argument);
  }
  // A grid placed beyond half the index range (where index differences would overflow an int) is empty.
  using S = mp::VoxelState;
  EXPECT_EQ(mp::OccupancyGrid({L / 2 + 1, 0, 0}, {1, 1, 1}, 0.2, std::vector<S>(1, S::free)).dims().prod(), 0);
  EXPECT_EQ(mp::OccupancyGrid({0, -L / 2 - 1, 0}, {1, 1, 1}, 0.2, std::vector<S>(1, S::free)).dims().prod(), 0);
  EXPECT_EQ(mp::OccupancyGrid({0, 0, L / 2 - 1}, {1, 1, 1}, 0.2, std::vector<S>(1, S::free)).dims().prod(), 1);
  for (double res : {0.0, -0.2, kNan, kInf}) {  // so is one without a resolution
    const mp::OccupancyGrid g({0, 0, 0}, {1, 1, 1}, res, std::vector<S>(1, S::free));
    EXPECT_EQ(g.dims().prod(), 0) << res;
    EXPECT_EQ(g.resolution_m(), 0.2) << res;
    EXPECT_FALSE(g.segment_free(Vector3d(0.1, 0.1, 0.1), Vector3d(0.1, 0.1, 0.1), 0.0)) << res;
  }
}

// REQ: PLN-005
// The query templates refuse a sphere, box or segment that reaches outside the mapped index range
// [lo, hi] (everything there is unknown) before they look up a voxel. A Lookup that answers free
// everywhere and counts its calls shows it: before, it was asked for every voxel of a 20 m sphere
// (4.2 million) and the answer was free; for a 1e6 m radius the loop ran ~1e20 steps.
TEST(PlanningInputs, AQueryReachingOutsideTheMappedRangeIsRefusedBeforeAnyLookup) {
  namespace d = mp::detail;
  std::size_t lookups = 0;
  auto all_free = [&lookups](const Eigen::Vector3i&) {
    ++lookups;
    return mp::VoxelState::free;
  };
  const double res = 0.2;
  const Eigen::Vector3i lo(0, 0, 0), hi(49, 49, 49);  // [0, 10) m on each axis
  const Vector3d c(5.0, 5.0, 5.0);
  EXPECT_FALSE(d::sphere_free(all_free, lo, hi, c, 20.0, res));
  EXPECT_FALSE(d::sphere_free(all_free, lo, hi, Vector3d(0.3, 5.0, 5.0), 0.35, res));  // 5 cm below x = 0
  EXPECT_FALSE(d::box_free(all_free, lo, hi, c, Vector3d::Constant(20.0), res));
  EXPECT_FALSE(d::box_free(all_free, lo, hi, c, Vector3d(0.1, 0.1, 5.1), res));  // 10 cm above z = 10
  EXPECT_FALSE(d::segment_free(all_free, lo, hi, c, Vector3d(40.0, 5.0, 5.0), 0.3, res));
  EXPECT_FALSE(d::segment_free(all_free, lo, hi, Vector3d(5.0, -40.0, 5.0), c, 0.3, res));
  EXPECT_FALSE(d::segment_free(all_free, lo, hi, c, c, 20.0, res));
  EXPECT_EQ(lookups, 0u);
  // Inside the range the answers and the lookups are as before: every voxel the sphere meets.
  std::size_t meets = 0;
  for (int z = lo.z(); z <= hi.z(); ++z)
    for (int y = lo.y(); y <= hi.y(); ++y)
      for (int x = lo.x(); x <= hi.x(); ++x) meets += d::distance2_to_voxel(c, {x, y, z}, res) <= 0.5 * 0.5 ? 1 : 0;
  lookups = 0;
  EXPECT_TRUE(d::sphere_free(all_free, lo, hi, c, 0.5, res));
  EXPECT_EQ(lookups, meets);
  EXPECT_GT(meets, 0u);
  EXPECT_TRUE(d::sphere_free(all_free, lo, hi, Vector3d(0.5, 5.0, 5.0), 0.45, res));  // 5 cm above x = 0
  lookups = 0;
  EXPECT_TRUE(d::box_free(all_free, lo, hi, c, Vector3d::Constant(0.3), res));
  EXPECT_EQ(lookups, 64u);  // 4.7 .. 5.3 m: voxels 23 .. 26 on each axis
  EXPECT_TRUE(d::box_free(all_free, lo, hi, c, Vector3d::Constant(4.9), res));  // the whole range
  EXPECT_TRUE(d::segment_free(all_free, lo, hi, Vector3d(1.0, 5.0, 5.0), Vector3d(9.0, 5.0, 5.0), 0.3, res));
  // An empty range (an empty grid) holds nothing.
  lookups = 0;
  EXPECT_FALSE(d::sphere_free(all_free, lo, Eigen::Vector3i(-1, 49, 49), c, 0.0, res));
  EXPECT_FALSE(d::box_free(all_free, lo, Eigen::Vector3i(49, -1, 49), c, Vector3d::Zero(), res));
  EXPECT_EQ(lookups, 0u);
}

// REQ: PLN-005
// A radius or half extent that reaches outside the map is not free, answered at once (before: a 1e6 m
// sphere looped ~1e20 times, and set_free_sphere with it as long); the robot's sphere inside is free as
// before, and set_free_sphere with a huge radius marks the voxels in bounds.
TEST(PlanningInputs, AHugeRadiusOrExtentIsNotFreeAndAnsweredAtOnce) {
  auto map = scanned_room();
  const Vector3d inside(1.0, 1.0, 1.2), next(1.3, 1.0, 1.2);
  mp::OccupancyGrid accelerated = map.snapshot(map.bounds());
  accelerated.prepare_clearance(0.3);
  const mp::OccupancyGrid grid = map.snapshot(map.bounds());
  ASSERT_TRUE(map.sphere_free(inside, 0.3));
  ASSERT_TRUE(map.box_free(inside, Vector3d::Constant(0.2)));
  ASSERT_TRUE(map.segment_free(inside, next, 0.2));
  for (const mp::OccupancyGrid* g : {&grid, static_cast<const mp::OccupancyGrid*>(&accelerated)}) {
    ASSERT_TRUE(g->sphere_free(inside, 0.3));
    ASSERT_TRUE(g->box_free(inside, Vector3d::Constant(0.2)));
    ASSERT_TRUE(g->segment_free(inside, next, 0.2));
  }
  for (double r : {1e3, 1e6, 1e12}) {
    SCOPED_TRACE(r);
    EXPECT_FALSE(map.sphere_free(inside, r));
    EXPECT_FALSE(map.box_free(inside, Vector3d::Constant(r)));
    EXPECT_FALSE(map.box_free(inside, Vector3d(0.1, 0.1, r)));
    EXPECT_FALSE(map.segment_free(inside, next, r));
    EXPECT_FALSE(map.segment_free(inside, inside + Vector3d(r, 0.0, 0.0), 0.2));
    for (const mp::OccupancyGrid* g : {&grid, static_cast<const mp::OccupancyGrid*>(&accelerated)}) {
      EXPECT_FALSE(g->sphere_free(inside, r));
      EXPECT_FALSE(g->box_free(inside, Vector3d::Constant(r)));
      EXPECT_FALSE(g->segment_free(inside, next, r));
    }
  }
  // Bounds (-0.5, -0.5, -0.5) .. (3.5, 4.1, 3.0) at 0.2 m: voxels -3 .. 17, -3 .. 20, -3 .. 14.
  // A take-off sphere of 1e6 m would mark the whole map free: refused at once (radius in [0, 10] m),
  // the map unchanged.
  const auto before = map.statistics().free_voxels;
  EXPECT_EQ(map.set_free_sphere(inside, 1e6).status, mp::Status::invalid_argument);
  EXPECT_EQ(map.statistics().free_voxels, before);
}

// REQ: PLN-005
TEST(PlanningInputs, TheTopDownPictureRefusesBadSlabsAndScales) {
  mp::MapConfig c;
  c.resolution_m = 0.05;
  c.bounds_min_m = Vector3d(-27.5, 0.0, 0.0);  // 1100 x 1 x 1 voxels: 17 600 pixels wide at scale 16
  c.bounds_max_m = Vector3d(27.5, 0.05, 0.05);
  auto wide = mp::VolumetricMap::create(c);
  ASSERT_TRUE(wide.ok()) << wide.message;
  const std::string path = "/nonexistent-dir/never-written.png";
  auto big = wide->write_top_down_png(path, 0.0, 0.05, {}, {}, 16);
  EXPECT_EQ(big.status, mp::Status::invalid_argument);
  EXPECT_TRUE(names(big.message, "larger than 16384 pixels")) << big.message;
  mp::VolumetricMap map;
  for (const auto& [z0, z1, scale] : {std::tuple{kNan, 1.0, 4}, std::tuple{0.0, kInf, 4}, std::tuple{0.0, 1.0, 0},
                                      std::tuple{0.0, 1.0, 17}}) {
    auto r = map.write_top_down_png(path, z0, z1, {}, {}, scale);
    EXPECT_EQ(r.status, mp::Status::invalid_argument);
    EXPECT_TRUE(names(r.message, "scale in 1..16")) << r.message;
  }
  auto slab = map.write_top_down_png(path, 20.0, 30.0);  // above the default bounds (z up to 10 m)
  EXPECT_EQ(slab.status, mp::Status::invalid_argument);
  EXPECT_TRUE(names(slab.message, "misses the bounds")) << slab.message;
}

// REQ: PLN-005
TEST(PlanningInputs, AnOccupancyGridOfTheWrongSizeIsEmptyAndAnswersNotFree) {
  using S = mp::VoxelState;
  const mp::OccupancyGrid short_states({0, 0, 0}, {2, 2, 2}, 0.2, std::vector<S>(7, S::free));
  EXPECT_EQ(short_states.dims().prod(), 0);
  EXPECT_TRUE(short_states.states().empty());
  const mp::OccupancyGrid negative({0, 0, 0}, {-1, -1, 1}, 0.2, std::vector<S>(1, S::free));
  EXPECT_EQ(negative.dims().prod(), 0);
  mp::OccupancyGrid good({0, 0, 0}, {4, 4, 4}, 0.2, std::vector<S>(64, S::free));
  ASSERT_EQ(good.dims().prod(), 64);
  EXPECT_TRUE(good.box().isApprox(Eigen::AlignedBox3d(Vector3d::Zero(), Vector3d::Constant(0.8))));
  EXPECT_EQ(good.state(Vector3d(kNan, 0.1, 0.1)), S::unknown);
  EXPECT_EQ(good.state(Vector3d(0.1, 0.1, 0.1)), S::free);
  // A refused accelerator radius leaves the exact answers.
  for (double r : {kNan, -0.1}) {
    good.prepare_clearance(r);
    EXPECT_TRUE(good.sphere_free(Vector3d(0.4, 0.4, 0.4), 0.1));
    EXPECT_FALSE(good.sphere_free(Vector3d(0.4, 0.4, 0.4), 0.5));  // reaches outside: unknown
  }
  mp::OccupancyGrid empty;
  empty.prepare_clearance(0.3);
  EXPECT_FALSE(empty.sphere_free(Vector3d(0.1, 0.1, 0.1), 0.0));
  EXPECT_FALSE(good.box_free(Vector3d(0.4, 0.4, 0.4), Vector3d(0.1, -0.1, 0.1)));
  EXPECT_TRUE(good.box_free(Vector3d(0.4, 0.4, 0.4), Vector3d::Constant(0.1)));
  for (const auto& ray : {good.cast(Vector3d(kNan, 0, 0), Vector3d::UnitX(), 1.0), good.cast(Vector3d::Zero(), Vector3d::Zero(), 1.0),
                          good.cast(Vector3d::Constant(0.1), Vector3d::UnitX(), -1.0)}) {
    EXPECT_EQ(ray.unknown + ray.free, 0);
    EXPECT_FALSE(ray.hit);
  }
  EXPECT_TRUE(good.cast(Vector3d(-1, 0.1, 0.1), Vector3d::UnitX(), 1.0).left_bounds);
  // Along -y from inside: four free voxels, then the grid's edge before the range.
  const auto out = good.cast(Vector3d(0.1, 0.7, 0.1), -Vector3d::UnitY(), 2.0);
  EXPECT_EQ(out.free, 4);
  EXPECT_TRUE(out.left_bounds);
  EXPECT_FALSE(out.hit);
}

// REQ: PLN-005
TEST(PlanningInputs, PlannersRefuseNonFiniteStatesAndGoals) {
  auto map = scanned_room();
  auto explorer = mp::ExplorationPlanner::create();
  ASSERT_TRUE(explorer.ok());
  auto yaw = explorer.value().plan(map, {Vector3d(1.0, 1.0, 1.2), kNan});
  EXPECT_EQ(yaw.status, mp::Status::invalid_argument);
  EXPECT_TRUE(names(yaw.message, "not finite")) << yaw.message;

  auto points = mp::PointToPointPlanner::create();
  ASSERT_TRUE(points.ok());
  auto a = points.value().plan(map, Vector3d(kNan, 1, 1), Vector3d(2, 2, 1));
  EXPECT_EQ(a.status, mp::Status::invalid_argument);
  EXPECT_EQ(points.value().plan(map, Vector3d(1, 1, 1.2), Vector3d(2, kInf, 1)).status, mp::Status::invalid_argument);
  // The start in an occupied or unknown voxel, the goal in the wall.
  auto outside = points.value().plan(map, Vector3d(-0.3, 1.0, 1.2), Vector3d(1.5, 1.8, 1.2));
  EXPECT_EQ(outside.status, mp::Status::start_not_free);
  EXPECT_TRUE(names(outside.message, "not free")) << outside.message;
  auto wall = points.value().plan(map, Vector3d(1.0, 1.0, 1.2), Vector3d(3.05, 1.8, 1.2));
  EXPECT_EQ(wall.status, mp::Status::no_path);
  EXPECT_TRUE(names(wall.message, "goal")) << wall.message;

  mp::Opening o{{3.0, 1.8, 1.0}, {1.0, 0.0, 0.0}, 0.6, 0.8};
  EXPECT_EQ(mp::plan_alignment(points.value(), map, Vector3d(kNan, 1, 1), o).status, mp::Status::invalid_argument);
  auto start_bad = mp::plan_alignment(points.value(), map, Vector3d(-0.3, 1.0, 1.2), o);
  EXPECT_EQ(start_bad.status, mp::Status::start_not_free);
  mp::Opening flat = o;
  flat.normal = Vector3d::Zero();
  EXPECT_EQ(mp::plan_alignment(points.value(), map, Vector3d(1, 1, 1.2), flat).status, mp::Status::invalid_argument);
  mp::Opening lost = o;
  lost.center_m.y() = kNan;
  EXPECT_EQ(mp::alignment_points(lost, 1.0).status, mp::Status::invalid_argument);
  EXPECT_EQ(mp::alignment_points(o, kInf).status, mp::Status::invalid_argument);

  auto comps = mp::FreeSpaceComponents::build(map, 0.24);
  ASSERT_TRUE(comps.ok());
  EXPECT_EQ(mp::FreeSpaceComponents::build(map, kNan).status, mp::Status::invalid_argument);
  EXPECT_EQ(mp::FreeSpaceComponents{}.at(Vector3d(1, 1, 1)), -1);  // no labels yet
  auto route = mp::plan_route(points.value(), map, comps.value(), Vector3d(1, kNan, 1), Vector3d(2, 2, 1), {});
  EXPECT_EQ(route.status, mp::Status::invalid_argument);
  EXPECT_TRUE(names(route.message, "non-finite")) << route.message;
  // A start the planner refuses is an error of the route, not an unreachable goal.
  auto stuck = mp::plan_route(points.value(), map, comps.value(), Vector3d(-0.3, 1.0, 1.2), Vector3d(1.5, 1.8, 1.2), {});
  EXPECT_EQ(stuck.status, mp::Status::start_not_free);
}

// REQ: PLN-005
TEST(PlanningInputs, ViewsAndTraversalsRefuseBadOpeningsAndPoints) {
  const mp::Opening o{{3.0, 1.8, 1.0}, {1.0, 0.0, 0.0}, 0.6, 0.8};
  const mp::ViewConfig c;
  mp::Opening zero = o;
  zero.normal = Vector3d::Zero();
  EXPECT_FALSE(mp::opening_in_view(zero, Vector3d(2.0, 1.8, 1.0), c));
  EXPECT_FALSE(mp::opening_in_view(o, Vector3d(kNan, 1.8, 1.0), c));
  auto v = mp::view_poses(zero, 0, c);
  EXPECT_EQ(v.status, mp::Status::invalid_argument);
  EXPECT_TRUE(names(v.message, "view poses")) << v.message;
  EXPECT_EQ(mp::view_poses(o, -1, c).status, mp::Status::invalid_argument);
  for (const auto& [w, h] : {std::pair{0.0, 0.8}, std::pair{0.6, kNan}, std::pair{kInf, 0.8}, std::pair{0.6, -0.1}}) {
    mp::Opening s = o;
    s.width_m = w;
    s.height_m = h;
    auto r = mp::view_poses(s, 0, c);
    EXPECT_EQ(r.status, mp::Status::invalid_argument);
    EXPECT_TRUE(names(r.message, "sizes must be finite and > 0")) << r.message;
  }
  const std::vector<Vector3d> rim = {{3.0, 1.4, 1.0}, {3.0, 2.2, 1.0}};
  auto t = mp::check_traversal(Vector3d(2.0, 1.8, 1.0), o, 1.0, rim, 0.19, 0.03, Vector3d(kNan, 1.8, 1.0));
  EXPECT_EQ(t.status, mp::Status::invalid_argument);
  EXPECT_TRUE(names(t.message, "approach")) << t.message;
  EXPECT_EQ(mp::check_traversal(Vector3d(kInf, 1.8, 1.0), o, 1.0, rim).status, mp::Status::invalid_argument);
  EXPECT_EQ(mp::check_traversal(Vector3d(2.0, 1.8, 1.0), zero, 1.0, rim).status, mp::Status::invalid_argument);
  // An approach point that is the start is not repeated in the path.
  auto same = mp::check_traversal(Vector3d(2.0, 1.8, 1.0), o, 1.0, rim, 0.19, 0.03, Vector3d(2.0, 1.8, 1.0));
  ASSERT_TRUE(same.ok()) << same.message;
  EXPECT_EQ(same->path.size(), 3u);
  EXPECT_TRUE(same->clear) << same->reason;
}

// REQ: PLN-005
TEST(PlanningInputs, AKeepOutWithoutAPlaneIsSkippedAndAProperOneRefuses) {
  auto p = mp::ExplorationPlanner::create();
  ASSERT_TRUE(p.ok());
  mp::KeepOut k;
  k.center_m = {3.0, 1.8, 1.0};
  k.normal = Vector3d::UnitX();
  k.width_axis = Vector3d::UnitY();
  const std::vector<mp::KeepOut> proper = {k};
  EXPECT_FALSE(p->clear_of_keep_out(Vector3d(2.0, 1.8, 1.0), Vector3d(4.0, 1.8, 1.0), proper));  // through it
  EXPECT_FALSE(p->clear_of_keep_out(Vector3d(2.0, 1.8, 1.0), Vector3d(2.9, 1.8, 1.0), proper));  // ends in front of it
  EXPECT_TRUE(p->clear_of_keep_out(Vector3d(2.0, 1.8, 1.0), Vector3d(2.0, 0.2, 1.0), proper));   // along the wall, clear
  // Backing away from inside the grown slab is allowed (a robot that came near before the opening was
  // detected), and so is leaving the plane beside the opening, or flying on the far side.
  EXPECT_TRUE(p->clear_of_keep_out(Vector3d(2.8, 1.8, 1.0), Vector3d(1.5, 1.8, 1.0), proper));
  EXPECT_TRUE(p->clear_of_keep_out(Vector3d(3.0, 5.0, 1.0), Vector3d(4.0, 5.0, 1.0), proper));
  EXPECT_TRUE(p->clear_of_keep_out(Vector3d(5.0, 1.8, 1.0), Vector3d(6.0, 1.8, 1.0), proper));
  // A keep-out with a non-finite normal has no plane: it is skipped, not a NaN comparison.
  k.normal = Vector3d(kNan, 0.0, 0.0);
  const std::vector<mp::KeepOut> degenerate = {k};
  EXPECT_TRUE(p->clear_of_keep_out(Vector3d(2.0, 1.8, 1.0), Vector3d(4.0, 1.8, 1.0), degenerate));
  EXPECT_FALSE(p->clear_of_keep_out(Vector3d(2.0, 1.8, 1.0), Vector3d(4.0, 1.8, 1.0), std::vector<mp::KeepOut>{proper.front(), k}));
  // A zero normal has no plane either (Eigen's normalized() keeps it zero): skipped.
  k.normal = Vector3d::Zero();
  EXPECT_TRUE(p->clear_of_keep_out(Vector3d(2.9, 1.8, 1.0), Vector3d(2.95, 1.8, 1.0), std::vector<mp::KeepOut>{k}));
}

// REQ: PLN-005
// A keep-out whose width axis is zero or along its normal has no orientation in its plane: it keeps out
// the disc that holds the opening in any orientation, not the whole plane (before: every edge across
// the plane anywhere was refused). And a robot exactly on the plane inside the opening may leave it.
TEST(PlanningInputs, AKeepOutWithoutAWidthAxisKeepsOutADiscNotThePlane) {
  auto p = mp::ExplorationPlanner::create();
  ASSERT_TRUE(p.ok());
  const double R = p->check_radius_m() + p->config().keep_out_margin_m;
  mp::KeepOut k;
  k.center_m = {3.0, 1.8, 1.0};
  k.normal = Vector3d::UnitX();
  for (const Vector3d& axis : {Vector3d(0.0, 0.0, 0.0), Vector3d(2.0, 0.0, 0.0)}) {
    k.width_axis = axis;
    const std::vector<mp::KeepOut> keep = {k};
    EXPECT_FALSE(p->clear_of_keep_out(Vector3d(2.0, 1.8, 1.0), Vector3d(4.0, 1.8, 1.0), keep)) << axis.transpose();  // through it
    const double disc = 0.5 * std::hypot(k.width_m, k.height_m) + R;
    // Across the plane just outside the disc (in y and in z): allowed; just inside: refused.
    EXPECT_TRUE(p->clear_of_keep_out(Vector3d(2.0, 1.8 + disc + 0.05, 1.0), Vector3d(4.0, 1.8 + disc + 0.05, 1.0), keep));
    EXPECT_TRUE(p->clear_of_keep_out(Vector3d(2.0, 1.8, 1.0 - disc - 0.05), Vector3d(4.0, 1.8, 1.0 - disc - 0.05), keep));
    EXPECT_FALSE(p->clear_of_keep_out(Vector3d(2.0, 1.8, 1.0 + disc - 0.05), Vector3d(4.0, 1.8, 1.0 + disc - 0.05), keep));
  }
  // On the plane, inside the opening: backing away either way is allowed; moving along the plane to
  // another point within R of it, inside the rectangle, is not.
  k.width_axis = Vector3d::UnitY();
  const std::vector<mp::KeepOut> keep = {k};
  EXPECT_TRUE(p->clear_of_keep_out(Vector3d(3.0, 1.8, 1.0), Vector3d(1.5, 1.8, 1.0), keep));
  EXPECT_TRUE(p->clear_of_keep_out(Vector3d(3.0, 1.8, 1.0), Vector3d(4.5, 1.8, 1.0), keep));
  EXPECT_FALSE(p->clear_of_keep_out(Vector3d(3.0, 1.8, 1.0), Vector3d(3.0, 1.9, 1.0), keep));
}
