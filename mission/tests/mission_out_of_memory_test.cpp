// SPDX-License-Identifier: GPL-3.0-or-later
// SAF-006: memory running out anywhere inside Mission::step is a status that lands the mission, never
// an exception and never a mission that keeps flying on a half-updated map. This program replaces the
// global operator new (its own binary, so no other test sees it) so that the k-th allocation of one
// step throws std::bad_alloc, for a spread of k over every allocation the step makes.
#include <manhole/mission/mission.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <new>
#include <numbers>
#include <vector>

#include <manhole/geometry_testing/failing_new.hpp>

namespace {

namespace mm = manhole::mission;
using Eigen::Vector3d;

// Returns of a 3.0 x 3.6 x 2.5 m room's walls seen from o.
std::vector<Vector3d> room_scan(const Vector3d& o) {
  std::vector<Vector3d> pts;
  const Vector3d lo(0, 0, 0), hi(3.0, 3.6, 2.5);
  for (int e = 0; e < 30; ++e)
    for (int a = 0; a < 120; ++a) {
      const double el = (-45.0 + 3.0 * e) * std::numbers::pi / 180.0, az = 3.0 * a * std::numbers::pi / 180.0;
      const Vector3d d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      double t = 1e9;
      for (int k = 0; k < 3; ++k) {
        if (d[k] > 0) t = std::min(t, (hi[k] - o[k]) / d[k]);
        if (d[k] < 0) t = std::min(t, (lo[k] - o[k]) / d[k]);
      }
      pts.push_back(o + t * d);
    }
  return pts;
}

mm::Mission make() {
  mm::MissionConfig c;
  c.map.bounds_min_m = Vector3d(-0.5, -0.5, -0.5);
  c.map.bounds_max_m = Vector3d(3.5, 4.1, 3.0);
  auto m = mm::Mission::create(c);
  EXPECT_TRUE(m.ok()) << m.message;
  return std::move(m).value();
}

}  // namespace

// REQ: SAF-006
TEST(MissionOutOfMemory, AnyFailedAllocationInAStepLandsTheMissionWithTheReason) {
  const Vector3d o(1.5, 1.8, 1.2);
  const auto pts = room_scan(o);
  mm::StepInput in;
  in.position_m = o;
  in.points_m = pts;
  in.points_origin_m = o;
  // How many allocations one first step makes.
  long total = 0;
  {
    auto m = make();
    g_seen = 0;
    g_countdown = -1;
    g_armed = true;
    auto r = m.step(in);
    g_armed = false;
    total = g_seen;
    ASSERT_TRUE(r.ok()) << r.message;
    EXPECT_FALSE(m.failed());
  }
  ASSERT_GT(total, 10);
  const long stride = std::max(1L, total / 60);
  int failed_steps = 0;
  for (long k = 0; k < total; k += stride) {
    auto m = make();
    g_seen = 0;
    g_countdown = k;
    g_armed = true;
    auto r = m.step(in);
    g_armed = false;
    g_countdown = -1;
    if (r.ok()) continue;  // an allocation whose failure the step absorbed (none expected, but allowed)
    ++failed_steps;
    EXPECT_EQ(r.status, mm::Status::internal_error) << k << ": " << r.message;
    EXPECT_TRUE(m.failed()) << k;
    EXPECT_TRUE(m.landed()) << k;
    EXPECT_EQ(m.phase(), mm::Phase::land) << k;
    ASSERT_FALSE(m.transitions().empty());
    EXPECT_NE(m.transitions().back().reason.find("internal error"), std::string::npos) << m.transitions().back().reason;
    in.time_ns += 100'000'000;
    auto next = m.step(in);  // every later step lands
    ASSERT_TRUE(next.ok()) << next.message;
    EXPECT_EQ(next.value().kind, mm::Command::Kind::land);
    in.time_ns = 0;
  }
  EXPECT_GT(failed_steps, 30) << "of " << total << " allocations, stride " << stride;
}
