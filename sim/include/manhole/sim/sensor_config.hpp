// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// What the simulator adds to the ideal ray cast: range noise, range limits and dropouts (seeded).

#include <cstdint>
#include <string>

namespace manhole::sim {

/// Measurement model of a simulated range sensor. Defaults: an Ouster OS0 in a steel tank.
/// Randomness is per pixel: pixel i of frame f draws from a counter-based hash of (seed, f, i), so a
/// frame is the same whatever the thread count or the order the pixels are computed in.
struct SensorConfig {
  double range_noise_sigma_m = 0.015;   ///< σ of the Gaussian noise added along the ray [m] (0 = exact).
  double min_range_m = 0.3;             ///< Returns closer than this (true range) are dropped [m].
  double max_range_m = 50.0;            ///< Returns farther than this (true range) are dropped [m].
  double dropout_probability = 0.0;     ///< Probability that a pixel with a return has none, in [0, 1].
  std::uint64_t seed = 1;               ///< Seed of the noise and dropout streams.
  std::int64_t frame_period_ns = 100'000'000;  ///< Frame timestamp = frame_index · period [ns] (10 Hz).

  /// Empty when σ ≥ 0, 0 ≤ min_range_m < max_range_m (all finite), dropout in [0, 1] and the period
  /// ≥ 0; otherwise names the member and its value.
  [[nodiscard]] std::string validate() const;
};

/// The random numbers of one pixel: deterministic in (seed, frame_index, pixel_index).
struct PixelRandom {
  double normal = 0.0;    ///< Standard normal (inverse CDF of a hash uniform, Acklam's approximation).
  double uniform = 0.0;   ///< Uniform in [0, 1) (dropout decision), independent of `normal`.
};

/// Counter-based per-pixel draw (SplitMix64 finaliser over the three counters).
[[nodiscard]] PixelRandom pixel_random(std::uint64_t seed, std::uint64_t frame_index, std::uint64_t pixel_index) noexcept;

}  // namespace manhole::sim
