// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The real OS0-64 calibration of the paper's robot (../shared/sensors/os0-64-rmf-owl.json; ctest sets
// MANHOLE_SHARED_DIR) for the closed-loop tests, at the file's own 512 columns: the project's one test
// set-up (sim/testing/, manhole::sim_testing).
#include <manhole/sim_testing/sim_frames.hpp>

#include <memory>

namespace manhole::closedloop::test {

inline std::shared_ptr<const sensor::SensorGeometry> real_sensor() { return sim_testing::real_geometry(512); }

}  // namespace manhole::closedloop::test
