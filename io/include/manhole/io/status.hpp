// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// Outcomes of the io module (PCD, PLY and PNG readers and writers) as values. No reader or writer
/// throws: a malformed file gives a status and a one-line message naming the line, field or byte.

#include <manhole/geometry/status.hpp>
#include <manhole/io/export.hpp>
#include <manhole/sensor/file.hpp>

#include <cstddef>
#include <string_view>

namespace manhole::io {

/// Why a read or write did or did not produce a value.
enum class Status {
  ok,                ///< `value()` holds the result.
  io_error,          ///< A file could not be opened, read or written (or exceeds max_file_bytes).
  parse_error,       ///< Not the format, or a header line or data value that cannot be parsed.
  unsupported,       ///< A well-formed file using a feature these readers do not implement
                     ///< (PCD other than v0.7, PLY big endian, a PNG that is not 16-bit greyscale).
  missing_field,     ///< A required header line or field is absent (PCD WIDTH, field x, PLY element vertex).
  invalid_field,     ///< A header value that is wrong in itself: SIZE 3, TYPE Q, COUNT 0, WIDTH -5,
                     ///< a known field twice, x stored as a list.
  size_mismatch,     ///< Counts that must agree do not: POINTS != WIDTH * HEIGHT, a SIZE line with fewer
                     ///< entries than FIELDS, a data line with too many values, data after the last point.
  truncated,         ///< The data ends before the header's number of points (or inside a compressed block).
  invalid_value,     ///< A value that is not allowed: NaN in VIEWPOINT or in a PLY vertex, ring 70000,
                     ///< a zero quaternion, an F4 value beyond the float range.
  too_large,         ///< A declared size beyond max_points or beyond what the given bytes could hold.
  empty,             ///< The file is well formed but holds no points (or a writer was asked to write none).
  invalid_argument,  ///< A writer was given a frame or options it cannot write (sizes disagree, bad pose).
};

/// Stable lower-case name of a status, e.g. "truncated".
[[nodiscard]] MANHOLE_IO_EXPORT std::string_view to_string(Status status) noexcept;

/// A value of type T or the io Status (and message) saying why there is none (geometry::Result).
template <class T>
using Result = geometry::Result<T, Status>;
using geometry::fail;     // fail<T>(Status::..., message): the project's one failure helper
using geometry::succeed;  // succeed(value): the project's one success helper

/// Largest number of points (PCD, PLY) or pixels (PNG) any reader accepts: 2^26 = 67 108 864, which is
/// 256 times an OS0-128 frame at 2048 columns. Larger declared sizes give too_large before anything is
/// allocated; smaller ones must also fit in the bytes given (see each reader).
inline constexpr std::size_t max_points = std::size_t{1} << 26;

/// Largest file the load_* wrappers read into memory [bytes] (2 GiB); larger files give io_error. The
/// project's one whole-file limit, sensor::max_file_bytes (manhole/sensor/file.hpp).
inline constexpr std::size_t max_file_bytes = sensor::max_file_bytes;

}  // namespace manhole::io
