// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/sim/sensor_config.hpp>

#include "noise.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

namespace manhole::sim {
namespace {

/// SplitMix64's finaliser (Steele, Lea, Flood 2014): a bijective 64-bit mix with full avalanche.
constexpr std::uint64_t mix(std::uint64_t z) noexcept {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

/// Uniform in (0, 1) from 53 random bits (never 0 or 1, so the inverse CDF below is finite).
double unit_open(std::uint64_t bits) noexcept {
  return (static_cast<double>(bits >> 11) + 0.5) * 0x1.0p-53;
}

/// Inverse of the standard normal CDF (P. J. Acklam's rational approximation, relative error below
/// 1.2e-9): one uniform per normal, a log and a square root only in the 5 % tails, which makes it
/// several times cheaper than Box–Muller's log, square root and cosine for every pixel.
double inverse_normal_cdf(double p) noexcept {
  constexpr double a[] = {-3.969683028665376e+01, 2.209460984245205e+02, -2.759285104469687e+02,
                          1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
  constexpr double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                          6.680131188771972e+01,  -1.328068155288572e+01};
  constexpr double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                          -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
  constexpr double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                          3.754408661907416e+00};
  constexpr double p_low = 0.02425;
  const auto tail = [&](double q) {
    return (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
           ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
  };
  if (p < p_low) return tail(std::sqrt(-2.0 * std::log(p)));
  if (p > 1.0 - p_low) return -tail(std::sqrt(-2.0 * std::log1p(-p)));
  const double q = p - 0.5;
  const double r = q * q;
  return (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
         (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0);
}

}  // namespace

const char* to_string(SensorModel model) noexcept {
  switch (model) {
    case SensorModel::uniform: return "uniform";
    case SensorModel::calibrated: return "calibrated";
  }
  return "unknown";
}

std::string CalibratedSensor::validate() const {
  std::ostringstream os;
  const auto bad = [&](const char* name, double v, const char* rule) {
    os << "calibrated." << name << " must be " << rule << ", not " << v;
  };
  if (!std::isfinite(sigma0_m) || sigma0_m < 0.0) bad("sigma0_m", sigma0_m, "finite and >= 0");
  else if (!std::isfinite(sigma_per_range) || sigma_per_range < 0.0) bad("sigma_per_range", sigma_per_range, "finite and >= 0");
  else if (!std::isfinite(sigma_incidence_gain) || sigma_incidence_gain < 0.0)
    bad("sigma_incidence_gain", sigma_incidence_gain, "finite and >= 0");
  else if (!(sigma_max_incidence_rad > 0.0 && sigma_max_incidence_rad < std::numbers::pi / 2))
    bad("sigma_max_incidence_rad", sigma_max_incidence_rad, "in (0, pi/2)");
  else if (!(dropout_floor >= 0.0 && dropout_floor <= 1.0)) bad("dropout_floor", dropout_floor, "in [0, 1]");
  else if (!std::isfinite(dropout_half_incidence_rad)) bad("dropout_half_incidence_rad", dropout_half_incidence_rad, "finite");
  else if (!std::isfinite(dropout_incidence_width_rad) || !(dropout_incidence_width_rad > 0.0))
    bad("dropout_incidence_width_rad", dropout_incidence_width_rad, "finite and > 0");
  else if (!std::isfinite(dropout_shift_per_doubling_rad) || dropout_shift_per_doubling_rad < 0.0)
    bad("dropout_shift_per_doubling_rad", dropout_shift_per_doubling_rad, "finite and >= 0");
  else if (!std::isfinite(dropout_reference_range_m) || !(dropout_reference_range_m > 0.0))
    bad("dropout_reference_range_m", dropout_reference_range_m, "finite and > 0");
  else if (!(mixed_footprint_fraction >= 0.0 && mixed_footprint_fraction <= 1.0))
    bad("mixed_footprint_fraction", mixed_footprint_fraction, "in [0, 1]");
  else if (!std::isfinite(edge_min_step_m) || !(edge_min_step_m > 0.0)) bad("edge_min_step_m", edge_min_step_m, "finite and > 0");
  else if (!std::isfinite(edge_step_per_pitch) || edge_step_per_pitch < 0.0)
    bad("edge_step_per_pitch", edge_step_per_pitch, "finite and >= 0");
  return os.str();
}

double CalibratedSensor::sigma_m(double range_m, double cos_incidence) const noexcept {
  const double c = std::max(std::clamp(std::abs(cos_incidence), 0.0, 1.0), std::cos(sigma_max_incidence_rad));
  return std::sqrt(sigma0_m * sigma0_m + sigma_per_range * sigma_per_range * range_m * range_m) *
         (1.0 + sigma_incidence_gain * (1.0 / c - 1.0));
}

double CalibratedSensor::dropout(double range_m, double cos_incidence) const noexcept {
  const double theta = std::acos(std::clamp(std::abs(cos_incidence), 0.0, 1.0));
  double half = dropout_half_incidence_rad;
  if (dropout_shift_per_doubling_rad > 0.0 && range_m > dropout_reference_range_m)
    half -= dropout_shift_per_doubling_rad * std::log2(range_m / dropout_reference_range_m);
  return dropout_floor + (1.0 - dropout_floor) / (1.0 + std::exp(-(theta - half) / dropout_incidence_width_rad));
}

std::string SensorConfig::validate() const {
  std::ostringstream os;
  if (!std::isfinite(range_noise_sigma_m) || range_noise_sigma_m < 0.0)
    os << "range_noise_sigma_m must be finite and >= 0, not " << range_noise_sigma_m;
  else if (!std::isfinite(min_range_m) || min_range_m < 0.0)
    os << "min_range_m must be finite and >= 0, not " << min_range_m;
  else if (!std::isfinite(max_range_m) || !(max_range_m > min_range_m))
    os << "max_range_m must be finite and > min_range_m (" << min_range_m << "), not " << max_range_m;
  else if (!(dropout_probability >= 0.0 && dropout_probability <= 1.0))
    os << "dropout_probability must be in [0, 1], not " << dropout_probability;
  else if (frame_period_ns < 0)
    os << "frame_period_ns must be >= 0, not " << frame_period_ns;
  else if (model != SensorModel::uniform && model != SensorModel::calibrated)
    os << "model must be uniform or calibrated, not " << static_cast<int>(model);
  else if (model == SensorModel::calibrated)
    return calibrated.validate();
  return os.str();
}

namespace detail {

std::uint64_t frame_key(std::uint64_t seed, std::uint64_t frame_index) noexcept {
  return mix(mix(seed ^ 0x6d616e686f6c65ULL) ^ frame_index);
}

PixelRandom pixel_random_keyed(std::uint64_t frame_key, std::uint64_t pixel_index) noexcept {
  // A counter-based stream: each draw is a hash of (seed, frame, pixel, draw number), so pixels are
  // independent of each other and of the order (and thread) they are computed in.
  const std::uint64_t key = mix(frame_key ^ pixel_index);
  PixelRandom r;
  r.normal = inverse_normal_cdf(unit_open(mix(key + 0x9e3779b97f4a7c15ULL)));
  r.uniform = static_cast<double>(mix(key + 2 * 0x9e3779b97f4a7c15ULL) >> 11) * 0x1.0p-53;
  return r;
}

double pixel_uniform_keyed(std::uint64_t frame_key, std::uint64_t pixel_index, std::uint64_t stream) noexcept {
  const std::uint64_t key = mix(frame_key ^ pixel_index);
  return static_cast<double>(mix(key + (2 + stream) * 0x9e3779b97f4a7c15ULL) >> 11) * 0x1.0p-53;
}

}  // namespace detail

PixelRandom pixel_random(std::uint64_t seed, std::uint64_t frame_index, std::uint64_t pixel_index) noexcept {
  return detail::pixel_random_keyed(detail::frame_key(seed, frame_index), pixel_index);
}

}  // namespace manhole::sim
