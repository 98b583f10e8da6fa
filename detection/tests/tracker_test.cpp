// SPDX-License-Identifier: GPL-3.0-or-later
// The association step (set H): gates, confirmation, flips, windows, bad input, capacity, and the
// kd-tree path against a brute-force reference that checks every set.
#include <manhole/detection/tracker.hpp>

#include <manhole/geometry/pose.hpp>

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

namespace md = manhole::detection;
using Eigen::Vector3d;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

md::Detection det(const Vector3d& p, const Vector3d& n, std::int64_t t_ns = 0, double w = 0.6, double h = 0.8) {
  md::Detection d;
  d.position_m = p;
  d.normal = n;
  d.width_m = w;
  d.height_m = h;
  d.timestamp_ns = t_ns;
  return d;
}

md::Tracker make(md::TrackerConfig c = {}) {
  auto t = md::Tracker::create(c);
  EXPECT_TRUE(t.ok()) << t.message;
  return std::move(t).value();
}

/// `n` rotated by `angle_rad` about an axis perpendicular to it.
Vector3d tilted(const Vector3d& n, double angle_rad) {
  const Vector3d axis = n.unitOrthogonal();
  return Eigen::AngleAxisd(angle_rad, axis) * n;
}

// ---- Brute-force reference: the association rule of tracker.hpp over every set, no index --------

struct RefSet {
  Vector3d mean = Vector3d::Zero();
  Vector3d mean_flipped = Vector3d::Zero();
  Vector3d normal = Vector3d::UnitX();
  std::size_t count = 0;
  std::vector<std::int64_t> timestamps_ns;  // arrival order
};

/// Same formulas as the tracker (so means agree bit for bit); the search checks every set.
std::vector<RefSet> reference_associate(const std::vector<md::Detection>& ds, const md::TrackerConfig& c) {
  std::vector<RefSet> sets;
  for (const auto& d : ds) {
    const Vector3d scaled = d.normal / d.normal.cwiseAbs().maxCoeff();
    const Vector3d n = scaled / scaled.norm();
    std::size_t best = sets.size();
    double best_dist = 0.0;
    for (std::size_t i = 0; i < sets.size(); ++i) {
      const double dist = (d.position_m - sets[i].mean).norm();
      const double angle = manhole::geometry::angle_mod_flip_rad(n, sets[i].normal);
      if (dist <= c.lambda_th_m && angle < c.theta_th_deg / (180.0 / std::numbers::pi) && n.dot(sets[i].normal) != 0.0) {
        if (best == sets.size() || dist < best_dist) {
          best = i;
          best_dist = dist;
        }
      }
    }
    if (best == sets.size()) {
      RefSet s;
      s.mean = d.position_m;
      s.mean_flipped = n;
      s.normal = n;
      s.count = 1;
      s.timestamps_ns.push_back(d.timestamp_ns);
      sets.push_back(s);
      continue;
    }
    RefSet& s = sets[best];
    const Vector3d f = manhole::geometry::flip_into_half_space(n, s.normal);
    ++s.count;
    const double cnt = static_cast<double>(s.count);
    s.mean += (d.position_m - s.mean) / cnt;
    s.mean_flipped += (f - s.mean_flipped) / cnt;
    s.normal = s.mean_flipped.normalized();
    s.timestamps_ns.push_back(d.timestamp_ns);
  }
  return sets;
}

/// `manholes` manholes, `per` detections each, shuffled; timestamps are the (unique) input order.
/// Centres in a 12 x 8 x 4 m box (so some are closer than λ_th), normals deck- or wall-like.
std::vector<md::Detection> scattered_scene(int manholes, int per, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<md::Detection> out;
  for (int m = 0; m < manholes; ++m) {
    const Vector3d c(6.0 * u(rng), 4.0 * u(rng), 2.0 * u(rng));
    Vector3d n = (m % 3 == 0) ? Vector3d(0.05 * u(rng), 0.05 * u(rng), 1.0) : Vector3d(u(rng), u(rng), 0.1 * u(rng));
    n.normalize();
    for (int k = 0; k < per; ++k) {
      const Vector3d p = c + 0.15 * Vector3d(u(rng), u(rng), u(rng));
      Vector3d nk = tilted(n, 8.0 * kDeg * u(rng));
      if (u(rng) < 0.0) nk = -nk;
      out.push_back(det(p, nk, 0, 0.6 + 0.02 * u(rng), 0.8 + 0.02 * u(rng)));
    }
  }
  std::shuffle(out.begin(), out.end(), rng);
  for (std::size_t i = 0; i < out.size(); ++i) out[i].timestamp_ns = static_cast<std::int64_t>(i);
  return out;
}

}  // namespace

// ---- Configuration ------------------------------------------------------------------------------

TEST(TrackerConfig, DefaultsAreValidAndAsDocumented) {
  const md::TrackerConfig c;
  EXPECT_EQ(c.validate(), "");
  EXPECT_EQ(c.lambda_th_m, 0.6);
  EXPECT_EQ(c.theta_th_deg, 30.0);
  EXPECT_EQ(c.n_min, 4u);
  EXPECT_TRUE(md::Tracker::create(c).ok());
}

TEST(TrackerConfig, ValidateNamesTheBadMember) {
  const auto why = [](auto set) {
    md::TrackerConfig c;
    set(c);
    return c.validate();
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_NE(why([](auto& c) { c.lambda_th_m = 0.0; }).find("lambda_th_m = 0"), std::string::npos);
  EXPECT_NE(why([](auto& c) { c.lambda_th_m = -1.0; }).find("lambda_th_m"), std::string::npos);
  EXPECT_NE(why([nan](auto& c) { c.lambda_th_m = nan; }).find("lambda_th_m"), std::string::npos);
  EXPECT_NE(why([](auto& c) { c.theta_th_deg = 0.0; }).find("theta_th_deg = 0"), std::string::npos);
  EXPECT_NE(why([](auto& c) { c.theta_th_deg = 91.0; }).find("theta_th_deg = 91"), std::string::npos);
  EXPECT_EQ(why([](auto& c) { c.theta_th_deg = 90.0; }), "");
  EXPECT_NE(why([](auto& c) { c.n_min = 0; }).find("n_min = 0"), std::string::npos);
  EXPECT_NE(why([](auto& c) { c.max_sets = 0; }).find("max_sets = 0"), std::string::npos);
  EXPECT_NE(why([](auto& c) { c.max_sets = 2'000'000; }).find("max_sets = 2000000"), std::string::npos);
  EXPECT_NE(why([](auto& c) { c.rebuild_drift_m = 0.0; }).find("rebuild_drift_m = 0"), std::string::npos);
  EXPECT_NE(why([inf](auto& c) { c.rebuild_drift_m = inf; }).find("rebuild_drift_m = inf"), std::string::npos);

  md::TrackerConfig bad;
  bad.n_min = 0;
  const auto t = md::Tracker::create(bad);
  EXPECT_EQ(t.status, md::Status::invalid_config);
  EXPECT_NE(t.message.find("n_min"), std::string::npos);
}

// ---- Gates --------------------------------------------------------------------------------------

// REQ: TRK-001
TEST(Tracker, PositionGateAtLambda) {
  const Vector3d n(1, 0, 0);
  for (const double dist : {0.59, 0.61}) {
    auto t = make();
    ASSERT_TRUE(t.add(det(Vector3d(1, 2, 3), n)).ok());
    const auto r = t.add(det(Vector3d(1, 2, 3) + dist * Vector3d(0, 0.6, 0.8), n));
    ASSERT_TRUE(r.ok()) << r.message;
    EXPECT_EQ(r->created, dist > 0.6) << dist;
    EXPECT_EQ(t.sets().size(), dist > 0.6 ? 2u : 1u);
    if (!r->created) {
      EXPECT_NEAR(r->distance_m, dist, 1e-12);
    }
    if (r->created) {  // 0.61 m is outside the search ball (λ_th + drift 0): nothing proposed, nothing rejected
      EXPECT_EQ(r->candidates, 0u);
      EXPECT_EQ(r->nearest_rejected_id, 0u);
    }
  }
}

// REQ: TRK-001
TEST(Tracker, OrientationGateAtThetaIncludingFlippedNormals) {
  const Vector3d n = Vector3d(0.3, -0.9, 0.1).normalized();
  for (const double deg : {29.0, 31.0}) {
    for (const double sign : {1.0, -1.0}) {
      auto t = make();
      ASSERT_TRUE(t.add(det(Vector3d::Zero(), n)).ok());
      const auto r = t.add(det(Vector3d(0.1, 0, 0), sign * tilted(n, deg * kDeg)));
      ASSERT_TRUE(r.ok());
      EXPECT_EQ(r->created, deg > 30.0) << deg << " " << sign;
      if (!r->created) {
        EXPECT_NEAR(r->angle_deg, deg, 1e-9);
      }
      if (r->created) {
        EXPECT_NEAR(r->nearest_rejected_angle_deg, deg, 1e-9);
      }
    }
  }
}

TEST(Tracker, DeckAndWallManholesCloseTogetherStayApart) {
  auto t = make();
  for (int k = 0; k < 5; ++k) {
    ASSERT_TRUE(t.add(det(Vector3d(0, 0, 0.01 * k), Vector3d(0, 0, 1), k)).ok());  // deck
    ASSERT_TRUE(t.add(det(Vector3d(0.35, 0, 0.2 + 0.01 * k), Vector3d(1, 0, 0), k)).ok());  // wall, 0.4 m away
  }
  ASSERT_EQ(t.sets().size(), 2u);
  EXPECT_EQ(t.sets()[0].count, 5u);
  EXPECT_EQ(t.sets()[1].count, 5u);
}

TEST(Tracker, NearestPassingSetWinsAndTiesGoToTheLowerId) {
  auto t = make();
  const Vector3d n(0, 1, 0);
  ASSERT_TRUE(t.add(det(Vector3d(0, 0, 0), n)).ok());  // id 1
  ASSERT_TRUE(t.add(det(Vector3d(1, 0, 0), n)).ok());  // id 2
  ASSERT_EQ(t.sets().size(), 2u);

  md::Tracker near_second = t;
  const auto r = near_second.add(det(Vector3d(0.55, 0, 0), n));
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->id, 2u);
  EXPECT_EQ(r->candidates, 2u);

  const auto tie = t.add(det(Vector3d(0.5, 0, 0), n));  // exactly halfway (0.5 and 1 − 0.5 are exact)
  ASSERT_TRUE(tie.ok());
  EXPECT_EQ(tie->id, 1u);
}

TEST(Tracker, ANearbySetThatFailsTheAngleGateDoesNotHideAFartherOneThatPasses) {
  auto t = make();
  ASSERT_TRUE(t.add(det(Vector3d(0, 0, 0), Vector3d(0, 0, 1))).ok());  // id 1, deck
  ASSERT_TRUE(t.add(det(Vector3d(0.7, 0, 0), Vector3d(1, 0, 0))).ok());  // id 2, wall
  const auto r = t.add(det(Vector3d(0.2, 0, 0), Vector3d(1, 0, 0)));  // 0.2 from 1 (wrong way), 0.5 from 2
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->id, 2u);
  EXPECT_EQ(r->nearest_rejected_id, 1u);
  EXPECT_NEAR(r->nearest_rejected_angle_deg, 90.0, 1e-9);
}

// ---- Means, flips, confirmation -------------------------------------------------------------------

TEST(Tracker, FlippedNormalJoinsTheSameSetAndChangesNothing) {
  const Vector3d n = Vector3d(-0.8, 0.6, 0.0);
  const std::vector<md::Detection> ds = {det(Vector3d(0, 0, 0), n, 1), det(Vector3d(0.1, 0, 0), tilted(n, 5 * kDeg), 2),
                                         det(Vector3d(0, 0.1, 0), tilted(n, -4 * kDeg), 3)};
  auto a = make();
  auto b = make();
  for (std::size_t i = 0; i < ds.size(); ++i) {
    ASSERT_TRUE(a.add(ds[i]).ok());
    md::Detection f = ds[i];
    if (i > 0) f.normal = -f.normal;  // flip every member but the first
    ASSERT_TRUE(b.add(f).ok());
  }
  ASSERT_EQ(a.sets().size(), 1u);
  ASSERT_EQ(b.sets().size(), 1u);
  EXPECT_EQ(a.sets()[0].position_m, b.sets()[0].position_m);
  EXPECT_EQ(a.sets()[0].normal, b.sets()[0].normal);
  EXPECT_EQ(a.sets()[0].rms_angle_deg, b.sets()[0].rms_angle_deg);
  EXPECT_GT(a.sets()[0].normal.dot(n), 0.99);  // the first detection's sign

  auto c = make();  // flip the first one only: the mean normal is negated, nothing else changes
  for (std::size_t i = 0; i < ds.size(); ++i) {
    md::Detection f = ds[i];
    if (i == 0) f.normal = -f.normal;
    ASSERT_TRUE(c.add(f).ok());
  }
  ASSERT_EQ(c.sets().size(), 1u);
  EXPECT_EQ(c.sets()[0].position_m, a.sets()[0].position_m);
  EXPECT_EQ(c.sets()[0].normal, Vector3d(-a.sets()[0].normal));
  EXPECT_EQ(c.sets()[0].rms_angle_deg, a.sets()[0].rms_angle_deg);
}

TEST(Tracker, MeansAndSpreadsMatchDirectFormulas) {
  auto t = make();
  const Vector3d n0(0, 0, 1);
  const std::vector<Vector3d> ps = {{1, 1, 1}, {1.2, 1, 1}, {1, 1.3, 0.9}, {0.9, 1.1, 1.1}};
  const std::vector<double> tilt_deg = {0, 6, -3, 10};
  std::vector<Vector3d> ns;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    ns.push_back(tilted(n0, tilt_deg[i] * kDeg));
    ASSERT_TRUE(t.add(det(ps[i], i == 2 ? Vector3d(-ns.back()) : ns.back(), static_cast<std::int64_t>(i),
                          0.5 + 0.1 * static_cast<double>(i), 0.7))
                    .ok());
  }
  ASSERT_EQ(t.sets().size(), 1u);
  const auto& s = t.sets()[0];
  Vector3d mean = Vector3d::Zero(), nsum = Vector3d::Zero();
  for (std::size_t i = 0; i < ps.size(); ++i) {
    mean += ps[i] / 4.0;
    nsum += ns[i];
  }
  const Vector3d nu = nsum.normalized();
  double d2 = 0.0, c2 = 0.0, a2 = 0.0;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    d2 += (ps[i] - mean).squaredNorm() / 4.0;
    c2 += (ns[i] - nu).squaredNorm() / 4.0;
    const double a = std::acos(std::clamp(ns[i].dot(nu), -1.0, 1.0)) / kDeg;
    a2 += a * a / 4.0;
  }
  EXPECT_TRUE(s.position_m.isApprox(mean, 1e-14));
  EXPECT_TRUE(s.normal.isApprox(nu, 1e-14));
  EXPECT_NEAR(s.width_m, 0.65, 1e-14);
  EXPECT_NEAR(s.height_m, 0.7, 1e-14);
  EXPECT_NEAR(s.rms_distance_m, std::sqrt(d2), 1e-14);
  EXPECT_NEAR(s.rms_angle_deg, 2.0 * std::asin(std::sqrt(c2) / 2.0) / kDeg, 1e-9);
  EXPECT_NEAR(s.rms_angle_deg, std::sqrt(a2), 1e-3);  // chordal vs angular RMS: O(angle³)
  const auto q = manhole::geometry::orientation_from_normal(s.normal);
  EXPECT_EQ(s.orientation.coeffs(), q->coeffs());
  EXPECT_EQ(s.first_seen_ns, 0);
  EXPECT_EQ(s.last_seen_ns, 3);
}

// Issue 26 (generated tank 42): a 1.2 x 0.6 m deck manhole's view poses were judged with the circle of
// its larger side, for want of its orientation. The set carries the members' width axis: their frames'
// y axes (the detector's width edge), sign-free, in the plane.
TEST(Tracker, TheWidthAxisIsTheMembersMeanYAxisInThePlane) {
  auto t = make();
  const Vector3d n(0, 0, 1);
  auto with_y = [&](std::int64_t k, const Vector3d& y) {
    md::Detection d = det(Vector3d(2.0, 1.0, 2.5), n, k, 1.2, 0.6);
    Eigen::Matrix3d r;
    r.col(0) = n;
    r.col(1) = y.normalized();
    r.col(2) = n.cross(y.normalized());
    d.orientation = Eigen::Quaterniond(r);
    return d;
  };
  const double a = 30.0 * kDeg;
  const Vector3d y0(std::cos(a), std::sin(a), 0.0);
  ASSERT_TRUE(t.add(with_y(0, y0)).ok());
  EXPECT_TRUE(t.sets()[0].width_axis.isApprox(y0, 1e-12));
  ASSERT_TRUE(t.add(with_y(1, Vector3d(std::cos(a + 4 * kDeg), std::sin(a + 4 * kDeg), 0.0))).ok());
  ASSERT_TRUE(t.add(with_y(2, -Vector3d(std::cos(a - 4 * kDeg), std::sin(a - 4 * kDeg), 0.0))).ok());  // the same edge, flipped
  ASSERT_EQ(t.sets().size(), 1u);
  const auto& s = t.sets()[0];
  EXPECT_NEAR(std::abs(s.width_axis.dot(y0)), 1.0, 1e-12);  // the flipped member does not cancel the others
  EXPECT_NEAR(s.width_axis.norm(), 1.0, 1e-12);
  EXPECT_NEAR(s.width_axis.dot(s.normal), 0.0, 1e-12);
  EXPECT_NEAR(s.width_m, 1.2, 1e-12);
  // A member without a usable orientation (not finite; its y axis along the normal) adds its normal's
  // reference axis, in the plane.
  auto u = make();
  md::Detection bad = det(Vector3d(0, 0, 0), Vector3d(0, 1, 0), 0);  // identity orientation: y along the normal
  ASSERT_TRUE(u.add(bad).ok());
  EXPECT_NEAR(u.sets()[0].width_axis.dot(Vector3d(0, 1, 0)), 0.0, 1e-12);
  EXPECT_NEAR(u.sets()[0].width_axis.norm(), 1.0, 1e-12);
  bad.orientation.coeffs().setConstant(std::numeric_limits<double>::quiet_NaN());
  ASSERT_TRUE(u.add(bad).ok());
  EXPECT_TRUE(u.sets()[0].width_axis.allFinite());
  EXPECT_NEAR(u.sets()[0].width_axis.norm(), 1.0, 1e-12);
}

TEST(Tracker, RmsAngleIsAccurateForNearlyEqualNormals) {
  auto t = make();
  const Vector3d n0(1, 0, 0);
  ASSERT_TRUE(t.add(det(Vector3d::Zero(), tilted(n0, 1e-7))).ok());
  ASSERT_TRUE(t.add(det(Vector3d::Zero(), tilted(n0, -1e-7))).ok());
  EXPECT_NEAR(t.sets()[0].rms_angle_deg, 1e-7 / kDeg, 1e-13);
}

// REQ: TRK-002
TEST(Tracker, ConfirmedAtNMin) {
  auto t = make();
  const Vector3d n(0, 1, 0);
  for (int k = 1; k <= 6; ++k) {
    const auto r = t.add(det(Vector3d(0.01 * k, 0, 0), n, k));
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r->count, static_cast<std::size_t>(k));
    EXPECT_EQ(r->confirmed_now, k == 4) << k;
    EXPECT_EQ(t.sets()[0].confirmed, k >= 4);
    EXPECT_EQ(t.confirmed()->size(), k >= 4 ? 1u : 0u);
  }
  ASSERT_TRUE(t.add(det(Vector3d(5, 0, 0), n, 7)).ok());  // a second, unconfirmed set
  ASSERT_EQ(t.confirmed()->size(), 1u);
  EXPECT_EQ(t.confirmed()->at(0).id, t.sets()[0].id);

  md::TrackerConfig one;
  one.n_min = 1;
  auto t1 = make(one);
  const auto r = t1.add(det(Vector3d::Zero(), n));
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r->created && r->confirmed_now && t1.sets()[0].confirmed);
}

// ---- Windows and ids ----------------------------------------------------------------------------

// REQ: TRK-002
TEST(Tracker, CountInWindowIncludesBothEnds) {
  auto t = make();
  const Vector3d n(1, 0, 0);
  for (const std::int64_t ts : {30, 0, 20, 10, 20}) ASSERT_TRUE(t.add(det(Vector3d::Zero(), n, ts)).ok());
  const auto id = t.sets()[0].id;
  EXPECT_EQ(t.sets()[0].timestamps_ns, (std::vector<std::int64_t>{0, 10, 20, 20, 30}));
  EXPECT_EQ(t.sets()[0].first_seen_ns, 0);
  EXPECT_EQ(t.sets()[0].last_seen_ns, 30);
  EXPECT_EQ(*t.count_in_window(id, 10, 10), 3u);  // 10, 20, 20
  EXPECT_EQ(*t.count_in_window(id, 11, 8), 0u);
  EXPECT_EQ(*t.count_in_window(id, 20, 0), 2u);
  EXPECT_EQ(*t.count_in_window(id, 0, 30), 5u);
  EXPECT_EQ(*t.count_in_window(id, -100, 99), 0u);
  EXPECT_EQ(*t.count_in_window(id, -100, 100), 1u);
  EXPECT_EQ(*t.count_in_window(id, 30, -1), 0u);  // negative t_v: empty
  constexpr auto kMax = std::numeric_limits<std::int64_t>::max();
  EXPECT_EQ(*t.count_in_window(id, 25, kMax), 1u);  // the end saturates instead of overflowing
  EXPECT_EQ(*t.count_in_window(id, -1, kMax), 5u);
  EXPECT_EQ(*t.count_in_window(id, std::numeric_limits<std::int64_t>::min(), kMax), 0u);  // ends at −1
}

// REQ: TRK-003
TEST(Tracker, UnknownIdsAreNotFoundAndIdsAreNeverReused) {
  auto t = make();
  EXPECT_EQ(t.count_in_window(1, 0, 10).status, md::Status::not_found);
  EXPECT_EQ(t.find(0), nullptr);
  ASSERT_TRUE(t.add(det(Vector3d::Zero(), Vector3d::UnitZ())).ok());
  ASSERT_TRUE(t.add(det(Vector3d(3, 0, 0), Vector3d::UnitZ())).ok());
  EXPECT_EQ(t.sets()[0].id, 1u);
  EXPECT_EQ(t.sets()[1].id, 2u);
  ASSERT_NE(t.find(2), nullptr);
  EXPECT_EQ(t.find(2)->position_m, Vector3d(3, 0, 0));
  EXPECT_EQ(t.find(3), nullptr);
  const auto missing = t.count_in_window(3, 0, 10);
  EXPECT_EQ(missing.status, md::Status::not_found);
  EXPECT_NE(missing.message.find("3"), std::string::npos);

  t.clear();
  EXPECT_TRUE(t.sets().empty());
  EXPECT_EQ(t.find(1), nullptr);
  EXPECT_EQ(t.count_in_window(2, 0, 10).status, md::Status::not_found);
  const auto r = t.add(det(Vector3d::Zero(), Vector3d::UnitZ()));
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->id, 3u);
  ASSERT_NE(t.find(3), nullptr);
  EXPECT_EQ(t.find(3)->count, 1u);
}

// ---- Bad input and capacity -----------------------------------------------------------------------

// REQ: TRK-003
TEST(Tracker, InvalidDetectionsAreRefusedAndChangeNothing) {
  auto t = make();
  ASSERT_TRUE(t.add(det(Vector3d::Zero(), Vector3d::UnitX())).ok());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<md::Detection> bad = {
      det(Vector3d(nan, 0, 0), Vector3d::UnitX()),    det(Vector3d(0, inf, 0), Vector3d::UnitX()),
      det(Vector3d::Zero(), Vector3d::Zero()),         det(Vector3d::Zero(), Vector3d(nan, 1, 0)),
      det(Vector3d::Zero(), Vector3d(0, -inf, 0)),     det(Vector3d::Zero(), Vector3d::UnitX(), 0, -0.1, 0.8),
      det(Vector3d::Zero(), Vector3d::UnitX(), 0, 0.6, nan), det(Vector3d::Zero(), Vector3d::UnitX(), 0, inf, 0.8),
  };
  for (const auto& d : bad) {
    const auto r = t.add(d);
    EXPECT_EQ(r.status, md::Status::invalid_frame) << r.message;
    EXPECT_FALSE(r.message.empty());
  }
  EXPECT_NE(t.add(det(Vector3d::Zero(), Vector3d::Zero())).message.find("zero length"), std::string::npos);
  ASSERT_EQ(t.sets().size(), 1u);
  EXPECT_EQ(t.sets()[0].count, 1u);

  const auto results = t.add_all(bad);  // add_all: one result each, the rest still processed
  ASSERT_TRUE(results.ok()) << results.message;
  ASSERT_EQ(results->size(), bad.size());
  for (const auto& r : *results) EXPECT_EQ(r.status, md::Status::invalid_frame);

  // Not unit, tiny or huge, but valid: normalised.
  EXPECT_TRUE(t.add(det(Vector3d(0.1, 0, 0), Vector3d(1e-300, 0, 0))).ok());
  EXPECT_TRUE(t.add(det(Vector3d(0.1, 0, 0), Vector3d(-1e300, 1e299, 0))).ok());
  EXPECT_EQ(t.sets().size(), 1u);
  EXPECT_EQ(t.sets()[0].count, 3u);
  EXPECT_NEAR(t.sets()[0].normal.norm(), 1.0, 1e-15);
}

TEST(Tracker, MaxSetsRefusesNewSetsButStillJoins) {
  md::TrackerConfig c;
  c.max_sets = 3;
  auto t = make(c);
  for (int k = 0; k < 3; ++k) ASSERT_TRUE(t.add(det(Vector3d(2.0 * k, 0, 0), Vector3d::UnitZ())).ok());
  const auto r = t.add(det(Vector3d(10, 0, 0), Vector3d::UnitZ()));
  EXPECT_EQ(r.status, md::Status::capacity_exceeded);
  EXPECT_NE(r.message.find("max_sets = 3"), std::string::npos);
  EXPECT_EQ(t.sets().size(), 3u);
  const auto j = t.add(det(Vector3d(2.1, 0, 0), Vector3d::UnitZ()));
  ASSERT_TRUE(j.ok());
  EXPECT_EQ(j->id, 2u);
  EXPECT_EQ(md::to_string(md::Status::capacity_exceeded), "capacity_exceeded");
}

// ---- The kd-tree path against the brute-force reference ---------------------------------------------

TEST(Tracker, ManySetsMatchTheBruteForceReferenceWhateverTheRebuildPolicy) {
  const auto ds = scattered_scene(200, 10, 20240611);  // 2000 detections
  md::TrackerConfig c;
  c.max_sets = 2000;
  const auto ref = reference_associate(ds, c);
  ASSERT_GT(ref.size(), 150u);  // close, differently oriented manholes and noise: not trivially 200

  for (const double drift_m : {1e-6, 0.01, 0.15, 100.0}) {
    SCOPED_TRACE(drift_m);
    c.rebuild_drift_m = drift_m;
    auto t = make(c);
    for (const auto& d : ds) ASSERT_TRUE(t.add(d).ok());
    if (drift_m < 1.0) {
      EXPECT_GT(t.index_rebuilds(), 0u);
    }
    if (drift_m >= 100.0) {
      EXPECT_EQ(t.index_rebuilds(), 0u);
    }
    ASSERT_EQ(t.sets().size(), ref.size());
    for (std::size_t i = 0; i < ref.size(); ++i) {
      const auto& s = t.sets()[i];
      ASSERT_EQ(s.count, ref[i].count) << i;
      auto ts = ref[i].timestamps_ns;
      std::sort(ts.begin(), ts.end());
      ASSERT_EQ(s.timestamps_ns, ts) << i;
      EXPECT_EQ(s.position_m, ref[i].mean) << i;  // same formulas: bit for bit
      EXPECT_EQ(s.normal, ref[i].normal) << i;
    }
  }
}

TEST(Tracker, ManySetsAtOnePointMatchTheReference) {
  // Identical tree points (one position, normals 1°+ apart): the kd-tree cannot split them.
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<md::Detection> ds;
  for (int i = 0; i < 300; ++i) ds.push_back(det(Vector3d(1, 2, 3), Vector3d(g(rng), g(rng), g(rng)), i));
  md::TrackerConfig c;
  c.theta_th_deg = 1.0;
  c.rebuild_drift_m = 1e-9;
  const auto ref = reference_associate(ds, c);
  auto t = make(c);
  for (const auto& d : ds) ASSERT_TRUE(t.add(d).ok());
  ASSERT_EQ(t.sets().size(), ref.size());
  EXPECT_GT(ref.size(), 250u);
  for (std::size_t i = 0; i < ref.size(); ++i) {
    EXPECT_EQ(t.sets()[i].count, ref[i].count);
    EXPECT_EQ(t.sets()[i].normal, ref[i].normal);
  }
}

TEST(Tracker, CopiesAndMovesAssociateLikeTheOriginal) {
  const auto ds = scattered_scene(50, 8, 7);
  md::TrackerConfig c;
  c.rebuild_drift_m = 0.02;
  auto a = make(c);
  for (std::size_t i = 0; i < ds.size() / 2; ++i) ASSERT_TRUE(a.add(ds[i]).ok());
  md::Tracker b = a;  // copy: its own tree
  md::Tracker moved = std::move(b);
  md::Tracker assigned;
  assigned = a;
  for (std::size_t i = ds.size() / 2; i < ds.size(); ++i) {
    const auto ra = a.add(ds[i]);
    const auto rm = moved.add(ds[i]);
    const auto rs = assigned.add(ds[i]);
    ASSERT_TRUE(ra.ok() && rm.ok() && rs.ok());
    EXPECT_EQ(ra->id, rm->id);
    EXPECT_EQ(ra->id, rs->id);
  }
  ASSERT_EQ(a.sets().size(), moved.sets().size());
  for (std::size_t i = 0; i < a.sets().size(); ++i) {
    EXPECT_EQ(a.sets()[i].position_m, moved.sets()[i].position_m);
    EXPECT_EQ(a.sets()[i].timestamps_ns, assigned.sets()[i].timestamps_ns);
  }
  // A moved-from tracker is empty and usable.
  EXPECT_TRUE(b.sets().empty());  // NOLINT(bugprone-use-after-move): documented state
  EXPECT_TRUE(b.add(det(Vector3d::Zero(), Vector3d::UnitX())).ok());
  EXPECT_EQ(b.sets().size(), 1u);
}

TEST(Tracker, SameInputsSameSets) {
  const auto ds = scattered_scene(30, 6, 99);
  auto a = make();
  auto b = make();
  const auto ra = a.add_all(ds);
  const auto rb = b.add_all(ds);
  ASSERT_TRUE(ra.ok() && rb.ok());
  ASSERT_EQ(a.sets().size(), b.sets().size());
  for (std::size_t i = 0; i < ra->size(); ++i) EXPECT_EQ((*ra)[i]->id, (*rb)[i]->id);
  for (std::size_t i = 0; i < a.sets().size(); ++i) {
    EXPECT_EQ(a.sets()[i].position_m, b.sets()[i].position_m);
    EXPECT_EQ(a.sets()[i].normal, b.sets()[i].normal);
  }
}
