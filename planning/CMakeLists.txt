# SPDX-License-Identifier: GPL-3.0-or-later
# Flight code: the volumetric map (OctoMap), the exploration planner (FLANN neighbourhoods, Boost.Graph
# Dijkstra). Links geometry and sensor, never sim/. OctoMap, FLANN and Boost stay in the .cpp files.
manhole_add_module(planning
  SOURCES src/status.cpp src/volumetric_map.cpp src/occupancy_grid.cpp src/exploration_planner.cpp
  PUBLIC_DEPS manhole::sensor manhole::geometry
  PRIVATE_DEPS octomap octomath opencv_core opencv_imgproc opencv_imgcodecs flann::flann_cpp_s Boost::boost
  COMPONENT_DEPS sensor geometry)

if(MANHOLE_BUILD_TESTS)
  manhole_add_gtest(planning_tests
    SOURCES tests/volumetric_map_test.cpp tests/exploration_planner_test.cpp
    LIBS manhole::planning manhole::sim)
endif()
