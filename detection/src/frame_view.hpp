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
  [[nodiscard]] bool masked(std::uint32_t i) const noexcept { return mask != nullptr && mask[i] != 0; }
  /// An isolated lost return among returns: says nothing of where an edge is.
  /// (`filled` is defined only for pixels without a usable return: prepare.hpp.)
  [[nodiscard]] bool hole(std::uint32_t i) const noexcept { return filled != nullptr && usable[i] == 0 && filled[i] != 0; }
  /// Pixel i's return as a double point [m, sensor frame].
  [[nodiscard]] Eigen::Vector3d point(std::uint32_t i) const noexcept { return frame->xyz[i].cast<double>(); }

  /// Where pixel i's ray meets `plane` in front of the sensor. The ray comes from the sensor model, or
  /// without one from the pixel's own return (origin at 0); false for a pixel with neither, or a ray
  /// (nearly) parallel to the plane.
  [[nodiscard]] bool plane_hit(std::uint32_t i, const geometry::Plane& plane, Eigen::Vector3d& hit) const noexcept {
    Eigen::Vector3d o = Eigen::Vector3d::Zero(), d;
    if (frame->geometry) {
      o = frame->geometry->rays[i].origin;
      d = frame->geometry->rays[i].direction;
    } else {
      if (frame->valid[i] == 0) return false;
      d = frame->xyz[i].cast<double>();
      const double len = d.norm();
      if (!(len > 0.0)) return false;
      d /= len;
    }
    const double den = plane.normal.dot(d);
    if (std::abs(den) < 1e-6) return false;
    const double along = -plane.signed_distance(o) / den;
    if (!(along > 0.0) || !std::isfinite(along)) return false;
    hit = o + along * d;
    return true;
  }
};

}  // namespace manhole::detection::detail
