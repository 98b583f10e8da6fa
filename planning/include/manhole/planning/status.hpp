// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// Outcomes of the planning module as values (OMPL-style status results; nothing throws per frame or
/// per planning iteration).

#include <manhole/geometry/status.hpp>
#include <manhole/planning/export.hpp>

#include <string_view>

namespace manhole::planning {

/// Why a planning-module call did or did not produce a value.
enum class Status {
  ok,                ///< `value()` holds the result.
  invalid_config,    ///< A config member is out of range; the message names it.
  invalid_frame,     ///< The frame is malformed (sensor::check_frame's message).
  invalid_argument,  ///< A non-finite position, a negative radius, an empty region, ...
  start_not_free,    ///< The robot's own sphere is not entirely free in the map (unknown is not free).
  no_vertex,         ///< No sampled vertex besides the robot's own survived the checks.
  no_path,           ///< No vertex with positive gain is reachable from the robot.
  io_error,          ///< A file could not be written.
  internal_error,    ///< Memory ran out or a library (OctoMap, OMPL) failed inside a call; the message says which.
};

/// Stable lower-case name, e.g. "start_not_free" (used in JSON and messages).
[[nodiscard]] MANHOLE_PLANNING_EXPORT std::string_view to_string(Status status) noexcept;

/// A value of type T or the planning Status (and message) saying why there is none (geometry::Result).
template <class T>
using Result = geometry::Result<T, Status>;

}  // namespace manhole::planning
