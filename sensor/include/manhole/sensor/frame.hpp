// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// The frame: one range image with its points, for the detector and everyone else.

#include <manhole/sensor/export.hpp>
#include <manhole/sensor/sensor_geometry.hpp>
#include <manhole/sensor/status.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace manhole::sensor {

/// One H x W frame in the destaggered layout of its SensorGeometry (row 0 = highest beam, columns
/// adjacent in azimuth). Pixel (row, col) is at index row * cols + col in every array.
/// A pixel with no return has range 0 or NaN, valid = 0 and xyz = NaN.
struct MANHOLE_SENSOR_EXPORT Frame {
  int rows = 0;                                 ///< H.
  int cols = 0;                                 ///< W.
  std::vector<float> range_m;                   ///< Range along the pixel's ray [m]; 0 or NaN = no return.
  std::vector<Eigen::Vector3f> xyz;             ///< Organized points, sensor frame [m]; NaN where invalid.
  std::vector<std::uint8_t> valid;              ///< 1 where the pixel has a return, else 0.
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  ///< Sensor pose in the world: x_world = pose * x_sensor.
  std::int64_t timestamp_ns = 0;                ///< Acquisition time [ns].
  std::shared_ptr<const SensorGeometry> geometry;  ///< Pixel → ray; may be null for a cloud with no sensor model.

  /// Number of pixels, rows * cols.
  [[nodiscard]] std::size_t size() const noexcept {
    return static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols);
  }
  /// Index of pixel (row, col) in every per-pixel array: row * cols + col (not bounds-checked).
  [[nodiscard]] std::size_t index(int row, int col) const noexcept {
    return static_cast<std::size_t>(row) * static_cast<std::size_t>(cols) + static_cast<std::size_t>(col);
  }
};

/// Checks a frame for the per-frame code: positive size (invalid_argument), array sizes equal to
/// rows * cols (size_mismatch), `valid` entries 0 or 1, valid pixels with a finite positive range and
/// a finite point (invalid_field), a finite rigid pose (rotation orthonormal within 1e-6, det +1,
/// bottom row 0 0 0 1; invalid_field), and a geometry (if any) that validates and has the same size
/// (size_mismatch) and whose rays give the valid points: |xyz − (origin + range · direction)| ≤
/// 1 mm + 1e-5 · range (invalid_field). Pixels with valid = 0 are not inspected further. The message
/// names the first problem found and its pixel.
[[nodiscard]] MANHOLE_SENSOR_EXPORT Result<bool> check_frame(const Frame& frame);

/// Builds a frame from ranges along the geometry's rays: xyz = origin + r * direction, valid where
/// r is finite and > 0. Other pixels get valid = 0, xyz = NaN and range 0 (if it was 0) or NaN.
/// Errors: invalid_argument for a null or invalid geometry, size_mismatch for a wrong-size range image.
[[nodiscard]] MANHOLE_SENSOR_EXPORT Result<Frame> frame_from_ranges(std::shared_ptr<const SensorGeometry> geometry,
                                              std::vector<float> range_m,
                                              const Eigen::Isometry3d& pose = Eigen::Isometry3d::Identity(),
                                              std::int64_t timestamp_ns = 0);

/// Builds a frame from an organized cloud alone (as an Ouster driver publishes it): range = |xyz|
/// (the distance from the sensor origin), valid where the point is finite and not at the origin;
/// other pixels get xyz = NaN and range 0. No geometry. Errors: invalid_argument for rows or cols
/// ≤ 0, size_mismatch unless xyz.size() == rows * cols.
[[nodiscard]] MANHOLE_SENSOR_EXPORT Result<Frame> frame_from_organized_points(int rows, int cols, std::vector<Eigen::Vector3f> xyz,
                                                        const Eigen::Isometry3d& pose = Eigen::Isometry3d::Identity(),
                                                        std::int64_t timestamp_ns = 0);

}  // namespace manhole::sensor
