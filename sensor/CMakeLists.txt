# SPDX-License-Identifier: GPL-3.0-or-later
# The frame type and the sensor models (Ouster metadata, pinhole): not simulation. Integrators link
# this to run the detector on real frames without the simulator.
manhole_add_module(sensor
  SOURCES src/status.cpp src/file.cpp src/sensor_geometry.cpp src/frame.cpp src/ouster.cpp src/pinhole.cpp
  PUBLIC_DEPS manhole::geometry Eigen3::Eigen
  PRIVATE_DEPS nlohmann_json::nlohmann_json
  PACKAGES nlohmann_json
  COMPONENT_DEPS geometry)

if(MANHOLE_BUILD_TESTS)
  manhole_add_gtest(sensor_tests
    SOURCES tests/file_test.cpp tests/frame_test.cpp tests/ouster_test.cpp tests/pinhole_test.cpp
    LIBS manhole::sensor nlohmann_json::nlohmann_json)  # the tests edit real metadata files as JSON
endif()
