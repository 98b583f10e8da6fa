// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// The geometry of a range sensor: for every pixel of its H x W image, the ray (origin, unit direction)
/// in the sensor frame. One type for the Ouster LiDAR and the pinhole depth camera, so the detector
/// and the simulator never ask which sensor they have.

#include <manhole/sensor/export.hpp>
#include <manhole/sensor/status.hpp>

#include <Eigen/Core>

#include <cstddef>
#include <string>
#include <vector>

namespace manhole::sensor {

/// Where a pixel's measurement starts and which way it points, in the sensor frame.
/// The measured point is `origin + range * direction` with the range exactly as the sensor reports it.
struct MANHOLE_SENSOR_EXPORT Ray {
  /// The point at range 0, sensor frame [m]. Pinhole: the optical centre. Ouster: NOT the physical beam
  /// origin but the beam origin moved back along the ray by the beam-origin distance (Ouster's ranges
  /// include it); see make_geometry(const OusterMetadata&).
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();  ///< Unit direction, sensor frame.
};

/// Per-pixel rays of a sensor, in the destaggered layout: row 0 = the highest beam (top of the image),
/// adjacent columns adjacent in azimuth, and for a 360° sensor column W-1 adjacent to column 0.
/// A point at range r along pixel (row, col) is `origin + r * direction` [m].
struct MANHOLE_SENSOR_EXPORT SensorGeometry {
  std::string name;                 ///< E.g. "OS0-64 os0-64-rmf-owl.json" or "pinhole 640x480".
  int rows = 0;                     ///< H.
  int cols = 0;                     ///< W.
  bool wraps_horizontally = false;  ///< True for a 360° LiDAR: column W-1 neighbours column 0.
  std::vector<Ray> rays;            ///< rows * cols rays, row-major (index = row * cols + col).

  /// Index of pixel (row, col) in `rays`: row * cols + col (not bounds-checked).
  [[nodiscard]] std::size_t index(int row, int col) const noexcept {
    return static_cast<std::size_t>(row) * static_cast<std::size_t>(cols) + static_cast<std::size_t>(col);
  }
  /// The ray of pixel (row, col) (not bounds-checked).
  [[nodiscard]] const Ray& ray(int row, int col) const { return rays[index(row, col)]; }
  /// Point at `range_m` along pixel (row, col), sensor frame [m].
  [[nodiscard]] Eigen::Vector3d point(int row, int col, double range_m) const {
    const Ray& r = ray(row, col);
    return r.origin + range_m * r.direction;
  }
  /// Empty when rows and cols are positive, rays.size() == rows * cols and every ray is finite with a
  /// unit direction (|‖d‖ − 1| ≤ 1e-6); otherwise names the member (and the first bad ray).
  [[nodiscard]] std::string validate() const;
};

}  // namespace manhole::sensor
