// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/sensor/pinhole.hpp>

#include <cmath>
#include <limits>
#include <sstream>
#include <utility>

namespace manhole::sensor {
namespace {

constexpr int kMaxImageSide = 16384;  // Bounds the ray table (16384² rays would already be 12 GiB).

/// Sensor-frame direction of pixel (v, u), not normalised: x forward, y left (u right), z up (v down).
Eigen::Vector3d unnormalised_ray(const PinholeIntrinsics& k, int v, int u) {
  return {1.0, -(static_cast<double>(u) - k.cx_px) / k.fx_px, -(static_cast<double>(v) - k.cy_px) / k.fy_px};
}

}  // namespace

std::string PinholeIntrinsics::validate() const {
  std::ostringstream msg;
  if (width < 1 || width > kMaxImageSide) {
    msg << "width = " << width << " px: must be in 1.." << kMaxImageSide;
  } else if (height < 1 || height > kMaxImageSide) {
    msg << "height = " << height << " px: must be in 1.." << kMaxImageSide;
  } else if (!std::isfinite(fx_px) || !(fx_px > 0.0)) {
    msg << "fx_px = " << fx_px << ": must be finite and > 0";
  } else if (!std::isfinite(fy_px) || !(fy_px > 0.0)) {
    msg << "fy_px = " << fy_px << ": must be finite and > 0";
  } else if (!std::isfinite(cx_px)) {
    msg << "cx_px = " << cx_px << ": must be finite";
  } else if (!std::isfinite(cy_px)) {
    msg << "cy_px = " << cy_px << ": must be finite";
  }
  return msg.str();
}

Result<std::shared_ptr<const SensorGeometry>> make_geometry(const PinholeIntrinsics& intrinsics) {
  using Ptr = std::shared_ptr<const SensorGeometry>;
  if (const std::string why = intrinsics.validate(); !why.empty()) {
    return fail<Ptr>(Status::invalid_argument, "pinhole intrinsics: " + why);
  }
  auto g = std::make_shared<SensorGeometry>();
  g->name = "pinhole " + std::to_string(intrinsics.width) + "x" + std::to_string(intrinsics.height);
  g->rows = intrinsics.height;
  g->cols = intrinsics.width;
  g->wraps_horizontally = false;
  g->rays.resize(static_cast<std::size_t>(g->rows) * static_cast<std::size_t>(g->cols));
  for (int v = 0; v < g->rows; ++v) {
    for (int u = 0; u < g->cols; ++u) {
      Ray& ray = g->rays[g->index(v, u)];
      ray.origin = Eigen::Vector3d::Zero();
      ray.direction = unnormalised_ray(intrinsics, v, u).normalized();
    }
  }
  return succeed<Ptr>(std::move(g));
}

Result<std::vector<float>> depth_image_to_range(const PinholeIntrinsics& intrinsics, std::vector<float> image) {
  if (const std::string why = intrinsics.validate(); !why.empty()) {
    return fail<std::vector<float>>(Status::invalid_argument, "pinhole intrinsics: " + why);
  }
  const std::size_t n = static_cast<std::size_t>(intrinsics.width) * static_cast<std::size_t>(intrinsics.height);
  if (image.size() != n) {
    return fail<std::vector<float>>(Status::size_mismatch,
                                    "depth image: " + std::to_string(image.size()) + " pixels, expected " +
                                        std::to_string(intrinsics.width) + " x " + std::to_string(intrinsics.height));
  }
  for (float& d : image) {
    if (d != 0.0f && !(std::isfinite(d) && d > 0.0f)) d = std::numeric_limits<float>::quiet_NaN();
  }
  if (intrinsics.range_along_ray) return succeed(std::move(image));
  for (int v = 0; v < intrinsics.height; ++v) {
    for (int u = 0; u < intrinsics.width; ++u) {
      float& d = image[static_cast<std::size_t>(v) * static_cast<std::size_t>(intrinsics.width) + static_cast<std::size_t>(u)];
      if (!(d > 0.0f)) continue;  // 0 or NaN: no return.
      // z-depth is the range times the cosine of the angle to the optical axis = 1 / |unnormalised ray|.
      d = static_cast<float>(static_cast<double>(d) * unnormalised_ray(intrinsics, v, u).norm());
    }
  }
  return succeed(std::move(image));
}

}  // namespace manhole::sensor
