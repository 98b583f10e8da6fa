// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// The project's one rule set for a pose given as input (issue 11 §5): every entry finite, bottom row
/// exactly 0 0 0 1, rotation orthonormal within 1e-6 (Frobenius norm of RᵀR − I) with det +1. The frame
/// check (sensor::check_frame), the simulator (sensor pose, occluder box poses) and the detector apply it.
/// Also the one pose of a sensor looking at a point (`looking_at`).

#include <manhole/geometry/pose.hpp>

#include <Eigen/Geometry>

#include <cmath>
#include <string_view>

namespace manhole::geometry {

/// Tolerance on ‖RᵀR − I‖ (Frobenius) of an input pose: poses composed in double or read from text stay
/// far below.
inline constexpr double kRigidPoseTolerance = 1e-6;

/// What is wrong with a pose, the first rule it breaks in the order below.
enum class PoseProblem {
  none,          ///< A finite rigid transform.
  non_finite,    ///< An entry is NaN or infinite.
  bottom_row,    ///< The bottom row is not exactly 0 0 0 1.
  not_rotation,  ///< The linear part is not orthonormal within kRigidPoseTolerance with det +1.
};

/// The first rule `pose` breaks (PoseProblem::none when it is a finite rigid transform).
[[nodiscard]] inline PoseProblem check_rigid_pose(const Eigen::Isometry3d& pose) noexcept {
  const Eigen::Matrix4d& m = pose.matrix();
  if (!m.allFinite()) return PoseProblem::non_finite;
  if (m(3, 0) != 0.0 || m(3, 1) != 0.0 || m(3, 2) != 0.0 || m(3, 3) != 1.0) return PoseProblem::bottom_row;
  if (!is_rigid(pose, kRigidPoseTolerance)) return PoseProblem::not_rotation;
  return PoseProblem::none;
}

/// "", "has a NaN or infinite entry", "bottom row must be 0 0 0 1", "rotation is not orthonormal with det +1".
[[nodiscard]] inline std::string_view to_string(PoseProblem p) noexcept {
  switch (p) {
    case PoseProblem::none: return "";
    case PoseProblem::non_finite: return "has a NaN or infinite entry";
    case PoseProblem::bottom_row: return "bottom row must be 0 0 0 1";
    case PoseProblem::not_rotation: return "rotation is not orthonormal with det +1";
  }
  return "unknown";
}

/// The project's one heading (issue 11 §5): the yaw [rad] of `d`'s horizontal part, atan2(d.y, d.x), or
/// `fallback` when that part is shorter than `min_horizontal_m` (straight up or down, or no motion) or
/// `d` is not finite.
[[nodiscard]] inline double heading_rad(const Eigen::Vector3d& d, double fallback = 0.0,
                                        double min_horizontal_m = 1e-6) noexcept {
  if (!d.allFinite()) return fallback;
  return std::hypot(d.x(), d.y()) > min_horizontal_m ? std::atan2(d.y(), d.x()) : fallback;
}

/// How `looking_at` orients the sensor's x axis.
enum class LookPitch {
  toward_target,  ///< Yawed and pitched: x points exactly at the target (a hand-held or gimballed sensor).
  level,          ///< Yawed only: x is the horizontal direction towards the target, z is world up (as
                  ///< mounted on the robot, which flies level).
};

/// The project's one "sensor at `position` looking at `target`" pose (issue 11 §5): translation
/// `position`, no roll, x towards `target` (or towards its horizontal direction with LookPitch::level),
/// y horizontal (to the left of x), z as close to world up (+z) as x allows; with toward_target the
/// rotation is Rz(yaw) Ry(pitch), yaw = atan2(dy, dx), pitch = atan2(−dz, √(dx² + dy²)).
/// Fallbacks, never NaN: when `target` is straight above or below `position` (no horizontal offset) the
/// yaw is 0, so y is world +y (with toward_target x is then ±z and z is ∓ world x); when `target`
/// equals `position`, or either has a NaN or infinite coordinate, the rotation is the identity.
[[nodiscard]] inline Eigen::Isometry3d looking_at(const Eigen::Vector3d& position, const Eigen::Vector3d& target,
                                                  LookPitch pitch = LookPitch::toward_target) noexcept {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = position;
  const Eigen::Vector3d d = target - position;
  if (!d.allFinite()) return pose;
  const double horizontal = std::hypot(d.x(), d.y());
  // Explicit test rather than atan2(0, 0): a −0 coordinate difference would give a yaw of −π.
  const double yaw = horizontal > 0.0 ? std::atan2(d.y(), d.x()) : 0.0;
  const double pitch_rad =
      pitch == LookPitch::toward_target && (horizontal > 0.0 || d.z() != 0.0) ? std::atan2(-d.z(), horizontal) : 0.0;
  pose.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch_rad, Eigen::Vector3d::UnitY()))
                      .toRotationMatrix();
  return pose;
}

}  // namespace manhole::geometry
