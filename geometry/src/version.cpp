// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/version.hpp>

namespace manhole {

Version version() noexcept { return Version{MANHOLE_VERSION_MAJOR, MANHOLE_VERSION_MINOR, MANHOLE_VERSION_PATCH}; }

const char* version_string() noexcept { return MANHOLE_VERSION_STRING; }

}  // namespace manhole
