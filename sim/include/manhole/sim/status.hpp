// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// Outcomes of the simulator (scenario loading and validation, ray casting, frame simulation) as values.

#include <manhole/geometry/status.hpp>
#include <manhole/sim/export.hpp>

#include <string_view>

namespace manhole::sim {

/// Why a simulator operation did or did not produce a value.
enum class Status {
  ok,                ///< `value()` holds the result.
  io_error,          ///< A file could not be opened or read.
  parse_error,       ///< Not YAML (the message has the line and column), or a PNG that cannot be decoded.
  unknown_key,       ///< A scenario key that the format does not have (typos are errors, not ignored).
  missing_field,     ///< A required key is absent; the message names it.
  invalid_field,     ///< A key with the wrong type, size, or an out-of-range / non-finite value; named.
  invalid_scenario,  ///< Well-formed entries that do not make a world: overlapping compartments, a
                     ///< manhole not inside a shared face, a start outside every compartment, ...
  invalid_argument,  ///< A parameter is out of range (bad SensorConfig, null geometry, bad pose).
  size_mismatch,     ///< An occlusion mask whose size is not that of the frame.
  unsupported,       ///< A ray-casting backend that this build does not have (Embree off amd64).
  internal_error,    ///< Not the input's fault: memory ran out, or a library threw where it should not
                     ///< (std::bad_alloc, std::exception from yaml-cpp or a ray caster); the message says what.
};

/// Stable lower-case name of a status, e.g. "invalid_scenario".
[[nodiscard]] MANHOLE_SIM_EXPORT std::string_view to_string(Status status) noexcept;

template <class T>
using Result = geometry::Result<T, Status>;
using geometry::fail;     // fail<T>(Status::..., message): the project's one failure helper
using geometry::succeed;  // succeed(value): the project's one success helper

}  // namespace manhole::sim
