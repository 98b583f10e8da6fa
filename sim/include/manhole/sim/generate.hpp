// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// Seeded ship-sized ballast tanks (issue 26): a double-bottom grid of cells between floors and girders,
/// joined by lightening holes and manholes in their walls, with side-tank stacks on top of its outboard
/// row joined by deck manholes in the stringer decks; flat-bar stiffeners, brackets, floor pipes, blind
/// recesses, manholes too narrow for the robot and manholes with an obstacle just beyond them. The result
/// is an ordinary Scenario (scenario.hpp) that passes validate_scenario(); scenario_to_yaml() writes it in
/// the documented format (docs/scenario-format.md, "Generated tanks" lists what is drawn and the ranges).

#include <manhole/sim/export.hpp>
#include <manhole/sim/scenario.hpp>
#include <manhole/sim/status.hpp>

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace manhole::sim {

/// What generate_tank() draws from. Every range is uniform; probabilities are per item named.
struct MANHOLE_SIM_EXPORT TankGeneratorConfig {
  std::uint64_t seed = 1;                 ///< The whole tank follows from it (std::mt19937_64, geometry/random.hpp).
  int compartments = 8;                   ///< K, the number of compartments, 4 ≤ K ≤ 30 [1].
  double plate_thickness_m = 0.012;       ///< Every plate [m], 0.005 ≤ t ≤ 0.03.

  double cell_length_min_m = 2.4;         ///< Double-bottom cell length along x (floor spacing),
  double cell_length_max_m = 3.6;         ///< drawn per column of the grid [m] ...
  double cell_width_min_m = 2.4;          ///< ... and width along y (girder spacing), drawn per row [m];
  double cell_width_max_m = 3.6;          ///< both within [2.0, 6.0] m.
  double double_bottom_height_min_m = 1.6;  ///< Height of the double bottom (outer to inner bottom),
  double double_bottom_height_max_m = 2.5;  ///< drawn once [m], within [1.4, 4.0] m.
  double side_level_height_min_m = 2.2;   ///< Height of one side-tank level (stringer deck to stringer deck),
  double side_level_height_max_m = 3.0;   ///< drawn per level, the same for every stack [m], within [1.4, 4.0] m.
  double side_share_min = 0.25;           ///< The share of the K compartments in side-tank stacks, drawn in
  double side_share_max = 0.40;           ///< [min, max], at least one compartment [1], 0 ≤ min ≤ max ≤ 0.6.
  int side_levels_max = 3;                ///< Levels per stack, 1 ≤ levels ≤ 4 (more when the stacks would not fit) [1].

  double loop_probability = 0.30;         ///< Each pair of touching compartments outside the spanning tree gets
                                          ///< an opening with this probability (loops) [1].
  double narrow_probability = 0.10;       ///< An opening is the narrow 0.32 x 0.5 m one (the robot cannot pass) [1].
  double small_hole_probability = 0.12;   ///< ... or a 0.4 x 0.6 m lightening hole (0.2 m half width: too narrow
                                          ///< for a 0.19 m robot with its 0.03 m margin) [1].
  double large_probability = 0.20;        ///< ... or a 0.6 x 1.2 m manhole; otherwise 0.6 x 0.8 m [1].
  /// On the spanning tree's openings the narrow, small-hole and beyond probabilities are multiplied by this:
  /// a ship's access manholes reach every compartment, its lightening holes are extra openings [1], in [0, 1].
  double tree_impassable_factor = 0.25;
  double rounded_probability = 0.6;       ///< An opening or recess has rounded corners (radius drawn in
                                          ///< [0.05 m, half its smaller side]) [1].
  double floor_level_probability = 0.25;  ///< A wall opening sits at floor level (lower edge `opening_margin_m` above
  double top_level_probability = 0.20;    ///< the floor), or at the top of the wall; otherwise anywhere between [1].
  double beyond_probability = 0.15;       ///< A passable opening gets an obstacle just beyond it on the far side [1].
  double beyond_distance_min_m = 0.3;     ///< The obstacle's near side is this far past the plate's surface,
  double beyond_distance_max_m = 0.6;     ///< drawn [m], within (0, 0.9].
  double recess_probability = 0.35;       ///< A compartment gets a blind recess in one of its outer walls [1].
  double pipe_probability = 0.5;          ///< A compartment gets a pipe run on its floor [1].
  double bracket_probability = 0.5;       ///< A compartment gets a bracket under its deck [1].
  int stiffeners_per_wall_max = 3;        ///< Flat bars per vertical wall, drawn in [0, max], 0 ≤ max ≤ 6 [1].

  double opening_margin_m = 0.12;         ///< An opening's rectangle stays this far inside its face (beyond the
                                          ///< half plate), and this far from other openings on its plate [m], ≥ 0.05.
  double keep_clear_m = 0.2;              ///< No obstacle within this of an opening's rectangle in its plate ...
  double keep_clear_reach_m = 1.3;        ///< ... over this distance on both sides [m] (at least ℓ = 1 m plus the
                                          ///< robot's 0.19 m and its 0.03 m margin, so that reachable_compartments()
                                          ///< finds every corridor free), except an opening's own beyond-obstacle.
  double start_clearance_m = 0.6;         ///< The start is this far from every obstacle (along some axis) [m].

  /// Empty when valid; otherwise the first member out of range, by name, with the bound.
  [[nodiscard]] std::string validate() const;
};

/// The tank for `config` (the same bytes from scenario_to_yaml() on every platform for the same seed and K).
/// Layout, x along the ship, y across, z up: a double-bottom grid of nx x ny cells (ny = 2 or 3 rows,
/// column-major ids c1, c2, ... from the cell at the origin, which holds the start; the last column may be
/// partial), then side-tank stacks on the outboard row (y max) from x = 0 upwards. Openings: a random
/// spanning tree of the pairs of touching compartments plus loops, each `between` ordered from the start
/// outwards; ids m1, m2, ..., with "-beyond" appended to the id of an obstacle just past the plate (e.g.
/// manhole m7 and obstacle m7-beyond). Recesses r1, r2, ... on outer walls. Errors: invalid_argument (a bad
/// config, e.g. K outside 4..30), invalid_scenario (a generator fault: the tank does not validate).
[[nodiscard]] MANHOLE_SIM_EXPORT Result<Scenario> generate_tank(const TankGeneratorConfig& config);

/// generate_tank() and scenario_to_yaml() with a comment header: the generator's seed and K, the counts of
/// each feature, and the compartments reachable by a robot of radius 0.19 m (reachable_compartments()).
[[nodiscard]] MANHOLE_SIM_EXPORT Result<std::string> generate_tank_yaml(const TankGeneratorConfig& config);

/// The scenario as YAML text in the documented format (flow-style entries, numbers in the shortest form
/// that reads back to the same double), so that parse_scenario(scenario_to_yaml(s), s.source) gives back
/// s. `header_comment` (may hold several lines) is written first as `#` comments. Any Scenario; an
/// invalid one is written as it is (parse_scenario() then refuses it).
[[nodiscard]] MANHOLE_SIM_EXPORT std::string scenario_to_yaml(const Scenario& scenario, std::string_view header_comment = {});

/// True when a sphere of radius robot_radius_m with margin_m passes through the manhole: its inscribed
/// half width min(width, height) / 2 ≥ robot_radius_m + margin_m (rounded corners do not reduce it).
[[nodiscard]] MANHOLE_SIM_EXPORT bool manhole_wide_enough(const ManholeSpec& manhole, double robot_radius_m, double margin_m = 0.03);

/// The first obstacle (its id) reaching into the corridor of scenario.manholes[manhole_index]: every point
/// within robot_radius_m + margin_m of the segment along the plate normal through the opening's centre,
/// corridor_m to either side (the mission's alignment distance ℓ); empty when the corridor is free (or the
/// index or the manhole's shared face is bad).
[[nodiscard]] MANHOLE_SIM_EXPORT std::string manhole_corridor_obstacle(const Scenario& scenario, std::size_t manhole_index,
                                                                       double robot_radius_m, double margin_m = 0.03,
                                                                       double corridor_m = 1.0);

/// The compartments (ids, file order) a robot of radius robot_radius_m can reach from the start's
/// compartment: breadth-first over the manholes that are wide enough (manhole_wide_enough()) and whose
/// corridor is free (manhole_corridor_obstacle(): an obstacle reaching into it, e.g. a generated "-beyond"
/// one, blocks the opening). A manhole whose compartments share no face is ignored. Empty when the start
/// is in no compartment's free box.
[[nodiscard]] MANHOLE_SIM_EXPORT std::vector<std::string> reachable_compartments(const Scenario& scenario, double robot_radius_m,
                                                                                 double margin_m = 0.03, double corridor_m = 1.0);

/// The K of run `seed` in a campaign over generated tanks with K in [k_min, k_max]: k_min +
/// uniform_index(std::mt19937_64(seed ^ 0x9e3779b97f4a7c15), k_max − k_min + 1), so that K and the tank
/// (generate_tank with the same seed) do not share the engine's first output. k_min > k_max gives k_min.
[[nodiscard]] MANHOLE_SIM_EXPORT int generated_compartment_count(std::uint64_t seed, int k_min, int k_max);

}  // namespace manhole::sim
