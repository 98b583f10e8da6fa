// SPDX-License-Identifier: GPL-3.0-or-later
// Occupied voxels that know their surface (MapConfig::surface_voxels, docs/planning.md, docs/safety.md
// SAF-001): the occupied part of a voxel whose returns lie on one plane seen from one side is the cube
// behind that plane (plus a margin), so the robot's sphere may come as close to a floor as the margin
// allows instead of stopping at the floor voxel's top face.
#include <manhole/planning/seen_free.hpp>
#include <manhole/planning/volumetric_map.hpp>
#include <manhole/sim/simulator.hpp>
#include <manhole/sim_testing/sim_frames.hpp>

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <limits>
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
void integrate_floor_frames(mp::VolumetricMap& map, int frames = 5) {
  static const auto world = st::SimWorld::from(st::tall_manhole_yaml());
  static const auto geometry = st::real_geometry(1024);
  for (int k = 0; k < frames; ++k) {
    manhole::sim::SensorConfig sc;
    sc.model = manhole::sim::SensorModel::calibrated;
    sc.seed = 11 + static_cast<std::uint64_t>(k);
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() = Eigen::AngleAxisd(0.3 * k, Vector3d::UnitZ()).toRotationMatrix();
    // A robot drifting about its hover point: the beams' rings on the floor move between frames.
    const Vector3d drift[] = {{0.0, 0.0, 0.0}, {0.12, -0.07, 0.05}, {-0.09, 0.1, -0.06}, {0.05, 0.13, 0.1}, {-0.13, -0.05, -0.1}};
    pose.translation() = Vector3d(2.0, 2.0, 1.0) + drift[k % 5];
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
  mp::MapConfig cubes;
  cubes.surface_voxels = false;
  auto whole = make_map(cubes);
  integrate_floor_frames(whole);
  for (const auto& g : goals) {
    ASSERT_EQ(map.state(Vector3d(g.x(), g.y(), 0.1)), mp::VoxelState::occupied) << g.transpose();
    EXPECT_EQ(map.state(g), mp::VoxelState::free) << g.transpose();
    EXPECT_TRUE(map.sphere_free(g, 0.24)) << g.transpose();
    // The floor voxel's surface faces up and lies within a few centimetres of the plate (inner face 0.005).
    const auto s = map.surface(Vector3d(g.x(), g.y(), 0.1));
    ASSERT_TRUE(s.has_value()) << g.transpose();
    EXPECT_GT(s->normal.z(), 0.99);
    EXPECT_GT(s->offset_m, 0.005 + 0.03);
    EXPECT_LT(s->offset_m, 0.1);
    // Whole cubes: the sphere meets the floor voxel's top face (0.19 < 0.2), as before.
    EXPECT_FALSE(whole.sphere_free(g, 0.24)) << g.transpose();
    EXPECT_FALSE(whole.surface(Vector3d(g.x(), g.y(), 0.1)).has_value());
    // A sphere whose lowest point comes 2 cm from the floor (inside the 3 cm margin) is not free, nor a
    // segment descending to it.
    const Vector3d low(g.x(), g.y(), 0.005 + 0.24 + 0.02);
    EXPECT_FALSE(map.sphere_free(low, 0.24)) << g.transpose();
    EXPECT_FALSE(map.segment_free(g, low, 0.24)) << g.transpose();
    EXPECT_TRUE(map.segment_free(g, g + Vector3d(0.0, 0.0, 0.3), 0.24)) << g.transpose();
  }
  EXPECT_GT(map.statistics().surface_voxels, 100u);
  EXPECT_EQ(whole.statistics().surface_voxels, 0u);
}

namespace {

// Returns on the face x = x0 of a box (y ∈ [y0, y1], z ∈ [z0, z1]) seen from `o`, every `step` m, each
// moved along its ray by Gaussian noise of `sigma_m`.
std::vector<Vector3d> face_x(const Vector3d& o, double x0, double y0, double y1, double z0, double z1, double step,
                             double sigma_m, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma_m);
  std::vector<Vector3d> pts;
  for (double y = y0 + 0.5 * step; y < y1; y += step)
    for (double z = z0 + 0.5 * step; z < z1; z += step) {
      const Vector3d p(x0, y, z);
      pts.push_back(p + (p - o).normalized() * noise(rng));
    }
  return pts;
}

// A map whose whole neighbourhood of the box is known free (the take-off sphere, as a test device), then
// `frames` frames of `points` from `o`: the voxels holding them become occupied (4 hits outweigh the
// clamped free value), the rest stays free, so the queries below test the occupied voxels alone.
mp::VolumetricMap known_free_then(const std::vector<std::pair<Vector3d, std::vector<Vector3d>>>& views, int frames = 4,
                                  mp::MapConfig c = {}) {
  auto map = make_map(c);
  EXPECT_TRUE(map.set_free_sphere(Vector3d(1.0, 0.0, 1.0), 2.0).ok());
  for (int f = 0; f < frames; ++f)
    for (const auto& [o, pts] : views) EXPECT_TRUE(map.integrate_points(o, pts).ok());
  return map;
}

// 24 frames of the real calibration (1024 columns, the calibrated noise model, seeds seed0 + k) flying
// along x past a stiffener under the ceiling of c1, 1 m beside it and 0.6 m under it.
void fly_past_the_stiffener(const st::SimWorld& world, mp::VolumetricMap& map, std::uint64_t seed0) {
  static const auto geometry = st::real_geometry(1024);
  for (int k = 0; k < 24; ++k) {
    manhole::sim::SensorConfig sc;
    sc.model = manhole::sim::SensorModel::calibrated;
    sc.seed = seed0 + static_cast<std::uint64_t>(k);
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() = Eigen::AngleAxisd(0.4 * k, Vector3d::UnitZ()).toRotationMatrix();
    pose.translation() = Vector3d(1.5 + 0.05 * k, 1.9 + 0.05 * (k % 3), 1.6 - 0.04 * (k % 2));
    const auto frame = world.frame(geometry, pose, sc, static_cast<std::uint64_t>(k));
    auto r = map.integrate(frame);
    ASSERT_TRUE(r.ok()) << r.message;
  }
}

}  // namespace

// REQ: SAF-001
// A solid box 0.1 m deep (x ∈ [1.1, 1.2]) seen only from its front: the voxels x ∈ [1.0, 1.2] hold the
// front face's returns and, behind them, the box's unseen volume. The part behind the surface stays
// occupied: a sphere reaching into it from the side or from behind is not free; one in front of the
// face (beyond the margin) is.
TEST(SurfaceVoxels, TheHiddenPartBehindASurfaceStaysOccupied) {
  const Vector3d o(0.0, 0.0, 1.0);
  auto map = known_free_then({{o, face_x(o, 1.1, -0.5, 0.6, 0.4, 1.6, 0.01, 0.005, 1)}});
  const auto s = map.surface(Vector3d(1.1, 0.5, 1.1));  // voxel y ∈ [0.4, 0.6]: the box's side face at y = 0.6
  ASSERT_TRUE(s.has_value());
  EXPECT_LT(s->normal.x(), -0.99);
  EXPECT_GT(s->offset_m, -1.1);   // occupied where −x ≤ offset: in front of the face
  EXPECT_LT(s->offset_m, -1.04);  // ... by the margin and the noise
  // From the side, beside the box's side face y = 0.6, overlapping the box (0.2 < 0.22).
  EXPECT_FALSE(map.sphere_free(Vector3d(1.15, 0.8, 1.1), 0.22));
  EXPECT_FALSE(map.segment_free(Vector3d(1.15, 1.2, 1.1), Vector3d(1.15, 0.8, 1.1), 0.22));
  // From behind, overlapping the box's back 5 cm.
  EXPECT_FALSE(map.sphere_free(Vector3d(1.45, 0.0, 1.0), 0.3));
  // In front, 6 cm from the face, reaching 4 cm into its voxel: free (whole cubes: not).
  EXPECT_TRUE(map.sphere_free(Vector3d(0.75, 0.0, 1.0), 0.29));
  EXPECT_TRUE(map.sphere_free(Vector3d(0.75, 0.45, 1.1), 0.29));
  mp::MapConfig cubes;
  cubes.surface_voxels = false;
  auto whole = known_free_then({{o, face_x(o, 1.1, -0.5, 0.6, 0.4, 1.6, 0.01, 0.005, 1)}}, 4, cubes);
  EXPECT_FALSE(whole.sphere_free(Vector3d(0.75, 0.0, 1.0), 0.29));
}

// REQ: SAF-001
// A deck seen from the compartment below and then from the one above (generated tank 4, after passing a
// deck manhole up and coming back to it): a thin plate seen from both sides lies in one voxel layer,
// whose returns make one plane with rays from both sides. The majority's side decided, and the whole
// voxel above the plate's underside stayed occupied: every view pose 0.41 m over the deck was "not
// free" (the layer [2.0, 2.2] under a 0.24 m sphere at 2.43). Where each side saw all of the voxel's
// face, the occupied part is the slab between the two faces (plus the margin); where one side saw only
// part of it, the majority's half space as before.
TEST(SurfaceVoxels, APlateSeenFromBothSidesIsTheSlabBetweenItsFaces) {
  const Vector3d front(0.0, 0.0, 1.0), back(2.2, 0.0, 1.0);
  const Vector3d q(1.1, 0.1, 1.1);  // voxel x ∈ [1.0, 1.2]; the 1 cm plate x ∈ [1.095, 1.105]
  auto inside = [](const mp::VoxelSurface& s, double x) {
    const double h = s.normal.dot(Vector3d(x, 0.1, 1.1));
    return h <= s.offset_m && h >= s.back_offset_m;
  };
  // Seen about equally from both sides (once the rays cancelled: a whole cube), and 3 : 1.
  for (const int back_frames : {1, 3}) {
    std::vector<std::pair<Vector3d, std::vector<Vector3d>>> views;
    views.emplace_back(front, face_x(front, 1.095, -0.5, 0.5, 0.5, 1.5, 0.02, 0.003, 2));
    for (int f = 0; f < back_frames; ++f)
      views.emplace_back(back, face_x(back, 1.105, -0.5, 0.5, 0.5, 1.5, 0.02, 0.003, 3 + static_cast<std::uint64_t>(f)));
    auto map = known_free_then(views);
    ASSERT_EQ(map.state(q), mp::VoxelState::occupied);
    const auto s = map.surface(q);
    ASSERT_TRUE(s.has_value()) << back_frames;
    EXPECT_GT(std::abs(s->normal.x()), 0.99);
    EXPECT_TRUE(std::isfinite(s->back_offset_m));
    for (const double x : {1.095, 1.1, 1.105}) EXPECT_TRUE(inside(*s, x)) << x;  // the plate is occupied
    EXPECT_FALSE(inside(*s, 1.03)) << back_frames;  // 6.5 cm in front of either face: not
    EXPECT_FALSE(inside(*s, 1.17)) << back_frames;
    // Free 6 cm from either face, reaching into the voxel; overlapping the plate from either side: never.
    EXPECT_TRUE(map.sphere_free(Vector3d(0.75, 0.1, 1.1), 0.285)) << back_frames;
    EXPECT_TRUE(map.sphere_free(Vector3d(1.45, 0.1, 1.1), 0.285)) << back_frames;
    EXPECT_FALSE(map.sphere_free(Vector3d(0.85, 0.1, 1.1), 0.26)) << back_frames;
    EXPECT_FALSE(map.sphere_free(Vector3d(1.35, 0.1, 1.1), 0.26)) << back_frames;
    EXPECT_FALSE(map.segment_free(Vector3d(0.75, 0.1, 1.1), Vector3d(1.45, 0.1, 1.1), 0.1)) << back_frames;
  }
  // The back side saw only the lower half of the voxel's face (z < 1.1; a box on the plate's back, in the
  // voxel, that no ray hit, could hide the rest): the front's half space, the back of the voxel occupied.
  {
    auto map = known_free_then({{front, face_x(front, 1.095, -0.5, 0.5, 0.5, 1.5, 0.01, 0.003, 4)},
                                {back, face_x(back, 1.105, -0.5, 0.5, 0.5, 1.1, 0.02, 0.003, 5)}});
    const auto s = map.surface(q);
    ASSERT_TRUE(s.has_value());
    EXPECT_LT(s->normal.x(), -0.99);
    EXPECT_FALSE(std::isfinite(s->back_offset_m));
    EXPECT_GT(s->offset_m, -1.095);
    EXPECT_FALSE(map.sphere_free(Vector3d(1.45, 0.1, 1.1), 0.3));  // behind the plate, in its voxel
    EXPECT_TRUE(map.sphere_free(Vector3d(0.75, 0.1, 1.1), 0.285));
  }
  mp::MapConfig cubes;
  cubes.surface_voxels = false;
  auto whole = known_free_then({{front, face_x(front, 1.095, -0.5, 0.5, 0.5, 1.5, 0.02, 0.003, 2)},
                                {back, face_x(back, 1.105, -0.5, 0.5, 0.5, 1.5, 0.02, 0.003, 3)}},
                               4, cubes);
  EXPECT_FALSE(whole.sphere_free(Vector3d(0.75, 0.1, 1.1), 0.285));
}

// REQ: SAF-001
// Whole cubes where the returns do not make one surface seen from one side, or a slab seen from both.
TEST(SurfaceVoxels, BothSidesGrazingAndFewReturnsGiveTheWholeCube) {
  const Vector3d front(0.0, 0.0, 1.0), back(2.2, 0.0, 1.0);
  // A 0.15 m thick box seen from both sides in one voxel layer (faces x = 1.02 and 1.17): σ far above
  // surface_max_sigma_m.
  {
    auto map = known_free_then({{front, face_x(front, 1.02, -0.5, 0.5, 0.5, 1.5, 0.01, 0.003, 6)},
                                {back, face_x(back, 1.17, -0.5, 0.5, 0.5, 1.5, 0.02, 0.003, 7)}});
    EXPECT_EQ(map.state(Vector3d(1.1, 0.1, 1.1)), mp::VoxelState::occupied);
    EXPECT_FALSE(map.surface(Vector3d(1.1, 0.1, 1.1)).has_value());
  }
  // Grazing: a floor z = 0.1 seen 3 degrees from its plane (4 m away, 0.2 m above): |n · u| < 0.1.
  {
    std::vector<Vector3d> pts;
    for (double x = 3.91; x < 4.2; x += 0.02)
      for (double y = -0.49; y < 0.5; y += 0.02) pts.emplace_back(x, y, 0.1);
    const Vector3d o(0.0, 0.0, 0.3);
    auto map = make_map();
    ASSERT_TRUE(map.set_free_sphere(Vector3d(4.0, 0.0, 0.6), 0.7).ok());
    for (int f = 0; f < 4; ++f) ASSERT_TRUE(map.integrate_points(o, pts).ok());
    ASSERT_EQ(map.state(Vector3d(4.1, 0.1, 0.1)), mp::VoxelState::occupied);
    EXPECT_FALSE(map.surface(Vector3d(4.1, 0.1, 0.1)).has_value());
    EXPECT_FALSE(map.sphere_free(Vector3d(4.1, 0.1, 0.43), 0.24));
  }
  // Too few returns: 16 on a plane in one voxel, one in each sixteenth of its face, are a surface;
  // with surface_min_returns = 17 not. Nor are returns over only part of the face (an edge of a plate, or
  // a surface partly shadowed by something in front of it that no ray hit).
  {
    const Vector3d o(0.0, 0.0, 1.0);
    std::vector<Vector3d> sixteen, part;
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b < 4; ++b) {
        sixteen.emplace_back(1.05, 0.025 + 0.05 * a, 1.025 + 0.05 * b);
        if (a < 3) part.emplace_back(1.05, 0.025 + 0.05 * a, 1.025 + 0.05 * b);
        if (a < 3) part.emplace_back(1.05, 0.035 + 0.05 * a, 1.035 + 0.05 * b);
      }
    mp::MapConfig c;
    c.surface_min_returns = 17;
    auto many = make_map();
    auto few = make_map(c);
    auto edge = make_map();
    ASSERT_TRUE(many.integrate_points(o, sixteen).ok());  // one frame into unknown space: occupied
    ASSERT_TRUE(few.integrate_points(o, sixteen).ok());
    ASSERT_TRUE(edge.integrate_points(o, part).ok());
    ASSERT_EQ(few.state(Vector3d(1.1, 0.1, 1.1)), mp::VoxelState::occupied);
    ASSERT_EQ(edge.state(Vector3d(1.1, 0.1, 1.1)), mp::VoxelState::occupied);
    EXPECT_TRUE(many.surface(Vector3d(1.1, 0.1, 1.1)).has_value());
    EXPECT_FALSE(few.surface(Vector3d(1.1, 0.1, 1.1)).has_value());
    EXPECT_FALSE(edge.surface(Vector3d(1.1, 0.1, 1.1)).has_value());
  }
}

// REQ: SAF-001
// Generated tanks 62 and 126 (160-tank campaign): a pipe face 1.6 cm past a voxel face (y = 3.816 beside
// [3.6, 3.8]) and a stiffener top 1 mm past one. Range noise puts a few returns of each into the voxel in
// front, too few and too patchy for a surface of their own: that voxel was a whole cube, 0.2 m proud of
// the real surface, and a pass that had flown 0.3 m from the pipe was refused on the way back ("beyond
// occupied: 1.19 m beyond the opening's plane"). The voxel in front of a surface voxel whose returns are
// seen from the surface's side takes its normal, with the plane in front of its own returns by the margin.
TEST(SurfaceVoxels, ANoiseTailInTheVoxelInFrontOfASurfaceTakesItsPlane) {
  const Vector3d o(0.0, 0.0, 1.0);
  const double wall = 1.012;  // the face, 1.2 cm past the voxel face x = 1.0
  std::vector<std::pair<Vector3d, std::vector<Vector3d>>> views;
  for (std::uint64_t k = 0; k < 4; ++k) views.emplace_back(o, face_x(o, wall, -0.5, 0.6, 0.4, 1.6, 0.05, 0.012, 20 + k));
  auto map = known_free_then(views, 1);
  const Vector3d tail(0.9, 0.1, 1.1);  // voxel x ∈ [0.8, 1.0]
  ASSERT_EQ(map.state(tail), mp::VoxelState::occupied);
  ASSERT_EQ(map.state(Vector3d(1.1, 0.1, 1.1)), mp::VoxelState::occupied);
  ASSERT_TRUE(map.surface(Vector3d(1.1, 0.1, 1.1)).has_value());
  const auto s = map.surface(tail);
  ASSERT_TRUE(s.has_value());
  EXPECT_LT(s->normal.x(), -0.99);
  EXPECT_GT(s->offset_m, -wall);        // the face itself is occupied
  EXPECT_LT(s->offset_m, -wall + 0.12); // and the tail's plane lies within the noise and margin of it
  // 12 cm from the face: free (the whole cube of the tail voxel: not); overlapping the face: never.
  EXPECT_TRUE(map.sphere_free(Vector3d(wall - 0.12 - 0.19, 0.1, 1.1), 0.19));
  EXPECT_FALSE(map.sphere_free(Vector3d(wall - 0.17, 0.1, 1.1), 0.19));
  EXPECT_FALSE(map.sphere_free(Vector3d(wall - 0.02, 0.1, 1.1), 0.19));
  const std::vector<Vector3d> along{Vector3d(wall - 0.31, -0.3, 1.1), Vector3d(wall - 0.31, 0.5, 1.1)};
  auto a = mp::path_seen_free(map, along, 0.19);
  ASSERT_TRUE(a.ok()) << a.message;
  EXPECT_TRUE(a.value().free) << a.value().reason;
  mp::MapConfig cubes;
  cubes.surface_voxels = false;
  auto whole = known_free_then(views, 1, cubes);
  EXPECT_FALSE(whole.sphere_free(Vector3d(wall - 0.12 - 0.19, 0.1, 1.1), 0.19));
}

// REQ: SAF-001
// Generated tanks 49 and 110 (160-tank campaign at e65428c): a stiffener's underside 4 mm below a voxel
// face (z = 3.196 in [3.0, 3.2], tank 49) ends halfway across the voxel (y = 3.497 in [3.4, 3.6]). Its
// returns reach only half the voxel's face, so it was a whole cube, and a pass the raw returns cleared by
// 0.27 m was refused on the way home. The other half of the face is where rays went past the edge on to the
// deck above: a face cell a ray crossed at the returns' plane without a return in the voxel is as seen as
// one a return fell in. Where no ray came through (a plate's edge seen only from the front, a surface
// shadowed by something nothing hit) the voxel stays a whole cube (BothSidesGrazingAndFewReturnsGiveTheWholeCube).
TEST(SurfaceVoxels, ASurfaceThatEndsInsideAVoxelIsSeenWhereRaysWentPastItsEdge) {
  // A stiffener under the ceiling of c1 (4 x 4 x 3 m): underside z = 2.196, edge y = 1.097, in the voxel
  // [2.0, 2.2] x [1.0, 1.2] x [2.0, 2.2]; the rays past its edge go on to the ceiling z = 3.
  static const auto world = st::SimWorld::from(st::obstacle_behind_manhole_yaml(
      "{id: stiffener, min: [0.5, 0.6, 2.196], max: [3.5, 1.097, 2.3]}"));
  auto integrate = [&](mp::VolumetricMap& map) { fly_past_the_stiffener(world, map, 31); };
  auto map = make_map();
  integrate(map);
  const Vector3d edge(2.1, 1.1, 2.1);
  ASSERT_EQ(map.state(edge), mp::VoxelState::occupied);
  const auto s = map.surface(edge);
  ASSERT_TRUE(s.has_value()) << "the edge voxel is a whole cube";
  EXPECT_LT(s->normal.z(), -0.99);     // facing down
  EXPECT_GT(s->offset_m, -2.196);      // the underside is occupied (−z ≤ offset)
  EXPECT_LT(s->offset_m, -2.196 + 0.1); // within the noise and margin of it
  // 12 cm under the underside, under the edge: free (the whole cube: 0.08 m into it). Overlapping the
  // stiffener: never.
  EXPECT_TRUE(map.sphere_free(Vector3d(2.1, 1.1, 2.196 - 0.12 - 0.19), 0.19));
  EXPECT_FALSE(map.sphere_free(Vector3d(2.1, 1.1, 2.196 - 0.17), 0.19));
  EXPECT_FALSE(map.sphere_free(Vector3d(2.1, 1.25, 2.25), 0.19));
  // Generated tank 49 again (3cf7170): with its surface the voxel was still occupied across the whole
  // cube behind the plane, 0.1 m past the stiffener's end, and the way home rising beside the end was
  // refused ("occupied voxel at (4.7, 3.5, 3.1)"; the raw returns cleared it by 0.27 m). The face row
  // past the end, whose cells rays crossed and no return fell in, is not part of it: clipped across at
  // the returns' extent plus the margin (mixed pixels reach 3.5 cm past the edge here), never short of
  // the stiffener.
  EXPECT_GE(s->part_max_m.y(), 1.097 + mp::MapConfig{}.surface_margin_m);
  EXPECT_LT(s->part_max_m.y(), 1.17);
  EXPECT_EQ(s->part_min_m.y(), -std::numeric_limits<double>::infinity());
  EXPECT_EQ(s->part_max_m.x(), std::numeric_limits<double>::infinity());  // the stiffener runs on along x
  const Vector3d beside(2.1, 1.37, 2.05);  // 0.27 m past the end, 0.15 m under the underside: 0.31 m clear
  EXPECT_TRUE(map.sphere_free(beside, 0.19));
  const auto grid = map.snapshot(Eigen::AlignedBox3d(Vector3d(0.0, 0.0, 0.0), Vector3d(4.0, 4.0, 3.0)));
  EXPECT_TRUE(grid.sphere_free(beside, 0.19));
  EXPECT_FALSE(grid.sphere_free(Vector3d(2.1, 1.25, 2.25), 0.19));
  const std::vector<Vector3d> rise{Vector3d(2.1, 1.35, 1.6), beside};
  auto up = mp::path_seen_free(map, rise, 0.19);
  ASSERT_TRUE(up.ok()) << up.message;
  EXPECT_TRUE(up.value().free) << up.value().reason;
  mp::MapConfig cubes;
  cubes.surface_voxels = false;
  auto whole = make_map(cubes);
  integrate(whole);
  EXPECT_FALSE(whole.sphere_free(Vector3d(2.1, 1.1, 2.196 - 0.12 - 0.19), 0.19));
}

// REQ: SAF-001
// Generated tanks 47 and 58 (the 75 tanks at 8446eae): a pipe's end 2.5 cm into a voxel (x = 2.975 in
// [2.8, 3.0], tank 47) and a deck's last 2 cm beside the hole of a narrow deck manhole (tank 58). The
// surface's returns there are a strip too narrow for a plane of their own (σ across it under
// surface_min_spread_m), so the voxel was a whole cube 0.2 m proud of the surface and gathered no passes,
// and a pass the raw returns cleared by 0.29 m was refused on the way home, for good. The strip lies on
// the plane of the planar voxel beside it: it takes that normal, and is then fitted as any voxel is, its
// face seen where the returns fell or rays went past the end, clipped across to the returns.
TEST(SurfaceVoxels, ASurfacesLastCentimetresInAVoxelTakeThePlaneOfTheVoxelBeside) {
  // The stiffener of ASurfaceThatEndsInsideAVoxelIsSeenWhereRaysWentPastItsEdge, ending at x = 2.025:
  // its underside covers 2.5 cm of the voxel [2.0, 2.2] x [0.8, 1.0] x [2.0, 2.2].
  static const auto world = st::SimWorld::from(st::obstacle_behind_manhole_yaml(
      "{id: stiffener, min: [0.5, 0.6, 2.196], max: [2.025, 1.097, 2.3]}"));
  auto map = make_map();
  fly_past_the_stiffener(world, map, 57);
  const Vector3d end(2.1, 0.9, 2.1), beside(1.9, 0.9, 2.1);
  ASSERT_EQ(map.state(end), mp::VoxelState::occupied);
  const auto lender = map.surface(beside);
  ASSERT_TRUE(lender.has_value());
  const auto s = map.surface(end);
  ASSERT_TRUE(s.has_value()) << "the voxel holding the stiffener's last 2.5 cm is a whole cube";
  EXPECT_LT(s->normal.z(), -0.99);
  EXPECT_GT(s->offset_m, -2.196);        // the underside is occupied
  EXPECT_LT(s->offset_m, -2.196 + 0.1);
  EXPECT_GE(s->part_max_m.x(), 2.025 + mp::MapConfig{}.surface_margin_m);  // never short of the end
  EXPECT_LT(s->part_max_m.x(), 2.1);
  // 0.12 m under the underside, under the end voxel: free (the whole cube: 0.08 m into it). Into the
  // stiffener's end or its underside: never.
  EXPECT_TRUE(map.sphere_free(Vector3d(2.1, 0.9, 2.196 - 0.12 - 0.19), 0.19));
  EXPECT_FALSE(map.sphere_free(Vector3d(2.0, 0.9, 2.196 - 0.17), 0.19));
  EXPECT_FALSE(map.sphere_free(Vector3d(2.025 + 0.17, 0.9, 2.25), 0.19));
  const std::vector<Vector3d> pass{Vector3d(2.5, 0.9, 1.88), Vector3d(1.7, 0.9, 1.88)};
  auto under = mp::path_seen_free(map, pass, 0.19);
  ASSERT_TRUE(under.ok()) << under.message;
  EXPECT_TRUE(under.value().free) << under.value().reason;
}

// REQ: SAF-001
// Generated tank 71 (3cf7170): a 3.5 cm flat bar on a wall (front face y = 9.426, 2.6 cm past the voxel
// face 9.4; underside and top in one voxel layer) holds its front face, underside, top and the wall behind
// it in one voxel: no surface. Range noise puts a few of the front face's returns into the voxel in
// front, which had nothing to lend it a plane: a whole cube 0.2 m proud of the bar, and the way home from
// a view pose beside it was refused ("occupied voxel at (2.1, 9.3, 2.9)"; the raw returns cleared it by
// 0.3 m). A voxel behind without a surface lends its face's axis when its returns seen from the tail's
// side cover that face: the rays reached every cell of it through the tail's voxel, as a planar lender's.
TEST(SurfaceVoxels, ANoiseTailInFrontOfAThinBarOnAWallTakesTheBarsFace) {
  // The wall's face y = 3.977 and the bar's front y = 3.826, underside 1.963 and top 1.998 all lie in the
  // voxels y ∈ [3.8, 4.0], z ∈ [1.8, 2.0]; the tail's voxels are y ∈ [3.6, 3.8].
  static const auto world = st::SimWorld::from(st::obstacle_behind_manhole_yaml(
      "{id: plate, min: [0.0, 3.977, 0.0], max: [4.0, 4.0, 3.0]}\n  - {id: bar, min: [0.3, 3.826, 1.963], max: [3.7, 3.977, 1.998]}"));
  static const auto geometry = st::real_geometry(1024);
  auto map = make_map();
  // Flying along the bar 1.8 m in front of it, below, level with and above it.
  for (int k = 0; k < 30; ++k) {
    manhole::sim::SensorConfig sc;
    sc.model = manhole::sim::SensorModel::calibrated;
    sc.seed = 71 + static_cast<std::uint64_t>(k);
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() = Eigen::AngleAxisd(0.3 * k, Vector3d::UnitZ()).toRotationMatrix();
    pose.translation() = Vector3d(0.6 + 0.1 * k, 2.0 + 0.03 * (k % 3), 1.2 + 0.4 * (k % 3));
    const auto frame = world.frame(geometry, pose, sc, static_cast<std::uint64_t>(k));
    auto r = map.integrate(frame);
    ASSERT_TRUE(r.ok()) << r.message;
  }
  const Vector3d bar(1.9, 3.9, 1.9), tail(1.9, 3.7, 1.9);  // a tail the rays did not carve
  ASSERT_EQ(map.state(bar), mp::VoxelState::occupied);
  EXPECT_FALSE(map.surface(bar).has_value()) << "the bar's voxel holds four faces";
  ASSERT_EQ(map.state(tail), mp::VoxelState::occupied) << "no noise tail: the test shows nothing";
  const auto s = map.surface(tail);
  ASSERT_TRUE(s.has_value()) << "the tail voxel is a whole cube";
  EXPECT_LT(s->normal.y(), -0.99);        // facing the robot
  EXPECT_GT(s->offset_m, -3.826);         // the bar's face is occupied (−y ≤ offset)
  EXPECT_LT(s->offset_m, -3.826 + 0.1);   // within the noise and margin of it
  // 0.3 m in front of the bar's face, level with it: free (the whole tail cube: 0.07 m into it; the
  // tail's returns reach 5 cm in front of the face, its plane lies δ before them); one overlapping the
  // bar: never.
  const Vector3d beside(1.9, 3.826 - 0.3, 1.98);
  EXPECT_TRUE(map.sphere_free(beside, 0.19));
  EXPECT_FALSE(map.sphere_free(Vector3d(1.9, 3.826 - 0.15, 1.98), 0.19));
  const std::vector<Vector3d> along{Vector3d(1.2, 3.826 - 0.3, 1.98), Vector3d(3.0, 3.826 - 0.3, 1.98)};
  auto a = mp::path_seen_free(map, along, 0.19);
  ASSERT_TRUE(a.ok()) << a.message;
  EXPECT_TRUE(a.value().free) << a.value().reason;
}

// REQ: SAF-001
TEST(SurfaceVoxels, ConfigIsValidated) {
  mp::MapConfig c;
  EXPECT_EQ(c.validate(), "");
  c.surface_max_sigma_m = 0.0;
  EXPECT_EQ(c.validate().rfind("surface_max_sigma_m = 0: ", 0), 0u) << c.validate();
  c = {};
  c.surface_max_sigma_m = std::nan("");
  EXPECT_EQ(c.validate().rfind("surface_max_sigma_m", 0), 0u);
  c = {};
  c.surface_min_spread_m = -1.0;
  EXPECT_EQ(c.validate().rfind("surface_min_spread_m = -1: ", 0), 0u);
  c = {};
  c.surface_margin_m = std::numeric_limits<double>::infinity();
  EXPECT_EQ(c.validate().rfind("surface_margin_m", 0), 0u);
  c = {};
  c.surface_min_returns = 2;
  EXPECT_EQ(c.validate().rfind("surface_min_returns = 2: ", 0), 0u);
  EXPECT_EQ(mp::VolumetricMap::create(c).status, mp::Status::invalid_config);
  c = {};
  c.surface_margin_m = 0.0;
  c.surface_voxels = false;
  EXPECT_EQ(c.validate(), "");
}

// REQ: SAF-001
// The snapshot answers as the octree, sphere for sphere and segment for segment, in every insertion
// mode, with and without the clearance accelerator; clear() forgets the surfaces.
TEST(SurfaceVoxels, TheSnapshotAnswersAsTheOctree) {
  for (auto mode : {mp::Insertion::batched, mp::Insertion::point_cloud, mp::Insertion::point_cloud_discrete}) {
    mp::MapConfig c;
    c.insertion = mode;
    auto map = make_map(c);
    integrate_floor_frames(map);
    const Eigen::AlignedBox3d region(Vector3d(-0.3, -0.3, -0.3), Vector3d(4.3, 4.3, 3.3));
    const auto grid = map.snapshot(region);
    auto fast = map.snapshot(region);
    fast.prepare_clearance(0.3);
    EXPECT_GT(grid.surface_count(), 100u) << mp::to_string(mode);
    std::size_t surfaces = 0;
    for (int z = 0; z < grid.dims().z(); ++z)
      for (int y = 0; y < grid.dims().y(); ++y)
        for (int x = 0; x < grid.dims().x(); ++x) {
          const Eigen::Vector3i i = grid.first() + Eigen::Vector3i(x, y, z);
          const auto a = map.surface(mp::voxel_center(i, 0.2));
          const mp::VoxelSurface* b = grid.surface_at(i);
          ASSERT_EQ(a.has_value(), b != nullptr) << i.transpose();
          if (b == nullptr) continue;
          ++surfaces;
          EXPECT_EQ(a->normal, b->normal);
          EXPECT_EQ(a->offset_m, b->offset_m);
          EXPECT_EQ(a->part_min_m, b->part_min_m);
          EXPECT_EQ(a->part_max_m, b->part_max_m);
        }
    EXPECT_EQ(surfaces, grid.surface_count());
    EXPECT_LE(surfaces, map.statistics().surface_voxels + map.statistics().borrowed_surface_voxels);
    std::mt19937_64 rng(7);
    auto u = [&] { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
    int free_count = 0, differ = 0, surface_helped = 0;
    for (int i = 0; i < 20000; ++i) {
      // Mostly near the floor, where the surfaces decide.
      const Vector3d p(0.2 + 3.6 * u(), 0.2 + 3.6 * u(), i % 2 == 0 ? 0.2 + 0.4 * u() : 0.2 + 2.6 * u());
      const double r = 0.3 * u();
      const bool a = map.sphere_free(p, r);
      differ += a != grid.sphere_free(p, r);
      differ += a != fast.sphere_free(p, r);
      free_count += a;
      if (a) {
        const Eigen::Vector3i lo = mp::voxel_index(p - Vector3d::Constant(r), 0.2);
        surface_helped += lo.z() <= 0;
      }
      if (i % 10 == 0) {
        const Vector3d q(0.2 + 3.6 * u(), 0.2 + 3.6 * u(), 0.2 + 0.6 * u());
        const bool s = map.segment_free(p, q, 0.24);
        differ += s != grid.segment_free(p, q, 0.24);
        differ += s != fast.segment_free(p, q, 0.24);
      }
    }
    EXPECT_EQ(differ, 0) << mp::to_string(mode);
    EXPECT_GT(free_count, 3000) << mp::to_string(mode);
    EXPECT_GT(surface_helped, 500) << mp::to_string(mode);  // free spheres reaching into the floor voxels
    map.clear();
    EXPECT_EQ(map.statistics().surface_voxels, 0u);
    EXPECT_FALSE(map.surface(Vector3d(3.4, 2.3, 0.1)).has_value());
  }
}

// REQ: SAF-001
// path_seen_free uses the same occupied part: a path at the alignment height over the floor is seen free;
// one descending into the margin is not; a robot already within the margin may only back away (the
// distance to a voxel's occupied part is the same for the start and the path).
TEST(SurfaceVoxels, PathSeenFreeUsesTheSurfaces) {
  auto map = make_map();
  integrate_floor_frames(map);
  const std::vector<Vector3d> level = {{3.4, 2.3, 0.43}, {3.4, 1.7, 0.43}};
  auto a = mp::path_seen_free(map, level, 0.24);
  ASSERT_TRUE(a.ok()) << a.message;
  EXPECT_TRUE(a.value().free) << a.value().reason;
  const std::vector<Vector3d> down = {{3.4, 2.3, 0.43}, {3.4, 2.3, 0.265}};
  auto b = mp::path_seen_free(map, down, 0.24);
  ASSERT_TRUE(b.ok());
  EXPECT_FALSE(b.value().free);
  EXPECT_EQ(b.value().blocking, mp::VoxelState::occupied) << b.value().reason;
  // Starting 2.5 cm above the floor (within the margin): up is allowed, along the floor is not.
  const std::vector<Vector3d> up = {{3.4, 2.3, 0.27}, {3.4, 2.3, 0.6}};
  auto c = mp::path_seen_free(map, up, 0.24);
  ASSERT_TRUE(c.ok());
  EXPECT_TRUE(c.value().free) << c.value().reason;
  const std::vector<Vector3d> along = {{3.4, 2.3, 0.27}, {3.4, 1.7, 0.26}};
  auto d = mp::path_seen_free(map, along, 0.24);
  ASSERT_TRUE(d.ok());
  EXPECT_FALSE(d.value().free) << d.value().reason;
  // Whole cubes: the level path meets the floor voxels.
  mp::MapConfig cubes;
  cubes.surface_voxels = false;
  auto whole = make_map(cubes);
  integrate_floor_frames(whole);
  auto e = mp::path_seen_free(whole, level, 0.24);
  ASSERT_TRUE(e.ok());
  EXPECT_FALSE(e.value().free);
}
