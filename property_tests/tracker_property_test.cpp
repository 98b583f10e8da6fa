// SPDX-License-Identifier: GPL-3.0-or-later
// Properties of the association step (manhole::detection::Tracker, the paper's set H):
//   (a) for well-separated manholes the sets do not depend on the arrival order;
//   (b) flipping any subset of the input normals changes nothing: the same results, members, means
//       and spreads, and the same mean normal up to its sign, which is that of the set's first
//       detection (so it is negated exactly when that one was flipped, and otherwise unchanged);
//   (c) a set's mean position is the arithmetic mean of its members' positions and lies in their
//       bounding box (a convex combination), and its RMS distance is that of its members.
// As in generators.hpp, RapidCheck generates small integer specs and a seed; std::mt19937_64 makes
// the detections, so a printed counterexample rebuilds the same input.
#include <manhole/detection/tracker.hpp>

#include <gtest/gtest.h>

#include <rapidcheck.h>
#include <rapidcheck/gtest.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <numbers>
#include <ostream>
#include <random>
#include <vector>

namespace manhole::property_tests {
namespace {

using detection::Detection;
using detection::Tracker;
using detection::TrackerConfig;
using Eigen::Vector3d;

constexpr double kDeg = std::numbers::pi / 180.0;

/// Uniformly distributed unit vector.
Vector3d random_direction(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  Vector3d v;
  do {
    v = Vector3d(g(rng), g(rng), g(rng));
  } while (!(v.norm() > 1e-6));
  return v.normalized();
}

/// `n` tilted by `angle_rad` towards a uniformly random direction perpendicular to it.
Vector3d tilt(const Vector3d& n, double angle_rad, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 2.0 * std::numbers::pi);
  const Vector3d a = n.unitOrthogonal();
  const Vector3d b = n.cross(a);
  const double phi = u(rng);
  const Vector3d axis = std::cos(phi) * a + std::sin(phi) * b;
  return Eigen::AngleAxisd(angle_rad, axis) * n;
}

Tracker make_tracker(const TrackerConfig& c) {
  auto t = Tracker::create(c);
  RC_ASSERT(t.ok());
  return std::move(t).value();
}

/// Members' timestamps → set index; timestamps are unique input indices in these properties.
std::map<std::int64_t, std::size_t> owner_of(const Tracker& t) {
  std::map<std::int64_t, std::size_t> out;
  for (std::size_t i = 0; i < t.sets().size(); ++i) {
    for (const auto ts : t.sets()[i].timestamps_ns) out[ts] = i;
  }
  return out;
}

// ---- (a) Well-separated manholes: order does not matter -------------------------------------------

/// Manholes on a grid 3.5 λ_th apart (each centre jittered by ≤ 0.2 λ_th per axis, so centres are
/// ≥ 3.1 λ_th apart), members within 0.99·λ_th/3 of their centre and 0.99·θ_th/3 of its normal
/// (either sign). Then every member is within 2/3 of both gates of its own set's mean, whatever the
/// order, and ≥ 7/3 λ_th from any other manhole's.
struct SeparatedSpec {
  int manholes = 1;         ///< 1..8.
  int per = 1;              ///< Detections per manhole, 1..10.
  int lambda_mm = 600;      ///< λ_th [mm], 100..2000.
  int theta_deg = 30;       ///< θ_th [deg], 3..90.
  int drift_um = 150000;    ///< rebuild_drift_m [µm], 1..1e6.
  std::uint32_t seed = 0;   ///< Detections.
  std::uint32_t order = 0;  ///< Shuffle of the second run.
};

void showValue(const SeparatedSpec& s, std::ostream& os) {
  os << "SeparatedSpec{manholes=" << s.manholes << ", per=" << s.per << ", lambda_mm=" << s.lambda_mm
     << ", theta_deg=" << s.theta_deg << ", drift_um=" << s.drift_um << ", seed=" << s.seed << ", order=" << s.order
     << "}";
}

rc::Gen<SeparatedSpec> gen_separated() {
  return rc::gen::build<SeparatedSpec>(
      rc::gen::set(&SeparatedSpec::manholes, rc::gen::inRange(1, 9)),
      rc::gen::set(&SeparatedSpec::per, rc::gen::inRange(1, 11)),
      rc::gen::set(&SeparatedSpec::lambda_mm, rc::gen::inRange(100, 2001)),
      rc::gen::set(&SeparatedSpec::theta_deg, rc::gen::inRange(3, 91)),
      rc::gen::set(&SeparatedSpec::drift_um, rc::gen::inRange(1, 1000001)),
      rc::gen::set(&SeparatedSpec::seed, rc::gen::arbitrary<std::uint32_t>()),
      rc::gen::set(&SeparatedSpec::order, rc::gen::arbitrary<std::uint32_t>()));
}

TrackerConfig config_of(int lambda_mm, int theta_deg, int drift_um) {
  TrackerConfig c;
  c.lambda_th_m = lambda_mm * 1e-3;
  c.theta_th_deg = theta_deg;
  c.rebuild_drift_m = drift_um * 1e-6;
  return c;
}

/// Detections with timestamp = index; `truth[i]` is the manhole of detection i.
std::vector<Detection> make_separated(const SeparatedSpec& s, std::vector<int>& truth) {
  std::mt19937_64 rng(s.seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0), u01(0.0, 1.0);
  const double lambda = s.lambda_mm * 1e-3;
  const Vector3d origin = 50.0 * Vector3d(u(rng), u(rng), u(rng));
  std::vector<Detection> out;
  for (int m = 0; m < s.manholes; ++m) {
    const Vector3d grid(m % 2, (m / 2) % 2, m / 4);
    const Vector3d centre = origin + 3.5 * lambda * grid + 0.2 * lambda * Vector3d(u(rng), u(rng), u(rng));
    const Vector3d normal = random_direction(rng);
    for (int k = 0; k < s.per; ++k) {
      Detection d;
      d.position_m = centre + 0.99 * lambda / 3.0 * std::cbrt(u01(rng)) * random_direction(rng);
      d.normal = tilt(normal, 0.99 * s.theta_deg / 3.0 * kDeg * u01(rng), rng);
      if (u(rng) < 0.0) d.normal = -d.normal;
      d.width_m = 0.3 + 0.9 * u01(rng);
      d.height_m = 0.3 + 0.9 * u01(rng);
      out.push_back(d);
      truth.push_back(m);
    }
  }
  for (std::size_t i = 0; i < out.size(); ++i) out[i].timestamp_ns = static_cast<std::int64_t>(i);
  return out;
}

// REQ: TRK-001
RC_GTEST_PROP(TrackerProperty, separated_manholes_give_the_same_sets_in_any_order, ()) {
  const SeparatedSpec spec = *gen_separated();
  std::vector<int> truth;
  const auto ds = make_separated(spec, truth);
  std::vector<Detection> shuffled = ds;
  std::mt19937_64 order(spec.order);
  std::shuffle(shuffled.begin(), shuffled.end(), order);

  const TrackerConfig c = config_of(spec.lambda_mm, spec.theta_deg, spec.drift_um);
  Tracker a = make_tracker(c);
  Tracker b = make_tracker(c);
  for (const auto& d : ds) RC_ASSERT(a.add(d).ok());
  for (const auto& d : shuffled) RC_ASSERT(b.add(d).ok());
  RC_ASSERT(a.sets().size() == static_cast<std::size_t>(spec.manholes));
  RC_ASSERT(b.sets().size() == a.sets().size());

  // Each set is exactly one manhole's detections (so the two runs agree as multisets of member lists).
  for (const Tracker* t : {&a, &b}) {
    for (const auto& s : t->sets()) {
      RC_ASSERT(s.count == static_cast<std::size_t>(spec.per));
      const int m = truth[static_cast<std::size_t>(s.timestamps_ns.front())];
      for (const auto ts : s.timestamps_ns) RC_ASSERT(truth[static_cast<std::size_t>(ts)] == m);
    }
  }
  std::map<std::vector<std::int64_t>, const detection::TrackedManhole*> by_members;
  for (const auto& s : b.sets()) by_members[s.timestamps_ns] = &s;
  for (const auto& sa : a.sets()) {
    const auto it = by_members.find(sa.timestamps_ns);
    RC_ASSERT(it != by_members.end());
    const auto& sb = *it->second;
    RC_ASSERT((sa.position_m - sb.position_m).cwiseAbs().maxCoeff() <= 1e-9);
    RC_ASSERT(std::min((sa.normal - sb.normal).norm(), (sa.normal + sb.normal).norm()) <= 1e-9);
    RC_ASSERT(std::abs(sa.width_m - sb.width_m) <= 1e-9);
    RC_ASSERT(std::abs(sa.height_m - sb.height_m) <= 1e-9);
    RC_ASSERT(std::abs(sa.rms_distance_m - sb.rms_distance_m) <= 1e-9);
    RC_ASSERT(std::abs(sa.rms_angle_deg - sb.rms_angle_deg) <= 1e-6);  // √ of a rounding-level M2 when spread ≈ 0
    RC_ASSERT(sa.first_seen_ns == sb.first_seen_ns && sa.last_seen_ns == sb.last_seen_ns);
  }
}

// ---- Clustered detections (gates and merges in play) for (b) and (c) -------------------------------

/// Detections around 1..4 centres inside a 2 λ_th box, normals around deck, wall or random
/// directions (axis-exact when tilt_deg = 0, so exactly perpendicular pairs occur), a small max_sets
/// now and then so that capacity_exceeded is exercised too.
struct ClusteredSpec {
  int count = 1;             ///< Detections, 1..80.
  int clusters = 1;          ///< Centres, 1..4.
  int spread_mm = 0;         ///< Member offset per axis from its centre [mm], 0..1500.
  int tilt_deg = 0;          ///< Normal tilt from its centre's normal [deg], 0..60.
  int lambda_mm = 600;       ///< λ_th [mm], 100..2000.
  int theta_deg = 30;        ///< θ_th [deg], 1..90.
  int drift_um = 150000;     ///< rebuild_drift_m [µm], 1..1e6.
  int max_sets = 1024;       ///< 1..20 or 1024.
  std::uint32_t seed = 0;    ///< Detections.
  std::uint32_t flips = 0;   ///< Which normals (b) flips.
};

void showValue(const ClusteredSpec& s, std::ostream& os) {
  os << "ClusteredSpec{count=" << s.count << ", clusters=" << s.clusters << ", spread_mm=" << s.spread_mm
     << ", tilt_deg=" << s.tilt_deg << ", lambda_mm=" << s.lambda_mm << ", theta_deg=" << s.theta_deg
     << ", drift_um=" << s.drift_um << ", max_sets=" << s.max_sets << ", seed=" << s.seed << ", flips=" << s.flips
     << "}";
}

rc::Gen<ClusteredSpec> gen_clustered() {
  return rc::gen::build<ClusteredSpec>(
      rc::gen::set(&ClusteredSpec::count, rc::gen::inRange(1, 81)),
      rc::gen::set(&ClusteredSpec::clusters, rc::gen::inRange(1, 5)),
      rc::gen::set(&ClusteredSpec::spread_mm, rc::gen::inRange(0, 1501)),
      rc::gen::set(&ClusteredSpec::tilt_deg, rc::gen::inRange(0, 61)),
      rc::gen::set(&ClusteredSpec::lambda_mm, rc::gen::inRange(100, 2001)),
      rc::gen::set(&ClusteredSpec::theta_deg, rc::gen::inRange(1, 91)),
      rc::gen::set(&ClusteredSpec::drift_um, rc::gen::inRange(1, 1000001)),
      rc::gen::set(&ClusteredSpec::max_sets, rc::gen::oneOf(rc::gen::inRange(1, 21), rc::gen::just(1024))),
      rc::gen::set(&ClusteredSpec::seed, rc::gen::arbitrary<std::uint32_t>()),
      rc::gen::set(&ClusteredSpec::flips, rc::gen::arbitrary<std::uint32_t>()));
}

std::vector<Detection> make_clustered(const ClusteredSpec& s) {
  std::mt19937_64 rng(s.seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0), u01(0.0, 1.0);
  const double lambda = s.lambda_mm * 1e-3;
  const Vector3d origin = 20.0 * Vector3d(u(rng), u(rng), u(rng));
  std::vector<Vector3d> centres, normals;
  for (int k = 0; k < s.clusters; ++k) {
    centres.push_back(origin + lambda * Vector3d(u(rng), u(rng), u(rng)));
    const int kind = static_cast<int>(rng() % 3);
    normals.push_back(kind == 0 ? Vector3d(0, 0, 1) : kind == 1 ? Vector3d(1, 0, 0) : random_direction(rng));
  }
  std::vector<Detection> out;
  for (int i = 0; i < s.count; ++i) {
    const std::size_t k = rng() % centres.size();
    Detection d;
    d.position_m = centres[k] + s.spread_mm * 1e-3 * Vector3d(u(rng), u(rng), u(rng));
    d.normal = s.tilt_deg == 0 ? normals[k] : tilt(normals[k], s.tilt_deg * kDeg * u01(rng), rng);
    if (u(rng) < 0.0) d.normal = -d.normal;
    d.width_m = 0.3 + 0.9 * u01(rng);
    d.height_m = 0.3 + 0.9 * u01(rng);
    d.timestamp_ns = i;
    out.push_back(d);
  }
  return out;
}

TrackerConfig config_of(const ClusteredSpec& s) {
  TrackerConfig c = config_of(s.lambda_mm, s.theta_deg, s.drift_um);
  c.max_sets = static_cast<std::size_t>(s.max_sets);
  return c;
}

// ---- (b) Flipping input normals changes nothing ----------------------------------------------------

RC_GTEST_PROP(TrackerProperty, flipping_any_input_normals_changes_nothing_but_the_sign_of_nu, ()) {
  const ClusteredSpec spec = *gen_clustered();
  const auto ds = make_clustered(spec);
  std::mt19937_64 rng(spec.flips);
  std::vector<bool> flipped(ds.size());
  std::vector<Detection> fs = ds;
  for (std::size_t i = 0; i < fs.size(); ++i) {
    flipped[i] = (rng() & 1u) != 0;
    if (flipped[i]) fs[i].normal = -fs[i].normal;
  }

  Tracker a = make_tracker(config_of(spec));
  Tracker b = make_tracker(config_of(spec));
  std::map<std::uint64_t, std::size_t> first_member;  // set id → input index that created it
  for (std::size_t i = 0; i < ds.size(); ++i) {
    const auto ra = a.add(ds[i]);
    const auto rb = b.add(fs[i]);
    RC_ASSERT(ra.status == rb.status);
    if (!ra.ok()) continue;  // capacity_exceeded in both
    RC_ASSERT(ra->id == rb->id);
    RC_ASSERT(ra->created == rb->created);
    RC_ASSERT(ra->confirmed_now == rb->confirmed_now);
    RC_ASSERT(ra->distance_m == rb->distance_m);
    RC_ASSERT(ra->angle_deg == rb->angle_deg);
    if (ra->created) first_member[ra->id] = i;
  }
  const auto joined_flipped = std::count(flipped.begin(), flipped.end(), true);
  RC_CLASSIFY(a.sets().size() > 1 && a.sets().size() < ds.size(), "several sets, some with several members");
  RC_CLASSIFY(a.sets().size() == static_cast<std::size_t>(spec.max_sets) && ds.size() > a.sets().size(), "max_sets reached");
  RC_CLASSIFY(joined_flipped > 0 && static_cast<std::size_t>(joined_flipped) < ds.size(), "some normals flipped");
  RC_ASSERT(a.sets().size() == b.sets().size());
  for (std::size_t i = 0; i < a.sets().size(); ++i) {
    const auto& sa = a.sets()[i];
    const auto& sb = b.sets()[i];
    RC_ASSERT(sa.id == sb.id);
    RC_ASSERT(sa.timestamps_ns == sb.timestamps_ns);
    RC_ASSERT((sa.position_m - sb.position_m).cwiseAbs().maxCoeff() <= 1e-12);
    const double sign = flipped[first_member.at(sa.id)] ? -1.0 : 1.0;
    RC_ASSERT((sa.normal - sign * sb.normal).cwiseAbs().maxCoeff() <= 1e-12);
    RC_ASSERT(std::abs(sa.width_m - sb.width_m) <= 1e-12 && std::abs(sa.height_m - sb.height_m) <= 1e-12);
    RC_ASSERT(std::abs(sa.rms_distance_m - sb.rms_distance_m) <= 1e-12);
    RC_ASSERT(std::abs(sa.rms_angle_deg - sb.rms_angle_deg) <= 1e-12);
    RC_ASSERT(sa.confirmed == sb.confirmed);
  }
}

// ---- (c) The mean is the members' arithmetic mean, inside their bounding box ----------------------

RC_GTEST_PROP(TrackerProperty, mean_position_is_the_arithmetic_mean_inside_the_members_box, ()) {
  const ClusteredSpec spec = *gen_clustered();
  const auto ds = make_clustered(spec);
  Tracker t = make_tracker(config_of(spec));
  for (const auto& d : ds) {
    const auto r = t.add(d);
    RC_ASSERT(r.ok() || r.status == detection::Status::capacity_exceeded);
  }
  const auto owner = owner_of(t);
  std::size_t members = 0;
  for (const auto& s : t.sets()) {
    Vector3d sum = Vector3d::Zero();
    Vector3d lo = Vector3d::Constant(INFINITY), hi = Vector3d::Constant(-INFINITY);
    for (const auto ts : s.timestamps_ns) {
      const Vector3d& p = ds[static_cast<std::size_t>(ts)].position_m;
      sum += p;
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    members += s.count;
    RC_ASSERT(s.count == s.timestamps_ns.size());
    const Vector3d mean = sum / static_cast<double>(s.count);
    const double scale = 1.0 + hi.cwiseAbs().maxCoeff() + lo.cwiseAbs().maxCoeff();
    RC_ASSERT((s.position_m - mean).cwiseAbs().maxCoeff() <= 1e-9);
    RC_ASSERT((s.position_m.array() >= lo.array() - 1e-12 * scale).all());
    RC_ASSERT((s.position_m.array() <= hi.array() + 1e-12 * scale).all());
    double d2 = 0.0;
    for (const auto ts : s.timestamps_ns) d2 += (ds[static_cast<std::size_t>(ts)].position_m - mean).squaredNorm();
    RC_ASSERT(std::abs(s.rms_distance_m - std::sqrt(d2 / static_cast<double>(s.count))) <= 1e-9);
    RC_ASSERT(std::abs(s.normal.norm() - 1.0) <= 1e-12);
  }
  RC_ASSERT(members == owner.size());  // every accepted detection is in exactly one set
  RC_CLASSIFY(t.index_rebuilds() > 0, "kd-tree rebuilt after drift");
  RC_CLASSIFY(std::any_of(t.sets().begin(), t.sets().end(), [](const auto& s) { return s.count >= 3; }),
              "a set with >= 3 members");
}

}  // namespace
}  // namespace manhole::property_tests
