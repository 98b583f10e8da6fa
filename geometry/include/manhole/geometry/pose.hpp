// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// Poses and normals: `Eigen::Isometry3d` helpers, the deterministic orientation of a plane normal
/// (Algorithm 1, `getOrientation`), and the flip-aware normal comparisons of the association step.

#include <manhole/geometry/export.hpp>
#include <manhole/geometry/status.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace manhole::geometry {

/// Rigid transform from a translation [m] and a rotation (normalised here; a zero or non-finite
/// quaternion is an error, not NaN output).
[[nodiscard]] MANHOLE_GEOMETRY_EXPORT Result<Eigen::Isometry3d> make_pose(const Eigen::Vector3d& translation_m,
                                                  const Eigen::Quaterniond& rotation);

/// Rigid transform from a translation [m] and a rotation matrix; the matrix must be orthonormal with
/// det = +1 within `tolerance` (Frobenius norm of RᵀR − I).
[[nodiscard]] MANHOLE_GEOMETRY_EXPORT Result<Eigen::Isometry3d> make_pose(const Eigen::Vector3d& translation_m,
                                                  const Eigen::Matrix3d& rotation, double tolerance = 1e-9);

/// True when the linear part of `pose` is a rotation (orthonormal, det +1) within `tolerance`.
[[nodiscard]] MANHOLE_GEOMETRY_EXPORT bool is_rigid(const Eigen::Isometry3d& pose, double tolerance = 1e-9) noexcept;

/// Rotates a direction (no translation) into the frame `pose` maps to.
[[nodiscard]] inline Eigen::Vector3d transform_direction(const Eigen::Isometry3d& pose, const Eigen::Vector3d& d) {
  return pose.linear() * d;
}

/// Right-handed frame whose x-axis is `normal` (the convention of getOrientation, documented in
/// docs/degeneracy.md):
///  - wall-like normals (|n_z| ≤ cos 45°): y = normalise(ẑ × n), horizontal; z = x × y points up-ish;
///  - deck-like normals (|n_z| > cos 45°): y = normalise(n × x̂); z = x × y.
/// Both branches are well conditioned (the cross product has norm ≥ sin 45°), the same normal always
/// gives the same quaternion, and the quaternion has w ≥ 0 (the sign is canonical).
/// Errors: non_finite_input, invalid_argument for a zero-length normal.
[[nodiscard]] MANHOLE_GEOMETRY_EXPORT Result<Eigen::Quaterniond> orientation_from_normal(const Eigen::Vector3d& normal);

/// Pose whose translation is `position_m` and whose rotation is orientation_from_normal(normal).
[[nodiscard]] MANHOLE_GEOMETRY_EXPORT Result<Eigen::Isometry3d> pose_from_normal(const Eigen::Vector3d& position_m,
                                                         const Eigen::Vector3d& normal);

/// Angle between the lines spanned by two normals, ignoring the 180° flip, in [0, π/2] [rad].
/// Uses atan2(|a×b|, |a·b|), accurate near 0 and π/2. Zero or non-finite input gives NaN; callers on
/// per-frame paths check with `std::isfinite`.
[[nodiscard]] MANHOLE_GEOMETRY_EXPORT double angle_mod_flip_rad(const Eigen::Vector3d& a, const Eigen::Vector3d& b) noexcept;

/// Angle between two directions, in [0, π] [rad] (atan2 form). NaN for zero or non-finite input.
[[nodiscard]] MANHOLE_GEOMETRY_EXPORT double angle_rad(const Eigen::Vector3d& a, const Eigen::Vector3d& b) noexcept;

/// `normal` or `-normal`, whichever lies within ±90° of `reference` (n·ref ≥ 0; a perpendicular normal
/// is returned unchanged). The paper's association step flips each new detection this way.
[[nodiscard]] MANHOLE_GEOMETRY_EXPORT Eigen::Vector3d flip_into_half_space(const Eigen::Vector3d& normal,
                                                   const Eigen::Vector3d& reference) noexcept;

}  // namespace manhole::geometry
