// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// What the exploration and the mission loops share: wall-time measurement (reported only), and the
// seeded SLAM drift model.
#include <Eigen/Core>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

namespace manhole::closedloop::detail {

inline double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

/// Box-Muller on 53-bit uniforms: the same numbers on every standard library.
inline double gaussian(std::mt19937_64& rng) {
  const double u1 = (static_cast<double>(rng() >> 11) + 1.0) * 0x1.0p-53;
  const double u2 = static_cast<double>(rng() >> 11) * 0x1.0p-53;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

/// The estimate moves away from the truth by `fraction` of the distance flown, in a direction that
/// wanders (a random walk of 0.3 rad per √m), seeded.
class Drift {
 public:
  Drift(std::uint64_t seed, double fraction) : rng_(seed ^ 0x9e3779b97f4a7c15ULL), fraction_(fraction) {
    dir_ = Eigen::Vector3d(gaussian(rng_), gaussian(rng_), gaussian(rng_)).normalized();
  }
  void advance(double distance_m) {
    if (!(fraction_ > 0.0) || !(distance_m > 0.0)) return;
    dir_ += 0.3 * std::sqrt(distance_m) * Eigen::Vector3d(gaussian(rng_), gaussian(rng_), gaussian(rng_));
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

}  // namespace manhole::closedloop::detail
