// SPDX-License-Identifier: GPL-3.0-or-later
// Properties of the corridor clearance (path_clearance, sphere_sweep_clear) against a brute-force
// point–segment distance computed here with plain Eigen.
#include "generators.hpp"

#include <manhole/geometry/clearance.hpp>

#include <gtest/gtest.h>

#include <rapidcheck/gtest.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace manhole::property_tests {
namespace {

/// A polyline of 1..8 vertices and 1..100 points in a 4 m cube, posed anywhere (|t| ≤ 100 m per axis).
/// Each path vertex repeats the previous one with probability repeat_percent (repeated vertices are
/// allowed); each point copies an earlier one with probability duplicate_percent (to exercise the
/// tie rule); near_percent of the points are put within 10 cm of the path (small distances, points on
/// the path).
struct CorridorSpec {
  int vertices = 1;
  int points = 1;
  int repeat_percent = 0;
  int duplicate_percent = 0;
  int near_percent = 0;
  std::uint32_t seed = 0;
  PoseSpec pose;
};

void showValue(const CorridorSpec& s, std::ostream& os) {
  os << "CorridorSpec{vertices=" << s.vertices << ", points=" << s.points << ", repeat_percent=" << s.repeat_percent
     << ", duplicate_percent=" << s.duplicate_percent << ", near_percent=" << s.near_percent << ", seed=" << s.seed
     << ", pose=";
  showValue(s.pose, os);
  os << "}";
}

rc::Gen<CorridorSpec> gen_corridor() {
  return rc::gen::build<CorridorSpec>(
      rc::gen::set(&CorridorSpec::vertices, rc::gen::inRange(1, 9)),
      rc::gen::set(&CorridorSpec::points, rc::gen::inRange(1, 101)),
      rc::gen::set(&CorridorSpec::repeat_percent, rc::gen::inRange(0, 41)),
      rc::gen::set(&CorridorSpec::duplicate_percent, rc::gen::inRange(0, 41)),
      rc::gen::set(&CorridorSpec::near_percent, rc::gen::inRange(0, 51)),
      rc::gen::set(&CorridorSpec::seed, rc::gen::arbitrary<std::uint32_t>()),
      rc::gen::set(&CorridorSpec::pose, gen_pose()));
}

struct Corridor {
  Points3 path;
  Points3 points;
};

Corridor make_corridor(const CorridorSpec& spec) {
  std::mt19937_64 rng(spec.seed);
  std::uniform_real_distribution<double> cube(-2.0, 2.0), unit(0.0, 1.0), near(-0.1, 0.1);
  const Eigen::Isometry3d pose = to_isometry(spec.pose);
  Corridor c;
  for (int i = 0; i < spec.vertices; ++i) {
    if (i > 0 && 100.0 * unit(rng) < spec.repeat_percent) {
      c.path.push_back(c.path.back());
    } else {
      c.path.push_back(pose * Eigen::Vector3d(cube(rng), cube(rng), cube(rng)));
    }
  }
  std::uniform_int_distribution<std::size_t> pick_vertex(0, c.path.size() - 1);
  for (int j = 0; j < spec.points; ++j) {
    if (j > 0 && 100.0 * unit(rng) < spec.duplicate_percent) {
      std::uniform_int_distribution<std::size_t> earlier(0, c.points.size() - 1);
      c.points.push_back(c.points[earlier(rng)]);
    } else if (100.0 * unit(rng) < spec.near_percent) {
      const std::size_t i = pick_vertex(rng);
      const Eigen::Vector3d& a = c.path[i];
      const Eigen::Vector3d& b = c.path[std::min(i + 1, c.path.size() - 1)];
      c.points.push_back(a + unit(rng) * (b - a) + Eigen::Vector3d(near(rng), near(rng), near(rng)));
    } else {
      c.points.push_back(pose * Eigen::Vector3d(cube(rng), cube(rng), cube(rng)));
    }
  }
  return c;
}

// Absolute tolerance of distances: the library's distance is exact then rounded once; the brute force
// loses ≤ ~10 ε·R (R = coordinate magnitude ≤ ~110 m, set size ≤ ~7 m), i.e. ~2.5e-13 m. 1e-11·(1 + R).
double distance_tol(const Corridor& c) {
  return 1e-11 * (1.0 + std::max(max_abs_coordinate_m(c.path), max_abs_coordinate_m(c.points)));
}

// ---- 6. path_clearance = brute force, and its witnesses are consistent --------------------------

// REQ: GEO-007
RC_GTEST_PROP(PathClearanceProperty, equals_brute_force_with_consistent_witnesses, ()) {
  const Corridor c = make_corridor(*gen_corridor());
  const auto r = geometry::path_clearance(c.path, c.points);
  RC_ASSERT(r.ok());
  const double tol = distance_tol(c);
  const std::size_t segments = c.path.size() > 1 ? c.path.size() - 1 : 0;

  double brute = std::numeric_limits<double>::infinity();
  for (const auto& p : c.points) brute = std::min(brute, point_path_distance(p, c.path));
  RC_LOG() << "distance " << r->distance_m << " brute force " << brute << " point " << r->point_index << " segment "
           << r->segment_index << "\n";
  RC_ASSERT(std::abs(r->distance_m - brute) <= tol);

  // Witnesses: the reported point is that input point, the path point is on the reported segment,
  // and the two are distance_m apart.
  RC_ASSERT(r->point_index < c.points.size());
  RC_ASSERT(r->segment_index < std::max<std::size_t>(segments, 1));
  RC_ASSERT(r->closest_point == c.points[r->point_index]);
  const Eigen::Vector3d& a = c.path[r->segment_index];
  const Eigen::Vector3d& b = segments == 0 ? c.path.front() : c.path[r->segment_index + 1];
  RC_ASSERT(point_segment_distance(r->path_point, a, b) <= tol);
  RC_ASSERT(std::abs((r->closest_point - r->path_point).norm() - r->distance_m) <= tol);
  RC_ASSERT(std::abs(point_segment_distance(r->closest_point, a, b) - r->distance_m) <= tol);

  // Ties go to the lowest point index (an identical earlier point ties exactly) and then to the
  // lowest segment index (a witness at the shared vertex of segments i−1 and i ties exactly).
  for (std::size_t j = 0; j < r->point_index; ++j) RC_ASSERT(c.points[j] != c.points[r->point_index]);
  if (r->segment_index > 0) RC_ASSERT(r->path_point != c.path[r->segment_index]);
}

// The result does not depend on the direction the path is travelled, nor on the order of the points.
RC_GTEST_PROP(PathClearanceProperty, invariant_under_reversal_and_point_permutation, ()) {
  const Corridor c = make_corridor(*gen_corridor());
  const auto shuffle_seed = *rc::gen::arbitrary<std::uint32_t>();
  const auto r = geometry::path_clearance(c.path, c.points);
  RC_ASSERT(r.ok());
  Points3 reversed(c.path.rbegin(), c.path.rend());
  Points3 shuffled = c.points;
  std::mt19937 rng(shuffle_seed);
  std::shuffle(shuffled.begin(), shuffled.end(), rng);
  const auto r2 = geometry::path_clearance(reversed, shuffled);
  RC_ASSERT(r2.ok());
  RC_LOG() << "distance " << r->distance_m << " reversed+shuffled " << r2->distance_m << "\n";
  RC_ASSERT(std::abs(r->distance_m - r2->distance_m) <= distance_tol(c));
}

// sphere_sweep_clear: slack = distance − radius − margin, clear ⇔ slack ≥ 0, and `clear` agrees with
// the brute-force distance whenever that is not within rounding of the boundary.
RC_GTEST_PROP(SphereSweepProperty, clear_agrees_with_brute_force, ()) {
  const Corridor c = make_corridor(*gen_corridor());
  const int radius_mm = *rc::gen::inRange(0, 3001);
  const int margin_mm = *rc::gen::inRange(0, 501);
  const double radius = 1e-3 * radius_mm, margin = 1e-3 * margin_mm;
  const auto sweep = geometry::sphere_sweep_clear(c.path, c.points, radius, margin);
  RC_ASSERT(sweep.ok());
  const auto clearance = geometry::path_clearance(c.path, c.points);
  RC_ASSERT(clearance.ok());
  RC_ASSERT(sweep->clearance.distance_m == clearance->distance_m);
  RC_ASSERT(sweep->slack_m == clearance->distance_m - radius - margin);
  RC_ASSERT(sweep->clear == (sweep->slack_m >= 0.0));

  double brute = std::numeric_limits<double>::infinity();
  for (const auto& p : c.points) brute = std::min(brute, point_path_distance(p, c.path));
  const double brute_slack = brute - radius - margin;
  RC_LOG() << "slack " << sweep->slack_m << " brute-force slack " << brute_slack << "\n";
  if (std::abs(brute_slack) > distance_tol(c)) RC_ASSERT(sweep->clear == (brute_slack >= 0.0));
  // Brute force: no point is inside the swept sphere grown by the margin iff clear.
  if (std::abs(brute_slack) > distance_tol(c)) {
    bool any_inside = false;
    for (const auto& p : c.points) any_inside = any_inside || point_path_distance(p, c.path) < radius + margin;
    RC_ASSERT(sweep->clear == !any_inside);
  }
}

}  // namespace
}  // namespace manhole::property_tests
