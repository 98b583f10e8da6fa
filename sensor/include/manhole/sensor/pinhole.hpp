// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// A pinhole depth camera (the paper: the method works with any depth sensor), producing the same
/// SensorGeometry and Frame as the LiDAR. Camera frame convention of the sensor frame: x forward
/// (optical axis), y left, z up, so a camera and a LiDAR mounted alike see the same world the same way.

#include <manhole/sensor/export.hpp>
#include <manhole/sensor/sensor_geometry.hpp>
#include <manhole/sensor/status.hpp>

#include <memory>
#include <string>
#include <vector>

namespace manhole::sensor {

/// Intrinsics of an undistorted pinhole camera, image u to the right, v down.
struct MANHOLE_SENSOR_EXPORT PinholeIntrinsics {
  int width = 640;         ///< Image width [px].
  int height = 480;        ///< Image height [px].
  double fx_px = 385.0;    ///< Focal length along u [px] (≈ 80° horizontal field of view at 640 px).
  double fy_px = 385.0;    ///< Focal length along v [px].
  double cx_px = 319.5;    ///< Principal point u [px].
  double cy_px = 239.5;    ///< Principal point v [px].
  /// The depth camera reports range along the ray (true) or z-depth along the optical axis (false).
  bool range_along_ray = true;

  /// Empty when width and height are in 1..16384, the focal lengths finite and > 0 and the principal
  /// point finite; otherwise names the member.
  [[nodiscard]] std::string validate() const;
};

/// Rays of every pixel: row = v (top first), col = u; never wraps horizontally. Pixel (v, u) has the
/// camera-frame direction ((u − cx)/fx right, (v − cy)/fy down, 1 forward), i.e. in the sensor frame
/// normalise(1, −(u − cx)/fx, −(v − cy)/fy); every origin is 0. invalid_argument for bad intrinsics.
[[nodiscard]] MANHOLE_SENSOR_EXPORT Result<std::shared_ptr<const SensorGeometry>> make_geometry(const PinholeIntrinsics& intrinsics);

/// The image as ranges along each pixel's ray [m], ready for frame_from_ranges(): unchanged when
/// `range_along_ray`, otherwise each z-depth (along the optical axis) divided by the cosine of the
/// pixel's angle to the axis. No-return pixels (0, NaN, negative, infinite) stay 0 or become NaN.
/// Errors: invalid_argument for bad intrinsics, size_mismatch unless image.size() == width * height.
[[nodiscard]] MANHOLE_SENSOR_EXPORT Result<std::vector<float>> depth_image_to_range(const PinholeIntrinsics& intrinsics,
                                                              std::vector<float> image);

}  // namespace manhole::sensor
