// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// What the simulator adds to the ideal ray cast: range noise, range limits, dropouts and (calibrated
/// model) mixed pixels at depth edges, all seeded.

#include <manhole/sim/export.hpp>

#include <cstdint>
#include <string>

namespace manhole::sim {

/// Which measurement model the simulator applies to the ideal ray cast.
enum class SensorModel : std::uint8_t {
  uniform,     ///< The original model: one σ for every pixel (range_noise_sigma_m), dropouts at one rate
               ///< (dropout_probability), no mixed pixels. The default: the detector's and mission's tests
               ///< and the numbers of docs/detector.md are on it.
  calibrated,  ///< Measured on real Ouster recordings (docs/simulator.md): σ(range, incidence), missing
               ///< returns rising at grazing incidence, mixed pixels at depth edges (CalibratedSensor).
               ///< range_noise_sigma_m and dropout_probability are not used.
};

/// Stable lower-case name: "uniform", "calibrated".
[[nodiscard]] MANHOLE_SIM_EXPORT const char* to_string(SensorModel model) noexcept;

/// Parameters of SensorModel::calibrated. Defaults: fitted by bench/sensor_calibration.cpp to the real
/// OS0-32 hall and OS0-128 street recordings (../shared/data/ouster-samples/; docs/simulator.md).
/// θ is the incidence angle: between the ray and the hit surface's normal (0 = frontal).
struct MANHOLE_SIM_EXPORT CalibratedSensor {
  /// Range noise σ(r, θ) = sqrt(σ0² + (k_r r)²) · (1 + k_θ (1/cos θ' − 1)), θ' = min(θ, max_incidence).
  double sigma0_m = 0.0075;                   ///< σ0: frontal σ at range 0 [m].
  double sigma_per_range = 0.0013;            ///< k_r: frontal σ growth per metre of range [m/m].
  double sigma_incidence_gain = 0.94;         ///< k_θ: how σ grows with 1/cos θ [1].
  double sigma_max_incidence_rad = 1.4835298641951802;  ///< θ' cap of the noise law (85°) [rad].
  /// Missing returns: p(θ) = p0 + (1 − p0) / (1 + exp(−(θ − θ50(r)) / s)),
  /// θ50(r) = θ50 − shift · max(0, log2(r / reference)).
  double dropout_floor = 0.016;               ///< p0: missing-return probability at any incidence [1].
  double dropout_half_incidence_rad = 1.5009831567151235;  ///< θ50: incidence of 50 % missing (86°) [rad].
  double dropout_incidence_width_rad = 0.026179938779914945;  ///< s: width of the rise (1.5°) [rad].
  double dropout_shift_per_doubling_rad = 0.0;  ///< θ50 lowers by this per doubling of range beyond
                                                ///< dropout_reference_range_m [rad] (not measurable in
                                                ///< the recordings: 0).
  double dropout_reference_range_m = 10.0;    ///< Range from which θ50 shifts [m].
  /// Mixed pixels. A depth edge between pixel i and a neighbour j (left, right, up, down) is a true-range
  /// step |r_j − r_i| > max(edge_min_step_m, edge_step_per_pitch · α · min(r_i, r_j)), α the angle of
  /// their rays. The edge lies uniformly between the two rays; when it is within w · α of ray i (u < w,
  /// u uniform) the footprint straddles it and pixel i returns r_i + a (r_j − r_i), a = (w − u) / (2w) ∈
  /// (0, ½] (the share of the footprint on the other surface). One edge per pixel (the largest step).
  double mixed_footprint_fraction = 0.038;    ///< w: footprint reach across an edge, fraction of the pitch [1].
  double edge_min_step_m = 0.15;              ///< Smallest range step that is a depth edge [m].
  double edge_step_per_pitch = 6.0;           ///< Range step per (α r) that is a depth edge [1] (6 ≈ 80° incidence).

  /// Empty when every member is finite, σ0, k_r, k_θ ≥ 0, 0 < σ cap < π/2, p0 in [0, 1], s > 0,
  /// shift ≥ 0, reference > 0, w in [0, 1], edge_min_step_m > 0 and edge_step_per_pitch ≥ 0; otherwise
  /// names the member and its value.
  [[nodiscard]] std::string validate() const;
  /// σ at true range r [m] and incidence cos θ (|cos|, clamped to [0, 1]) [m].
  [[nodiscard]] double sigma_m(double range_m, double cos_incidence) const noexcept;
  /// Probability of a missing return at true range r [m] and incidence cos θ [1].
  [[nodiscard]] double dropout(double range_m, double cos_incidence) const noexcept;
};

/// Measurement model of a simulated range sensor. Defaults: an Ouster OS0 in a steel tank.
/// Randomness is per pixel: pixel i of frame f draws from a counter-based hash of (seed, f, i), so a
/// frame is the same whatever the thread count or the order the pixels are computed in.
struct MANHOLE_SIM_EXPORT SensorConfig {
  double range_noise_sigma_m = 0.015;   ///< σ of the Gaussian noise added along the ray [m] (0 = exact).
  double min_range_m = 0.3;             ///< Returns closer than this (true range) are dropped [m].
  double max_range_m = 50.0;            ///< Returns farther than this (true range) are dropped [m].
  double dropout_probability = 0.0;     ///< Probability that a pixel with a return has none, in [0, 1].
  std::uint64_t seed = 1;               ///< Seed of the noise and dropout streams.
  std::int64_t frame_period_ns = 100'000'000;  ///< Frame timestamp = frame_index · period [ns] (10 Hz).
  SensorModel model = SensorModel::uniform;    ///< Which model; `calibrated` uses `calibrated` below.
  CalibratedSensor calibrated{};               ///< Parameters of SensorModel::calibrated.

  /// Empty when σ ≥ 0, 0 ≤ min_range_m < max_range_m (all finite), dropout in [0, 1], the period
  /// ≥ 0, the model a known one and (for `calibrated`) calibrated.validate() empty; otherwise names the
  /// member and its value.
  [[nodiscard]] std::string validate() const;
};

/// The random numbers of one pixel: deterministic in (seed, frame_index, pixel_index).
struct MANHOLE_SIM_EXPORT PixelRandom {
  double normal = 0.0;    ///< Standard normal (inverse CDF of a hash uniform, Acklam's approximation).
  double uniform = 0.0;   ///< Uniform in [0, 1) (dropout decision), independent of `normal`.
};

/// Counter-based per-pixel draw (SplitMix64 finaliser over the three counters).
[[nodiscard]] MANHOLE_SIM_EXPORT PixelRandom pixel_random(std::uint64_t seed, std::uint64_t frame_index, std::uint64_t pixel_index) noexcept;

}  // namespace manhole::sim
