// SPDX-License-Identifier: GPL-3.0-or-later
// The state machine with scripted inputs: a room scanned from the robot (world points), detections
// injected where a manhole is (or is not), and a vehicle that arrives wherever it is sent.
#include <manhole/mission/mission.hpp>

#include <gtest/gtest.h>

#include <array>
#include <limits>

#include <cmath>
#include <numbers>

namespace mm = manhole::mission;
using Eigen::Vector3d;

namespace {

// Three 3.0 x 3.6 x 2.5 m compartments in a row along x; the robot starts in the middle one.
using Rooms = std::vector<Eigen::AlignedBox3d>;
const Rooms three_rooms = {Eigen::AlignedBox3d{Vector3d(-3, 0, 0), Vector3d(0, 3.6, 2.5)},
                           Eigen::AlignedBox3d{Vector3d(0, 0, 0), Vector3d(3.0, 3.6, 2.5)},
                           Eigen::AlignedBox3d{Vector3d(3, 0, 0), Vector3d(6.0, 3.6, 2.5)}};
const Eigen::AlignedBox3d room = three_rooms[1];

// Returns of a full scan of the room's walls from o; rays through an opening (its size is 0 along the
// wall's normal axis: (0, w, h) in an x wall, (w, 0, h) in a y wall) go on into the next room and
// return from its walls (or, past the outer rooms, from 20 m: beyond the map's range). Rays through an opening once returned
// from 20 m whatever their slope, so the map held free voxels under the next room's floor, and the
// exploration flew there (a test artefact the seen-free check cannot see: the map said free).
std::vector<Vector3d> scan(const Vector3d& o, const std::vector<std::pair<Vector3d, Vector3d>>& holes, const Rooms& rooms = three_rooms) {
  std::vector<Vector3d> pts;
  const Eigen::AlignedBox3d* box = nullptr;
  for (const auto& r : rooms)
    if (r.contains(o)) box = &r;
  if (box == nullptr) return pts;
  const Eigen::AlignedBox3d& here = *box;
  for (int e = 0; e < 46; ++e) {
    const double el = (-45.0 + 2 * e) * std::numbers::pi / 180.0;
    for (int a = 0; a < 180; ++a) {
      const double az = 2 * a * std::numbers::pi / 180.0;
      const Vector3d d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      double t = 1e9;
      for (int k = 0; k < 3; ++k) {
        if (d[k] > 0) t = std::min(t, (here.max()[k] - o[k]) / d[k]);
        if (d[k] < 0) t = std::min(t, (here.min()[k] - o[k]) / d[k]);
      }
      const Vector3d p = o + t * d;
      bool hole = false;
      for (const auto& [c, size] : holes) {
        const int k = size.x() == 0.0 ? 0 : (size.y() == 0.0 ? 1 : 2);
        bool in = std::abs(p[k] - c[k]) < 1e-6;
        for (int j = 0; j < 3; ++j)
          if (j != k) in = in && std::abs(p[j] - c[j]) < 0.5 * size[j];
        hole = hole || in;
      }
      if (!hole) {
        pts.push_back(p);
        continue;
      }
      const Eigen::AlignedBox3d* next = nullptr;
      for (const auto& r : rooms)
        if (&r != box && r.contains(p + 1e-6 * d)) next = &r;
      if (next == nullptr) {
        pts.push_back(o + 20.0 * d);
        continue;
      }
      double u = 1e9;
      for (int k = 0; k < 3; ++k) {
        if (d[k] > 0) u = std::min(u, (next->max()[k] - p[k]) / d[k]);
        if (d[k] < 0) u = std::min(u, (next->min()[k] - p[k]) / d[k]);
      }
      pts.push_back(p + u * d);
    }
  }
  return pts;
}

manhole::detection::Detection seen(const Vector3d& c, const Vector3d& n, std::int64_t t_ns) {
  manhole::detection::Detection d;
  d.position_m = c;
  d.normal = n;
  d.width_m = 0.6;
  d.height_m = 0.8;
  d.timestamp_ns = t_ns;
  return d;
}

struct Script {
  mm::Mission mission = created(config());
  Vector3d position{1.5, 1.8, 1.2};
  std::int64_t t_ns = 0;
  std::vector<std::pair<Vector3d, Vector3d>> holes;
  Rooms rooms = three_rooms;
  // Manholes the "detector" reports while exploring, and whether they are seen again when verifying.
  std::vector<std::pair<Vector3d, Vector3d>> detectable;  // centre, normal
  std::vector<bool> redetectable;
  bool traversed_not_redetected = false;  // a traversed manhole is not seen again when it is to be passed
  // >= 0: the first verification window reports the manhole in only this many frames, every later one
  // in none (a real opening seen poorly once, then not at all).
  int first_view_frames = -1;
  int seen_only_homing = -1;  // this detectable is reported only once the robot is on its way home
  std::vector<mm::Command> verify_paths;  // the new paths commanded in the verify phase, with where from
  std::vector<Vector3d> verify_from;
  // The step that ends the first verification reports the robot inside the y = 0 wall's voxels (as
  // SLAM would after a jump), once: the selection that follows meets start_not_free.
  bool jump_into_wall_at_verify_end = false;
  std::int64_t verify_seen_ns = -1;
  int verify_frames = 0;

  // One 0.6 x 0.8 manhole at c in the x = 3 wall (normal -x), seen while exploring and when verifying.
  void one_manhole(const Vector3d& c) {
    holes = {{c, Vector3d(0, 0.6, 0.8)}};
    detectable = {{c, -Vector3d::UnitX()}};
    redetectable = {true};
  }

  Script() = default;
  explicit Script(const mm::MissionConfig& c) : mission(created(c)) {}
  static mm::Mission created(const mm::MissionConfig& c) {
    auto m = mm::Mission::create(c);
    if (!m.ok()) ADD_FAILURE() << m.message;  // value() below then aborts with the message
    return std::move(m).value();
  }
  static mm::MissionConfig config() {
    mm::MissionConfig c;
    c.map.bounds_min_m = {-3.5, -0.5, -0.5};
    c.map.bounds_max_m = {6.5, 4.1, 3.0};
    return c;
  }
  // Steps at 10 Hz until landed or `max` steps; the vehicle arrives at the end of each path at once.
  void run(int max = 3000) {
    for (int i = 0; i < max && !mission.landed(); ++i) {
      std::vector<manhole::detection::Detection> dets;
      const bool verifying = mission.phase() == mm::Phase::verify;
      bool homing = false;
      for (const auto& t : mission.transitions()) homing = homing || t.reason.find("home beyond traversed manhole") != std::string::npos;
      for (std::size_t k = 0; k < detectable.size(); ++k) {
        if (static_cast<int>(k) == seen_only_homing && !homing) continue;
        bool traversed = false;
        for (const auto& m : mission.manholes())
          traversed = traversed || (m.status == mm::ManholeStatus::traversed && (m.opening.center_m - detectable[k].first).norm() < 0.2);
        if (verifying && traversed_not_redetected && traversed) continue;
        if (verifying && first_view_frames >= 0) {
          int windows = 0;
          for (const auto& t : mission.transitions()) windows += t.to == mm::Phase::verify;
          if (windows > 1 || verify_frames >= first_view_frames) continue;
          ++verify_frames;
        }
        if (!verifying || redetectable[k])
        {
          // As the detector reports it: the normal faces the sensor and the rim is the plate face on the
          // sensor's side (1 cm plates), so from the far side it is flipped and 1 cm away.
          const Vector3d n = detectable[k].second.dot(position - detectable[k].first) >= 0.0 ? detectable[k].second
                                                                                              : Vector3d(-detectable[k].second);
          dets.push_back(seen(detectable[k].first + 0.005 * n, n, t_ns));
        }
      }
      const auto pts = scan(position, holes, rooms);
      mm::StepInput in;
      in.time_ns = t_ns;
      in.position_m = position;
      if (jump_into_wall_at_verify_end && verifying) {
        if (verify_seen_ns < 0) verify_seen_ns = t_ns;
        if (t_ns - verify_seen_ns >= 2'900'000'000LL && t_ns - verify_seen_ns < 3'000'000'000LL) in.position_m = Vector3d(position.x(), -0.05, position.z());
      }
      in.detections = dets;
      in.points_m = pts;
      in.points_origin_m = position;
      auto cmd = mission.step(in);
      ASSERT_TRUE(cmd.ok()) << cmd.message;
      if (mission.phase() == mm::Phase::verify && cmd.value().kind == mm::Command::Kind::follow && cmd.value().new_path) {
        verify_paths.push_back(cmd.value());
        verify_from.push_back(position);
      }
      if (cmd.value().kind == mm::Command::Kind::follow && cmd.value().new_path) position = cmd.value().path.back().position_m;
      t_ns += 100'000'000;
    }
  }
  [[nodiscard]] std::string log() const {
    std::string s;
    for (const auto& t : mission.transitions())
      s += std::to_string(t.t_s) + " " + std::string(mm::to_string(t.from)) + " -> " + std::string(mm::to_string(t.to)) + ": " + t.reason + "\n";
    return s;
  }
};

}  // namespace

// REQ: MIS-001
TEST(Mission, ConfirmedManholeIsAlignedVerifiedTraversedThenLands) {
  auto cfg = Script::config();
  cfg.return_home = false;  // the paper's ending: land where the exploration ends
  Script s(cfg);
  const Vector3d c(3.0, 1.8, 1.0);
  s.one_manhole(c);
  s.run();
  ASSERT_TRUE(s.mission.landed()) << s.log();
  // Seen from the far side after the traversal (normal flipped, the other plate face) it is the same
  // manhole, not a new one to go back through.
  ASSERT_EQ(s.mission.manholes().size(), 1u);
  ASSERT_EQ(s.mission.tracker().sets().size(), 1u);
  const auto& m = s.mission.manholes()[0];
  EXPECT_EQ(m.status, mm::ManholeStatus::traversed) << m.reason << "\n" << s.log();
  EXPECT_GE(m.verify_detections, 4u);
  EXPECT_GE(m.clearance_m, 0.29);  // the rim is 0.3 m from the centre line (sampled by 2° rays)
  EXPECT_LT(m.clearance_m, 0.34);
  // The phases in Fig. 2's order.
  std::vector<mm::Phase> seq;
  for (const auto& t : s.mission.transitions()) seq.push_back(t.to);
  const std::vector<mm::Phase> want = {mm::Phase::align, mm::Phase::verify, mm::Phase::traverse, mm::Phase::explore, mm::Phase::land};
  EXPECT_EQ(seq, want) << s.log();
  EXPECT_GT(s.position.x(), 3.5);  // on the far side
}

// Home again (issue 26): after the last manhole the robot flies back to its start through the
// traversed manhole, re-detecting and checking it before passing it again, and lands there.
// REQ: MIS-001 SAF-001
TEST(Mission, HomeAgainThroughTheTraversedManholeReDetectedOnTheWay) {
  Script s;
  const Vector3d c(3.0, 1.8, 1.0);
  const Vector3d start = s.position;
  s.one_manhole(c);
  s.run();
  ASSERT_TRUE(s.mission.landed()) << s.log();
  EXPECT_FALSE(s.mission.failed());
  EXPECT_EQ(s.mission.manholes()[0].status, mm::ManholeStatus::traversed) << s.log();
  std::vector<mm::Phase> seq;
  for (const auto& t : s.mission.transitions()) seq.push_back(t.to);
  const std::vector<mm::Phase> want = {mm::Phase::align, mm::Phase::verify, mm::Phase::traverse, mm::Phase::explore, mm::Phase::align,
                                       mm::Phase::verify, mm::Phase::traverse, mm::Phase::home, mm::Phase::land};
  EXPECT_EQ(seq, want) << s.log();
  EXPECT_NE(s.log().find("again on the way to home"), std::string::npos) << s.log();
  EXPECT_NE(s.mission.transitions().back().reason.find("home reached"), std::string::npos) << s.log();
  EXPECT_LT((s.position - start).norm(), 0.5) << s.log();
}

// Issue 26 (generated tank 5): a manhole confirmed only while the robot passes a traversed one on its
// way home (seen anew from there) is selected like any other; the old mission flew on home and left it
// `candidate` ("not tried: left for the next flight"), without a flight-time budget.
// REQ: MIS-001
TEST(Mission, AManholeConfirmedOnTheWayHomeIsStillTried) {
  Script s;
  const Vector3d c(3.0, 1.8, 1.0), d(3.0, 0.8, 1.2);
  s.holes = {{c, Vector3d(0, 0.6, 0.8)}, {d, Vector3d(0, 0.6, 0.8)}};
  s.detectable = {{c, -Vector3d::UnitX()}, {d, -Vector3d::UnitX()}};
  s.redetectable = {true, true};
  s.seen_only_homing = 1;
  s.run();
  ASSERT_TRUE(s.mission.landed()) << s.log();
  ASSERT_EQ(s.mission.manholes().size(), 2u) << s.log();
  for (const auto& m : s.mission.manholes()) EXPECT_NE(m.status, mm::ManholeStatus::candidate) << m.reason << "\n" << s.log();
  EXPECT_EQ(s.mission.manholes()[1].status, mm::ManholeStatus::traversed) << s.log();
  EXPECT_NE(s.mission.transitions().back().reason.find("home reached"), std::string::npos) << s.log();
}

// REQ: MIS-002
TEST(Mission, FailedRedetectionIsAFalseManholeAndTheNextIsTried) {
  auto cfg = Script::config();
  cfg.return_home = false;  // where it lands says which manhole it went through
  Script s(cfg);
  // Two detections on the x = 3 wall, one of them on plain plate (a false detection: the scan returns
  // from the plate there, and it is not seen again). It is false (SAF-003: the returns at its place met
  // the plate), and the real one is traversed.
  const Vector3d a(3.0, 0.9, 1.0), b(3.0, 2.7, 1.0);
  s.holes = {{b, Vector3d(0, 0.6, 0.8)}};
  s.detectable = {{a, -Vector3d::UnitX()}, {b, -Vector3d::UnitX()}};
  s.redetectable = {false, true};
  s.run();
  ASSERT_TRUE(s.mission.landed()) << s.log();
  ASSERT_EQ(s.mission.manholes().size(), 2u);
  int false_manholes = 0, traversed = 0;
  for (const auto& m : s.mission.manholes()) {
    false_manholes += m.status == mm::ManholeStatus::false_manhole;
    traversed += m.status == mm::ManholeStatus::traversed;
    if (m.status == mm::ManholeStatus::false_manhole) {
      EXPECT_NE(m.reason.find("false manhole"), std::string::npos);
      EXPECT_LT((m.opening.center_m - a).norm(), 0.1) << m.reason;  // the plate
      EXPECT_GE(m.verify_closed, 4u);
    }
  }
  EXPECT_EQ(false_manholes, 1) << s.log();
  EXPECT_EQ(traversed, 1) << s.log();
  EXPECT_GT(s.position.x(), 3.5);  // went through the other one, into the next compartment
}

// Generated tank 62 (K = 26): one floor-level 1.2 x 0.6 m opening held two tracker sets, 0.28 m apart
// (partial rims from the two sides). One was traversed; the other, re-detected from its own biased
// alignment point, saw nothing and was called false: a real manhole `false_manhole`. A confirmed set
// whose opening overlaps a known manhole's (one plane, centres closer than half the larger side) is the
// same opening: `duplicate` of it once that one is resolved, and never false while it is undecided.
// Here the tracker's λ_th is cut to 0.2 m so that two sets 0.25 m apart form on one opening.
// REQ: SAF-003
TEST(Mission, TwoSetsOnOneOpeningAreOneManholeNotAFalseOne) {
  auto cfg = Script::config();
  cfg.return_home = false;
  cfg.tracker.lambda_th_m = 0.2;
  Script s(cfg);
  const Vector3d c(3.0, 1.8, 1.0), biased(3.0, 2.05, 1.0);
  s.holes = {{c, Vector3d(0, 0.6, 0.8)}};
  s.detectable = {{c, -Vector3d::UnitX()}, {biased, -Vector3d::UnitX()}};
  s.redetectable = {true, false};  // from its own alignment point the biased set is not seen again
  s.run();
  ASSERT_TRUE(s.mission.landed()) << s.log();
  ASSERT_EQ(s.mission.tracker().sets().size(), 2u) << s.log();
  int traversed = 0, duplicates = 0;
  for (const auto& m : s.mission.manholes()) {
    EXPECT_NE(m.status, mm::ManholeStatus::false_manhole) << m.reason << "\n" << s.log();
    traversed += m.status == mm::ManholeStatus::traversed;
    if (m.status == mm::ManholeStatus::duplicate) {
      ++duplicates;
      EXPECT_NE(m.reason.find("the same opening as manhole"), std::string::npos) << m.reason;
    }
  }
  EXPECT_EQ(traversed, 1) << s.log();
  EXPECT_EQ(duplicates, 1) << s.log();
  EXPECT_GT(s.position.x(), 3.5);  // through it
}

// Generated tank 70 (K = 27, 160-tank campaign): a 0.6 x 1.2 m deck manhole viewed from the side four
// times was re-detected 3 times (fewer than n_min) from the third view and called false after the fourth
// saw nothing. A view that re-detected it at all is evidence of an opening that a later blank view does
// not undo: never false, `unverified` when no view pose is left (SAF-003).
// REQ: SAF-003
TEST(Mission, AManholeReDetectedInPartOnceIsNeverCalledFalseLater) {
  auto cfg = Script::config();
  cfg.return_home = false;
  Script s(cfg);
  // A deck manhole in the room's ceiling (the scan keeps the ceiling closed: it is never passed); from
  // the side there are several view poses.
  s.detectable = {{Vector3d(1.5, 1.8, 2.5), -Vector3d::UnitZ()}};
  s.redetectable = {true};
  s.first_view_frames = 2;  // < n_min = 4
  s.run();
  ASSERT_TRUE(s.mission.landed()) << s.log();
  ASSERT_EQ(s.mission.manholes().size(), 1u);
  const auto& m = s.mission.manholes()[0];
  EXPECT_NE(m.status, mm::ManholeStatus::false_manhole) << m.reason << "\n" << s.log();
  EXPECT_EQ(m.status, mm::ManholeStatus::unverified) << m.reason << "\n" << s.log();
  EXPECT_EQ(m.views_in_part, 1) << s.log();
  int windows = 0;
  for (const auto& t : s.mission.transitions()) windows += t.to == mm::Phase::verify;
  EXPECT_GE(windows, 2) << s.log();  // it was looked at again, and that view saw nothing
}

// Generated tank 5 (K = 26) with 1 % drift: a 0.4 x 0.6 m lightening hole, confirmed from a slant, was
// called false from its alignment point: the detector refused its rim frontally (the floor of the next
// compartment, 0.4 m below the hole's sill, broke the rim's edge loop, the contour ran inside the hole
// and its extent came out at 5 m), so 0 re-detections, although every ray through its place went on
// through it. A missed re-detection is not evidence of a plate: `false_manhole` needs the returns at
// the opening's place to lie on its plane (SAF-003). Here the "detector" never reports the opening
// again while the scan looks through it.
// REQ: SAF-003
TEST(Mission, AnOpeningThatLooksThroughIsNotCalledFalseWhenItsRimIsNotReDetected) {
  auto cfg = Script::config();
  cfg.return_home = false;
  Script s(cfg);
  const Vector3d c(3.0, 1.8, 1.0);
  s.holes = {{c, Vector3d(0, 0.6, 0.8)}};
  s.detectable = {{c, -Vector3d::UnitX()}};
  s.redetectable = {false};
  s.run();
  ASSERT_TRUE(s.mission.landed()) << s.log();
  ASSERT_EQ(s.mission.manholes().size(), 1u);
  const auto& m = s.mission.manholes()[0];
  EXPECT_NE(m.status, mm::ManholeStatus::false_manhole) << m.reason << "\n" << s.log();
  EXPECT_EQ(m.status, mm::ManholeStatus::unverified) << m.reason << "\n" << s.log();
  EXPECT_GE(m.verify_looked_through, 4u) << s.log();
  EXPECT_NE(s.log().find("look through its place"), std::string::npos) << s.log();
  EXPECT_LT(s.position.x(), 3.0);  // not traversed
}

// Generated tanks 58 and 132: a pass refused at ℓ = 1 m only at its ends (a plate 1.2 m beyond the
// opening; a pipe corner's whole-cube voxel 0.23 m from the alignment point), while the rest of the
// straight line through the opening was clear. Here the next room is 1.2 m deep: its far wall is 0.2 m
// from the point 1 m beyond the manhole, inside the robot sphere with the traversal's margin. The far
// end of the pass at 0.9 m clears it, checked exactly as ℓ (raw returns and seen free).
TEST(Mission, APassBlockedOnlyAtItsFarEndEndsNearerTheOpening) {
  auto cfg = Script::config();
  cfg.return_home = false;
  Script s(cfg);
  s.rooms[2] = Eigen::AlignedBox3d(Vector3d(3, 0, 0), Vector3d(4.2, 3.6, 2.5));
  s.one_manhole(Vector3d(3.0, 1.8, 1.0));
  s.run();
  ASSERT_TRUE(s.mission.landed()) << s.log();
  ASSERT_EQ(s.mission.manholes().size(), 1u);
  const auto& m = s.mission.manholes()[0];
  EXPECT_EQ(m.status, mm::ManholeStatus::traversed) << m.reason << "\n" << s.log();
  EXPECT_NE(m.reason.find("m beyond; at 1 m: blocked"), std::string::npos) << m.reason;
  EXPECT_GT(s.position.x(), 3.5);
  EXPECT_LT(s.position.x(), 4.2 - 0.19);
  // With ℓ alone it is blocked, as before.
  cfg.pass_standoffs_m.clear();
  Script t(cfg);
  t.rooms = s.rooms;
  t.one_manhole(Vector3d(3.0, 1.8, 1.0));
  t.run();
  ASSERT_EQ(t.mission.manholes().size(), 1u);
  EXPECT_EQ(t.mission.manholes()[0].status, mm::ManholeStatus::blocked) << t.log();
  cfg.pass_standoffs_m = {0.4};
  EXPECT_NE(cfg.validate().find("pass_standoffs_m[]"), std::string::npos);
}

TEST(Mission, ANarrowManholeIsBlockedWithItsClearance) {
  Script s;
  const Vector3d c(3.0, 1.8, 1.0);
  s.holes = {{c, Vector3d(0, 0.36, 0.8)}};    // 0.36 m wide: 0.18 m from the centre line < 0.19 + 0.03
  s.detectable = {{c, -Vector3d::UnitX()}};
  s.redetectable = {true};
  s.run();
  ASSERT_TRUE(s.mission.landed()) << s.log();
  ASSERT_EQ(s.mission.manholes().size(), 1u);
  const auto& m = s.mission.manholes()[0];
  EXPECT_EQ(m.status, mm::ManholeStatus::blocked) << s.log();
  EXPECT_GE(m.clearance_m, 0.17);  // 0.18 m, sampled by 2° rays: below 0.19 + 0.03
  EXPECT_LT(m.clearance_m, 0.22);
  EXPECT_NE(m.reason.find("blocked: clearance"), std::string::npos) << m.reason;
  EXPECT_LT(s.position.x(), 3.0);  // never flew into the plate
}

// SAF-005 (issue 26's review finding): one start_not_free made a candidate unreachable for good, and
// with it every later one. Here, at the step that ends the first verification, the robot's position
// is reported inside a wall's voxels (a jump of the estimate): the pass from there is refused, and the
// selection of the other manhole meets start_not_free. It is deferred, the robot explores on, selects
// again and traverses it; no manhole is unreachable.
// REQ: SAF-005
TEST(Mission, AStartNotFreeAtSelectionIsRetriedNotAPermanentStatus) {
  auto cfg = Script::config();
  cfg.return_home = false;
  Script s(cfg);
  const Vector3d a(3.0, 0.9, 1.0), b(3.0, 2.7, 1.0);
  s.holes = {{a, Vector3d(0, 0.6, 0.8)}, {b, Vector3d(0, 0.6, 0.8)}};
  s.detectable = {{a, -Vector3d::UnitX()}, {b, -Vector3d::UnitX()}};
  s.redetectable = {true, true};
  s.jump_into_wall_at_verify_end = true;
  s.run();
  ASSERT_TRUE(s.mission.landed()) << s.log();
  EXPECT_NE(s.log().find("selection deferred (1 of 5)"), std::string::npos) << s.log();
  int traversed = 0;
  for (const auto& m : s.mission.manholes()) {
    traversed += m.status == mm::ManholeStatus::traversed;
    EXPECT_NE(m.status, mm::ManholeStatus::unreachable) << m.reason << "\n" << s.log();
  }
  EXPECT_EQ(traversed, 1) << s.log();
}

TEST(Mission, AManholeWithNoReachableAlignmentPointIsUnreachable) {
  Script s;
  s.detectable = {{Vector3d(6.0, 1.8, 1.0), Vector3d::UnitX()}};  // the far wall of the next room: both points unknown
  s.redetectable = {true};
  s.run();
  ASSERT_TRUE(s.mission.landed()) << s.log();
  ASSERT_EQ(s.mission.manholes().size(), 1u);
  EXPECT_EQ(s.mission.manholes()[0].status, mm::ManholeStatus::unreachable) << s.log();
  EXPECT_NE(s.mission.manholes()[0].reason.find("unreachable"), std::string::npos);
}

TEST(Mission, BadInputIsAStatusAndTheStateIsKept) {
  Script s;
  mm::StepInput in;
  in.position_m = {std::nan(""), 0, 0};
  auto r = s.mission.step(in);
  EXPECT_EQ(r.status, mm::Status::invalid_input);
  EXPECT_EQ(s.mission.phase(), mm::Phase::explore);
  in.position_m = {1.5, 1.8, 1.2};
  in.time_ns = 1'000'000'000;
  ASSERT_TRUE(s.mission.step(in).ok());
  in.time_ns = 0;
  EXPECT_EQ(s.mission.step(in).status, mm::Status::invalid_input);  // time went backwards
  manhole::sensor::Frame bad;
  bad.rows = 1;
  bad.cols = 2;
  in.time_ns = 2'000'000'000;
  in.frame = &bad;
  EXPECT_EQ(s.mission.step(in).status, mm::Status::invalid_input);
  EXPECT_EQ(s.mission.phase(), mm::Phase::explore);
  mm::MissionConfig c;
  c.verify_time_s = 0;
  auto m = mm::Mission::create(c);
  EXPECT_EQ(m.status, mm::Status::invalid_config);
  EXPECT_NE(m.message.find("verify_time_s"), std::string::npos);
  // The robot's own returns left out of the raw-return check may not reach the plate slab the map
  // leaves to them (issue 26's review finding, SAF-001): 0.8 m with ℓ = 1 m and 0.2 m voxels is refused.
  mm::MissionConfig own;
  own.own_returns_radius_m = 0.8;
  auto o = mm::Mission::create(own);
  EXPECT_EQ(o.status, mm::Status::invalid_config);
  EXPECT_NE(o.message.find("own_returns_radius_m"), std::string::npos) << o.message;
  // The robot's own returns never enter the map, where no ray takes an occupied voxel back: a map that
  // integrates returns nearer than own_returns_radius_m is refused.
  mm::MissionConfig cage;
  cage.map.min_range_m = 0.35;
  auto cg = mm::Mission::create(cage);
  EXPECT_EQ(cg.status, mm::Status::invalid_config);
  EXPECT_NE(cg.message.find("map.min_range_m"), std::string::npos) << cg.message;
  for (const double sweep : {-0.01, 0.3, std::numeric_limits<double>::quiet_NaN()}) {
    mm::MissionConfig bad_sweep;
    bad_sweep.verify_sweep_m = sweep;
    auto b = mm::Mission::create(bad_sweep);
    EXPECT_EQ(b.status, mm::Status::invalid_config) << sweep;
    EXPECT_NE(b.message.find("verify_sweep_m"), std::string::npos) << b.message;
  }
}

// The state machine's times and the take-off radius have upper bounds (issue 26): a verify window or a
// retry hover of 1e300 s, or a take-off sphere of 1e6 m, were accepted. Each bound is inclusive and the
// message names the member.
TEST(Mission, ConfigTimesAndTheStartRadiusAreBoundedByName) {
  EXPECT_EQ(mm::MissionConfig{}.validate(), "");
  struct Case {
    const char* member;
    double mm::MissionConfig::*field;
    double bound;
  };
  for (const Case& k : {Case{"verify_time_s", &mm::MissionConfig::verify_time_s, 60.0},
                        Case{"retry_after_s", &mm::MissionConfig::retry_after_s, 60.0},
                        Case{"start_free_radius_m", &mm::MissionConfig::start_free_radius_m, 2.0}}) {
    SCOPED_TRACE(k.member);
    mm::MissionConfig c;
    c.*k.field = k.bound;
    EXPECT_EQ(c.validate(), "");
    for (const double bad : {k.bound * 1.01, 1e300, std::numeric_limits<double>::infinity()}) {
      c.*k.field = bad;
      const std::string why = c.validate();
      EXPECT_NE(why.find(k.member), std::string::npos) << bad << ": \"" << why << "\"";
    }
    auto m = mm::Mission::create(c);
    EXPECT_EQ(m.status, mm::Status::invalid_config);
    EXPECT_NE(m.message.find(k.member), std::string::npos) << m.message;
  }
}

// The glimpses' members and the off-catalogue side views are bounded by name (issue 26): a negative frame
// count, no view pose (or more than 20) for a glimpse, fewer than 2 side views to compare sizes, refused.
TEST(Mission, GlimpseAndSizeViewMembersAreBoundedByName) {
  mm::MissionConfig c;
  for (const int frames : {0, 1, 20, 1000}) {
    c.glimpse_min_frames = frames;
    EXPECT_EQ(c.validate(), "") << frames;
  }
  c.glimpse_min_frames = -1;
  EXPECT_NE(c.validate().find("glimpse_min_frames"), std::string::npos);
  c = {};
  for (const int views : {1, 20}) {
    c.glimpse_views = views;
    EXPECT_EQ(c.validate(), "") << views;
  }
  for (const int views : {0, -3, 21}) {
    c.glimpse_views = views;
    EXPECT_NE(c.validate().find("glimpse_views"), std::string::npos) << views;
    auto m = mm::Mission::create(c);
    EXPECT_EQ(m.status, mm::Status::invalid_config);
  }
  c = {};
  for (const int views : {2, 20}) {
    c.off_catalogue_side_views = views;
    EXPECT_EQ(c.validate(), "") << views;
  }
  for (const int views : {1, 0, 21}) {
    c.off_catalogue_side_views = views;
    EXPECT_NE(c.validate().find("off_catalogue_side_views"), std::string::npos) << views;
  }
}

// REQ: MIS-001
// The re-detection sweeps: once aligned, the robot rises and sinks verify_sweep_m about its view pose
// and comes back, facing as aligned, so that the beams meet the opening's edges at different places
// (docs/mission.md); with verify_sweep_m = 0 it hovers.
TEST(Mission, TheVerificationSweepsUpAndDownAboutTheViewPose) {
  for (const double sweep : {0.1, 0.0}) {
    auto c = Script::config();
    c.verify_sweep_m = sweep;
    c.return_home = false;  // one verification: the pass back home would add its own sweep
    Script s(c);
    s.one_manhole(Vector3d(3.0, 1.8, 1.0));
    s.run();
    ASSERT_TRUE(s.mission.landed()) << s.log();
    if (sweep == 0.0) {
      EXPECT_TRUE(s.verify_paths.empty()) << s.verify_paths.size();
      continue;
    }
    ASSERT_EQ(s.verify_paths.size(), 1u) << s.log();
    const auto& path = s.verify_paths[0].path;
    const Vector3d p = s.verify_from[0];
    ASSERT_EQ(path.size(), 4u);
    const double dz[4] = {0.0, sweep, -sweep, 0.0};
    for (std::size_t i = 0; i < 4; ++i) {
      EXPECT_LT((path[i].position_m - (p + dz[i] * Vector3d::UnitZ())).norm(), 1e-12) << i;
      EXPECT_EQ(path[i].yaw_rad, path[0].yaw_rad) << i;
    }
  }
}

// Manholes on both sides of the middle room: after the first is traversed, the other lies behind it.
// The robot aligns in front of the traversed one, re-detects it, checks the corridor against the raw
// returns, passes it and goes on.
// REQ: MIS-003
TEST(Mission, ACandidateBehindATraversedManholeIsReachedThroughItAfterItIsCheckedAgain) {
  auto cfg = Script::config();
  cfg.return_home = false;  // the route through the portal is the point here; home again has its own test
  Script s(cfg);
  const Vector3d right(3.0, 1.8, 1.0), left(0.0, 2.4, 1.0);
  s.holes = {{right, Vector3d(0, 0.6, 0.8)}, {left, Vector3d(0, 0.6, 0.8)}};
  s.detectable = {{right, -Vector3d::UnitX()}, {left, Vector3d::UnitX()}};
  s.redetectable = {true, true};
  s.run();
  ASSERT_TRUE(s.mission.landed()) << s.log();
  ASSERT_EQ(s.mission.manholes().size(), 2u) << s.log();
  for (const auto& m : s.mission.manholes()) EXPECT_EQ(m.status, mm::ManholeStatus::traversed) << m.reason << "\n" << s.log();
  EXPECT_NE(s.log().find("again on the way to manhole"), std::string::npos) << s.log();
  EXPECT_TRUE(s.position.x() < -0.5 || s.position.x() > 3.5) << s.log();  // in a side room at the end
  ASSERT_EQ(s.mission.portals().size(), 2u);
  // It went through both: it ends on the far side of the second one, away from the first.
  const double first = s.mission.portals()[0].opening.center_m.x(), second = s.mission.portals()[1].opening.center_m.x();
  EXPECT_GT(std::abs(first - second), 2.9);
  EXPECT_GT((s.position.x() - 1.5) * (second - 1.5), 0.0) << s.log();
}

// The 160-tank campaign at c74b3bd lost "every reachable compartment" in 17 of its first 66 runs: the
// double bottoms are grids, and a wall manhole between two cells was tried from the robot's side of its
// plane first. From the diagonal cell that side lies in a cell no traversed manhole leads to, and its
// 20 view poses (the alignment point, its lifts, the other standoffs and theirs) each spent one of the
// 6 route attempts on the same "no route", so the side the robot can reach was never tried: the
// manhole ended `unreachable` and the cell behind it unvisited. Here A (the start), B, C and D are a
// 2 x 2 grid: A-B and B-D are passed first (nearer); from D, A-C's side in C is joined to D by nothing.
// REQ: MIS-003
TEST(Mission, AWallManholeSeenFromTheDiagonalCellIsReachedFromTheSideARouteLeadsTo) {
  auto cfg = Script::config();
  cfg.map.bounds_max_m = {6.5, 7.7, 3.0};
  cfg.return_home = false;
  Script s(cfg);
  s.rooms = {Eigen::AlignedBox3d{Vector3d(0, 0, 0), Vector3d(3, 3.6, 2.5)}, Eigen::AlignedBox3d{Vector3d(3, 0, 0), Vector3d(6, 3.6, 2.5)},
             Eigen::AlignedBox3d{Vector3d(0, 3.6, 0), Vector3d(3, 7.2, 2.5)}, Eigen::AlignedBox3d{Vector3d(3, 3.6, 0), Vector3d(6, 7.2, 2.5)}};
  const Vector3d ab(3.0, 1.0, 1.0), bd(4.5, 3.6, 1.0), ac(0.8, 3.6, 1.0);
  s.holes = {{ab, Vector3d(0, 0.6, 0.8)}, {bd, Vector3d(0.6, 0, 0.8)}, {ac, Vector3d(0.6, 0, 0.8)}};
  s.detectable = {{ab, -Vector3d::UnitX()}, {bd, -Vector3d::UnitY()}, {ac, -Vector3d::UnitY()}};
  s.redetectable = {true, true, true};
  s.run(6000);
  ASSERT_TRUE(s.mission.landed()) << s.log();
  ASSERT_EQ(s.mission.manholes().size(), 3u) << s.log();
  for (const auto& m : s.mission.manholes()) EXPECT_EQ(m.status, mm::ManholeStatus::traversed) << m.reason << "\n" << s.log();
  EXPECT_GT(s.position.y(), 3.6) << s.log();
  EXPECT_LT(s.position.x(), 3.0) << s.log();  // it ends in C, past A-C
}

// SAF-005: an `unreachable` is the answer of the portals known at the time, and each traversal tries it
// again (generated tank 60 at 8d9504a; since the map's narrow strips take their neighbour's plane, that
// tank no longer needs it). Room B is 7.2 m long; C and D lie beside it, C joined to it by P at its far
// end, D by nothing. X, between C and D, is nearer and tried first: its view poses lie in C and D,
// which no traversed manhole joins to B, so it is `unreachable`. Once P is traversed it is tried again
// from C, and traversed.
// REQ: SAF-005 MIS-003
TEST(Mission, AManholeUnreachableBeforeAnotherIsTraversedIsTriedAgainAfterIt) {
  auto cfg = Script::config();
  cfg.map.bounds_max_m = {6.5, 7.7, 3.0};
  cfg.return_home = false;
  Script s(cfg);
  s.rooms = {Eigen::AlignedBox3d{Vector3d(0, 0, 0), Vector3d(3, 7.2, 2.5)}, Eigen::AlignedBox3d{Vector3d(3, 3.6, 0), Vector3d(6, 7.2, 2.5)},
             Eigen::AlignedBox3d{Vector3d(3, 0, 0), Vector3d(6, 3.6, 2.5)}};
  s.position = Vector3d(1.5, 2.0, 1.2);
  const Vector3d p(3.0, 6.7, 1.0), x(3.6, 3.6, 1.0);
  s.holes = {{p, Vector3d(0, 0.6, 0.8)}, {x, Vector3d(0.6, 0, 0.8)}};
  s.detectable = {{p, -Vector3d::UnitX()}, {x, Vector3d::UnitY()}};
  s.redetectable = {true, true};
  s.run(6000);
  ASSERT_TRUE(s.mission.landed()) << s.log();
  ASSERT_EQ(s.mission.manholes().size(), 2u) << s.log();
  for (const auto& m : s.mission.manholes()) EXPECT_EQ(m.status, mm::ManholeStatus::traversed) << m.reason << "\n" << s.log();
  const std::string log = s.log();
  const auto retry = log.find("1 unreachable manhole(s) to be tried again");
  ASSERT_NE(retry, std::string::npos) << log;  // X, judged unreachable from B
  EXPECT_EQ(log.find("is the closest candidate"), log.find("manhole 1 is the closest candidate") + 10) << log;  // P (1) first, though farther
  EXPECT_LT(s.position.y(), 3.6) << log;  // it ends in D, past X
  EXPECT_GT(s.position.x(), 3.0) << log;
}

// REQ: MIS-003
TEST(Mission, ATraversedManholeNotSeenAgainIsNotPassedBlind) {
  Script s;
  const Vector3d right(3.0, 1.8, 1.0), left(0.0, 2.4, 1.0);
  s.holes = {{right, Vector3d(0, 0.6, 0.8)}, {left, Vector3d(0, 0.6, 0.8)}};
  s.detectable = {{right, -Vector3d::UnitX()}, {left, Vector3d::UnitX()}};
  s.redetectable = {true, true};
  s.traversed_not_redetected = true;
  s.run();
  ASSERT_TRUE(s.mission.landed()) << s.log();
  ASSERT_EQ(s.mission.manholes().size(), 2u) << s.log();
  const auto& a = s.mission.manholes()[0];
  const auto& b = s.mission.manholes()[1];
  const bool a_first = a.status == mm::ManholeStatus::traversed;
  const auto& portal = a_first ? a : b;
  const auto& goal = a_first ? b : a;
  EXPECT_EQ(portal.status, mm::ManholeStatus::traversed) << s.log();  // stays traversed
  EXPECT_EQ(goal.status, mm::ManholeStatus::unreachable) << s.log();
  EXPECT_NE(goal.reason.find("unreachable this way"), std::string::npos) << goal.reason;
  // Never went back through: still beyond the traversed one.
  EXPECT_GT((s.position.x() - 1.5) * (portal.opening.center_m.x() - 1.5), 0.0) << s.log();
  EXPECT_GT(std::abs(s.position.x() - 1.5), 2.0) << s.log();
}
