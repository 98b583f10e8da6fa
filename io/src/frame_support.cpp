// SPDX-License-Identifier: GPL-3.0-or-later
#include "frame_support.hpp"

#include "detail.hpp"

#include <manhole/geometry/pose.hpp>

#include <algorithm>
#include <cmath>

namespace manhole::io::detail {

std::string check_frame_arrays(const sensor::Frame& frame) {
  if (frame.rows <= 0 || frame.cols <= 0) {
    return "frame size " + std::to_string(frame.rows) + " x " + std::to_string(frame.cols) + ": must be > 0";
  }
  const std::size_t n = frame.size();
  const auto differs = [&](const char* name, std::size_t got) -> std::string {
    if (got == n) return {};
    return std::string("frame ") + name + " has " + std::to_string(got) + " entries for " + std::to_string(frame.rows) +
           " x " + std::to_string(frame.cols) + " pixels";
  };
  for (auto why : {differs("range_m", frame.range_m.size()), differs("xyz", frame.xyz.size()),
                   differs("valid", frame.valid.size())}) {
    if (!why.empty()) return why;
  }
  return {};
}

std::string check_pose(const Eigen::Isometry3d& pose) {
  const Eigen::Matrix4d& m = pose.matrix();
  if (!m.allFinite()) return "frame pose has a NaN or infinite entry";
  if (m(3, 0) != 0.0 || m(3, 1) != 0.0 || m(3, 2) != 0.0 || m(3, 3) != 1.0) return "frame pose: bottom row is not 0 0 0 1";
  if (!geometry::is_rigid(pose, 1e-6)) return "frame pose: rotation is not orthonormal with det +1";
  return {};
}

std::array<double, 7> viewpoint_of(const Eigen::Isometry3d& pose) {
  Eigen::Quaterniond q(pose.linear());
  q.normalize();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  const Eigen::Vector3d t = pose.translation();
  return {t.x(), t.y(), t.z(), q.w(), q.x(), q.y(), q.z()};
}

std::string viewpoint_text(const Eigen::Isometry3d& pose) {
  std::string out;
  for (const double v : viewpoint_of(pose)) {
    if (!out.empty()) out += ' ';
    append_number(out, v);
  }
  return out;
}

std::string pose_matrix_text(const Eigen::Isometry3d& pose) {
  std::string out;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) {
      if (!out.empty()) out += ' ';
      append_number(out, pose.matrix()(r, c));
    }
  }
  return out;
}

Result<Eigen::Isometry3d> pose_from_viewpoint(const std::array<double, 7>& vp) {
  const Eigen::Quaterniond q(vp[3], vp[4], vp[5], vp[6]);
  const double norm = q.norm();
  if (!(std::abs(norm - 1.0) <= 1e-3)) {
    return fail<Eigen::Isometry3d>(Status::invalid_value, "quaternion (qw qx qy qz) has norm " + std::to_string(norm) +
                                                              ", must be 1 (within 1e-3)");
  }
  auto pose = geometry::make_pose(Eigen::Vector3d(vp[0], vp[1], vp[2]), q);
  if (!pose) return fail<Eigen::Isometry3d>(Status::invalid_value, pose.message);
  return succeed(pose.value());
}

std::optional<Eigen::Isometry3d> pose_from_matrix_comment(const std::array<double, 12>& matrix,
                                                          const std::array<double, 7>& viewpoint) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) pose.matrix()(r, c) = matrix[static_cast<std::size_t>(4 * r + c)];
  }
  if (!check_pose(pose).empty()) return std::nullopt;
  const std::array<double, 7> expected = viewpoint_of(pose);
  // A tolerance far below any edit, so that another compiler's last bit does not matter.
  const auto close = [](double a, double b) { return std::abs(a - b) <= 1e-12 * std::max(1.0, std::abs(b)); };
  bool same = true;
  bool flipped = true;
  for (std::size_t k = 0; k < 7; ++k) {
    same = same && close(viewpoint[k], expected[k]);
    flipped = flipped && close(viewpoint[k], k < 3 ? expected[k] : -expected[k]);
  }
  if (!same && !flipped) return std::nullopt;
  return pose;
}

}  // namespace manhole::io::detail
