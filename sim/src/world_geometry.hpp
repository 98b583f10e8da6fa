// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Geometry shared by scenario validation and world triangulation: shared faces of compartments,
// opening frames and outlines.

#include <manhole/sim/scenario.hpp>

#include <Eigen/Core>

#include <optional>
#include <vector>

namespace manhole::sim::detail {

/// Tolerance of "on the plane", "touching" [m].
inline constexpr double plane_tolerance_m = 1e-6;

/// Axis-aligned rectangle in the two in-plane axes u = (axis + 1) % 3, v = (axis + 2) % 3.
struct Rect2 {
  Eigen::Vector2d lo = Eigen::Vector2d::Zero();
  Eigen::Vector2d hi = Eigen::Vector2d::Zero();
  [[nodiscard]] bool contains(const Rect2& other, double tolerance) const {
    return (other.lo.array() >= lo.array() - tolerance).all() && (other.hi.array() <= hi.array() + tolerance).all();
  }
  /// Positive-area overlap (more than `tolerance` on both axes).
  [[nodiscard]] bool overlaps(const Rect2& other, double tolerance) const {
    return (other.lo.array() < hi.array() - tolerance).all() && (lo.array() < other.hi.array() - tolerance).all();
  }
};

[[nodiscard]] inline int axis_u(int axis) { return (axis + 1) % 3; }
[[nodiscard]] inline int axis_v(int axis) { return (axis + 2) % 3; }
[[nodiscard]] inline Eigen::Vector2d to_uv(const Eigen::Vector3d& p, int axis) {
  return {p[axis_u(axis)], p[axis_v(axis)]};
}

/// The face two compartment boxes share: they touch along `axis` at `coord` and overlap with positive
/// area in the other two axes. `sign` is +1 when b lies on the + side of a.
struct SharedFace {
  int axis = 0;
  double coord = 0.0;
  int sign = 1;
  Rect2 rect;
};
[[nodiscard]] std::optional<SharedFace> shared_face(const CompartmentSpec& a, const CompartmentSpec& b);

/// Unit axes of an opening on a plate with axis-aligned unit normal `normal`: height = normal × width;
/// width starts along x on a horizontal plate and along z × normal on a vertical one, then turns by
/// rotation_deg about the normal.
struct OpeningAxes {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();
  Eigen::Vector3d width = Eigen::Vector3d::UnitY();
  Eigen::Vector3d height = Eigen::Vector3d::UnitZ();
};
[[nodiscard]] OpeningAxes opening_axes(const Eigen::Vector3d& normal, double rotation_deg);

/// Index of the axis a unit axis-aligned vector points along, or -1 if it is not one.
[[nodiscard]] int axis_of(const Eigen::Vector3d& unit_axis);

/// The rounded-rectangle outline (corner_segments per quarter circle; 4 vertices when r = 0), centred
/// at `center`, counter-clockwise seen from the side `axes.normal` points to. Consecutive duplicates
/// (r equal to a half side) are removed.
[[nodiscard]] std::vector<Eigen::Vector3d> opening_outline(const Eigen::Vector3d& center, const OpeningAxes& axes,
                                                           double width_m, double height_m, double corner_radius_m);

/// Bounding rectangle of an outline in the plate's (u, v) axes.
[[nodiscard]] Rect2 outline_rect(const std::vector<Eigen::Vector3d>& outline, int axis);

}  // namespace manhole::sim::detail
