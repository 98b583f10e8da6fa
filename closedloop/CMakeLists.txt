# SPDX-License-Identifier: GPL-3.0-or-later
# The closed loop (simulation only): simulator + vehicle model + map + planner + detector. It is the one
# module that knows both sim/ and the flight code (planning/, detection/); flight code never links it.
manhole_add_module(closedloop
  SOURCES src/vehicle.cpp src/explore.cpp src/mission_run.cpp
  PUBLIC_DEPS manhole::mission manhole::planning manhole::detection manhole::sim
  COMPONENT_DEPS mission planning detection sim sensor geometry)

if(MANHOLE_BUILD_TESTS)
  manhole_add_gtest(closedloop_tests
    SOURCES tests/vehicle_test.cpp tests/explore_test.cpp tests/planner_truth_test.cpp tests/mission_run_test.cpp
    LIBS manhole::closedloop manhole::sim_testing)
endif()
