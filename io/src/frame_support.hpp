// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Frame checks shared by the writers, and the text form of poses in PCD headers (not installed).

#include <manhole/io/status.hpp>
#include <manhole/sensor/frame.hpp>

#include <Eigen/Geometry>

#include <array>
#include <optional>
#include <string>

namespace manhole::io::detail {

/// Empty when rows and cols are > 0 and range_m, xyz and valid have rows * cols entries; else says which not.
std::string check_frame_arrays(const sensor::Frame& frame);
/// Empty when the pose is finite, its bottom row 0 0 0 1 and its rotation orthonormal with det +1 (1e-6).
std::string check_pose(const Eigen::Isometry3d& pose);

/// VIEWPOINT values of a pose: tx ty tz qw qx qy qz, the quaternion normalised with qw >= 0.
std::array<double, 7> viewpoint_of(const Eigen::Isometry3d& pose);
/// viewpoint_of as header text, shortest round-trip decimals.
std::string viewpoint_text(const Eigen::Isometry3d& pose);
/// The 3 x 4 upper part of the pose matrix, row-major, shortest round-trip decimals.
std::string pose_matrix_text(const Eigen::Isometry3d& pose);

/// Pose of VIEWPOINT values (finite): invalid_value unless |‖q‖ − 1| ≤ 1e-3; q is then normalised.
Result<Eigen::Isometry3d> pose_from_viewpoint(const std::array<double, 7>& viewpoint);
/// The pose of a `# manhole pose` matrix when it is rigid and `viewpoint` is what viewpoint_of gives for
/// it (to 1e-12, either sign of q), i.e. VIEWPOINT was written from this matrix; nullopt otherwise.
std::optional<Eigen::Isometry3d> pose_from_matrix_comment(const std::array<double, 12>& matrix,
                                                          const std::array<double, 7>& viewpoint);

}  // namespace manhole::io::detail
