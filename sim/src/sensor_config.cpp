// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/sim/sensor_config.hpp>

#include "noise.hpp"

#include <cmath>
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

}  // namespace detail

PixelRandom pixel_random(std::uint64_t seed, std::uint64_t frame_index, std::uint64_t pixel_index) noexcept {
  return detail::pixel_random_keyed(detail::frame_key(seed, frame_index), pixel_index);
}

}  // namespace manhole::sim
