# SPDX-License-Identifier: GPL-3.0-or-later
# Flight code: the volumetric map (OctoMap), the exploration planner (FLANN neighbourhoods, Boost.Graph
# Dijkstra), alignment and traversal (OMPL, the geometry core's corridor clearance). Links geometry and sensor, never sim/. OctoMap, FLANN and Boost stay in the .cpp files.
# OMPL 1.5's CMake config gives variables, not targets, with absolute paths that a cross build's sysroot
# does not re-root (scripts/test-arm64): prefix the sysroot where the path exists only there.
set(_ompl_libraries ${OMPL_LIBRARIES})
set(_ompl_include_dirs ${OMPL_INCLUDE_DIRS})
if(CMAKE_CROSSCOMPILING AND CMAKE_SYSROOT)
  foreach(_v _ompl_libraries _ompl_include_dirs)
    set(_rerooted "")
    foreach(_p IN LISTS ${_v})
      if(IS_ABSOLUTE "${_p}" AND NOT "${_p}" MATCHES "^${CMAKE_SYSROOT}" AND EXISTS "${CMAKE_SYSROOT}${_p}")
        set(_p "${CMAKE_SYSROOT}${_p}")
      endif()
      list(APPEND _rerooted "${_p}")
    endforeach()
    set(${_v} ${_rerooted})
  endforeach()
endif()
manhole_add_module(planning
  SOURCES src/status.cpp src/volumetric_map.cpp src/occupancy_grid.cpp src/exploration_planner.cpp src/traversal.cpp src/route.cpp src/seen_free.cpp
  PUBLIC_DEPS manhole::sensor manhole::geometry
  # tsl::robin_map is header-only and private: build interface only, so no install names it.
  PRIVATE_DEPS octomap octomath $<BUILD_INTERFACE:tsl::robin_map> opencv_core opencv_imgproc opencv_imgcodecs flann::flann_cpp_s Boost::boost ${_ompl_libraries}
  PACKAGES octomap OpenCV flann Boost ompl
  COMPONENT_DEPS sensor geometry)
target_include_directories(manhole_planning SYSTEM PRIVATE ${_ompl_include_dirs})

if(MANHOLE_BUILD_TESTS)
  manhole_add_gtest(planning_tests
    SOURCES tests/volumetric_map_test.cpp tests/exploration_planner_test.cpp tests/traversal_test.cpp tests/route_test.cpp
            tests/input_checks_test.cpp tests/seen_free_test.cpp tests/carving_test.cpp tests/surface_voxels_test.cpp
    LIBS manhole::planning manhole::sim manhole::sim_testing)
endif()
