# SPDX-License-Identifier: GPL-3.0-or-later
# The mission state machine of Fig. 2 (explore → align → re-detect → traverse → … → land). Flight code:
# planning and detection, never sim/ or closedloop/.
manhole_add_module(mission
  SOURCES src/mission.cpp
  PUBLIC_DEPS manhole::planning manhole::detection
  COMPONENT_DEPS planning detection sensor geometry)

if(MANHOLE_BUILD_TESTS)
  manhole_add_gtest(mission_tests SOURCES tests/mission_test.cpp LIBS manhole::mission)
  manhole_add_gtest(mission_out_of_memory_tests SOURCES tests/mission_out_of_memory_test.cpp LIBS manhole::mission manhole::geometry_testing)
endif()
