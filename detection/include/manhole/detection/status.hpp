// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// Outcomes of the detection module as values (OMPL-style status results; nothing throws per frame).

#include <manhole/detection/export.hpp>
#include <manhole/geometry/status.hpp>

#include <string_view>

namespace manhole::detection {

/// Why a detection-module call did or did not produce a value.
enum class Status {
  ok,                ///< `value()` holds the result.
  invalid_frame,     ///< The frame is malformed (zero size, array sizes disagree, non-finite values, ...).
  invalid_config,    ///< A config member is out of range; the message names it.
  size_mismatch,     ///< An image (e.g. the occlusion mask) does not have the frame's size.
  parse_error,       ///< A config file is not valid YAML, or has a value of the wrong type.
  unknown_key,       ///< A config file has a key that does not exist; the message names it.
  io_error,          ///< A file could not be read or written.
  not_found,         ///< A queried set or item does not exist.
  capacity_exceeded, ///< A bounded container is full (e.g. TrackerConfig::max_sets); the input was refused.
  internal_error,    ///< Memory ran out or a library (OpenCV) failed inside a call; the input was not processed.
};

/// Stable lower-case name of a status, e.g. "invalid_config" (used in JSON and messages); "unknown" for a value
/// outside the enum.
[[nodiscard]] MANHOLE_DETECTION_EXPORT std::string_view to_string(Status status) noexcept;

/// A value of type T or the detection Status (and message) saying why there is none (geometry::Result).
template <class T>
using Result = geometry::Result<T, Status>;
using geometry::fail;     // fail<T>(Status::..., message): the project's one failure helper
using geometry::succeed;  // succeed(value): the project's one success helper

}  // namespace manhole::detection
