// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// The ballast-tank scenario: what a YAML scenario file says (docs/scenario-format.md), parsed and
/// validated. A Scenario is plain data; make_world() (world.hpp) turns a valid one into geometry.
///
/// Frames and conventions: world frame, z up, metres. Compartments are axis-aligned boxes whose faces
/// are the mid-planes of the plates around them; every plate is `plate_thickness_m` thick, so the
/// surface seen from inside a compartment is its box shrunk by plate_thickness_m / 2 on every side.

#include <manhole/sim/export.hpp>
#include <manhole/sim/status.hpp>

#include <Eigen/Core>

#include <array>
#include <string>
#include <string_view>
#include <vector>

namespace manhole::sim {

/// An interior box (plate mid-planes), world frame [m].
struct MANHOLE_SIM_EXPORT CompartmentSpec {
  std::string id;                                     ///< Unique name, e.g. "c1".
  Eigen::Vector3d min_m = Eigen::Vector3d::Zero();    ///< Lower corner [m].
  Eigen::Vector3d max_m = Eigen::Vector3d::Ones();    ///< Upper corner [m]; every coordinate > min_m's.
};

/// A rectangular opening (optionally with rounded corners) through the plate shared by two compartments.
/// On a vertical plate `width_m` is horizontal and `height_m` vertical; on a horizontal plate (deck or
/// floor) `width_m` runs along world x and `height_m` along world y. `rotation_deg` turns the opening
/// about the plate normal (right hand about the normal from between[0] to between[1]).
struct MANHOLE_SIM_EXPORT ManholeSpec {
  std::string id;                        ///< Unique name among manholes and recesses, e.g. "m1".
  std::array<std::string, 2> between;    ///< The two compartments whose shared face holds the opening.
  Eigen::Vector3d center_m = Eigen::Vector3d::Zero();  ///< Centre, on the shared plate mid-plane [m].
  double width_m = 0.6;                  ///< Opening width [m] (horizontal on a vertical plate).
  double height_m = 0.8;                 ///< Opening height [m] (vertical on a vertical plate).
  double corner_radius_m = 0.0;          ///< Corner radius [m], 0 ≤ r ≤ min(width, height) / 2.
  double rotation_deg = 0.0;             ///< Rotation about the plate normal [deg].
};

/// A solid axis-aligned box: stiffener, bracket, pipe run.
struct MANHOLE_SIM_EXPORT ObstacleSpec {
  std::string id;                                     ///< Optional name ("obstacles[i]" when empty).
  Eigen::Vector3d min_m = Eigen::Vector3d::Zero();    ///< Lower corner [m].
  Eigen::Vector3d max_m = Eigen::Vector3d::Ones();    ///< Upper corner [m].
};

/// A blind, manhole-shaped pocket in a wall of one compartment: it looks like a manhole from afar but
/// is closed `depth_m` behind the wall surface, and must not be detected as one.
struct MANHOLE_SIM_EXPORT RecessSpec {
  std::string id;                                       ///< Unique name among manholes and recesses.
  std::string compartment;                              ///< The compartment the pocket opens into.
  Eigen::Vector3d center_m = Eigen::Vector3d::Zero();   ///< Centre, on the compartment's box face [m].
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();    ///< Axis-aligned unit normal into the compartment.
  double width_m = 0.6;                                 ///< Same orientation rule as ManholeSpec [m].
  double height_m = 0.8;                                ///< [m].
  double depth_m = 0.15;                                ///< Back of the pocket behind the wall surface [m].
  double corner_radius_m = 0.0;                         ///< [m].
  double rotation_deg = 0.0;                            ///< About the normal [deg].
};

/// A whole scenario file.
struct MANHOLE_SIM_EXPORT Scenario {
  int version = 1;                       ///< Format version; only 1 exists.
  std::string name;                      ///< E.g. "straight".
  std::string source;                    ///< Where it came from ("builtin:straight", a path, "<string>").
  double plate_thickness_m = 0.01;       ///< Thickness of every plate [m], 0 < t ≤ 0.5.
  std::vector<CompartmentSpec> compartments;
  std::vector<ManholeSpec> manholes;
  std::vector<ObstacleSpec> obstacles;
  std::vector<RecessSpec> recesses;
  Eigen::Vector3d start_m = Eigen::Vector3d::Zero();  ///< Where the robot starts; inside a compartment [m].
};

/// Parses and validates YAML text (docs/scenario-format.md). Never throws. Errors, each message
/// starting with `source` and naming the entry by path and id (e.g. "manholes[1] (m2).width_m"):
/// parse_error (not YAML; line and column), unknown_key, missing_field, invalid_field (type, size,
/// non-finite, version) and invalid_scenario (every rule of validate_scenario()); internal_error when
/// any other exception is raised inside (std::bad_alloc: out of memory), also for the two loaders below.
[[nodiscard]] MANHOLE_SIM_EXPORT Result<Scenario> parse_scenario(std::string_view yaml_text, const std::string& source = "<string>");

/// Reads a file (io_error if it cannot be read; at most 16 MiB) and parses it.
[[nodiscard]] MANHOLE_SIM_EXPORT Result<Scenario> load_scenario_file(const std::string& path);

/// "builtin:NAME" gives a built-in scenario, anything else is a file path.
[[nodiscard]] MANHOLE_SIM_EXPORT Result<Scenario> load_scenario(const std::string& spec);

/// Names of the built-in scenarios: straight, right-angle, single-manhole, realistic, manhole-free.
[[nodiscard]] MANHOLE_SIM_EXPORT std::vector<std::string> builtin_scenario_names();

/// The YAML text of a built-in scenario (the same bytes as sim/scenarios/NAME.yaml, compiled in), or
/// an empty view for an unknown name.
[[nodiscard]] MANHOLE_SIM_EXPORT std::string_view builtin_scenario_yaml(std::string_view name);

/// Empty when the scenario makes a world; otherwise the first problem, naming the entry:
///  - version 1, 0 < plate_thickness_m ≤ 0.5, at least one compartment, ids unique and non-empty;
///  - every box finite with min < max on every axis, each side longer than the plate thickness;
///  - no two compartments overlap (positive common volume);
///  - a manhole's `between` names two different compartments that share a face (touching boxes with a
///    common face of positive area), its centre lies on that face's plane (within 1e-6 m), the bounding
///    rectangle of the (rotated, sharp-cornered) opening lies inside the common face shrunk by half a
///    plate thickness, sizes are positive, 0 ≤ corner radius ≤ min(width, height)/2;
///  - a recess's compartment exists, its normal is ±x, ±y or ±z (unit) pointing into the compartment,
///    its centre lies on that compartment face, the opening lies inside the face, depth_m > 0, and the
///    pocket does not reach into another compartment;
///  - openings (manholes and recesses) on the same plate do not overlap (bounding rectangles);
///  - the start lies inside a compartment (inside its wall surfaces) and not inside an obstacle.
[[nodiscard]] MANHOLE_SIM_EXPORT std::string validate_scenario(const Scenario& scenario);

}  // namespace manhole::sim
