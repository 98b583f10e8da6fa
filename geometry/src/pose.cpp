// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/geometry/pose.hpp>

#include "internal.hpp"

#include <cmath>
#include <limits>

namespace manhole::geometry {

namespace {
constexpr double kCos45 = 0.70710678118654752440;

// Unit vector of a finite vector of any magnitude (dividing by the largest |component| first keeps the
// norm from overflowing above ~1e154 or underflowing below ~1e-154). Zero vector in, zero vector out.
Eigen::Vector3d unit(const Eigen::Vector3d& v) {
  const double m = v.cwiseAbs().maxCoeff();
  if (!(m > 0.0)) return Eigen::Vector3d::Zero();
  const Eigen::Vector3d s = v / m;
  return s / s.norm();
}
}

Result<Eigen::Isometry3d> make_pose(const Eigen::Vector3d& translation_m, const Eigen::Quaterniond& rotation) {
  using R = Result<Eigen::Isometry3d>;
  if (!translation_m.allFinite() || !rotation.coeffs().allFinite()) {
    return R::failure(Status::non_finite_input, "pose: translation or quaternion has a NaN or infinite component");
  }
  const double m = rotation.coeffs().cwiseAbs().maxCoeff();
  if (!(m > 0.0)) return R::failure(Status::invalid_argument, "pose: quaternion has zero length");
  const Eigen::Vector4d scaled = rotation.coeffs() / m;  // no overflow or underflow in the norm
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::Quaterniond(scaled / scaled.norm()).toRotationMatrix();
  pose.translation() = translation_m;
  return R::success(pose);
}

Result<Eigen::Isometry3d> make_pose(const Eigen::Vector3d& translation_m, const Eigen::Matrix3d& rotation, double tolerance) {
  using R = Result<Eigen::Isometry3d>;
  if (!translation_m.allFinite() || !rotation.allFinite()) {
    return R::failure(Status::non_finite_input, "pose: translation or rotation has a NaN or infinite entry");
  }
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = rotation;
  pose.translation() = translation_m;
  if (!is_rigid(pose, tolerance)) {
    return R::failure(Status::invalid_argument, "pose: rotation matrix is not orthonormal with det +1");
  }
  return R::success(pose);
}

bool is_rigid(const Eigen::Isometry3d& pose, double tolerance) noexcept {
  const Eigen::Matrix3d r = pose.linear();
  if (!r.allFinite() || !pose.translation().allFinite()) return false;
  return (r.transpose() * r - Eigen::Matrix3d::Identity()).norm() <= tolerance && r.determinant() > 0.0;
}

Result<Eigen::Quaterniond> orientation_from_normal(const Eigen::Vector3d& normal) {
  using R = Result<Eigen::Quaterniond>;
  if (!normal.allFinite()) return R::failure(Status::non_finite_input, "orientation: normal has a NaN or infinite component");
  const Eigen::Vector3d x = unit(normal);
  if (x.isZero(0.0)) return R::failure(Status::invalid_argument, "orientation: normal has zero length");
  Eigen::Vector3d y;
  if (std::abs(x.z()) <= kCos45) {
    y = Eigen::Vector3d::UnitZ().cross(x).normalized();  // wall-like: y horizontal
  } else {
    y = x.cross(Eigen::Vector3d::UnitX()).normalized();  // deck-like
  }
  const Eigen::Vector3d z = x.cross(y);
  Eigen::Matrix3d m;
  m.col(0) = x;
  m.col(1) = y;
  m.col(2) = z;
  Eigen::Quaterniond q(m);
  q.normalize();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  return R::success(q);
}

Result<Eigen::Isometry3d> pose_from_normal(const Eigen::Vector3d& position_m, const Eigen::Vector3d& normal) {
  auto q = orientation_from_normal(normal);
  if (!q) return Result<Eigen::Isometry3d>::failure(q.status, q.message);
  return make_pose(position_m, *q);
}

double angle_rad(const Eigen::Vector3d& a, const Eigen::Vector3d& b) noexcept {
  if (!a.allFinite() || !b.allFinite() || a.isZero(0.0) || b.isZero(0.0)) return std::numeric_limits<double>::quiet_NaN();
  const Eigen::Vector3d ua = unit(a), ub = unit(b);
  return std::atan2(ua.cross(ub).norm(), ua.dot(ub));
}

double angle_mod_flip_rad(const Eigen::Vector3d& a, const Eigen::Vector3d& b) noexcept {
  if (!a.allFinite() || !b.allFinite() || a.isZero(0.0) || b.isZero(0.0)) return std::numeric_limits<double>::quiet_NaN();
  const Eigen::Vector3d ua = unit(a), ub = unit(b);
  return std::atan2(ua.cross(ub).norm(), std::abs(ua.dot(ub)));
}

Eigen::Vector3d flip_into_half_space(const Eigen::Vector3d& normal, const Eigen::Vector3d& reference) noexcept {
  return normal.dot(reference) < 0.0 ? Eigen::Vector3d(-normal) : normal;
}

namespace internal {

// Makes `axis1` point along +y of orientation_from_normal(axis0) (or +z when perpendicular to y),
// then completes a right-handed frame.
Eigen::Matrix3d canonical_frame(const Eigen::Vector3d& axis0, Eigen::Vector3d axis1) {
  Eigen::Matrix3d ref = Eigen::Matrix3d::Identity();
  if (auto q = orientation_from_normal(axis0)) ref = q->toRotationMatrix();
  const double dy = axis1.dot(ref.col(1));
  const double dz = axis1.dot(ref.col(2));
  if (dy < -1e-12 || (std::abs(dy) <= 1e-12 && dz < 0.0)) axis1 = -axis1;
  Eigen::Matrix3d r;
  r.col(0) = axis0.normalized();
  r.col(1) = axis1.normalized();
  r.col(2) = r.col(0).cross(r.col(1));
  return r;
}


}  // namespace internal

}  // namespace manhole::geometry
