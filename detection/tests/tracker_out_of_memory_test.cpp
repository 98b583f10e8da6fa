// SPDX-License-Identifier: GPL-3.0-or-later
// Out of memory inside Tracker::add is a status, never an exception, and leaves a tracker that still
// works. This program replaces the global operator new (its own binary, so no other test sees it) so
// that the k-th allocation of one add() call throws std::bad_alloc, for every k the call makes.
#include <manhole/detection/tracker.hpp>

#include <gtest/gtest.h>

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <new>
#include <vector>

#include <manhole/geometry_testing/failing_new.hpp>

namespace {

namespace md = manhole::detection;
using Eigen::Vector3d;

md::Detection det(const Vector3d& p, std::int64_t t_ns) {
  md::Detection d;
  d.position_m = p;
  d.normal = Vector3d::UnitX();
  d.width_m = 0.6;
  d.height_m = 0.8;
  d.timestamp_ns = t_ns;
  return d;
}

/// add(d) with the k-th allocation failing (k = 0 first); g_seen tells how many the call made.
manhole::detection::Result<md::AddResult> add_failing_at(md::Tracker& t, const md::Detection& d, long k) {
  g_seen = 0;
  g_countdown = k;
  g_armed = true;
  auto r = t.add(d);
  g_armed = false;
  g_countdown = -1;
  return r;
}

// REQ: TRK-003
// Every allocation of add(), in both of its paths (a new set, which grows the FLANN index; a member of
// an existing set, which may rebuild it), fails in turn. The call returns internal_error (or, when the
// failing allocation was not needed after all, succeeds) and afterwards the tracker holds exactly the
// sets and members of the calls that succeeded: the same detections added again give the counts a
// tracker without failures has.
TEST(TrackerOutOfMemory, EveryFailedAllocationIsAStatusAndTheTrackerStaysConsistent) {
  md::TrackerConfig c;
  c.n_min = 3;
  c.rebuild_drift_m = 0.01;  // members move the set's mean by more: the rebuild path runs too
  int failures = 0;
  bool member_done = false, new_set_done = false;  // the failing index passed the path's last allocation
  for (long k = 0; !(member_done && new_set_done); ++k) {
    auto made = md::Tracker::create(c);
    ASSERT_TRUE(made.ok()) << made.message;
    md::Tracker t = std::move(made).value();
    // Ten sets 1 m apart, each with one member.
    for (int i = 0; i < 10; ++i) ASSERT_TRUE(t.add(det(Vector3d(i, 0, 0), i)).ok());
    // The call under test: a member 4 cm off set 3 (its mean moves 2 cm: a rebuild), or a new set.
    const bool member = k % 2 == 0;
    const auto d = member ? det(Vector3d(3.04, 0, 0), 100) : det(Vector3d(20, 0, 0), 100);
    const auto r = add_failing_at(t, d, k / 2);
    const long made_allocations = g_seen;
    const bool failed = !r.ok();
    if (failed) {
      ++failures;
      EXPECT_EQ(r.status, md::Status::internal_error) << k;
      EXPECT_NE(r.message.find("out of memory"), std::string::npos) << r.message;
    }
    // The tracker works and holds what the successful calls put in it.
    const std::size_t want_sets = 10 + (!member && !failed ? 1 : 0);
    EXPECT_EQ(t.sets().size(), want_sets) << "k = " << k;
    const auto again = t.add(det(Vector3d(3.0, 0, 0), 200));
    ASSERT_TRUE(again.ok()) << again.message;
    EXPECT_EQ(again.value().count, member && !failed ? 3u : 2u) << "k = " << k;
    EXPECT_EQ(t.confirmed()->size(), member && !failed ? 1u : 0u) << "k = " << k;
    const auto far = t.add(det(Vector3d(20.0, 0, 0), 300));
    ASSERT_TRUE(far.ok()) << far.message;
    EXPECT_EQ(far.value().created, member || failed) << "k = " << k;
    for (const auto& s : t.sets()) {
      EXPECT_EQ(s.timestamps_ns.size(), s.count) << "set " << s.id << ", k = " << k;
    }
    if (k / 2 >= made_allocations) (member ? member_done : new_set_done) = true;
    ASSERT_LT(k, 10000) << "add() never stops allocating";
  }
  EXPECT_GT(failures, 2);
}

// REQ: TRK-003
// The two calls that return copies, add_all() and confirmed(), with each of their allocations failing in
// turn: a status, never an exception. add_all() that fails has added nothing (it allocates its result list
// before the first add), and one that succeeds reports each detection's own result.
TEST(TrackerOutOfMemory, AddAllAndConfirmedReturnAStatus) {
  md::TrackerConfig c;
  c.n_min = 2;
  auto fresh = [&] {
    auto made = md::Tracker::create(c);
    EXPECT_TRUE(made.ok()) << made.message;
    md::Tracker t = std::move(made).value();
    for (int i = 0; i < 4; ++i) EXPECT_TRUE(t.add(det(Vector3d(i, 0, 0), i)).ok());
    return t;
  };
  const std::vector<md::Detection> batch = {det(Vector3d(0.02, 0, 0), 10), det(Vector3d(1.02, 0, 0), 11),
                                            det(Vector3d(2.02, 0, 0), 12), det(Vector3d(9, 0, 0), 13)};
  // add_all, each allocation failing in turn.
  int add_all_failures = 0;
  for (long k = 0;; ++k) {
    md::Tracker t = fresh();
    g_seen = 0;
    g_countdown = k;
    g_armed = true;
    const auto all = t.add_all(batch);
    g_armed = false;
    g_countdown = -1;
    if (all.ok()) {
      ASSERT_EQ(all->size(), batch.size());
      std::size_t added = 0;
      for (const auto& r : *all) added += r.ok() ? 1u : 0u;
      std::size_t members = 0;
      for (const auto& s : t.sets()) members += s.count;
      EXPECT_EQ(members, 4u + added) << "k = " << k;  // exactly the detections reported as added
    } else {
      ++add_all_failures;
      EXPECT_EQ(all.status, md::Status::internal_error);
      EXPECT_NE(all.message.find("out of memory"), std::string::npos) << all.message;
      EXPECT_EQ(t.sets().size(), 4u) << "a failed add_all added a set, k = " << k;
      for (const auto& s : t.sets()) EXPECT_EQ(s.count, 1u) << "a failed add_all added a member, k = " << k;
    }
    for (const auto& s : t.sets()) EXPECT_EQ(s.timestamps_ns.size(), s.count) << "set " << s.id << ", k = " << k;
    if (k >= g_seen) break;
    ASSERT_LT(k, 10000) << "add_all never stops allocating";
  }
  EXPECT_EQ(add_all_failures, 1);  // its own list; a failure inside add() is that detection's result

  // confirmed() on three confirmed sets, each allocation failing in turn: every one it makes is needed.
  md::Tracker t = fresh();
  const auto all = t.add_all(batch);
  ASSERT_TRUE(all.ok()) << all.message;
  long needed = -1;
  int confirmed_failures = 0;
  for (long k = 0;; ++k) {
    g_seen = 0;
    g_countdown = k;
    g_armed = true;
    const auto conf = t.confirmed();
    g_armed = false;
    g_countdown = -1;
    if (conf.ok()) {
      ASSERT_EQ(conf->size(), 3u) << "k = " << k;
      for (const auto& s : *conf) EXPECT_EQ(s.count, 2u);
      needed = g_seen;
      break;
    }
    ++confirmed_failures;
    EXPECT_EQ(conf.status, md::Status::internal_error);
    EXPECT_NE(conf.message.find("out of memory"), std::string::npos) << conf.message;
    ASSERT_LT(k, 10000) << "confirmed never stops allocating";
  }
  EXPECT_GE(confirmed_failures, 4);  // the list (grown at least twice) and each set's timestamps
  EXPECT_EQ(confirmed_failures, needed);
}

}  // namespace
