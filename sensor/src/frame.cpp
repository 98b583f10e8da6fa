// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/sensor/frame.hpp>

#include <manhole/geometry/rigid_pose.hpp>

#include <cmath>
#include <limits>
#include <sstream>
#include <utility>

namespace manhole::sensor {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

bool is_return(float r) { return std::isfinite(r) && r > 0.0f; }

std::string pixel(const Frame& f, std::size_t i) {
  const auto cols = static_cast<std::size_t>(f.cols);
  return "pixel " + std::to_string(i) + " (row " + std::to_string(i / cols) + ", col " + std::to_string(i % cols) + ")";
}

}  // namespace

Result<bool> check_frame(const Frame& frame) {
  std::ostringstream msg;
  msg << "frame: ";
  if (frame.rows <= 0 || frame.cols <= 0) {
    msg << "size " << frame.rows << " x " << frame.cols << ": rows and cols must be > 0";
    return fail<bool>(Status::invalid_argument, msg.str());
  }
  const std::size_t n = frame.size();
  const auto size_differs = [&](const char* name, std::size_t got) {
    if (got == n) return false;
    msg << name << " has " << got << " entries, expected rows * cols = " << frame.rows << " * " << frame.cols << " = " << n;
    return true;
  };
  if (size_differs("range_m", frame.range_m.size()) || size_differs("xyz", frame.xyz.size()) ||
      size_differs("valid", frame.valid.size())) {
    return fail<bool>(Status::size_mismatch, msg.str());
  }
  // The project's one rule set for input poses (geometry/rigid_pose.hpp).
  if (const auto problem = geometry::check_rigid_pose(frame.pose); problem != geometry::PoseProblem::none) {
    msg << (problem == geometry::PoseProblem::non_finite ? "pose " : "pose: ") << geometry::to_string(problem);
    return fail<bool>(Status::invalid_field, msg.str());
  }
  const SensorGeometry* g = frame.geometry.get();
  if (g != nullptr) {
    if (const std::string why = g->validate(); !why.empty()) {
      msg << "geometry \"" << g->name << "\": " << why;
      return fail<bool>(Status::invalid_field, msg.str());
    }
    if (g->rows != frame.rows || g->cols != frame.cols) {
      msg << "geometry \"" << g->name << "\" is " << g->rows << " x " << g->cols << " but the frame is " << frame.rows
          << " x " << frame.cols;
      return fail<bool>(Status::size_mismatch, msg.str());
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t v = frame.valid[i];
    if (v > 1) {
      msg << pixel(frame, i) << ": valid = " << int{v} << ", must be 0 or 1";
      return fail<bool>(Status::invalid_field, msg.str());
    }
    if (v == 0) continue;
    const float r = frame.range_m[i];
    if (!is_return(r)) {
      msg << pixel(frame, i) << ": valid but range_m = " << r << " (must be finite and > 0)";
      return fail<bool>(Status::invalid_field, msg.str());
    }
    const Eigen::Vector3f& p = frame.xyz[i];
    if (!p.allFinite()) {
      msg << pixel(frame, i) << ": valid but xyz is not finite";
      return fail<bool>(Status::invalid_field, msg.str());
    }
    if (g != nullptr) {
      // Points stored as float: 1 mm plus float rounding at long range.
      const Eigen::Vector3d expected = g->rays[i].origin + static_cast<double>(r) * g->rays[i].direction;
      const double err = (p.cast<double>() - expected).norm();
      if (!(err <= 1e-3 + 1e-5 * static_cast<double>(r))) {
        msg << pixel(frame, i) << ": xyz is " << err << " m from its ray's point at range_m = " << r
            << " (the points are not in this geometry's sensor frame)";
        return fail<bool>(Status::invalid_field, msg.str());
      }
    }
  }
  return succeed(true);
}

Result<Frame> frame_from_ranges(std::shared_ptr<const SensorGeometry> geometry, std::vector<float> range_m,
                                const Eigen::Isometry3d& pose, std::int64_t timestamp_ns) {
  if (geometry == nullptr) return fail<Frame>(Status::invalid_argument, "frame_from_ranges: no geometry");
  if (const std::string why = geometry->validate(); !why.empty()) {
    return fail<Frame>(Status::invalid_argument, "frame_from_ranges: geometry \"" + geometry->name + "\": " + why);
  }
  const std::size_t n = geometry->rays.size();
  if (range_m.size() != n) {
    return fail<Frame>(Status::size_mismatch, "frame_from_ranges: " + std::to_string(range_m.size()) +
                                                  " ranges for a " + std::to_string(geometry->rows) + " x " +
                                                  std::to_string(geometry->cols) + " geometry");
  }
  Frame f;
  f.rows = geometry->rows;
  f.cols = geometry->cols;
  f.pose = pose;
  f.timestamp_ns = timestamp_ns;
  f.xyz.assign(n, Eigen::Vector3f::Constant(kNaN));
  f.valid.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    float& r = range_m[i];
    if (!is_return(r)) {
      if (r != 0.0f) r = kNaN;  // "No return" is spelled 0 or NaN, never -1 or inf.
      continue;
    }
    const Ray& ray = geometry->rays[i];
    f.xyz[i] = (ray.origin + static_cast<double>(r) * ray.direction).cast<float>();
    f.valid[i] = 1;
  }
  f.range_m = std::move(range_m);
  f.geometry = std::move(geometry);
  return succeed(std::move(f));
}

Result<Frame> frame_from_organized_points(int rows, int cols, std::vector<Eigen::Vector3f> xyz,
                                          const Eigen::Isometry3d& pose, std::int64_t timestamp_ns) {
  if (rows <= 0 || cols <= 0) {
    return fail<Frame>(Status::invalid_argument, "frame_from_organized_points: size " + std::to_string(rows) + " x " +
                                                     std::to_string(cols) + ": rows and cols must be > 0");
  }
  const std::size_t n = static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols);
  if (xyz.size() != n) {
    return fail<Frame>(Status::size_mismatch, "frame_from_organized_points: " + std::to_string(xyz.size()) +
                                                  " points for " + std::to_string(rows) + " x " + std::to_string(cols) +
                                                  " = " + std::to_string(n) + " pixels");
  }
  Frame f;
  f.rows = rows;
  f.cols = cols;
  f.pose = pose;
  f.timestamp_ns = timestamp_ns;
  f.range_m.assign(n, 0.0f);
  f.valid.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    Eigen::Vector3f& p = xyz[i];
    // The norm in double: a float norm of a finite point can overflow to inf.
    const double r = p.allFinite() ? p.cast<double>().norm() : 0.0;
    if (!(r > 0.0) || !(r <= static_cast<double>(std::numeric_limits<float>::max()))) {
      p = Eigen::Vector3f::Constant(kNaN);
      continue;
    }
    f.range_m[i] = static_cast<float>(r);
    f.valid[i] = 1;
  }
  f.xyz = std::move(xyz);
  return succeed(std::move(f));
}

}  // namespace manhole::sensor
