// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// The manhole package's version: the one place it is written. The top-level CMakeLists.txt reads the three
/// macros below for `project(manhole VERSION ...)` (and so for the SOVERSION and the package version file).
///
/// The macros give the version of the headers a program was compiled against; `manhole::version()` gives
/// the version of the library it runs with. While the major version is 0, a change of the minor
/// version may break the interface (the shared libraries' SOVERSION is MAJOR.MINOR); a patch release
/// never does. docs/integration.md states the policy.

#include <manhole/geometry/export.hpp>

/// The major version of the headers (0 while the interface is not yet stable).
#define MANHOLE_VERSION_MAJOR 0
/// The minor version of the headers (while MAJOR is 0, a new minor version may break the interface).
#define MANHOLE_VERSION_MINOR 1
/// The patch version of the headers (fixes only; never breaks the interface).
#define MANHOLE_VERSION_PATCH 0
/// Helper of MANHOLE_VERSION_STR: the argument's tokens as a string literal, unexpanded.
#define MANHOLE_VERSION_STR_(x) #x
/// The macro-expanded argument as a string literal, e.g. MANHOLE_VERSION_STR(MANHOLE_VERSION_MAJOR) is "0".
#define MANHOLE_VERSION_STR(x) MANHOLE_VERSION_STR_(x)
/// "MAJOR.MINOR.PATCH", from the three numbers above.
#define MANHOLE_VERSION_STRING \
  MANHOLE_VERSION_STR(MANHOLE_VERSION_MAJOR) "." MANHOLE_VERSION_STR(MANHOLE_VERSION_MINOR) "." MANHOLE_VERSION_STR(MANHOLE_VERSION_PATCH)

namespace manhole {

/// A version triple.
struct MANHOLE_GEOMETRY_EXPORT Version {
  int major = 0;  ///< Incompatible changes (from 1.0 on).
  int minor = 0;  ///< New features; while major is 0, also incompatible changes.
  int patch = 0;  ///< Fixes that keep the interface and the layout of every public type.
};

/// The version of the library linked at run time (compare with the MANHOLE_VERSION_* macros of the
/// headers compiled against). Thread-safe, allocation-free.
[[nodiscard]] MANHOLE_GEOMETRY_EXPORT Version version() noexcept;

/// The version of the library linked at run time, "MAJOR.MINOR.PATCH" (static storage).
[[nodiscard]] MANHOLE_GEOMETRY_EXPORT const char* version_string() noexcept;

}  // namespace manhole
