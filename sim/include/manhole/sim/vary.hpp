// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// Seeded scenario variation for campaigns (`manhole mission --vary`, `manhole campaign --vary`): one
/// base scenario (e.g. the paper's two layouts) becomes as many different tanks as there are seeds.
/// docs/verification.md lists the ranges.

#include <manhole/sim/export.hpp>
#include <manhole/sim/scenario.hpp>
#include <manhole/sim/status.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace manhole::sim {

/// One catalogue manhole the variation may put in place of each manhole.
struct MANHOLE_SIM_EXPORT VaryManholeSize {
  double width_m = 0.6;          ///< [m]
  double height_m = 0.8;         ///< [m]
  double corner_radius_m = 0.0;  ///< [m]
};

/// The ranges a variation draws from, every one uniform. Defaults: the spread of the ballast tanks the
/// paper describes, with manholes the default robot (0.5 m wide with its margin) passes.
struct MANHOLE_SIM_EXPORT VaryConfig {
  double scale_min = 0.85;            ///< Each axis of the whole tank is scaled by a factor in
  double scale_max = 1.15;            ///< [scale_min, scale_max] (compartments, obstacles, positions) [1].
  double manhole_shift_m = 0.3;       ///< Each manhole moves by up to this along each axis of its plate [m],
                                      ///< kept 0.1 m inside the shared face.
  std::vector<VaryManholeSize> sizes{{0.6, 0.8, 0.0}, {0.6, 0.8, 0.1}, {0.6, 1.2, 0.1}};  ///< Drawn per manhole.
  double start_shift_m = 0.3;         ///< The start moves by up to this in x and y [m] ...
  double start_shift_z_m = 0.2;       ///< ... and this in z [m], kept 0.5 m from its compartment's walls.
  int max_attempts = 32;              ///< Draws until one passes validate_scenario().

  /// Empty when valid: 0 < scale_min ≤ scale_max ≤ 2, shifts finite and ≥ 0, at least one size with
  /// positive sides and 0 ≤ radius ≤ half the smaller side, 1 ≤ max_attempts ≤ 1000.
  [[nodiscard]] std::string validate() const;
};

/// What was drawn, for the report (enough to see what tank a seed made).
struct MANHOLE_SIM_EXPORT Variation {
  std::uint64_t seed = 0;
  double scale_x = 1.0, scale_y = 1.0, scale_z = 1.0;  ///< [1]
  int attempt = 0;                                     ///< Which draw (0-based) passed validation.
  Scenario scenario;                                   ///< The varied scenario (name "NAME~vSEED").
};

/// The variation of `base` for `seed` (the same on every platform: std::mt19937_64 seeded with `seed`,
/// mapped to [0, 1) by geometry::uniform_real ((x >> 11) · 2^-53), the size index by geometry::uniform_index).
/// Draw order per attempt: the three scales (x, y, z), then per manhole (in file order) its size index and
/// its two shifts, then the start's three shifts (z, y, x). invalid_argument
/// for a bad config; invalid_scenario when `base` is invalid or no attempt validates.
[[nodiscard]] MANHOLE_SIM_EXPORT Result<Variation> vary_scenario(const Scenario& base, std::uint64_t seed, const VaryConfig& config = {});

}  // namespace manhole::sim
