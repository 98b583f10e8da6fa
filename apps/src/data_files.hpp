// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The data files the `manhole` command ships (the real OS0-64 calibration the studies and the closed
// loop default to), found relative to the running executable so that an installed or relocated tool
// does not depend on the checkout it was built from.
#include <string>

namespace manhole::apps {

/// The tool's data directory: <directory of the executable>/MANHOLE_DATA_FROM_BIN (installed:
/// <prefix>/bin/../share/manhole; in the build tree: <build>/share/manhole, copied at configure time).
/// "" when the executable's path cannot be read.
std::string data_dir();

/// The sensor metadata used when none is given: $MANHOLE_SHARED_DIR/sensors/os0-64-rmf-owl.json if that
/// exists, else <data_dir()>/sensors/os0-64-rmf-owl.json if that exists, else "" (the built-in nominal
/// OS0-64).
std::string default_sensor_path();

}  // namespace manhole::apps
