// SPDX-License-Identifier: GPL-3.0-or-later
// Occupied voxels that know their surface (MapConfig::surface_voxels, docs/planning.md, docs/safety.md
// SAF-001): the occupied part of a voxel whose returns lie on one plane seen from one side is the cube
// behind that plane (plus a margin), so the robot's sphere may come as close to a floor as the margin
// allows instead of stopping at the floor voxel's top face.
#include <manhole/planning/volumetric_map.hpp>
#include <manhole/sim/simulator.hpp>
#include <manhole/sim_testing/sim_frames.hpp>

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <random>
#include <vector>

namespace mp = manhole::planning;
namespace st = manhole::sim_testing;
using Eigen::Vector3d;

namespace {

mp::VolumetricMap make_map(mp::MapConfig c = {}) {
  auto m = mp::VolumetricMap::create(c);
  EXPECT_TRUE(m.ok()) << m.message;
  return std::move(m).value();
}

// Frames of the real OS0-64 calibration (1024 columns, the calibrated noise model) from a sensor hovering
// 1 m above the floor of c1 of two 4 x 4 x 3 m compartments (floor plate at z = 0).
void integrate_floor_frames(mp::VolumetricMap& map, int frames = 3) {
  static const auto world = st::SimWorld::from(st::tall_manhole_yaml());
  static const auto geometry = st::real_geometry(1024);
  for (int k = 0; k < frames; ++k) {
    manhole::sim::SensorConfig sc;
    sc.model = manhole::sim::SensorModel::calibrated;
    sc.seed = 11 + static_cast<std::uint64_t>(k);
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() = Eigen::AngleAxisd(0.3 * k, Vector3d::UnitZ()).toRotationMatrix();
    pose.translation() = Vector3d(2.0 + 0.05 * k, 2.0, 1.0);
    const auto frame = world.frame(geometry, pose, sc, static_cast<std::uint64_t>(k));
    auto r = map.integrate(frame);
    ASSERT_TRUE(r.ok()) << r.message;
  }
}

}  // namespace

// REQ: SAF-001
// The measured problem: a floor-level manhole's alignment point is 0.43 m above the floor and the
// aligner's sphere 0.24 m (0.19 robot + 0.05 margin). The floor lies in the voxel layer [0, 0.2], whose
// top face is 0.19 m from the centre: with whole cubes the goal is "not free" although the robot clears
// the floor by 0.19 m.
TEST(SurfaceVoxels, TheAlignmentSphereAboveAFloorIsFree) {
  auto map = make_map();
  integrate_floor_frames(map);
  // 1.4 m from the sensor's foot: the OS0's beams reach 45° down.
  const Vector3d goals[] = {{3.4, 2.3, 0.43}, {0.7, 1.5, 0.43}, {2.3, 0.6, 0.43}};
  for (const auto& g : goals) {
    ASSERT_EQ(map.state(Vector3d(g.x(), g.y(), 0.1)), mp::VoxelState::occupied) << g.transpose();
    EXPECT_EQ(map.state(g), mp::VoxelState::free) << g.transpose();
    EXPECT_TRUE(map.sphere_free(g, 0.24)) << g.transpose();
  }
}
