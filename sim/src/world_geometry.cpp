// SPDX-License-Identifier: GPL-3.0-or-later
#include "world_geometry.hpp"

#include <manhole/sim/world.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace manhole::sim::detail {

std::optional<SharedFace> shared_face(const CompartmentSpec& a, const CompartmentSpec& b) {
  for (int axis = 0; axis < 3; ++axis) {
    int sign = 0;
    double coord = 0.0;
    if (std::abs(a.max_m[axis] - b.min_m[axis]) <= plane_tolerance_m) {
      sign = 1;
      coord = a.max_m[axis];
    } else if (std::abs(a.min_m[axis] - b.max_m[axis]) <= plane_tolerance_m) {
      sign = -1;
      coord = a.min_m[axis];
    } else {
      continue;
    }
    const int u = axis_u(axis);
    const int v = axis_v(axis);
    Rect2 r;
    r.lo = {std::max(a.min_m[u], b.min_m[u]), std::max(a.min_m[v], b.min_m[v])};
    r.hi = {std::min(a.max_m[u], b.max_m[u]), std::min(a.max_m[v], b.max_m[v])};
    if ((r.hi - r.lo).minCoeff() > plane_tolerance_m) return SharedFace{axis, coord, sign, r};
  }
  return std::nullopt;
}

int axis_of(const Eigen::Vector3d& n) {
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d e = Eigen::Vector3d::Zero();
    e[k] = 1.0;
    if ((n - e).norm() <= 1e-9 || (n + e).norm() <= 1e-9) return k;
  }
  return -1;
}

OpeningAxes opening_axes(const Eigen::Vector3d& normal, double rotation_deg) {
  OpeningAxes axes;
  axes.normal = normal;
  const Eigen::Vector3d w0 = axis_of(normal) == 2 ? Eigen::Vector3d::UnitX()
                                                  : Eigen::Vector3d(Eigen::Vector3d::UnitZ().cross(normal));
  const double theta = rotation_deg * std::numbers::pi / 180.0;
  axes.width = (std::cos(theta) * w0 + std::sin(theta) * normal.cross(w0)).normalized();
  axes.height = normal.cross(axes.width).normalized();
  return axes;
}

std::vector<Eigen::Vector3d> opening_outline(const Eigen::Vector3d& center, const OpeningAxes& axes, double width_m,
                                             double height_m, double corner_radius_m) {
  const double a = 0.5 * width_m;
  const double b = 0.5 * height_m;
  const double r = std::clamp(corner_radius_m, 0.0, std::min(a, b));
  std::vector<Eigen::Vector2d> wh;
  const double sx[4] = {1, -1, -1, 1};
  const double sy[4] = {1, 1, -1, -1};
  for (int corner = 0; corner < 4; ++corner) {
    const Eigen::Vector2d c(sx[corner] * (a - r), sy[corner] * (b - r));
    if (r <= 0.0) {
      wh.emplace_back(sx[corner] * a, sy[corner] * b);
      continue;
    }
    for (int s = 0; s <= corner_segments; ++s) {
      const double phi = (corner + static_cast<double>(s) / corner_segments) * 0.5 * std::numbers::pi;
      wh.push_back(c + r * Eigen::Vector2d(std::cos(phi), std::sin(phi)));
    }
  }
  std::vector<Eigen::Vector3d> out;
  for (const auto& p : wh) {
    const Eigen::Vector3d q = center + p.x() * axes.width + p.y() * axes.height;
    if (!out.empty() && (out.back() - q).norm() <= 1e-12) continue;
    out.push_back(q);
  }
  if (out.size() > 1 && (out.front() - out.back()).norm() <= 1e-12) out.pop_back();
  return out;
}

Rect2 outline_rect(const std::vector<Eigen::Vector3d>& outline, int axis) {
  Rect2 r;
  r.lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  r.hi = -r.lo;
  for (const auto& p : outline) {
    const Eigen::Vector2d q = to_uv(p, axis);
    r.lo = r.lo.cwiseMin(q);
    r.hi = r.hi.cwiseMax(q);
  }
  return r;
}

}  // namespace manhole::sim::detail
