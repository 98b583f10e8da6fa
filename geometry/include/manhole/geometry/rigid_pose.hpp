// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// The project's one rule set for a pose given as input (issue 11 §5): every entry finite, bottom row
/// exactly 0 0 0 1, rotation orthonormal within 1e-6 (Frobenius norm of RᵀR − I) with det +1. The frame
/// check (sensor::check_frame), the simulator (sensor pose, occluder box poses) and the detector apply it.

#include <manhole/geometry/pose.hpp>

#include <Eigen/Geometry>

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

}  // namespace manhole::geometry
