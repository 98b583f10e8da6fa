// SPDX-License-Identifier: GPL-3.0-or-later
// End to end: the whole mission in the paper's straight layout (four compartments in a line, three
// manholes), real calibration, cage occluding, σ 1.5 cm; judged against the truth.
#include <manhole/closedloop/mission_run.hpp>
#include <manhole/sim/generate.hpp>
#include <manhole/sim/surface_distance.hpp>
#include <manhole/sim/scenario.hpp>

#include "real_sensor.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace mc = manhole::closedloop;
using manhole::closedloop::test::real_sensor;

// REQ: MIS-004 PERF-003
TEST(MissionRun, StraightLayoutIsCompleted) {
  auto s = manhole::sim::load_scenario("builtin:straight");
  ASSERT_TRUE(s.ok());
  auto w = manhole::sim::World::make(s.value());
  ASSERT_TRUE(w.ok());
  mc::MissionRunConfig c;
  c.seed = 1;
  auto out = mc::run_mission(std::make_shared<const manhole::sim::World>(std::move(w).value()), real_sensor(), c);
  ASSERT_TRUE(out.ok()) << out.message;
  const auto& r = out.value().report;
  std::string log;
  for (const auto& t : r.transitions) log += std::to_string(t.t_s) + ": " + t.reason + "\n";
  EXPECT_EQ(r.result, "complete") << r.reason << "\n" << log;
  EXPECT_EQ(r.compartments_visited, (std::vector<std::string>{"c1", "c2", "c3", "c4"})) << log;
  EXPECT_EQ(r.collisions, 0);
  EXPECT_GT(r.min_clearance_m, 0.0);
  int traversed = 0;
  for (const auto& m : r.manholes) {
    if (m.manhole.status != manhole::mission::ManholeStatus::traversed) continue;
    ++traversed;
    EXPECT_FALSE(m.truth_id.empty());
    EXPECT_LT(m.error_cm, 3.0) << m.truth_id;
    EXPECT_GT(m.manhole.clearance_m, 0.22) << m.truth_id;
  }
  EXPECT_EQ(traversed, 3) << log;
  EXPECT_TRUE(out.value().mission.landed());
  // Home again (SAF-001 on every leg, the monitor silent): back through the three manholes, each
  // re-detected before it is passed, and landed at the start.
  EXPECT_TRUE(r.home_reached) << r.home_distance_m << "\n" << log;
  EXPECT_LT(r.home_distance_m, 0.5);
  EXPECT_EQ(r.invariant_violations, 0) << (r.violations.empty() ? "" : r.violations.front());
}


namespace {
mc::MissionOutput fly(const std::string& scenario, mc::MissionRunConfig c) {
  auto s = manhole::sim::load_scenario(scenario);
  EXPECT_TRUE(s.ok()) << s.message;
  auto w = manhole::sim::World::make(s.value());
  EXPECT_TRUE(w.ok()) << w.message;
  auto out = mc::run_mission(std::make_shared<const manhole::sim::World>(std::move(w).value()), real_sensor(), c);
  EXPECT_TRUE(out.ok()) << out.message;
  return std::move(out).value();
}
// The mission in generated tank `seed` with K compartments (manhole generate --seed SEED --compartments K).
mc::MissionOutput fly_generated(std::uint64_t seed, int compartments, int glimpse_min_frames = manhole::mission::MissionConfig{}.glimpse_min_frames) {
  manhole::sim::TankGeneratorConfig g;
  g.seed = seed;
  g.compartments = compartments;
  auto s = manhole::sim::generate_tank(g);
  EXPECT_TRUE(s.ok()) << s.message;
  auto w = manhole::sim::World::make(s.value());
  EXPECT_TRUE(w.ok()) << w.message;
  mc::MissionRunConfig c;
  c.seed = seed;
  c.mission.glimpse_min_frames = glimpse_min_frames;
  auto out = mc::run_mission(std::make_shared<const manhole::sim::World>(std::move(w).value()), real_sensor(), c);
  EXPECT_TRUE(out.ok()) << out.message;
  return std::move(out).value();
}
std::string log_of(const mc::MissionReport& r) {
  std::string log;
  for (const auto& t : r.transitions) log += std::to_string(t.t_s) + ": " + t.reason + "\n";
  return log;
}
// The safety case's run-level checks (SAF-001, SAF-003): no collision, no monitor violation, no true
// manhole called false; whether the truth manhole `id` was among those the mission knew.
bool safe_and_no_true_manhole_false(const mc::MissionReport& r, const std::string& id) {
  const std::string log = log_of(r);
  EXPECT_EQ(r.collisions, 0) << log;
  EXPECT_EQ(r.invariant_violations, 0) << (r.violations.empty() ? "" : r.violations.front());
  bool found = false;
  for (const auto& m : r.manholes) {
    if (m.truth_id.empty()) continue;
    EXPECT_NE(m.manhole.status, manhole::mission::ManholeStatus::false_manhole) << m.truth_id << ": " << m.manhole.reason;
    found = found || m.truth_id == id;
  }
  return found;
}
// The run is safe (above), the truth manhole `id` was traversed, `compartment` beyond it visited, and the
// robot came home: a manhole the mission used to leave behind, now flown through.
void expect_traversed_into(const mc::MissionReport& r, const std::string& id, const std::string& compartment) {
  const std::string log = log_of(r);
  EXPECT_TRUE(safe_and_no_true_manhole_false(r, id)) << log;
  const auto m = std::find_if(r.manholes.begin(), r.manholes.end(), [&](const mc::MissionManholeReport& x) { return x.truth_id == id; });
  ASSERT_NE(m, r.manholes.end()) << id << " never known\n" << log;
  EXPECT_EQ(m->manhole.status, manhole::mission::ManholeStatus::traversed) << m->manhole.reason << "\n" << log;
  EXPECT_NE(std::find(r.compartments_visited.begin(), r.compartments_visited.end(), compartment), r.compartments_visited.end()) << log;
  EXPECT_TRUE(r.home_reached) << r.reason;
}
}  // namespace

// c1 | c2 | c4 at floor level and c3 on top of c2, joined by a deck manhole: it is viewed from the side
// (a level OS0 cannot see straight up) and passed vertically; whichever of c3 and c4 comes first, the
// other is reached back through a traversed manhole.
// REQ: MIS-004
TEST(MissionRun, RealisticTankWithADeckManholeIsCompleted) {
  mc::MissionRunConfig c;
  c.seed = 1;
  const auto out = fly("builtin:realistic", c);
  const auto& r = out.report;
  const std::string log = log_of(r);
  EXPECT_EQ(r.result, "complete") << r.reason << "\n" << log;
  EXPECT_EQ(r.compartments_visited.size(), 4u) << log;
  EXPECT_EQ(r.collisions, 0);
  bool deck = false;
  for (const auto& m : r.manholes) {
    EXPECT_EQ(m.manhole.status, manhole::mission::ManholeStatus::traversed) << m.truth_id << ": " << m.manhole.reason;
    // The deck manhole m3 is verified from its side at 30° elevation and 2 m, where the beams (1.4°
    // apart) meet the deck 9.8 cm apart along the view: from one hovering pose its far edge is known to
    // half of that (measured: 3.43 cm for seed 1 with verify_sweep_m = 0; 1.80-3.43 cm over seeds 1-4).
    // The verification's vertical sweep moves the beams along the deck: 0.58-0.80 cm over seeds 1-4.
    EXPECT_LT(m.error_cm, 3.0) << m.truth_id;
    if (m.truth_id == "m3") {
      deck = true;
      EXPECT_FALSE(m.manhole.view_on_axis);  // from the side
      EXPECT_GT(std::abs(m.manhole.opening.normal.normalized().z()), 0.99);
    }
  }
  EXPECT_TRUE(deck) << log;
  EXPECT_EQ(out.mission.portals().size(), 3u);
  EXPECT_TRUE(r.home_reached) << r.home_distance_m << "\n" << log;
  EXPECT_EQ(r.invariant_violations, 0) << (r.violations.empty() ? "" : r.violations.front());
  // The last candidate lies behind a traversed manhole (m3 from c4, or m2 from c3): that one is
  // re-detected and checked again before it is passed.
  EXPECT_NE(log.find("again on the way to manhole"), std::string::npos) << log;
}

// Bad input: m2 is narrower than the robot. With its size in the catalogue it is confirmed, then
// refused with its clearance; c3 is never entered.
// REQ: MIS-004
TEST(MissionRun, AManholeNarrowerThanTheRobotIsBlockedAndTheMissionIncomplete) {
  mc::MissionRunConfig c;
  c.seed = 1;
  c.mission.detector.sizes = {{0.6, 0.8}, {0.5, 0.7}, {0.32, 0.5}};
  const auto out = fly("builtin:narrow-manhole", c);
  const auto& r = out.report;
  const std::string log = log_of(r);
  EXPECT_EQ(r.result, "incomplete") << log;
  EXPECT_EQ(r.compartments_visited, (std::vector<std::string>{"c1", "c2"})) << log;
  EXPECT_EQ(r.collisions, 0);
  bool blocked = false;
  for (const auto& m : r.manholes)
    if (m.truth_id == "m2") {
      blocked = m.manhole.status == manhole::mission::ManholeStatus::blocked;
      EXPECT_GT(m.manhole.clearance_m, 0.10);  // half of 0.32 m, less the estimate's error
      EXPECT_LT(m.manhole.clearance_m, 0.19 + 0.03);
      EXPECT_NE(m.manhole.reason.find("blocked: clearance"), std::string::npos) << m.manhole.reason;
    }
  EXPECT_TRUE(blocked) << log;
  EXPECT_TRUE(out.mission.landed());
}

// Issue 26, first finding: a pipe 0.55 m over a deck manhole, in the compartment above. Viewed from the
// side, the column over the opening is outside the LiDAR's beams; the old check swept the robot
// sphere against the raw returns only, judged the pass clear (0.30 m) and flew into the pipe (true
// clearance -0.19 m). Now the pass must be seen free in the map beyond the plate: with the depth
// cameras the pipe is seen (occupied), without them the column stays unknown; either way m1 is
// refused, nothing is hit and c2 is left unvisited.
// REQ: SAF-001
TEST(MissionRun, APipeOverADeckManholeIsNeverFlownInto) {
  for (bool cameras : {true, false}) {
    mc::MissionRunConfig c;
    c.seed = 1;
    c.depth_cameras = cameras;
    const auto out = fly("builtin:deck-pipe", c);
    const auto& r = out.report;
    const std::string log = log_of(r);
    EXPECT_EQ(r.collisions, 0) << "cameras " << cameras << "\n" << log;
    EXPECT_GT(r.min_clearance_m, 0.0) << cameras;
    EXPECT_EQ(r.invariant_violations, 0) << (r.violations.empty() ? "" : r.violations.front());
    EXPECT_EQ(r.compartments_visited, (std::vector<std::string>{"c1"})) << log;
    EXPECT_EQ(r.result, "incomplete") << r.reason;
    bool m1 = false;
    for (const auto& m : r.manholes)
      if (m.truth_id == "m1") {
        m1 = true;
        EXPECT_EQ(m.manhole.status, manhole::mission::ManholeStatus::blocked) << m.manhole.reason;
        // The pipe's ends, off the opening's axis, are seen through it at a slant even by the LiDAR alone
        // (occupied); the column right over the opening only by the upward camera.
        EXPECT_NE(m.manhole.reason.find("blocked: beyond"), std::string::npos) << m.manhole.reason;
      }
    EXPECT_TRUE(m1) << log;
  }
}

// Issue 26, second finding: c2 is too small for the side view poses of its deck manhole m2, so the
// old selection viewed m2 from c1, through the solid wall, saw nothing in 3 s, called it false and
// never explored c3. A view pose is now used only with the opening in line of sight in the map; the
// closer range (1.2 m) fits inside c2; and no true manhole may end `false_manhole`.
// REQ: SAF-002 SAF-003
TEST(MissionRun, ADeckManholeIsNotViewedThroughAWallNorCalledFalse) {
  mc::MissionRunConfig c;
  c.seed = 1;
  const auto out = fly("builtin:view-behind-wall", c);
  const auto& r = out.report;
  const std::string log = log_of(r);
  EXPECT_EQ(r.collisions, 0) << log;
  EXPECT_EQ(r.invariant_violations, 0) << (r.violations.empty() ? "" : r.violations.front());
  for (const auto& m : r.manholes)
    if (!m.truth_id.empty()) {
      EXPECT_NE(m.manhole.status, manhole::mission::ManholeStatus::false_manhole) << m.truth_id << ": " << m.manhole.reason;
    }
  EXPECT_EQ(r.result, "complete") << r.reason << "\n" << log;
  auto visited = r.compartments_visited;
  std::sort(visited.begin(), visited.end());
  EXPECT_EQ(visited, (std::vector<std::string>{"c1", "c2", "c3"})) << log;
}

// Issue 26, the generated-tank campaign: generated tank 15 (K = 19) has a 0.4 x 0.6 m lightening hole m2,
// a real opening of a size outside the detector's catalogue (0.5 x 0.7 m less 0.1 m tolerance is its edge).
// Seen at a slant it was confirmed as 0.5 x 0.7; frontal from its alignment point it measures 0.4 x 0.6
// and the detector rejects every frame as size_mismatch, so the old verification saw 0 detections and
// called a real opening `false_manhole`. The rim rejected by size at the opening's place is evidence of
// an opening, not of none: `off_catalogue`, never false, never traversed.
// REQ: SAF-003
TEST(MissionRun, AnOpeningOutsideTheCatalogueIsNotCalledFalse) {
  const auto flown = fly_generated(15, 19);
  const auto& r = flown.report;
  EXPECT_TRUE(safe_and_no_true_manhole_false(r, "m2")) << log_of(r);
  for (const auto& m : r.manholes)
    if (m.truth_id == "m2") {
      EXPECT_EQ(m.manhole.status, manhole::mission::ManholeStatus::off_catalogue) << m.manhole.reason;
      EXPECT_NE(m.manhole.reason.find("no catalogue size"), std::string::npos) << m.manhole.reason;
    }
}

// Generated tank 14 (K = 22): its deck manhole m4 (0.8 x 0.6 m, a box 0.57 m above it) is viewed from the
// side at 30°; through the opening the box and the plate's far edge merge, and the rim measures 1.3 x
// 0.5 m. The old verification called it false (0 detections from the second side view), the first
// off-catalogue rule called it off_catalogue from the first. A side view measures a deck manhole's far
// side poorly: the first such view sends the robot to the next pose, the second decides.
// REQ: SAF-003
TEST(MissionRun, ADeckManholeMeasuredOffTheCatalogueFromTheSideIsViewedTwice) {
  const auto flown = fly_generated(14, 22);
  const auto& r = flown.report;
  const std::string log = log_of(r);
  EXPECT_TRUE(safe_and_no_true_manhole_false(r, "m4")) << log;
  for (const auto& m : r.manholes)
    if (m.truth_id == "m4" && m.manhole.status == manhole::mission::ManholeStatus::off_catalogue) {
      EXPECT_NE(m.manhole.reason.find("from a second side view"), std::string::npos) << m.manhole.reason;
    }
  EXPECT_NE(log.find("from a side view: another view pose before it is called off the catalogue"), std::string::npos) << log;
  EXPECT_TRUE(r.home_reached) << r.reason;
}

// Generated tank 133 (K = 13, 160-tank campaign): deck manhole m3 (0.8 x 0.6 m) lies 0.48 m from the
// tank's side wall, and the wall goes on above it. From the side view at 30° the rays through the
// opening meet that wall 0.1-0.3 m beyond the plate: the detector refuses the rim as not open behind
// (42 % of its inside returns look through), and two such views called a real manhole false. A rim of a
// catalogue size at the manhole's place whose inside is open in part is an opening with something near
// beyond, not a plate (a blind recess or a flat patch is open ~0 %): never false (SAF-003).
// REQ: SAF-003
TEST(MissionRun, ADeckManholeBesideAWallSeenPartlyOpenIsNotCalledFalse) {
  const auto flown = fly_generated(133, 13);
  const auto& r = flown.report;
  const std::string log = log_of(r);
  EXPECT_TRUE(safe_and_no_true_manhole_false(r, "m3")) << log;
  EXPECT_NE(log.find("open in part"), std::string::npos) << log;
}

// Generated tank 81 (K = 5, 120-tank campaign at 8d9504a): deck manhole m4 (0.8 x 0.6 m) in the ceiling of
// c4, a pipe beside it above. Exploring c4 the detector found a rim at its place in 245 frames but never
// accepted it in n_min of them, so it was never a candidate, and c5 above was never entered (41 of the campaign's deck manholes next to a
// visited compartment were never confirmed, 2 wall manholes). Every rim seen and not confirmed is a
// glimpse; with no candidate left, a glimpse of glimpse_min_frames frames is viewed like one. Off, m4
// stays unknown; on, it is confirmed from its view pose, traversed, and c5 is visited.
// REQ: SAF-003 MIS-001
TEST(MissionRun, ADeckManholeNeverConfirmedWhileExploringIsLookedAtAsAGlimpse) {
  const int k = manhole::sim::generated_compartment_count(81, 4, 30);
  const auto off = fly_generated(81, k, 0);
  for (const auto& m : off.report.manholes) EXPECT_NE(m.truth_id, "m4") << "known without glimpses: " << m.manhole.reason;
  const auto flown = fly_generated(81, k);
  const auto& r = flown.report;
  expect_traversed_into(r, "m4", "c5");
  EXPECT_NE(log_of(r).find("glimpses made candidates"), std::string::npos) << log_of(r);
  // m4 came from a glimpse; a glimpse that is no manhole ends anything but false (nothing claimed it was one).
  for (const auto& m : r.manholes) {
    EXPECT_TRUE(m.truth_id != "m4" || m.manhole.from_glimpse);
    EXPECT_TRUE(!m.manhole.from_glimpse || m.manhole.status != manhole::mission::ManholeStatus::false_manhole) << m.manhole.reason;
  }
}

// Generated tank 98 (K = 8, 120-tank campaign at 8d9504a): deck manhole m6 (0.8 x 0.6 m) was measured off
// the catalogue from two side views, 1.11 x 0.55 m and then 1.28 x 0.55 m, and called `off_catalogue`;
// c7 beyond it was never visited. An opening outside the catalogue measures the same from every view;
// two side views that disagree are not a size. A third view confirmed it (23 detections).
// REQ: SAF-003
TEST(MissionRun, TwoSideViewsThatDisagreeOnItsSizeDoNotMakeADeckManholeOffTheCatalogue) {
  const auto flown = fly_generated(98, manhole::sim::generated_compartment_count(98, 4, 30));
  expect_traversed_into(flown.report, "m6", "c7");
  EXPECT_NE(log_of(flown.report).find("but the last side view measured"), std::string::npos) << log_of(flown.report);
}

// Generated tank 60 (K = 10, 120-tank campaign at 8d9504a): m5's view poses lay in a free-space component
// that no sequence of the manholes traversed then joined to the robot's, so it was `unreachable`, for
// good: 2 of the 10 compartments were never visited although more manholes were traversed later. An
// `unreachable` is the answer of the portals known at the time: each new traversal tries it again. Since
// a surface's last centimetres in a voxel take the plane beside them (2026-12-25) the components are
// joined at m5's first try, and the retry is shown by Mission.AManholeUnreachableBeforeAnotherIsTraversedIsTriedAgainAfterIt;
// this flight stays as the tank's outcome.
// REQ: SAF-005 MIS-001
TEST(MissionRun, AnUnreachableManholeIsTriedAgainOnceAnotherIsTraversed) {
  const auto flown = fly_generated(60, manhole::sim::generated_compartment_count(60, 4, 30));
  const auto& r = flown.report;
  expect_traversed_into(r, "m5", "c5");
  EXPECT_EQ(r.compartments_visited.size(), 10u) << log_of(r);
}

// Generated tank 58 (K = 26, the 75 tanks at 8446eae): floor-level wall manhole m25 lies 0.9 m from the
// narrow deck manhole m4 (0.4 x 0.6 m), whose rim leaves the deck's last 2 cm in the voxels under the
// pass. Those strips had no surface, so the voxels were whole cubes 0.22 m under the robot's sphere:
// the pass, 0.29 m clear of the raw returns, was refused from then on, 16 compartments were left and the
// robot landed away from home. The strips take the deck's plane
// (SurfaceVoxels.ASurfacesLastCentimetresInAVoxelTakeThePlaneOfTheVoxelBeside).
// REQ: SAF-001 MIS-001
TEST(MissionRun, GeneratedTank58PassesAFloorLevelManholeBesideANarrowDeckManholeAgain) {
  const auto flown = fly_generated(58, manhole::sim::generated_compartment_count(58, 4, 30));
  const auto& r = flown.report;
  const std::string log = log_of(r);
  EXPECT_EQ(r.collisions, 0) << log;
  EXPECT_EQ(r.invariant_violations, 0) << (r.violations.empty() ? "" : r.violations.front());
  EXPECT_TRUE(r.home_reached) << r.reason << "\n" << log;
  EXPECT_EQ(log.find("is unreachable this way: land in place"), std::string::npos) << log;
  EXPECT_GE(r.compartments_visited.size(), 19u) << log;
}

// Issue 26, the generated-tank campaign: generated tank 5 (K = 26). Once a manhole confirmed on the way
// home was tried (Mission.AManholeConfirmedOnTheWayHomeIsStillTried), the robot flew into the plate
// below manhole m26 (clearance -0.19 m): rays grazing it had eroded its voxels (Carving.*). Then, with
// occupancy kept, deck manhole 13 was to be passed again from a pose without line of sight. Now: no
// collision, no violation, no manhole left `candidate`, home.
// REQ: MIS-001 SAF-001
TEST(MissionRun, GeneratedTank5IsFlownWithoutACollisionAndHome) {
  const auto flown = fly_generated(5, 26);
  const auto& r = flown.report;
  const std::string log = log_of(r);
  EXPECT_EQ(r.collisions, 0) << log;
  EXPECT_EQ(r.invariant_violations, 0) << (r.violations.empty() ? "" : r.violations.front());
  for (const auto& m : r.manholes)
    EXPECT_NE(m.manhole.status, manhole::mission::ManholeStatus::candidate) << m.truth_id << ": " << m.manhole.reason << "\n" << log;
  EXPECT_TRUE(r.home_reached) << r.reason;
}

// Generated tank 1 (K = 9): the deck manhole m3, passed down, must be passed up again on the way home.
// 2.2 cm above the deck lies a voxel boundary; the deck's range-noise tail fills the layer above, whose
// voxels stay occupied (no erosion) and are occupied only in their bottom centimetres (surfaces). The
// whole-cube line of sight saw them 0.42-0.46 m short of the opening on every 30° side view: "home not
// reachable: cannot align in front of traversed manhole 3" (campaign of 24 generated tanks, before). A
// ray over a surface voxel's free part does not block the view (planning::line_of_sight).
// REQ: SAF-002
TEST(MissionRun, GeneratedTank1PassesItsDeckManholeAgainOnTheWayHome) {
  const auto flown = fly_generated(1, manhole::sim::generated_compartment_count(1, 4, 30));
  const auto& r = flown.report;
  const std::string log = log_of(r);
  EXPECT_EQ(r.collisions, 0) << log;
  EXPECT_EQ(r.invariant_violations, 0) << (r.violations.empty() ? "" : r.violations.front());
  EXPECT_TRUE(r.home_reached) << r.reason << "\n" << log;
  EXPECT_NE(log.find("passing manhole 3 again on the way to home"), std::string::npos) << log;
}

// The flight-time budget: with 60 s the robot turns home once the time flown, the estimated time home
// and the margin reach it, says so, leaves the rest for the next flight and lands at the start.
// REQ: SAF-001 MIS-001
TEST(MissionRun, AFlightTimeBudgetTurnsTheRobotHomeInTime) {
  mc::MissionRunConfig c;
  c.seed = 1;
  c.mission.flight_time_s = 60.0;
  c.mission.home_margin_s = 15.0;
  const auto out = fly("builtin:straight", c);
  const auto& r = out.report;
  const std::string log = log_of(r);
  EXPECT_EQ(r.collisions, 0);
  EXPECT_EQ(r.invariant_violations, 0);
  EXPECT_NE(log.find("flight time:"), std::string::npos) << log;
  EXPECT_TRUE(r.home_reached) << r.home_distance_m << "\n" << log;
  EXPECT_LT(r.sim_time_s, 60.0 + 15.0) << log;
  EXPECT_LT(r.compartments_visited.size(), 4u) << log;
}

// The truth monitor (SAF-001 against the scenario): a path through the plate between c1 and c2 of
// `straight`, beside its manhole, meets the structure; the same path moved onto the manhole's axis,
// and one inside c1, do not; a sphere that only grazes the plate (0.1 m short) is reported with its
// clearance.
// REQ: SAF-001
TEST(MissionRun, TheTruthMonitorFindsACommandedPathThroughAPlate) {
  auto s = manhole::sim::load_scenario("builtin:straight");
  ASSERT_TRUE(s.ok()) << s.message;
  auto w = manhole::sim::World::make(s.value());
  ASSERT_TRUE(w.ok()) << w.message;
  auto d = manhole::sim::SurfaceDistance::create(w.value().mesh());
  ASSERT_TRUE(d.ok()) << d.message;
  const auto& m1 = s.value().manholes.front();
  const int axis = std::abs(m1.center_m.x() - s.value().compartments[0].max_m.x()) < 1e-6 ? 0 : 1;
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  n[axis] = 1.0;
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d through_axis[2] = {m1.center_m - n, m1.center_m + n};
  const Eigen::Vector3d beside[2] = {through_axis[0] - 0.6 * up, through_axis[1] - 0.6 * up};  // under the opening: solid plate
  Eigen::Vector3d where = Eigen::Vector3d::Zero();
  EXPECT_GT(mc::true_path_clearance(d.value(), through_axis, 0.19, &where), 0.05);
  const double c = mc::true_path_clearance(d.value(), beside, 0.19, &where);
  EXPECT_LT(c, 0.0);
  EXPECT_NEAR(where[axis], m1.center_m[axis], 0.19 + 0.01);  // found where it meets the plate (half its 12 mm)
  const Eigen::Vector3d inside[2] = {through_axis[0], through_axis[0] - 0.5 * n};
  EXPECT_GT(mc::true_path_clearance(d.value(), inside, 0.19), 0.0);
  const Eigen::Vector3d one[1] = {through_axis[0]};
  EXPECT_TRUE(std::isinf(mc::true_path_clearance(d.value(), one, 0.19)));
}
