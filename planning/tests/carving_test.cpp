// SPDX-License-Identifier: GPL-3.0-or-later
// Free-space carving must not erode a plate seen at grazing incidence (issue 26, generated tank 5).
#include <manhole/planning/volumetric_map.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

namespace mp = manhole::planning;
using Eigen::Vector3d;

// Generated tank 5 (K = 26), the old closed loop: the robot flew 0.5-0.6 m beside the plate x = 5.719 m
// (it crosses its voxel layer [5.6, 5.8] 8 cm from one face), and rays to returns far along the plate
// crossed that layer, 0.4 m and more before their ends, through the air in front of the plate. Over the
// frames the plate's voxels became free: an alignment path was seen free through the solid plate below
// manhole m26, and the robot flew into it (clearance −0.19 m), the monitor silent. Here: a sensor with
// an OS0-64-like beam pattern (64 beams over ±45°, 1024 columns) flies along the plate at 0.58 m, then
// hovers 0.33 m from it, range noise σ 1.5 cm. Every voxel of the plate's layer that a return fell in must stay occupied.
namespace {
// Ray parameter where o + t d enters the box [5.719, 5.818] x [5.062, 5.119] x [4.295, 6.613] (slabs), or
// +inf.
double stiffener(const Vector3d& o, const Vector3d& d) {
  const Vector3d lo(5.719, 5.062, 4.295), hi(5.818, 5.119, 6.613);
  double t0 = 0.0, t1 = 1e9;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-12) {
      if (o[a] < lo[a] || o[a] > hi[a]) return 1e9;
      continue;
    }
    double ta = (lo[a] - o[a]) / d[a], tb = (hi[a] - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t0 <= t1 ? t0 : 1e9;
}
}  // namespace

// REQ: SAF-001 MAP-003
TEST(Carving, APlateSeenAtGrazingIncidenceKeepsItsVoxels) {
  mp::MapConfig c;
  auto made = mp::VolumetricMap::create(c);
  ASSERT_TRUE(made.ok()) << made.message;
  auto map = std::move(made).value();
  const double plate_x = 5.719, z_lo = 4.295, z_hi = 6.613, y_lo = 0.0, y_hi = 9.0;
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0.0, 0.015);
  std::vector<Vector3d> hit_voxels;  // centres of the voxels returns fell in
  for (int f = 0; f < 90; ++f) {
    // 60 frames flying along the plate at 0.58 m, then 3 s hovering 0.33 m from it (the side view of a
    // deck manhole the old mission verified from, 2 m from the eroded voxels).
    const Vector3d o = f < 60 ? Vector3d(6.3, 3.0 + 0.05 * f, 4.9) : Vector3d(6.05, 3.36, 5.30 + 0.003 * (f - 60));
    std::vector<Vector3d> pts;
    for (int row = 0; row < 64; ++row) {
      const double el = (-45.0 + 90.0 * row / 63.0) * std::numbers::pi / 180.0;
      for (int col = 0; col < 1024; ++col) {
        const double az = 2.0 * std::numbers::pi * col / 1024.0;
        const Vector3d d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
        if (d.x() > -1e-3) continue;  // away from the plate: no return modelled
        double t = (plate_x - o.x()) / d.x();
        Vector3d p = o + t * d;
        if (p.y() < y_lo || p.y() > y_hi || p.z() < z_lo || p.z() > z_hi) continue;
        if (std::abs(p.y() - 5.632) < 0.3 && std::abs(p.z() - 5.887) < 0.6) {
          // Through manhole m26 (0.6 x 1.2 m) into c21: its far wall x = 3.211 m, floor and deck.
          t = (3.211 - o.x()) / d.x();
          if (d.z() < 0.0) t = std::min(t, (z_lo - o.z()) / d.z());
          if (d.z() > 0.0) t = std::min(t, (z_hi - o.z()) / d.z());
          p = o + t * d;
        }
        // The flat bar c23-stiffener-x-2 on the plate's c23 face (10 cm deep): it hides the plate behind it.
        if (const double ts = stiffener(o, d); ts < t) t = ts;
        if (t > 4.5) continue;
        pts.push_back(o + (t + noise(rng)) * d);
      }
    }
    auto in = map.integrate_points(o, pts);
    ASSERT_TRUE(in.ok()) << in.message;
    for (const auto& p : pts) hit_voxels.push_back(((p / c.resolution_m).array().floor() + 0.5).matrix() * c.resolution_m);
  }
  int eroded = 0, checked = 0;
  std::vector<Vector3d> seen;
  for (const auto& v : hit_voxels) {
    if (std::abs(v.x() - 5.7) > 1e-6) continue;  // the plate's own layer
    if (v.z() < 4.5 || v.z() > 5.3 || v.y() < 3.0 || v.y() > 6.0) continue;
    bool dup = false;
    for (const auto& s : seen) dup = dup || (s - v).norm() < 1e-6;
    if (dup) continue;
    seen.push_back(v);
    ++checked;
    if (map.state(v) == mp::VoxelState::free) ++eroded;
  }
  EXPECT_GT(checked, 50);
  EXPECT_EQ(eroded, 0) << "of " << checked << " voxels of the plate beside the path";
}

#include <manhole/sensor/ouster.hpp>
#include <manhole/sim/occlusion.hpp>
#include <manhole/sim/simulator.hpp>

#include <cstdio>
#include <cstdlib>

// The robot's own returns never enter the map. The cage struts (0.25 m out, ±0.2 m high) lie up to 0.32 m
// from the sensor; the beams start 28 mm off its axis and the range noise is σ 1.5 cm, so now and then a
// strut return lies beyond 0.35 m (the old min_range_m). With occupancy that rays no longer take back, one
// such return in generated tank 6's first frame stayed occupied 0.238 m from the start, and the robot
// could not plan home (its sphere, 0.24 m, not free). 100 frames of the real OS0-64 calibration
// in builtin:single-manhole, cage on, σ 1.5 cm, each the first frame of a fresh map: nothing within
// 0.45 m of the sensor is occupied.
// REQ: SAF-001 MAP-003
TEST(Carving, TheCageNeverEntersTheMap) {
  const char* env = std::getenv("MANHOLE_SHARED_DIR");
  const std::string shared = env != nullptr ? env : "../shared";
  auto meta = manhole::sensor::load_ouster_metadata(shared + "/sensors/os0-64-rmf-owl.json");
  ASSERT_TRUE(meta.ok()) << meta.message;
  auto geometry = manhole::sensor::make_geometry(meta.value());
  ASSERT_TRUE(geometry.ok()) << geometry.message;
  auto scenario = manhole::sim::load_scenario("builtin:single-manhole");
  ASSERT_TRUE(scenario.ok()) << scenario.message;
  auto world = manhole::sim::World::make(scenario.value());
  ASSERT_TRUE(world.ok()) << world.message;
  manhole::sim::RobotOcclusion occlusion;
  occlusion.frame_model = manhole::sim::cage_frame_model(4);
  auto sim = manhole::sim::Simulator::create(std::make_shared<const manhole::sim::World>(std::move(world).value()), occlusion);
  ASSERT_TRUE(sim.ok()) << sim.message;
  const Eigen::Isometry3d pose = sim.value().world().start_pose();
  manhole::sim::SensorConfig sc;
  sc.range_noise_sigma_m = 0.015;
  std::size_t too_close = 0;
  int near = 0, maps_with_near = 0;
  for (std::uint64_t f = 0; f < 100; ++f) {  // 100 take-offs: a fresh map, its first frame (nothing seen free yet)
    auto made = mp::VolumetricMap::create({});
    ASSERT_TRUE(made.ok()) << made.message;
    auto map = std::move(made).value();
    sc.seed = f + 1;
    auto frame = sim.value().simulate(geometry.value(), pose, sc, f);
    ASSERT_TRUE(frame.ok()) << frame.message;
    auto in = map.integrate(frame.value());
    ASSERT_TRUE(in.ok()) << in.message;
    too_close += in.value().too_close;
    int here = 0;
    for (const auto& v : map.occupied_centers())
      if ((v - pose.translation()).norm() < 0.45) ++here;
    near += here;
    maps_with_near += here > 0 ? 1 : 0;
  }
  EXPECT_GT(too_close, 100u * 50u);  // the cage is there, and skipped
  EXPECT_EQ(near, 0) << "in " << maps_with_near << " of 100 first frames";
}

// Generated tank 3 (K = 25): the ceiling's bottom face at z = 1.829 m lies 2.9 cm above a voxel
// boundary, so 2 σ of its returns fall in the layer below. Held occupied for good (rays no longer took
// occupancy back), those sparse returns make no surface, so each was a whole-cube obstacle 3 cm under the
// ceiling: the robot, exploring up there, ended 0.17 m from one and could not back away home. A voxel
// without a surface is freed by a ray through the box of its returns: the next rays to the ceiling
// cross them. Sensors 0.33 m under the ceiling, 60 frames, σ 1.5 cm: the layer below the ceiling ends
// free, the ceiling's own layer occupied.
// REQ: SAF-001 MAP-003
TEST(Carving, ARangeNoiseTailUnderACeilingDoesNotStay) {
  auto made = mp::VolumetricMap::create({});
  ASSERT_TRUE(made.ok()) << made.message;
  auto map = std::move(made).value();
  const double ceiling = 1.829;
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 0.015);
  for (int f = 0; f < 60; ++f) {
    const Vector3d o(0.5 + 0.03 * f, 5.0 + 0.4 * std::sin(0.2 * f), 1.5);
    std::vector<Vector3d> pts;
    for (int row = 0; row < 32; ++row)
      for (int col = 0; col < 512; ++col) {
        const double el = (5.0 + 40.0 * row / 31.0) * std::numbers::pi / 180.0, az = 2.0 * std::numbers::pi * col / 512.0;
        const Vector3d d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
        const double t = (ceiling - o.z()) / d.z();
        if (t > 3.0) continue;
        pts.push_back(o + (t + noise(rng)) * d);
      }
    ASSERT_TRUE(map.integrate_points(o, pts).ok());
  }
  int tail = 0, ceiling_layer = 0, cells = 0;
  for (double x = 0.7; x <= 2.1; x += 0.2)
    for (double y = 4.7; y <= 5.3; y += 0.2) {
      ++cells;
      tail += map.state(Vector3d(x, y, 1.7)) == mp::VoxelState::occupied ? 1 : 0;
      ceiling_layer += map.state(Vector3d(x, y, 1.82)) == mp::VoxelState::occupied ? 1 : 0;
    }
  EXPECT_EQ(ceiling_layer, cells);
  EXPECT_EQ(tail, 0) << "of " << cells << " voxels 3 cm under the ceiling";
}
