// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The real OS0-64 calibration of the paper's robot (../shared/sensors/os0-64-rmf-owl.json; ctest sets
// MANHOLE_SHARED_DIR) for the closed-loop tests.
#include <manhole/sensor/ouster.hpp>

#include <gtest/gtest.h>

#include <cstdlib>
#include <memory>
#include <string>

namespace manhole::closedloop::test {

inline std::shared_ptr<const sensor::SensorGeometry> real_sensor() {
  const char* env = std::getenv("MANHOLE_SHARED_DIR");
  auto meta = sensor::load_ouster_metadata(std::string(env != nullptr ? env : "../shared") + "/sensors/os0-64-rmf-owl.json");
  EXPECT_TRUE(meta.ok()) << meta.message;
  auto g = sensor::make_geometry(meta.value);
  EXPECT_TRUE(g.ok()) << g.message;
  return g.value;
}

}  // namespace manhole::closedloop::test
