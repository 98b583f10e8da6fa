// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// The project's one whole-file reader (issue 11 §5). Every module that reads a file into memory
/// (Ouster metadata, PCD/PLY/PNG, scenario and detector YAML, point text) goes through `read_file`, so
/// missing files, directories, oversized files, read errors and out-of-memory are told apart the same
/// way everywhere. It lives in `sensor/`, the lowest module that reads files (`geometry/` does no I/O).

#include <manhole/geometry/status.hpp>
#include <manhole/sensor/export.hpp>

#include <cstddef>
#include <string>
#include <string_view>

namespace manhole::sensor {

/// Why a whole-file read did or did not give the file's bytes.
enum class FileStatus {
  ok,             ///< `value()` holds every byte of the file.
  not_found,      ///< No file at the path (or an empty path).
  is_directory,   ///< The path names a directory.
  cannot_open,    ///< The file exists but cannot be opened (permissions, ...); the message has the OS reason.
  too_large,      ///< The file has more bytes than the limit.
  read_error,     ///< Reading failed part way; the message has the OS reason.
  out_of_memory,  ///< The bytes (within the limit) did not fit in memory (std::bad_alloc, caught).
};

/// Stable lower-case name of a file status, e.g. "is_directory".
[[nodiscard]] MANHOLE_SENSOR_EXPORT std::string_view to_string(FileStatus status) noexcept;

/// The one size limit of a whole-file read: 2 GiB [bytes]. The largest files read whole are PCD frames
/// (a 128 x 4096 binary cloud with every field is ~30 MiB), so the limit only refuses what is surely
/// not an input; a format with a smaller natural size passes its own, smaller `max_bytes` (detector
/// config 1 MiB, scenario 16 MiB, Ouster metadata 64 MiB) so that a wrong path cannot fill memory.
inline constexpr std::size_t max_file_bytes = std::size_t{1} << 31;

/// The whole file at `path`, read in blocks (so pipes and files whose size changes work, and reading
/// stops at the limit whatever the file claims). `max_bytes` is clamped to `max_file_bytes`. Never
/// throws. Messages start with the path: "<path>: cannot open file: Permission denied",
/// "<path>: is a directory", "<path>: larger than the limit of N bytes", "<path>: read error: ...",
/// "<path>: out of memory"; not_found: "<path>: cannot open file: No such file or directory".
[[nodiscard]] MANHOLE_SENSOR_EXPORT geometry::Result<std::string, FileStatus> read_file(const std::string& path,
                                                                  std::size_t max_bytes = max_file_bytes) noexcept;

}  // namespace manhole::sensor
