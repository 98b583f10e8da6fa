// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// What the exploration and the mission loops share: wall-time measurement (reported only), the seeded
// SLAM drift model and the frame the sensor takes at the vehicle's pose.
#include <manhole/closedloop/vehicle.hpp>
#include <manhole/geometry/random.hpp>
#include <manhole/sim/simulator.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <memory>
#include <numbers>
#include <random>
#include <vector>

namespace manhole::closedloop::detail {

inline double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

/// Box-Muller on geometry::uniform_unit's 53-bit uniforms: the same numbers on every standard library.
/// u1 is moved to (0, 1] (exactly, one step of 2^-53) so that log(u1) is finite.
inline double gaussian(std::mt19937_64& rng) {
  const double u1 = geometry::uniform_unit(rng) + 0x1.0p-53;
  const double u2 = geometry::uniform_unit(rng);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

/// Three standard normal draws as a vector, drawn z, y, x: one statement per draw, because the order in
/// which a constructor's arguments are evaluated is unspecified. z, y, x is the order GCC evaluated
/// Vector3d(gaussian(rng), gaussian(rng), gaussian(rng)) in, kept so that a seed keeps its drift.
inline Eigen::Vector3d gaussian_vector(std::mt19937_64& rng) {
  Eigen::Vector3d v;
  v.z() = gaussian(rng);
  v.y() = gaussian(rng);
  v.x() = gaussian(rng);
  return v;
}

/// The estimate moves away from the truth by `fraction` of the distance flown, in a direction that
/// wanders (a random walk of 0.3 rad per √m), seeded.
class Drift {
 public:
  Drift(std::uint64_t seed, double fraction) : rng_(seed ^ 0x9e3779b97f4a7c15ULL), fraction_(fraction) {
    dir_ = gaussian_vector(rng_).normalized();
  }
  void advance(double distance_m) {
    if (!(fraction_ > 0.0) || !(distance_m > 0.0)) return;
    dir_ += 0.3 * std::sqrt(distance_m) * gaussian_vector(rng_);
    dir_.normalize();
    offset_ += fraction_ * distance_m * dir_;
  }
  [[nodiscard]] const Eigen::Vector3d& offset() const noexcept { return offset_; }

 private:
  std::mt19937_64 rng_;
  double fraction_;
  Eigen::Vector3d dir_ = Eigen::Vector3d::UnitX();
  Eigen::Vector3d offset_ = Eigen::Vector3d::Zero();
};

/// The frame the sensor takes at the vehicle's true state `s` (level, yawed by its heading; frame number
/// `index`), carrying the pose SLAM believes: translation `estimate`. The simulation's wall time [ms] is
/// appended to `simulate_ms`, also when it fails. `pitch_rad` turns the sensor about its y axis after
/// the heading (a depth camera looking up: −π/2).
inline sim::Result<sensor::Frame> frame_at(const sim::Simulator& simulator, const std::shared_ptr<const sensor::SensorGeometry>& geometry,
                                           const VehicleState& s, const Eigen::Vector3d& estimate, const sim::SensorConfig& sensor_config,
                                           std::uint64_t index, std::vector<double>& simulate_ms, double pitch_rad = 0.0) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::AngleAxisd(s.yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  if (pitch_rad != 0.0) pose.linear() = pose.linear() * Eigen::AngleAxisd(pitch_rad, Eigen::Vector3d::UnitY()).toRotationMatrix();
  pose.translation() = s.position_m;
  const auto t0 = std::chrono::steady_clock::now();
  auto frame = simulator.simulate(geometry, pose, sensor_config, index);
  simulate_ms.push_back(ms_since(t0));
  if (frame) frame.value().pose.translation() = estimate;
  return frame;
}

}  // namespace manhole::closedloop::detail
