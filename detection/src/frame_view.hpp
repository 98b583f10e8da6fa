// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// What the detector's per-candidate steps read of one frame: its pixels, which of them are usable
// returns, the seam, and each pixel's ray. Internal to the detector (no heavy headers).
#include <manhole/geometry/plane.hpp>
#include <manhole/sensor/frame.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

namespace manhole::detection::detail {

struct FrameView {
  const sensor::Frame* frame = nullptr;
  const std::uint8_t* usable = nullptr;  ///< rows x cols: a return, not masked.
  const std::uint8_t* mask = nullptr;    ///< rows x cols occlusion mask (non-zero = robot), or null.
  const std::uint8_t* filled = nullptr;  ///< rows x cols: 1 = no return, filled as plate (prepare.hpp).
  int rows = 0;
  int cols = 0;
  bool wraps = false;                    ///< Column cols - 1 neighbours column 0 (360° sensor).

  /// Column x brought into the frame: modulo the width across the seam, clamped otherwise.
  [[nodiscard]] int wrap_col(int x) const noexcept {
    if (wraps) {
      // The callers step at most a frame's width past either end: one addition, not two divisions
      // (measured: the two divisions were most of the cost of the per-candidate pixel loops).
      if (x < 0) x += cols;
      else if (x >= cols) x -= cols;
      if (x >= 0 && x < cols) return x;
      return ((x % cols) + cols) % cols;
    }
    return std::clamp(x, 0, cols - 1);
  }
  /// Row-major index of pixel (y, x), x brought into the frame.
  [[nodiscard]] std::uint32_t pixel(int y, int x) const noexcept {
    return static_cast<std::uint32_t>(static_cast<std::size_t>(y) * static_cast<std::size_t>(cols) +
                                      static_cast<std::size_t>(wrap_col(x)));
  }
  /// Calls f(i) for each pixel of the 3x3 window around (y, x) that lies in the frame (across the seam
  /// when it wraps), row by row, the centre too unless `skip_centre`. x may be a padded column (>= cols).
  template <class F>
  void for_each_in_window(int y, int x, bool skip_centre, F&& f) const {
    for (int dy = -1; dy <= 1; ++dy) {
      if (y + dy < 0 || y + dy >= rows) continue;
      for (int dx = -1; dx <= 1; ++dx) {
        if ((skip_centre && dx == 0 && dy == 0) || (!wraps && (x + dx < 0 || x + dx >= cols))) continue;
        f(pixel(y + dy, x + dx));
      }
    }
  }
  [[nodiscard]] bool masked(std::uint32_t i) const noexcept { return mask != nullptr && mask[i] != 0; }
  /// An isolated lost return among returns: says nothing of where an edge is.
  /// (`filled` is defined only for pixels without a usable return: prepare.hpp.)
  [[nodiscard]] bool hole(std::uint32_t i) const noexcept { return filled != nullptr && usable[i] == 0 && filled[i] != 0; }
  /// Pixel i's return as a double point [m, sensor frame].
  [[nodiscard]] Eigen::Vector3d point(std::uint32_t i) const noexcept { return frame->xyz[i].cast<double>(); }

  /// Pixel i's ray: from the sensor model, or without one from the pixel's own return (origin at 0,
  /// unit direction). False for a pixel with neither.
  [[nodiscard]] bool ray(std::uint32_t i, Eigen::Vector3d& o, Eigen::Vector3d& d) const noexcept {
    if (frame->geometry) {
      o = frame->geometry->rays[i].origin;
      d = frame->geometry->rays[i].direction;
      return true;
    }
    if (frame->valid[i] == 0) return false;
    o = Eigen::Vector3d::Zero();
    d = frame->xyz[i].cast<double>();
    const double len = d.norm();
    if (!(len > 0.0)) return false;
    d /= len;
    return true;
  }
  /// How far along the ray (o, d) it meets `plane` in front of the sensor [m]; false for a ray (nearly)
  /// parallel to the plane or a plane behind it. The one ray-plane formula of the detector.
  [[nodiscard]] static bool along_to(const geometry::Plane& plane, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                                     double& t) noexcept {
    const double den = plane.normal.dot(d);
    if (std::abs(den) < 1e-6) return false;
    t = -plane.signed_distance(o) / den;
    return t > 0.0 && std::isfinite(t);
  }
  /// Where pixel i's ray meets `plane` in front of the sensor (false as `ray` and `along_to`).
  [[nodiscard]] bool plane_hit(std::uint32_t i, const geometry::Plane& plane, Eigen::Vector3d& hit) const noexcept {
    Eigen::Vector3d o, d;
    double t = 0.0;
    if (!ray(i, o, d) || !along_to(plane, o, d, t)) return false;
    hit = o + t * d;
    return true;
  }

  /// An opening's plane and in-plane axes, with the centre's coordinates along them computed once.
  struct OpeningAxes {
    geometry::Plane plane;
    Eigen::Vector3d u = Eigen::Vector3d::UnitY(), v = Eigen::Vector3d::UnitZ();  ///< Unit, in the plane.
    double center_u = 0.0, center_v = 0.0;  ///< The centre's coordinates along u and v [m].
  };
  [[nodiscard]] static OpeningAxes opening_axes(const geometry::Plane& plane, const Eigen::Vector3d& center,
                                                const Eigen::Vector3d& u, const Eigen::Vector3d& v) noexcept {
    return OpeningAxes{plane, u, v, center.dot(u), center.dot(v)};
  }
  /// plane_hit in the opening's coordinates: the hit's offsets from the centre along u and v [m]
  /// (the per-pixel loops of steps 5b and 6).
  [[nodiscard]] bool plane_hit_uv(std::uint32_t i, const OpeningAxes& a, double& pu, double& pv) const noexcept {
    Eigen::Vector3d o, d;
    double t = 0.0;
    if (!ray(i, o, d) || !along_to(a.plane, o, d, t)) return false;
    pu = o.dot(a.u) + t * d.dot(a.u) - a.center_u;
    pv = o.dot(a.v) + t * d.dot(a.v) - a.center_v;
    return true;
  }
};

}  // namespace manhole::detection::detail
