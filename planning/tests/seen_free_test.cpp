// SPDX-License-Identifier: GPL-3.0-or-later
// The safety checks of docs/safety.md on hand-built maps: a commanded path is seen free (unknown is
// occupied, the crossed plate's slab aside), a view is in line of sight, the take-off sphere keeps what
// a frame saw.
#include <manhole/planning/route.hpp>
#include <manhole/planning/seen_free.hpp>
#include <manhole/planning/volumetric_map.hpp>

#include "test_scenes.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

namespace mp = manhole::planning;
using Eigen::Vector3d;

namespace {

// Two 3.0 x 3.6 x 2.5 m rooms along x, the wall between them at x = 3 with a 0.6 x 0.8 opening
// centred at (3, 1.8, 1.0). Scanned from `o` in the first room; rays through the opening return from
// `beyond_m` along the ray, or (beyond_m = 0) 2 cm past the wall's plane, so that the map knows the
// space before the opening and nothing beyond it.
std::vector<Vector3d> two_room_scan(const Vector3d& o, double beyond_m) {
  const Eigen::AlignedBox3d room(Vector3d(0, 0, 0), Vector3d(3, 3.6, 2.5));
  std::vector<Vector3d> pts;
  for (const auto& p : mp::test::box_scan(o, room, 360, 90, 60.0)) {
    const bool hole = std::abs(p.x() - 3.0) < 1e-9 && std::abs(p.y() - 1.8) < 0.3 && std::abs(p.z() - 1.0) < 0.4;
    if (!hole) {
      pts.push_back(p);
    } else {
      const Vector3d d = (p - o).normalized();
      pts.push_back(o + d * (beyond_m > 0.0 ? beyond_m : (3.02 - o.x()) / d.x()));
    }
  }
  return pts;
}

mp::VolumetricMap scanned(const Vector3d& o, double beyond_m) {
  auto m = mp::VolumetricMap::create();
  EXPECT_TRUE(m.ok());
  auto r = m.value().integrate_points(o, two_room_scan(o, beyond_m));
  EXPECT_TRUE(r.ok()) << r.message;
  return std::move(m).value();
}

const mp::Opening wall_opening{Vector3d(3.0, 1.8, 1.0), Vector3d::UnitX(), 0.6, 0.8};
constexpr double radius = 0.24;  // robot 0.19 + the aligner's margin 0.05

}  // namespace

// REQ: SAF-001
TEST(PathSeenFree, FreeInsideUnknownOutsideAndThePlateOnlyForTheCrossedOpening) {
  const Vector3d o(1.5, 1.8, 1.0);
  const auto map = scanned(o, 20.0);  // rays through the opening pass the map's 5 m range: free beyond
  const std::vector<Vector3d> inside{o, Vector3d(1.0, 1.0, 1.2), Vector3d(2.0, 2.5, 0.8)};
  auto a = mp::path_seen_free(map, inside, radius);
  ASSERT_TRUE(a.ok()) << a.message;
  EXPECT_TRUE(a.value().free) << a.value().reason;
  EXPECT_GT(a.value().voxels_checked, 100u);
  // Outside the scanned room (through the wall, no opening crossed): not free.
  const std::vector<Vector3d> out{o, Vector3d(4.5, 1.0, 1.2)};
  auto b = mp::path_seen_free(map, out, radius);
  ASSERT_TRUE(b.ok());
  EXPECT_FALSE(b.value().free);
  // Straight through the opening: the rim's voxels close it unless it is the crossed opening; then the
  // space beyond, seen through it, is free.
  const std::vector<Vector3d> pass{Vector3d(2.0, 1.8, 1.0), wall_opening.center_m, Vector3d(4.0, 1.8, 1.0)};
  auto c = mp::path_seen_free(map, pass, radius);
  ASSERT_TRUE(c.ok());
  EXPECT_FALSE(c.value().free) << c.value().reason;
  const mp::Opening crossing[1] = {wall_opening};
  auto d = mp::path_seen_free(map, pass, radius, crossing);
  ASSERT_TRUE(d.ok());
  EXPECT_TRUE(d.value().free) << d.value().reason;
  EXPECT_GT(d.value().voxels_exempt, 0u);
}

// Issue 26's first finding in a unit: nothing returned from beyond the opening (a level sensor's beams
// do not reach the column over a deck manhole) is not free space.
// REQ: SAF-001
TEST(PathSeenFree, SpaceBeyondAnOpeningThatWasNotObservedIsRefusedAsSuch) {
  const auto map = scanned(Vector3d(1.5, 1.8, 1.0), 0.0);
  const std::vector<Vector3d> pass{Vector3d(2.0, 1.8, 1.0), wall_opening.center_m, Vector3d(4.0, 1.8, 1.0)};
  const mp::Opening crossing[1] = {wall_opening};
  auto r = mp::path_seen_free(map, pass, radius, crossing);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_FALSE(r.value().free);
  EXPECT_TRUE(r.value().beyond);
  EXPECT_EQ(r.value().blocking, mp::VoxelState::unknown);
  EXPECT_GT(r.value().where_m.x(), 3.0);
  EXPECT_NE(r.value().reason.find("blocked: beyond not observed"), std::string::npos) << r.value().reason;
}

// Issue 26's review finding: the free-radius ladder's reduced start radius held for the whole first
// edge. Now a voxel already inside the sphere at the start may only be backed away from.
// REQ: SAF-001
TEST(PathSeenFree, ARobotNearAWallMayBackAwayButNotFlyAlongIt) {
  const Vector3d o(1.5, 1.8, 1.0);
  const auto map = scanned(o, 20.0);
  const Vector3d near_wall(1.5, 0.15, 1.0);  // the y = 0 wall's voxels 0.15 m away: inside the 0.24 m sphere
  const std::vector<Vector3d> away{near_wall, Vector3d(1.5, 1.5, 1.0)};
  auto a = mp::path_seen_free(map, away, radius);
  ASSERT_TRUE(a.ok());
  EXPECT_TRUE(a.value().free) << a.value().reason;
  // Along the wall at the start's own distance the voxels ahead come closer than they were: refused
  // (the old ladder checked this whole metre with the reduced radius).
  const std::vector<Vector3d> along{near_wall, Vector3d(0.5, 0.15, 1.0)};
  auto b = mp::path_seen_free(map, along, radius);
  ASSERT_TRUE(b.ok());
  EXPECT_FALSE(b.value().free) << b.value().reason;
  const std::vector<Vector3d> closer{near_wall, Vector3d(0.5, 0.1, 1.0)};
  auto c = mp::path_seen_free(map, closer, radius);
  ASSERT_TRUE(c.ok());
  EXPECT_FALSE(c.value().free) << c.value().reason;
  // Leaving by regaining clearance at half the rate it flies or more: at 45° from the wall, and a corner
  // of two walls (and of three, with the floor) along its diagonal; not at 10° (generated tanks 21 and
  // 4: the corner was the test case of the rule the planners now share).
  for (const auto& [from, to] : {std::pair{near_wall, Vector3d(1.0, 0.65, 1.0)}, std::pair{Vector3d(0.22, 0.22, 1.0), Vector3d(0.6, 0.6, 1.0)},
                                 std::pair{Vector3d(0.22, 0.22, 0.22), Vector3d(0.6, 0.6, 0.6)}}) {
    ASSERT_FALSE(map.sphere_free(from, radius)) << from.transpose();
    const std::vector<Vector3d> leave{from, to};
    auto e = mp::path_seen_free(map, leave, radius);
    ASSERT_TRUE(e.ok());
    EXPECT_TRUE(e.value().free) << from.transpose() << " -> " << to.transpose() << ": " << e.value().reason;
  }
  const std::vector<Vector3d> shallow{near_wall, Vector3d(0.5, 0.15 + std::tan(10.0 * std::numbers::pi / 180.0), 1.0)};
  auto f = mp::path_seen_free(map, shallow, radius);
  ASSERT_TRUE(f.ok());
  EXPECT_FALSE(f.value().free) << f.value().reason;
  // A start well inside free space gets no such leave: the same along-the-wall path from 0.4 m away
  // that comes to 0.15 m is refused.
  const std::vector<Vector3d> approach{Vector3d(1.5, 0.4, 1.0), Vector3d(0.5, 0.15, 1.0)};
  auto d = mp::path_seen_free(map, approach, radius);
  ASSERT_TRUE(d.ok());
  EXPECT_FALSE(d.value().free) << d.value().reason;
}

// Generated tank 100 (160-tank campaign): the mission checked a 0.1 m verify sweep free at its
// 0.24 m check radius, the closed-loop monitor refused it at the robot's 0.19 m. A voxel 0.193 m from
// the start was exempt at 0.24 m (the start already inside, the path no closer) and blocked at 0.19 m
// (the start outside, but inside a sample's covering sphere). Free at a radius must stay free at
// every smaller radius.
// REQ: SAF-001
TEST(PathSeenFree, FreeAtARadiusIsFreeAtEverySmallerRadius) {
  // The first room, scanned, with a small object in it: returns from a 3 cm cluster (no plane) at
  // (1.1, 1.7, 1.1), one occupied voxel [1.0, 1.2] x [1.6, 1.8] x [1.0, 1.2] in the middle of free space.
  const Vector3d o(2.6, 1.7, 1.1);
  auto pts = two_room_scan(o, 20.0);
  const Vector3d object(1.1, 1.7, 1.1);
  for (int k = 0; k < 8; ++k) pts.push_back(object + 0.01 * Vector3d((k & 1) ? 1 : -1, (k & 2) ? 1 : -1, (k & 4) ? 1.5 : -1.5));
  auto m = mp::VolumetricMap::create();
  ASSERT_TRUE(m.ok());
  ASSERT_TRUE(m.value().integrate_points(o, pts).ok());
  const auto& map = m.value();
  ASSERT_EQ(map.state(object), mp::VoxelState::occupied);
  ASSERT_FALSE(map.surface(object).has_value());
  // Hover sweeps beside the object, starting 0.15 to 0.30 m from its voxel's face, up and down within
  // the voxel's height: the distance to the voxel never falls below the start's.
  int free_big = 0, pairs = 0;
  for (double gap = 0.15; gap <= 0.30; gap += 0.001) {
    const Vector3d p(1.2 + gap, 1.7, 1.1);
    const Vector3d up(0, 0, 0.095);
    const std::vector<Vector3d> sweep{p, p + up, p - up, p};
    auto big = mp::path_seen_free(map, sweep, 0.24);
    ASSERT_TRUE(big.ok()) << big.message;
    if (!big.value().free) continue;
    ++free_big;
    for (const double r : {0.22, 0.20, 0.19, 0.15, 0.05, 0.0}) {
      ++pairs;
      auto small = mp::path_seen_free(map, sweep, r);
      ASSERT_TRUE(small.ok()) << small.message;
      EXPECT_TRUE(small.value().free) << "gap " << gap << " m, radius " << r << " m: " << small.value().reason;
    }
  }
  EXPECT_GT(free_big, 100);  // the larger radius passed most sweeps (the voxel exempt: the path never comes closer)
  EXPECT_EQ(pairs, 6 * free_big);
}

// REQ: SAF-001 PLN-005
TEST(PathSeenFree, BadInputIsAStatus) {
  const auto map = scanned(Vector3d(1.5, 1.8, 1.0), 20.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<Vector3d> one{Vector3d(1, 1, 1)};
  EXPECT_EQ(mp::path_seen_free(map, one, radius).status, mp::Status::invalid_argument);
  const std::vector<Vector3d> bad{Vector3d(1, 1, 1), Vector3d(nan, 1, 1)};
  EXPECT_EQ(mp::path_seen_free(map, bad, radius).status, mp::Status::invalid_argument);
  const std::vector<Vector3d> huge{Vector3d(1, 1, 1), Vector3d(1e300, 1, 1)};
  EXPECT_EQ(mp::path_seen_free(map, huge, radius).status, mp::Status::invalid_argument);
  const std::vector<Vector3d> ok{Vector3d(1, 1, 1), Vector3d(1.5, 1, 1)};
  EXPECT_EQ(mp::path_seen_free(map, ok, 1e6).status, mp::Status::invalid_argument);
  EXPECT_EQ(mp::path_seen_free(map, ok, -0.1).status, mp::Status::invalid_argument);
  const mp::Opening zero[1] = {{Vector3d(3, 1.8, 1), Vector3d::Zero(), 0.6, 0.8}};
  EXPECT_EQ(mp::path_seen_free(map, ok, radius, zero).status, mp::Status::invalid_argument);
  EXPECT_EQ(mp::line_of_sight(map, Vector3d(nan, 0, 0), wall_opening).status, mp::Status::invalid_argument);
}

// Issue 26's second finding in a unit: a view through a solid wall is not in line of sight.
// REQ: SAF-002
TEST(LineOfSight, AnOpeningBehindAWallIsNotInSightOneInTheSameRoomIs) {
  const Vector3d o(1.5, 1.8, 1.0);
  const auto map = scanned(o, 20.0);
  // A deck opening in the first room's ceiling, seen from inside the room: in sight.
  const mp::Opening deck{Vector3d(1.5, 1.8, 2.5), Vector3d::UnitZ(), 0.6, 0.8};
  auto a = mp::line_of_sight(map, Vector3d(0.5, 1.0, 1.5), deck);
  ASSERT_TRUE(a.ok()) << a.message;
  EXPECT_TRUE(a.value().clear) << a.value().reason;
  // The same kind of opening in the next room's ceiling, viewed from the first room through the wall
  // at x = 3 (its voxels occupied): not in sight.
  const mp::Opening next{Vector3d(4.0, 0.9, 2.5), Vector3d::UnitZ(), 0.6, 0.8};
  auto b = mp::line_of_sight(map, Vector3d(2.3, 0.9, 1.5), next);
  ASSERT_TRUE(b.ok());
  EXPECT_FALSE(b.value().clear);
  EXPECT_NE(b.value().reason.find("no line of sight"), std::string::npos) << b.value().reason;
}

// Generated tank 62 (K = 26): passing deck manhole m28 again from above, all 32 side views were refused,
// 5 of them (the ones in the compartment) for line of sight. The deck's voxels at the opening's edge hold
// returns over only part of their face (the rest is the hole), so they have no surface and are whole
// cubes, reaching up to a voxel above and below the plate beside the rim; a 30-40° ray to the opening
// passes through them. They are the plate's own slab at the rim, which the traversal check leaves to
// the raw returns too: not an obstruction of the view. Something standing on the deck beside the rim,
// above the slab, still is.
// REQ: SAF-002
TEST(LineOfSight, TheDecksOwnVoxelsAtTheRimDoNotHideADeckManhole) {
  for (const double ceiling : {2.5, 2.41, 2.59}) {  // mid-voxel, and just past a voxel face either way
    const Eigen::AlignedBox3d room(Vector3d(0, 0, 0), Vector3d(3, 3.6, ceiling));
    const mp::Opening deck{Vector3d(1.5, 1.8, ceiling), -Vector3d::UnitZ(), 0.6, 0.8};
    auto m = mp::VolumetricMap::create();
    ASSERT_TRUE(m.ok());
    std::mt19937_64 rng(5);
    std::normal_distribution<double> noise(0.0, 0.012);
    for (const Vector3d& o : {Vector3d(1.5, 0.41, 1.7), Vector3d(1.5, 3.19, 1.7), Vector3d(0.6, 1.8, 1.2), Vector3d(2.4, 1.8, 1.2)}) {
      std::vector<Vector3d> pts;
      for (const auto& p : mp::test::box_scan(o, room, 360, 90, 60.0)) {
        const Vector3d d = (p - o).normalized();
        const bool hole = std::abs(p.z() - ceiling) < 1e-9 && std::abs(p.x() - 1.5) < 0.3 && std::abs(p.y() - 1.8) < 0.4;
        pts.push_back(hole ? Vector3d(o + d * 20.0) : Vector3d(p + d * noise(rng)));
      }
      ASSERT_TRUE(m.value().integrate_points(o, pts).ok());
    }
    const auto& map = m.value();
    // Side views at 30-40° below the opening, along and across it.
    for (const Vector3d& v : {Vector3d(1.5, 0.41, ceiling - 0.8), Vector3d(1.5, 3.19, ceiling - 0.8), Vector3d(0.2, 1.8, ceiling - 1.0),
                              Vector3d(2.8, 1.8, ceiling - 1.0)}) {
      auto los = mp::line_of_sight(map, v, deck);
      ASSERT_TRUE(los.ok()) << los.message;
      EXPECT_TRUE(los.value().clear) << "ceiling " << ceiling << " m, view from " << v.transpose() << ": " << los.value().reason;
    }
    // A box hanging 0.3-0.5 m under the deck beside the rim, between the first view and the opening: its
    // faces' returns are seen, and it hides the opening (out of the slab).
    std::vector<Vector3d> box;
    for (double x = 1.31; x < 1.7; x += 0.02)
      for (double t = 0.01; t < 0.2; t += 0.02) {
        box.emplace_back(x, 1.0, ceiling - 0.5 + t);   // the face towards the view
        box.emplace_back(x, 1.0 + 1.5 * t, ceiling - 0.5);  // its underside
      }
    for (int k = 0; k < 3; ++k) ASSERT_TRUE(m.value().integrate_points(Vector3d(1.5, 0.41, ceiling - 0.8), box).ok());
    auto hidden = mp::line_of_sight(map, Vector3d(1.5, 0.41, ceiling - 0.8), deck);
    ASSERT_TRUE(hidden.ok());
    EXPECT_FALSE(hidden.value().clear) << "ceiling " << ceiling << " m: " << hidden.value().reason;
  }
}

// Issue 26's review finding: the take-off free sphere overwrote the first frame's hits within it.
// REQ: SAF-001
// SAF-003's evidence: the rays through a 0.6 x 0.8 m opening in an x = 3 plate, from 1 m in front,
// return from a wall 2 m beyond it; a plate (or a 0.2 m pocket) at its place returns them on the plane;
// a pipe in front says nothing; seen from the far side the answer is the same.
TEST(LookThrough, RaysThroughAnOpeningGoOnBeyondItsPlaneAndAPlateStopsThem) {
  const mp::Opening o{Vector3d(3.0, 1.8, 1.2), Vector3d(-1, 0, 0), 0.6, 0.8};
  auto frame = [&](const Vector3d& origin, double hole_depth, double pipe_x) {
    std::vector<Vector3d> pts;
    for (int e = -40; e <= 40; ++e)
      for (int a = -60; a <= 60; ++a) {
        const double el = e * std::numbers::pi / 180.0, az = a * std::numbers::pi / 180.0;
        Vector3d d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
        if (origin.x() > 3.0) d.x() = -d.x();
        const double plate = (3.0 - origin.x()) / d.x();
        const Vector3d p = origin + plate * d;
        const bool in_hole = std::abs(p.y() - 1.8) < 0.3 && std::abs(p.z() - 1.2) < 0.4;
        // Through the hole, the return comes from hole_depth beyond the plate (0: a plate there).
        const double x_beyond = 3.0 + std::copysign(hole_depth, d.x());
        Vector3d q = in_hole ? Vector3d(origin + (x_beyond - origin.x()) / d.x() * d) : p;
        if (pipe_x != 0.0 && std::abs(d.y()) < 0.05) q = origin + (pipe_x - origin.x()) / d.x() * d;  // a vertical pipe
        pts.push_back(q);
      }
    return pts;
  };
  const Vector3d front(2.0, 1.8, 1.2), back(4.0, 1.8, 1.2);
  auto open = mp::look_through(frame(front, 2.0, 0.0), front, o, 0.04, 0.4, 0.1);
  ASSERT_TRUE(open.ok()) << open.message;
  EXPECT_GT(open.value().rays, 200u);
  EXPECT_EQ(open.value().on_plate, 0u);
  EXPECT_EQ(open.value().behind, open.value().rays);
  EXPECT_DOUBLE_EQ(open.value().open_fraction(), 1.0);
  auto from_behind = mp::look_through(frame(back, 2.0, 0.0), back, o, 0.04, 0.4, 0.1);
  ASSERT_TRUE(from_behind.ok());
  EXPECT_GT(from_behind.value().open_fraction(), 0.99);
  for (double depth : {0.0, 0.2}) {  // a plate, a blind pocket
    auto closed = mp::look_through(frame(front, depth, 0.0), front, o, 0.04, 0.4, 0.1);
    ASSERT_TRUE(closed.ok());
    EXPECT_GT(closed.value().rays, 200u);
    EXPECT_EQ(closed.value().behind, 0u) << depth;
    EXPECT_EQ(closed.value().open_fraction(), 0.0) << depth;
  }
  auto piped = mp::look_through(frame(front, 2.0, 2.5), front, o, 0.04, 0.4, 0.1);
  ASSERT_TRUE(piped.ok());
  EXPECT_GT(piped.value().in_front, 0u);
  EXPECT_EQ(piped.value().on_plate, 0u);
  EXPECT_EQ(piped.value().behind + piped.value().in_front, piped.value().rays);
  // Only rays through the disk count: the plate around the opening is not its place.
  EXPECT_LT(open.value().rays, frame(front, 2.0, 0.0).size() / 10);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(mp::look_through({}, Vector3d(nan, 0, 0), o, 0.04, 0.4, 0.1).status, mp::Status::invalid_argument);
  EXPECT_EQ(mp::look_through({}, front, {o.center_m, Vector3d::Zero(), 0.6, 0.8}, 0.04, 0.4, 0.1).status, mp::Status::invalid_argument);
  EXPECT_EQ(mp::look_through({}, front, o, -1.0, 0.4, 0.1).status, mp::Status::invalid_argument);
  const std::vector<Vector3d> bad{Vector3d(nan, 1, 1), Vector3d(5, 1.8, 1.2)};
  auto skipped = mp::look_through(bad, front, o, 0.04, 0.4, 0.1);
  ASSERT_TRUE(skipped.ok());
  EXPECT_EQ(skipped.value().rays, 1u);
  EXPECT_EQ(skipped.value().behind, 1u);
}

TEST(VolumetricMap, TheTakeOffFreeSphereKeepsAReturnAlreadySeen) {
  auto m = mp::VolumetricMap::create();
  ASSERT_TRUE(m.ok());
  auto& map = m.value();
  const Vector3d o(1.0, 1.0, 1.0);
  const std::vector<Vector3d> hit{Vector3d(1.47, 1.0, 1.0)};  // a return 0.47 m away (past the 0.45 m cage filter)
  ASSERT_TRUE(map.integrate_points(o, hit).ok());
  ASSERT_EQ(map.state(hit[0]), mp::VoxelState::occupied);
  auto n = map.set_free_sphere(o, 0.5);
  ASSERT_TRUE(n.ok()) << n.message;
  EXPECT_GT(n.value(), 10u);
  EXPECT_EQ(map.state(hit[0]), mp::VoxelState::occupied);
  EXPECT_EQ(map.state(Vector3d(0.6, 1.0, 1.0)), mp::VoxelState::free);
  EXPECT_EQ(map.set_free_sphere(o, 1e6).status, mp::Status::invalid_argument);
}

namespace {

// Rooms x ∈ [0, 3] and [3, 6] (y 3.6, z 2.5), the wall at x = 3 with a 1.0 x 1.0 m opening centred at
// (3, 1.8, 1.2); each room scanned from inside, rays through the opening returning from 20 m (free
// beyond, past the map's range). At resolution_m the voxels do not close the opening for the sphere.
mp::VolumetricMap wide_opening_map(double resolution_m) {
  mp::MapConfig c;
  c.resolution_m = resolution_m;
  c.bounds_min_m = Vector3d(-0.5, -0.5, -0.5);
  c.bounds_max_m = Vector3d(6.5, 4.1, 3.0);
  auto m = mp::VolumetricMap::create(c);
  EXPECT_TRUE(m.ok()) << m.message;
  for (const auto& [o, box] : {std::pair{Vector3d(1.5, 1.8, 1.2), Eigen::AlignedBox3d(Vector3d(0, 0, 0), Vector3d(3, 3.6, 2.5))},
                               std::pair{Vector3d(4.5, 1.8, 1.2), Eigen::AlignedBox3d(Vector3d(3, 0, 0), Vector3d(6, 3.6, 2.5))}}) {
    std::vector<Vector3d> pts;
    for (const auto& p : mp::test::box_scan(o, box, 360, 90, 60.0)) {
      const bool hole = std::abs(p.x() - 3.0) < 1e-9 && std::abs(p.y() - 1.8) < 0.5 && std::abs(p.z() - 1.2) < 0.5;
      pts.push_back(hole ? Vector3d(o + (p - o).normalized() * 20.0) : p);
    }
    EXPECT_TRUE(m.value().integrate_points(o, pts).ok());
  }
  return std::move(m).value();
}

// That opening as a keep-out.
mp::KeepOut wide_opening() {
  mp::KeepOut k;
  k.center_m = Vector3d(3.0, 1.8, 1.2);
  k.normal = Vector3d::UnitX();
  k.width_axis = Vector3d::UnitY();
  k.width_m = k.height_m = 1.0;
  return k;
}

}  // namespace

// Issue 26's review finding: nothing but 0.2 m voxels kept routes out of openings that are not their
// target. At 0.1 m, or at a wide manhole, the point planner flew through one. With the opening as a
// keep-out it never does, whatever the voxel size.
// REQ: SAF-004
TEST(KeepOut, ThePointPlannerNeverPassesAKeepOutOpeningAtAnyVoxelSize) {
  for (double res : {0.1, 0.2}) {
    const auto map = wide_opening_map(res);
    auto planner = mp::PointToPointPlanner::create();
    ASSERT_TRUE(planner.ok());
    const Vector3d a(1.5, 1.8, 1.2), b(4.5, 1.8, 1.2);
    auto through = planner.value().plan(map, a, b);
    ASSERT_TRUE(through.ok()) << "res " << res << ": without the keep-out the opening is passable: " << through.message;
    const mp::KeepOut k = wide_opening();
    const mp::KeepOut keep[1] = {k};
    EXPECT_FALSE(mp::keep_out_clear(a, b, keep, 0.24));
    auto kept = planner.value().plan(map, a, b, keep);
    EXPECT_FALSE(kept.ok()) << "res " << res << ": a path through the keep-out";
    EXPECT_EQ(kept.status, mp::Status::no_path) << kept.message;
    // A goal inside the keep-out's slab is refused by name; one on the same side is planned as before.
    auto inside = planner.value().plan(map, a, Vector3d(2.9, 1.8, 1.2), keep);
    EXPECT_EQ(inside.status, mp::Status::no_path);
    EXPECT_NE(inside.message.find("keep-out"), std::string::npos) << inside.message;
    auto same_side = planner.value().plan(map, a, Vector3d(1.0, 1.0, 1.0), keep);
    EXPECT_TRUE(same_side.ok()) << same_side.message;
  }
}

// The routes' free-space components met through any opening the voxels did not close (0.1 m, or a
// wide manhole), so a route to the next compartment was "direct" and the point planner, now kept out
// of the opening, found no path. With the openings as keep-outs the components meet only through
// portals, at any voxel size.
// REQ: SAF-004 PLN-004
TEST(KeepOut, FreeSpaceComponentsMeetOnlyThroughPortals) {
  const auto map = wide_opening_map(0.1);
  const Vector3d a(1.5, 1.8, 1.2), b(4.5, 1.8, 1.2);
  auto open = mp::FreeSpaceComponents::build(map, 0.24);
  ASSERT_TRUE(open.ok()) << open.message;
  EXPECT_EQ(open.value().at(a), open.value().at(b)) << "the voxels leave the 1 m opening open";
  const mp::KeepOut k = wide_opening();
  const mp::KeepOut keep[1] = {k};
  auto walled = mp::FreeSpaceComponents::build(map, 0.24, keep);
  ASSERT_TRUE(walled.ok());
  ASSERT_GE(walled.value().at(a), 0);
  ASSERT_GE(walled.value().at(b), 0);
  EXPECT_NE(walled.value().at(a), walled.value().at(b));
  // With the opening as a portal the route goes through it, straight, and every leg stays out of it.
  auto planner = mp::PointToPointPlanner::create();
  ASSERT_TRUE(planner.ok());
  const mp::Portal portals[1] = {{{k.center_m, k.normal, 1.0, 1.0}, 1.0}};
  auto route = mp::plan_route(planner.value(), map, walled.value(), a, b, portals, keep);
  ASSERT_TRUE(route.ok()) << route.message;
  EXPECT_TRUE(route.value().reachable) << route.value().reason;
  EXPECT_EQ(route.value().portals.size(), 1u) << route.value().reason;
}
