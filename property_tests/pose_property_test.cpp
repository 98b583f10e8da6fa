// SPDX-License-Identifier: GPL-3.0-or-later
// Properties of the pose helpers: orientation_from_normal (getOrientation), make_pose, and the
// flip-aware normal comparisons angle_mod_flip_rad / flip_into_half_space of the association step.
#include "generators.hpp"

#include <manhole/geometry/pose.hpp>

#include <gtest/gtest.h>

#include <rapidcheck/gtest.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace manhole::property_tests {
namespace {

constexpr double kCos45 = 0.70710678118654752440;

/// Nonzero vectors: uniformly distributed directions (the first column of a uniform rotation) and,
/// as often, the 342 nonzero integer vectors with components in −3..3 (axis-aligned normals, exact
/// 45° cases and exactly perpendicular pairs). Either is scaled by 10^k, |k| ≤ max_exponent.
rc::Gen<Eigen::Vector3d> gen_vector(int max_exponent = 6) {
  const auto uniform = rc::gen::map(gen_pose(), [](const PoseSpec& s) -> Eigen::Vector3d {
    return to_isometry(s).linear().col(0);
  });
  const auto lattice = rc::gen::map(rc::gen::inRange(0, 342), [](int k) -> Eigen::Vector3d {
    if (k >= 171) ++k;  // 171 = (3, 3, 3) in base 7 is the zero vector
    return Eigen::Vector3d(k / 49 - 3, (k / 7) % 7 - 3, k % 7 - 3);
  });
  return rc::gen::map(rc::gen::pair(rc::gen::oneOf(uniform, lattice), signed_in(max_exponent)),
                      [](const std::pair<Eigen::Vector3d, int>& vs) -> Eigen::Vector3d {
                        return std::pow(10.0, vs.second) * vs.first;
                      });
}

// ---- 5. orientation_from_normal: a proper frame whose x-axis is the normal ----------------------

// REQ: GEO-006
RC_GTEST_PROP(OrientationFromNormalProperty, x_axis_is_the_normal_and_frame_is_proper, ()) {
  const Eigen::Vector3d n = *gen_vector();
  RC_LOG() << "n = " << n.transpose() << "\n";
  const auto q = geometry::orientation_from_normal(n);
  RC_ASSERT(q.ok());
  RC_ASSERT(std::abs(q->norm() - 1.0) <= 1e-15 * 4);
  RC_ASSERT(q->w() >= 0.0);
  const Eigen::Matrix3d r = q->toRotationMatrix();
  RC_LOG() << "R =\n" << r << "\n";
  RC_ASSERT(rotation_error(r) <= 1e-12);
  const Eigen::Vector3d x = n.normalized();
  RC_ASSERT((r.col(0) - x).norm() <= 1e-12);
  // The two documented branches.
  if (std::abs(x.z()) <= kCos45 - 1e-12) {
    RC_ASSERT(std::abs(r(2, 1)) <= 1e-12);                              // wall-like: y horizontal
    RC_ASSERT((r.col(1) - Eigen::Vector3d::UnitZ().cross(x).normalized()).norm() <= 1e-12);
  } else if (std::abs(x.z()) > kCos45 + 1e-12) {
    RC_ASSERT((r.col(1) - x.cross(Eigen::Vector3d::UnitX()).normalized()).norm() <= 1e-12);  // deck-like
  }
  // Only the direction matters (away from the 45° switch, where rounding of n/|n| picks the branch).
  if (std::abs(std::abs(x.z()) - kCos45) > 1e-9) {
    const auto q2 = geometry::orientation_from_normal(1e3 * n);
    RC_ASSERT(q2.ok());
    RC_ASSERT((q2->coeffs() - q->coeffs()).norm() <= 1e-12);
  }
  const Eigen::Vector3d position(1.0, -2.0, 3.0);
  const auto pose = geometry::pose_from_normal(position, n);
  RC_ASSERT(pose.ok());
  RC_ASSERT(pose->translation() == position);
  RC_ASSERT((pose->linear() - r).norm() <= 1e-12);
}

// Any finite nonzero normal is valid input (pose.hpp: errors only for a non-finite or zero-length
// normal), whatever its magnitude: 10^k · n with |k| ≤ 300 is representable for the generated n
// (|n_i| ≤ 3) even where |n|² is not (it overflows above ~1e154 and underflows below ~1e-162). The frame
// must be that of the direction.
RC_GTEST_PROP(OrientationFromNormalProperty, any_finite_nonzero_magnitude_gives_the_same_frame, ()) {
  const Eigen::Vector3d n = *gen_vector(0);
  const int exponent = *signed_in(300);
  const Eigen::Vector3d scaled = std::pow(10.0, exponent) * n;
  RC_LOG() << "n = " << n.transpose() << ", scaled = " << scaled.transpose() << "\n";
  const auto q = geometry::orientation_from_normal(n);
  RC_ASSERT(q.ok());
  const auto q_scaled = geometry::orientation_from_normal(scaled);
  RC_LOG() << "status " << to_string(q_scaled.status) << ": " << q_scaled.message << "\n";
  RC_ASSERT(q_scaled.ok());
  const Eigen::Vector3d x = n.normalized();
  if (std::abs(std::abs(x.z()) - kCos45) > 1e-9) RC_ASSERT((q_scaled->coeffs() - q->coeffs()).norm() <= 1e-12);
  RC_ASSERT((q_scaled->toRotationMatrix().col(0) - x).norm() <= 1e-12);
}

// make_pose normalises any nonzero finite quaternion into a rigid transform (pose.hpp: "a zero or
// non-finite quaternion is an error"), whatever its scale: 10^k with |k| ≤ 300 keeps every
// coefficient a normal double.
RC_GTEST_PROP(MakePoseProperty, any_nonzero_quaternion_gives_a_rigid_transform, ()) {
  const Eigen::Isometry3d base = to_isometry(*gen_pose());
  const int scale_exp = *signed_in(300);
  Eigen::Quaterniond q(base.linear());
  q.coeffs() *= std::pow(10.0, scale_exp);
  RC_LOG() << "q = " << q.coeffs().transpose() << "\n";
  const auto pose = geometry::make_pose(base.translation(), q);
  RC_LOG() << "status " << to_string(pose.status) << ": " << pose.message << "\n";
  RC_ASSERT(pose.ok());
  RC_ASSERT(geometry::is_rigid(*pose, 1e-12));
  RC_ASSERT((pose->linear() - base.linear()).norm() <= 1e-12);
  RC_ASSERT(pose->translation() == base.translation());
}

// ---- 7. Flip-aware comparisons ------------------------------------------------------------------

// angle_mod_flip_rad is in [0, π/2], never changes when either normal is flipped (exactly: negation
// is exact in floating point), is symmetric, and equals min(θ, π − θ) for θ = angle_rad.
RC_GTEST_PROP(AngleModFlipProperty, flip_invariant_symmetric_and_in_range, ()) {
  const Eigen::Vector3d a = *gen_vector();
  const Eigen::Vector3d b = *gen_vector();
  RC_LOG() << "a = " << a.transpose() << ", b = " << b.transpose() << "\n";
  const double angle = geometry::angle_mod_flip_rad(a, b);
  RC_LOG() << "angle = " << angle << "\n";
  RC_ASSERT(angle >= 0.0);
  RC_ASSERT(angle <= std::numbers::pi / 2.0);
  RC_ASSERT(geometry::angle_mod_flip_rad(-a, b) == angle);
  RC_ASSERT(geometry::angle_mod_flip_rad(a, -b) == angle);
  RC_ASSERT(geometry::angle_mod_flip_rad(-a, -b) == angle);
  RC_ASSERT(geometry::angle_mod_flip_rad(b, a) == angle);
  const double full = geometry::angle_rad(a, b);
  RC_ASSERT(full >= 0.0);
  RC_ASSERT(full <= std::numbers::pi);
  RC_ASSERT(std::abs(angle - std::min(full, std::numbers::pi - full)) <= 1e-14);
}

// The angle between two lines does not depend on the lengths of the vectors spanning them, over the
// whole double range (pose.hpp: NaN only for zero or non-finite input). 10^k with |k| ≤ 300 keeps
// every component finite while |a|² overflows (k ≳ 154) or underflows (k ≲ −162).
RC_GTEST_PROP(AngleModFlipProperty, any_finite_nonzero_magnitudes_give_the_same_angle, ()) {
  const Eigen::Vector3d a = *gen_vector(0);
  const Eigen::Vector3d b = *gen_vector(0);
  const int ka = *signed_in(300), kb = *signed_in(300);
  const Eigen::Vector3d sa = std::pow(10.0, ka) * a, sb = std::pow(10.0, kb) * b;
  const double angle = geometry::angle_mod_flip_rad(a, b);
  const double scaled = geometry::angle_mod_flip_rad(sa, sb);
  RC_LOG() << "a = " << sa.transpose() << ", b = " << sb.transpose() << ": angle " << scaled << ", unscaled " << angle
           << "\n";
  RC_ASSERT(std::isfinite(scaled));
  RC_ASSERT(std::abs(scaled - angle) <= 1e-14);
}

// Accuracy where acos-based formulas fail: b is a rotated by a known θ near 0, π/2 or π (θ = base ±
// m·10^-e, e up to 12), and the result must be min(θ, π − θ) to 1e-14 rad.
RC_GTEST_PROP(AngleModFlipProperty, accurate_near_zero_right_angle_and_flip, ()) {
  const Eigen::Vector3d a = *gen_vector();
  const Eigen::Isometry3d frame = to_isometry(*gen_pose());
  const int base = *rc::gen::inRange(0, 3);
  const int mantissa = *rc::gen::inRange(0, 1001);
  const int exponent = *rc::gen::inRange(0, 13);
  const bool below = *rc::gen::arbitrary<bool>();
  double theta = base * std::numbers::pi / 2.0 + (below ? -1.0 : 1.0) * 1e-3 * mantissa * std::pow(10.0, -exponent);
  theta = std::clamp(theta, 0.0, std::numbers::pi);
  // Rotation axis perpendicular to a.
  Eigen::Vector3d axis = a.cross(frame.linear().col(0));
  if (axis.norm() < 1e-3 * a.norm()) axis = a.cross(frame.linear().col(1));
  axis.normalize();
  const Eigen::Vector3d b = Eigen::AngleAxisd(theta, axis) * a;
  const double expected = std::min(theta, std::numbers::pi - theta);
  const double got = geometry::angle_mod_flip_rad(a, b);
  RC_LOG() << "theta = " << theta << " expected " << expected << " got " << got << "\n";
  RC_ASSERT(std::abs(got - expected) <= 1e-14);
}

// flip_into_half_space returns ±normal (exactly), within ±90° of the reference; a normal already in
// that half space (including exactly perpendicular ones) is returned unchanged; flipping is idempotent.
RC_GTEST_PROP(FlipIntoHalfSpaceProperty, result_faces_the_reference, ()) {
  const Eigen::Vector3d n = *gen_vector();
  const Eigen::Vector3d ref = *gen_vector();
  RC_LOG() << "n = " << n.transpose() << ", ref = " << ref.transpose() << "\n";
  const Eigen::Vector3d out = geometry::flip_into_half_space(n, ref);
  RC_ASSERT(out.dot(ref) >= 0.0);
  RC_ASSERT(out == n || out == Eigen::Vector3d(-n));
  if (n.dot(ref) >= 0.0) RC_ASSERT(out == n);
  RC_ASSERT(geometry::flip_into_half_space(out, ref) == out);
  // Both senses of a normal land on the same side (unless it is exactly perpendicular).
  if (n.dot(ref) != 0.0) RC_ASSERT(geometry::flip_into_half_space(Eigen::Vector3d(-n), ref) == out);
}

}  // namespace
}  // namespace manhole::property_tests
