// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/sim/vary.hpp>

#include <manhole/geometry/random.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

namespace manhole::sim {
namespace {

bool finite_nonneg(double v) { return std::isfinite(v) && v >= 0.0; }

/// The axis along which boxes a and b touch (their shared face's normal), or -1.
int touching_axis(const CompartmentSpec& a, const CompartmentSpec& b) {
  for (int k = 0; k < 3; ++k)
    if (std::abs(a.max_m[k] - b.min_m[k]) < 1e-9 || std::abs(b.max_m[k] - a.min_m[k]) < 1e-9) return k;
  return -1;
}

const CompartmentSpec* find(const Scenario& s, const std::string& id) {
  for (const auto& c : s.compartments)
    if (c.id == id) return &c;
  return nullptr;
}

}  // namespace

std::string VaryConfig::validate() const {
  if (!(std::isfinite(scale_min) && std::isfinite(scale_max) && scale_min > 0.0 && scale_min <= scale_max && scale_max <= 2.0))
    return "scale_min, scale_max: need 0 < scale_min <= scale_max <= 2";
  if (!finite_nonneg(manhole_shift_m)) return "manhole_shift_m: must be finite and >= 0";
  if (!finite_nonneg(start_shift_m) || !finite_nonneg(start_shift_z_m)) return "start_shift_m, start_shift_z_m: must be finite and >= 0";
  if (sizes.empty()) return "sizes: at least one";
  for (const auto& s : sizes)
    if (!(std::isfinite(s.width_m) && std::isfinite(s.height_m) && s.width_m > 0.0 && s.height_m > 0.0 && std::isfinite(s.corner_radius_m) &&
          s.corner_radius_m >= 0.0 && s.corner_radius_m <= 0.5 * std::min(s.width_m, s.height_m)))
      return "sizes: each needs width, height > 0 and 0 <= corner radius <= half the smaller side";
  if (max_attempts < 1 || max_attempts > 1000) return "max_attempts: must be in [1, 1000]";
  return {};
}

Result<Variation> vary_scenario(const Scenario& base, std::uint64_t seed, const VaryConfig& config) {
  if (auto e = config.validate(); !e.empty()) return fail<Variation>(Status::invalid_argument, "vary: " + e);
  if (auto e = validate_scenario(base); !e.empty()) return fail<Variation>(Status::invalid_scenario, "vary: the base scenario: " + e);
  try {
    std::mt19937_64 rng(seed);
    std::string last_problem;
    for (int attempt = 0; attempt < config.max_attempts; ++attempt) {
      Variation v;
      v.seed = seed;
      v.attempt = attempt;
      v.scale_x = geometry::uniform_real(rng, config.scale_min, config.scale_max);
      v.scale_y = geometry::uniform_real(rng, config.scale_min, config.scale_max);
      v.scale_z = geometry::uniform_real(rng, config.scale_min, config.scale_max);
      const Eigen::Vector3d k(v.scale_x, v.scale_y, v.scale_z);
      Scenario s = base;
      s.name = base.name + "~v" + std::to_string(seed);
      s.source = base.source + " --vary " + std::to_string(seed);
      for (auto& c : s.compartments) {
        c.min_m = c.min_m.cwiseProduct(k);
        c.max_m = c.max_m.cwiseProduct(k);
      }
      for (auto& o : s.obstacles) {
        o.min_m = o.min_m.cwiseProduct(k);
        o.max_m = o.max_m.cwiseProduct(k);
      }
      for (auto& r : s.recesses) r.center_m = r.center_m.cwiseProduct(k);
      for (auto& m : s.manholes) {
        const auto& size = config.sizes[static_cast<std::size_t>(geometry::uniform_index(rng, config.sizes.size()))];
        m.width_m = size.width_m;
        m.height_m = size.height_m;
        m.corner_radius_m = size.corner_radius_m;
        m.center_m = m.center_m.cwiseProduct(k);
        const double shift[2] = {geometry::uniform_real(rng, -config.manhole_shift_m, config.manhole_shift_m),
                                 geometry::uniform_real(rng, -config.manhole_shift_m, config.manhole_shift_m)};
        const CompartmentSpec* a = find(s, m.between[0]);
        const CompartmentSpec* b = find(s, m.between[1]);
        const int axis = a != nullptr && b != nullptr ? touching_axis(*a, *b) : -1;
        if (axis < 0) continue;  // validate_scenario says why
        // The shift along the plate's two in-face axes, the opening's larger half side kept 0.1 m (plus
        // half the plate) inside the shared face whatever its rotation.
        const double half = 0.5 * std::max(m.width_m, m.height_m) + 0.1 + 0.5 * s.plate_thickness_m;
        int j = 0;
        for (int d = 0; d < 3; ++d) {
          if (d == axis) continue;
          const double lo = std::max(a->min_m[d], b->min_m[d]) + half, hi = std::min(a->max_m[d], b->max_m[d]) - half;
          const double moved = m.center_m[d] + shift[j++];
          m.center_m[d] = lo <= hi ? std::clamp(moved, lo, hi) : 0.5 * (lo + hi);
        }
      }
      s.start_m = s.start_m.cwiseProduct(k);
      // One statement per draw: the order of a constructor's arguments is unspecified, so three draws in
      // one call would differ between compilers. z, y, x is the order GCC gave the three arguments when they
      // were one call, kept so that every seed still makes the tank it made before.
      Eigen::Vector3d start_shift;
      start_shift.z() = geometry::uniform_real(rng, -config.start_shift_z_m, config.start_shift_z_m);
      start_shift.y() = geometry::uniform_real(rng, -config.start_shift_m, config.start_shift_m);
      start_shift.x() = geometry::uniform_real(rng, -config.start_shift_m, config.start_shift_m);
      for (const auto& c : s.compartments) {
        if (!((s.start_m.array() > c.min_m.array()).all() && (s.start_m.array() < c.max_m.array()).all())) continue;
        const Eigen::Vector3d moved = s.start_m + start_shift;
        for (int d = 0; d < 3; ++d) {
          const double lo = c.min_m[d] + 0.5, hi = c.max_m[d] - 0.5;
          s.start_m[d] = lo <= hi ? std::clamp(moved[d], lo, hi) : 0.5 * (c.min_m[d] + c.max_m[d]);
        }
        break;
      }
      if (auto e = validate_scenario(s); !e.empty()) {
        last_problem = e;
        continue;
      }
      v.scenario = std::move(s);
      return succeed(std::move(v));
    }
    return fail<Variation>(Status::invalid_scenario, "vary: no valid variation of " + base.name + " for seed " + std::to_string(seed) +
                                                    " in " + std::to_string(config.max_attempts) + " draws (last: " + last_problem + ")");
  } catch (const std::bad_alloc&) {
    return fail<Variation>(Status::internal_error, "vary: out of memory");
  }
}

}  // namespace manhole::sim
