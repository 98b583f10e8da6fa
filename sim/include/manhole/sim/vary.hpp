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

  // Stiffener layouts. Each vertical wall of each compartment gets a row of evenly spaced stiffeners,
  // as ship structure has them: on a wall normal to y (a side shell or longitudinal bulkhead) they are
  // horizontal and run the wall's whole length along x; on a wall normal to x (a transverse bulkhead)
  // they are vertical and run from floor to deck. Each is an obstacle box from the wall's plate
  // mid-plane to `depth` off the wall's surface. A stiffener is interrupted where it would enter the
  // keep-clear box of an opening (manhole or recess) or of the start; pieces shorter than
  // stiffener_min_piece_m are left out. docs/verification.md lists the ranges and the reasons.
  bool draw_stiffeners = true;        ///< false: the base's obstacles are only scaled with the tank (the
                                      ///< behaviour before stiffeners were drawn), and nothing below is drawn.
  int stiffener_count_min = 1;        ///< Stiffeners per wall, drawn in [count_min, count_max] (integers);
  int stiffener_count_max = 4;        ///< fewer when the row does not fit the wall [1].
  double stiffener_spacing_min_m = 0.5;   ///< Distance between neighbours in a row (centre to centre),
  double stiffener_spacing_max_m = 0.9;   ///< drawn per wall [m].
  double stiffener_depth_min_m = 0.08;    ///< How far a stiffener stands off the wall's surface, drawn per
  double stiffener_depth_max_m = 0.20;    ///< wall [m] (the built-in flat bars: 0.094 m).
  double stiffener_thickness_min_m = 0.02;  ///< Its extent along the wall across its run (a flat bar's
  double stiffener_thickness_max_m = 0.10;  ///< web to an angle's flange), drawn per wall [m] (built-ins: 0.06 m).
  double stiffener_edge_margin_m = 0.3;   ///< A row keeps this far from the wall's ends (the corners, the
                                          ///< floor and the deck), measured from the plate surfaces [m].
  /// A stiffener keeps this far from an opening's bounding rectangle in its plate (manholes and recesses):
  /// clear of the detector's plate-around ring, 3-12 cm outside the opening [m] ...
  double stiffener_opening_clearance_m = 0.2;
  /// ... over this distance from the plate on both sides: the alignment point (ℓ = 1 m) plus the robot's
  /// radius, so the straight traversal and the last metre before it are clear [m].
  double stiffener_opening_reach_m = 1.2;
  /// No stiffener within this of the start along any axis: the mission marks a 0.5 m sphere free at
  /// take-off [m].
  double stiffener_start_clearance_m = 0.5;
  double stiffener_min_piece_m = 0.3; ///< Shorter pieces of an interrupted stiffener are left out [m].

  /// Empty when valid: 0 < scale_min ≤ scale_max ≤ 2, shifts finite and ≥ 0, at least one size with
  /// positive sides and 0 ≤ radius ≤ half the smaller side, 1 ≤ max_attempts ≤ 1000; with
  /// draw_stiffeners: 0 ≤ count_min ≤ count_max ≤ 20, 0 < spacing_min ≤ spacing_max ≤ 5,
  /// 0 < depth_min ≤ depth_max ≤ 0.5, 0 < thickness_min ≤ thickness_max ≤ 0.5, and the margin,
  /// clearances, reach and minimum piece finite and ≥ 0 (the piece > 0). The message names the member.
  [[nodiscard]] std::string validate() const;
};

/// The stiffener row drawn for one wall of one compartment.
struct MANHOLE_SIM_EXPORT VaryWallStiffeners {
  std::string compartment;     ///< The compartment's id.
  std::string wall;            ///< "-x", "+x", "-y" or "+y": the wall's outward normal.
  int drawn = 0;               ///< The count drawn [1].
  int placed = 0;              ///< The stiffeners of the row that fit the wall (≤ drawn) [1].
  int pieces = 0;              ///< Obstacle boxes after the interruptions (0 when all were cut away) [1].
  double spacing_m = 0.0;      ///< [m]
  double first_m = 0.0;        ///< Lower side of the first stiffener along the row's axis (z on a y wall, y on an x wall) [m].
  double depth_m = 0.0;        ///< Off the wall's surface [m].
  double thickness_m = 0.0;    ///< [m]
};

/// What was drawn, for the report (enough to see what tank a seed made).
struct MANHOLE_SIM_EXPORT Variation {
  std::uint64_t seed = 0;
  double scale_x = 1.0, scale_y = 1.0, scale_z = 1.0;  ///< [1]
  int attempt = 0;                                     ///< Which draw (0-based) passed validation.
  bool stiffeners_drawn = false;                       ///< VaryConfig::draw_stiffeners.
  /// With stiffeners_drawn: the base's wall stiffeners that the drawn rows replaced [1]. A base obstacle is
  /// a wall stiffener when it lies inside one compartment, is flush with one of its vertical walls' plate
  /// mid-planes, stands at most 0.15 m off that wall's surface and is at most 0.15 m thick across
  /// (the built-ins' flat bars). Other obstacles (girders, pipes, brackets) are kept, scaled.
  int base_stiffeners_removed = 0;
  std::vector<VaryWallStiffeners> stiffener_walls;     ///< Per compartment (file order), walls -x, +x, -y, +y.
  Scenario scenario;                                   ///< The varied scenario (name "NAME~vSEED").
};

/// The variation of `base` for `seed` (the same on every platform: std::mt19937_64 seeded with `seed`,
/// mapped to [0, 1) by geometry::uniform_real ((x >> 11) · 2^-53), indices by geometry::uniform_index).
/// Draw order per attempt, one draw per statement:
///  1. the three scales (x, y, z);
///  2. per manhole (in file order) its size index and its two shifts;
///  3. the start's three shifts (z, y, x);
///  4. with draw_stiffeners, per compartment (in file order) and per wall (-x, +x, -y, +y): the count
///     (uniform_index over count_max − count_min + 1), the spacing, the row's offset (a fraction in [0, 1)
///     of the slack the row leaves on its wall), the depth, the thickness: five draws per wall whatever
///     the count, so every wall's draws sit at the same place in the stream.
/// The stiffener draws come last, so a tank's scales, manholes and start are those drawn with
/// draw_stiffeners off when the same attempt validates. Drawn stiffeners are named
/// "<compartment>-stiffener<wall>-<k>" (k from 1 along the row), with a suffix a, b, ... for the pieces
/// of an interrupted one. invalid_argument for a bad config; invalid_scenario when `base` is invalid or
/// no attempt validates.
[[nodiscard]] MANHOLE_SIM_EXPORT Result<Variation> vary_scenario(const Scenario& base, std::uint64_t seed, const VaryConfig& config = {});

}  // namespace manhole::sim
