// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/sensor/sensor_geometry.hpp>

#include <cmath>
#include <sstream>

namespace manhole::sensor {

std::string SensorGeometry::validate() const {
  std::ostringstream msg;
  if (rows <= 0) {
    msg << "rows = " << rows << ": must be > 0";
    return msg.str();
  }
  if (cols <= 0) {
    msg << "cols = " << cols << ": must be > 0";
    return msg.str();
  }
  const std::size_t n = static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols);
  if (rays.size() != n) {
    msg << "rays: " << rays.size() << " rays for " << rows << " x " << cols << " = " << n << " pixels";
    return msg.str();
  }
  for (std::size_t i = 0; i < n; ++i) {
    const Ray& r = rays[i];
    const auto where = [&] {
      msg << "rays[" << i << "] (row " << i / static_cast<std::size_t>(cols) << ", col "
          << i % static_cast<std::size_t>(cols) << "): ";
    };
    if (!r.origin.allFinite()) {
      where();
      msg << "origin is not finite";
      return msg.str();
    }
    if (!r.direction.allFinite()) {
      where();
      msg << "direction is not finite";
      return msg.str();
    }
    const double norm = r.direction.norm();
    // 1e-6 admits directions rounded to float and back, not a forgotten normalisation.
    if (std::abs(norm - 1.0) > 1e-6) {
      where();
      msg << "direction has norm " << norm << ", must be 1";
      return msg.str();
    }
  }
  return {};
}

}  // namespace manhole::sensor
