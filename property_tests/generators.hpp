// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// Generators and brute-force helpers shared by the geometry property suites.
///
/// What RapidCheck generates are small integer *specifications* (sizes in mm, amplitudes in µm, a
/// per-point seed), not the points themselves: integers shrink towards a readable minimum (3 points,
/// no noise, identity-like pose) and a failing case prints as one line that rebuilds the exact same
/// point set. The per-point randomness comes from std::mt19937_64 seeded by the spec, so a printed
/// counterexample is reproducible on any libstdc++ build.

#include <manhole/geometry/points.hpp>

#include <rapidcheck.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <ostream>
#include <random>
#include <vector>

namespace manhole::property_tests {

using geometry::Points3;
using geometry::PointSpan;

/// An integer in [-max_abs, max_abs] that shrinks towards 0 (and is small at small RapidCheck sizes):
/// k = 0, 1, 2, 3, ... maps to 0, -1, 1, -2, ... (zig-zag order).
inline rc::Gen<int> signed_in(int max_abs) {
  return rc::gen::map(rc::gen::inRange(0, 2 * max_abs + 1), [](int k) { return (k % 2 == 0) ? k / 2 : -(k + 1) / 2; });
}

// ---- Near-planar rims ---------------------------------------------------------------------------

/// A manhole rim in its own frame: points on the superellipse |x/a|^p + |y/b|^p = 1 in z = 0
/// (p = 2 is an ellipse, p = 12 a rectangle with slightly rounded corners), some pulled inside the
/// rim (returns on the plate), with in-plane jitter and out-of-plane noise.
///
/// Well-conditioned by construction: points 0..2 sit on the rim 120° apart in the curve parameter,
/// so even a 3-point set is a fat triangle (no near-collinear input unless a property asks for one),
/// and the noise (≤ 5 mm) is far below the smallest in-plane size (300 mm), so the TLS normal is
/// well separated from the in-plane eigenvectors.
struct RimSpec {
  int count = 3;             ///< Number of points, 3..300.
  int width_mm = 600;        ///< Full width 2a along local x [mm], 300..3000.
  int height_mm = 600;       ///< Full height 2b along local y [mm], 300..3000.
  int squareness = 2;        ///< Superellipse exponent p, 2..12.
  int interior_percent = 0;  ///< Chance that a point (index ≥ 3) is pulled inside the rim [%].
  int jitter_um = 0;         ///< In-plane jitter amplitude [µm], ≤ 10 mm.
  int noise_um = 0;          ///< Out-of-plane noise amplitude [µm], ≤ 5 mm.
  std::uint32_t seed = 0;    ///< Seed of the per-point randomness.
};

inline void showValue(const RimSpec& s, std::ostream& os) {
  os << "RimSpec{count=" << s.count << ", width_mm=" << s.width_mm << ", height_mm=" << s.height_mm
     << ", squareness=" << s.squareness << ", interior_percent=" << s.interior_percent << ", jitter_um=" << s.jitter_um
     << ", noise_um=" << s.noise_um << ", seed=" << s.seed << "}";
}

inline rc::Gen<RimSpec> gen_rim(int min_count = 3, int max_count = 300) {
  return rc::gen::build<RimSpec>(
      rc::gen::set(&RimSpec::count, rc::gen::inRange(min_count, max_count + 1)),
      rc::gen::set(&RimSpec::width_mm, rc::gen::inRange(300, 3001)),
      rc::gen::set(&RimSpec::height_mm, rc::gen::inRange(300, 3001)),
      rc::gen::set(&RimSpec::squareness, rc::gen::inRange(2, 13)),
      rc::gen::set(&RimSpec::interior_percent, rc::gen::inRange(0, 51)),
      rc::gen::set(&RimSpec::jitter_um, rc::gen::inRange(0, 10001)),
      rc::gen::set(&RimSpec::noise_um, rc::gen::inRange(0, 5001)),
      rc::gen::set(&RimSpec::seed, rc::gen::arbitrary<std::uint32_t>()));
}

/// The points of `spec`, in the rim's own frame (plane z ≈ 0, centred near the origin) [m].
inline Points3 make_rim_points(const RimSpec& spec) {
  std::mt19937_64 rng(spec.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::uniform_real_distribution<double> sym(-1.0, 1.0);
  const double a = 0.5e-3 * spec.width_mm, b = 0.5e-3 * spec.height_mm;
  const double e = 2.0 / spec.squareness;
  const double jitter = 1e-6 * spec.jitter_um, noise = 1e-6 * spec.noise_um;
  const double t0 = 2.0 * std::numbers::pi * unit(rng);
  Points3 pts;
  pts.reserve(static_cast<std::size_t>(spec.count));
  for (int i = 0; i < spec.count; ++i) {
    const double t = i < 3 ? t0 + 2.0 * std::numbers::pi * i / 3.0 : 2.0 * std::numbers::pi * unit(rng);
    const double c = std::cos(t), s = std::sin(t);
    double x = a * std::copysign(std::pow(std::abs(c), e), c);
    double y = b * std::copysign(std::pow(std::abs(s), e), s);
    if (i >= 3 && 100.0 * unit(rng) < spec.interior_percent) {
      const double shrink = unit(rng);
      x *= shrink;
      y *= shrink;
    }
    x += jitter * sym(rng);
    y += jitter * sym(rng);
    pts.emplace_back(x, y, noise * sym(rng));
  }
  return pts;
}

// ---- Rigid transforms ---------------------------------------------------------------------------

/// A rigid transform: a uniformly distributed unit quaternion (Shoemake's method from three uniform
/// numbers u1..u3 = k / 10⁶) and a translation of up to 100 m along each axis [mm].
struct PoseSpec {
  int u1 = 0, u2 = 0, u3 = 0;        ///< Uniform numbers ×10⁶, 0..10⁶.
  int tx_mm = 0, ty_mm = 0, tz_mm = 0;  ///< Translation [mm], |t_i| ≤ 100 m.
};

inline void showValue(const PoseSpec& s, std::ostream& os) {
  os << "PoseSpec{u=(" << s.u1 << ", " << s.u2 << ", " << s.u3 << "), t_mm=(" << s.tx_mm << ", " << s.ty_mm << ", "
     << s.tz_mm << ")}";
}

inline rc::Gen<PoseSpec> gen_pose() {
  return rc::gen::build<PoseSpec>(
      rc::gen::set(&PoseSpec::u1, rc::gen::inRange(0, 1000001)), rc::gen::set(&PoseSpec::u2, rc::gen::inRange(0, 1000001)),
      rc::gen::set(&PoseSpec::u3, rc::gen::inRange(0, 1000001)), rc::gen::set(&PoseSpec::tx_mm, signed_in(100000)),
      rc::gen::set(&PoseSpec::ty_mm, signed_in(100000)), rc::gen::set(&PoseSpec::tz_mm, signed_in(100000)));
}

inline Eigen::Isometry3d to_isometry(const PoseSpec& s) {
  const double u1 = 1e-6 * s.u1, u2 = 1e-6 * s.u2, u3 = 1e-6 * s.u3;
  const double two_pi = 2.0 * std::numbers::pi;
  // Shoemake (1992): (x, y, z, w) uniformly distributed on S³.
  const Eigen::Quaterniond q(std::sqrt(u1) * std::cos(two_pi * u3), std::sqrt(1.0 - u1) * std::sin(two_pi * u2),
                             std::sqrt(1.0 - u1) * std::cos(two_pi * u2), std::sqrt(u1) * std::sin(two_pi * u3));
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = q.normalized().toRotationMatrix();
  pose.translation() = 1e-3 * Eigen::Vector3d(s.tx_mm, s.ty_mm, s.tz_mm);
  return pose;
}

inline Points3 transformed(const Eigen::Isometry3d& pose, PointSpan points) {
  Points3 out;
  out.reserve(points.size());
  for (const auto& p : points) out.push_back(pose * p);
  return out;
}

// ---- Scenes: a rim placed somewhere in the world, seen from a viewpoint off its plane -------------

/// A rim, where it is (base pose) and the viewpoint that orients its normal. The viewpoint is
/// 0.5..20 m off the rim plane, so the normal's orientation is decided by the viewpoint, never by the
/// on-plane fallback rule (which is not rotation-equivariant).
struct SceneSpec {
  RimSpec rim;
  PoseSpec base;
  int view_x_mm = 0, view_y_mm = 0;  ///< Viewpoint in the rim frame, in-plane part [mm].
  int view_z_mm = 1000;              ///< Viewpoint height over the rim plane [mm], |z| in 500..20000.
};

inline void showValue(const SceneSpec& s, std::ostream& os) {
  os << "SceneSpec{";
  showValue(s.rim, os);
  os << ", base=";
  showValue(s.base, os);
  os << ", view_mm=(" << s.view_x_mm << ", " << s.view_y_mm << ", " << s.view_z_mm << ")}";
}

inline rc::Gen<SceneSpec> gen_scene(int min_count = 3, int max_count = 300) {
  return rc::gen::build<SceneSpec>(
      rc::gen::set(&SceneSpec::rim, gen_rim(min_count, max_count)), rc::gen::set(&SceneSpec::base, gen_pose()),
      rc::gen::set(&SceneSpec::view_x_mm, signed_in(3000)), rc::gen::set(&SceneSpec::view_y_mm, signed_in(3000)),
      rc::gen::set(&SceneSpec::view_z_mm,
                   rc::gen::map(rc::gen::pair(rc::gen::inRange(500, 20001), rc::gen::arbitrary<bool>()),
                                [](const std::pair<int, bool>& zs) { return zs.second ? -zs.first : zs.first; })));
}

struct Scene {
  Points3 points;                                   ///< World points [m].
  Eigen::Vector3d viewpoint = Eigen::Vector3d::Zero();  ///< World viewpoint [m].
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();  ///< Rim frame → world.
};

inline Scene make_scene(const SceneSpec& spec) {
  Scene s;
  s.base = to_isometry(spec.base);
  s.points = transformed(s.base, make_rim_points(spec.rim));
  s.viewpoint = s.base * (1e-3 * Eigen::Vector3d(spec.view_x_mm, spec.view_y_mm, spec.view_z_mm));
  return s;
}

// ---- Brute-force helpers -------------------------------------------------------------------------

/// Largest distance between two points of the set, bounded from above by the bounding-box diagonal
/// (all tolerances below are relative to this "set size") [m].
inline double set_size_m(PointSpan points) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (const auto& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return (hi - lo).norm();
}

/// Largest |coordinate| of the set [m].
inline double max_abs_coordinate_m(PointSpan points) {
  double m = 0.0;
  for (const auto& p : points) m = std::max(m, p.cwiseAbs().maxCoeff());
  return m;
}

/// True when a and b are parallel unit vectors, same or opposite sense, within `tol` (|a ∓ b|).
inline bool same_axis_up_to_sign(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double tol) {
  return std::min((a - b).norm(), (a + b).norm()) <= tol;
}

/// Deviation of a matrix from a rotation: max(‖RᵀR − I‖_F, |det R − 1|).
inline double rotation_error(const Eigen::Matrix3d& r) {
  return std::max((r.transpose() * r - Eigen::Matrix3d::Identity()).norm(), std::abs(r.determinant() - 1.0));
}

/// Distance from p to the segment [a, b] (a point when a == b), plain Eigen [m].
inline double point_segment_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d d = b - a;
  const double len2 = d.squaredNorm();
  if (len2 == 0.0) return (p - a).norm();
  const double t = std::clamp((p - a).dot(d) / len2, 0.0, 1.0);
  return (p - (a + t * d)).norm();
}

/// Distance from p to the polyline `path` (vertices in order; one vertex is a point) [m].
inline double point_path_distance(const Eigen::Vector3d& p, PointSpan path) {
  double best = (p - path.front()).norm();
  for (std::size_t i = 0; i + 1 < path.size(); ++i) best = std::min(best, point_segment_distance(p, path[i], path[i + 1]));
  return best;
}

}  // namespace manhole::property_tests
