// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// Outcomes of the sensor module (metadata loading, frame checks) as values.

#include <manhole/geometry/status.hpp>
#include <manhole/sensor/export.hpp>

#include <string_view>

namespace manhole::sensor {

/// Why a sensor operation did or did not produce a value.
enum class Status {
  ok,                ///< `value()` holds the result.
  io_error,          ///< A file could not be opened or read.
  parse_error,       ///< A file is not valid JSON (or not the format it claims).
  missing_field,     ///< A required field is absent; the message names it.
  invalid_field,     ///< A field has the wrong type, size or an out-of-range / non-finite value; named.
  size_mismatch,     ///< Arrays or images whose sizes must agree do not.
  invalid_argument,  ///< A parameter is out of range.
};

/// Stable lower-case name of a status, e.g. "missing_field" (used in JSON and messages); "unknown" for a value
/// outside the enum.
[[nodiscard]] MANHOLE_SENSOR_EXPORT std::string_view to_string(Status status) noexcept;

/// A value of type T or the sensor Status (and message) saying why there is none (geometry::Result).
template <class T>
using Result = geometry::Result<T, Status>;
using geometry::fail;     // fail<T>(Status::..., message): the project's one failure helper
using geometry::succeed;  // succeed(value): the project's one success helper

}  // namespace manhole::sensor
