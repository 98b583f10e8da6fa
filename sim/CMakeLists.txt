# SPDX-License-Identifier: GPL-3.0-or-later
# The simulator: ballast-tank worlds from YAML (sim/scenarios/ are compiled in as builtin:NAME), ray
# casting (CGAL AABB tree; Embree 3 when found, which Debian 12 ships for amd64 only), the sensor's
# measurement model and the robot's own occlusion. Produces sensor::Frame.

# Embree: used when found (and not switched off). Its absence is not an error: CGAL is the fallback.
option(MANHOLE_SIM_USE_EMBREE "Use Embree 3 for ray casting in sim/ when it is found" ON)
set(_sim_embree OFF)
if(MANHOLE_SIM_USE_EMBREE)
  find_package(embree 3 CONFIG QUIET)
  if(embree_FOUND)
    set(_sim_embree ON)
  endif()
endif()
if(_sim_embree)
  message(STATUS "manhole sim: Embree ${embree_VERSION} found, the default backend")
else()
  message(STATUS "manhole sim: no Embree, CGAL AABB tree only")
endif()
# For the package config (static builds must find the same private dependencies).
set(MANHOLE_SIM_EMBREE ${_sim_embree} PARENT_SCOPE)

# The built-in scenarios are the shipped files, byte for byte.
set(_scenario_names straight right-angle single-manhole realistic manhole-free narrow-manhole deck-pipe view-behind-wall)
set(MANHOLE_SIM_BUILTIN_ENTRIES "")
list(LENGTH _scenario_names MANHOLE_SIM_BUILTIN_COUNT)
foreach(_name IN LISTS _scenario_names)
  set(_file ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/${_name}.yaml)
  file(READ ${_file} _text)
  string(APPEND MANHOLE_SIM_BUILTIN_ENTRIES "    {\"${_name}\", R\"manhole_yaml(${_text})manhole_yaml\"},\n")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_file})
endforeach()
configure_file(src/builtin_scenarios.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/builtin_scenarios.cpp @ONLY)

set(_sim_sources
  src/status.cpp src/mesh.cpp src/world_geometry.cpp src/scenario_yaml.cpp src/scenario_validate.cpp src/world.cpp
  src/ray_caster.cpp src/ray_caster_cgal.cpp src/surface_distance.cpp src/sensor_config.cpp src/occlusion.cpp src/simulator.cpp src/vary.cpp src/generate.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/builtin_scenarios.cpp)
set(_sim_private CGAL::CGAL yaml-cpp)
set(_sim_packages CGAL yaml-cpp)
if(_sim_embree)
  list(APPEND _sim_sources src/ray_caster_embree.cpp)
  list(APPEND _sim_private embree)
  list(APPEND _sim_packages embree)
endif()

manhole_add_module(sim
  SOURCES ${_sim_sources}
  PUBLIC_DEPS manhole::sensor manhole::io  # io: the occlusion mask (RobotOcclusion holds an io::OcclusionMask)
  PRIVATE_DEPS ${_sim_private}
  PACKAGES ${_sim_packages}
  COMPONENT_DEPS io sensor geometry)
target_include_directories(manhole_sim PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
if(_sim_embree)
  target_compile_definitions(manhole_sim PRIVATE MANHOLE_SIM_HAVE_EMBREE=1)
endif()
install(DIRECTORY scenarios/ DESTINATION ${CMAKE_INSTALL_DATADIR}/manhole/scenarios FILES_MATCHING PATTERN "*.yaml")

# The simulated-frame setup that the tests and benchmarks of every module share (sim/testing/): header-only,
# not installed, linked only by test and benchmark programs (flight libraries never link it).
if(MANHOLE_BUILD_TESTS OR MANHOLE_BUILD_BENCHMARKS)
  add_library(manhole_sim_testing INTERFACE)
  add_library(manhole::sim_testing ALIAS manhole_sim_testing)
  target_include_directories(manhole_sim_testing INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/testing/include)
  target_link_libraries(manhole_sim_testing INTERFACE manhole::sim)
  # Where ../shared is when a program runs outside ctest (ctest sets MANHOLE_SHARED_DIR).
  target_compile_definitions(manhole_sim_testing INTERFACE MANHOLE_TESTING_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
endif()

if(MANHOLE_BUILD_TESTS)
  manhole_add_gtest(sim_tests
    SOURCES tests/scenario_test.cpp tests/world_test.cpp tests/ray_caster_test.cpp tests/simulator_test.cpp
            tests/occlusion_test.cpp tests/sensor_model_test.cpp tests/vary_test.cpp tests/generate_test.cpp
    LIBS manhole::sim_testing opencv_core opencv_imgcodecs)  # the occlusion tests write mask PNGs
  target_compile_definitions(sim_tests PRIVATE MANHOLE_SIM_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
