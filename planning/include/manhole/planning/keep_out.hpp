// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// Openings as walls (docs/safety.md, SAF-004): a known opening that is not the path's chosen target
/// is a rectangle no planned motion may pass, whatever the voxel size. The exploration planner, the
/// point-to-point planner, the routes and the mission's final check of every commanded path share
/// this one test.

#include <manhole/planning/export.hpp>

#include <Eigen/Core>

#include <span>

namespace manhole::planning {

/// A rectangle the exploration must not pass (a detected manhole): centre, unit normal, unit width axis
/// (the height axis is normal × width axis), full width and height.
struct MANHOLE_PLANNING_EXPORT KeepOut {
  Eigen::Vector3d center_m = Eigen::Vector3d::Zero();     ///< Centre of the rectangle, map frame [m].
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();      ///< Plate normal (normalised when used; zero length: skipped).
  Eigen::Vector3d width_axis = Eigen::Vector3d::UnitY();  ///< Direction of the width (its part in the plane is used).
  double width_m = 0.6;                                   ///< Full extent along the width axis [m].
  double height_m = 0.8;                                  ///< Full extent along normal × width axis [m].
};

/// With R = `grow_m`: false when a→b crosses a keep-out opening's plane inside its rectangle grown by
/// R, or ends within R of that plane inside the grown outline. A start inside is allowed (on the plane
/// too), so that a robot that came near an opening before it was detected can back away. A keep-out
/// whose normal has no length (or any non-finite member) is skipped; one whose width axis has none in
/// the plane keeps out the disc of half its diagonal (+ R). Non-finite a or b: false.
[[nodiscard]] MANHOLE_PLANNING_EXPORT bool keep_out_clear(const Eigen::Vector3d& a_m, const Eigen::Vector3d& b_m,
                                                         std::span<const KeepOut> keep_out, double grow_m) noexcept;

}  // namespace manhole::planning
