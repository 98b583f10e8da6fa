# SPDX-License-Identifier: GPL-3.0-or-later
cmake_minimum_required(VERSION 3.22)
# The version is written once, in geometry/include/manhole/version.hpp (MANHOLE_VERSION_MAJOR/MINOR/PATCH).
file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/geometry/include/manhole/version.hpp _manhole_version_lines
     REGEX "^#define MANHOLE_VERSION_(MAJOR|MINOR|PATCH) [0-9]+$")
foreach(_part MAJOR MINOR PATCH)
  string(REGEX MATCH "MANHOLE_VERSION_${_part} ([0-9]+)" _m "${_manhole_version_lines}")
  if(NOT _m)
    message(FATAL_ERROR "geometry/include/manhole/version.hpp: no MANHOLE_VERSION_${_part}")
  endif()
  set(_manhole_version_${_part} ${CMAKE_MATCH_1})
endforeach()
project(manhole VERSION ${_manhole_version_MAJOR}.${_manhole_version_MINOR}.${_manhole_version_PATCH} LANGUAGES CXX
        DESCRIPTION "Manhole detection and traversal for ballast-tank exploration with aerial robots")

# The build type is the user's choice; scripts/ pass RelWithDebInfo. Nothing is forced here.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(BUILD_SHARED_LIBS "Build the manhole libraries as shared libraries" ON)
option(MANHOLE_BUILD_TESTS "Build unit and property tests" ON)
option(MANHOLE_BUILD_BENCHMARKS "Build Google Benchmark programs" ON)
option(MANHOLE_BUILD_APPS "Build the manhole command" ON)
option(MANHOLE_SANITIZE "Build everything with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(MANHOLE_WARNINGS_AS_ERRORS "Treat warnings in our own code as errors" OFF)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
include(cmake/ManholeModule.cmake)

if(MANHOLE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Debian packages (see scripts/deps): every dependency is found once here.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(CGAL 5.5 REQUIRED)

if(MANHOLE_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

# Modules, in dependency order: geometry -> sensor -> (sim, io, detection, planning) -> closedloop; apps.
add_subdirectory(geometry)
find_package(nlohmann_json 3.10 REQUIRED)
add_subdirectory(sensor)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
# Ouster recordings (io/ouster_pcap): Debian libpcap-dev ships libpcap.pc.
find_package(PkgConfig REQUIRED)
pkg_check_modules(PCAP REQUIRED IMPORTED_TARGET libpcap)
add_subdirectory(io)
find_package(yaml-cpp REQUIRED)
add_subdirectory(sim)
# FLANN (the tracker's kd-tree) is header-only in use: flann::flann_cpp_s is an empty archive that carries
# the include path and lz4 (FLANN's index serialisation calls it). Not pkg-config flann: that adds HDF5 and MPI.
find_package(flann 1.9 REQUIRED CONFIG)
include(cmake/reroot_imported.cmake)
manhole_reroot_imported(flann::flann flann::flann_cpp flann::flann_s flann::flann_cpp_s)
add_subdirectory(detection)
add_subdirectory(overlay)  # the detector's picture (image codecs), apart from the flight library
# The volumetric map (Debian liboctomap-dev: imported targets octomap, octomath) and the planner's
# Dijkstra (Boost.Graph, header-only in use).
find_package(octomap 1.9 REQUIRED CONFIG)
find_package(Boost 1.74 REQUIRED)
# The map's per-voxel return moments (surface voxels): Debian robin-map-dev, header-only, used in one .cpp.
find_package(tsl-robin-map 1.0 REQUIRED CONFIG)
find_package(ompl 1.5 REQUIRED)  # planning: alignment paths (variables OMPL_INCLUDE_DIRS, OMPL_LIBRARIES)
add_subdirectory(planning)
add_subdirectory(mission)
add_subdirectory(closedloop)
if(MANHOLE_BUILD_TESTS OR MANHOLE_FUZZ)  # replay tests with the tests; libFuzzer targets with MANHOLE_FUZZ (clang)
  add_subdirectory(fuzz)
endif()

if(MANHOLE_BUILD_APPS)
  find_package(CLI11 REQUIRED)
  add_subdirectory(apps)
endif()

if(MANHOLE_BUILD_TESTS)
  find_package(rapidcheck REQUIRED)
  add_subdirectory(property_tests)
endif()

if(MANHOLE_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

# ---- package config: find_package(manhole 0.1 CONFIG REQUIRED COMPONENTS geometry) ----
set(MANHOLE_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/manhole)
get_property(MANHOLE_COMPONENTS GLOBAL PROPERTY MANHOLE_COMPONENTS)
set(MANHOLE_COMPONENT_DEP_LINES "")
foreach(_c IN LISTS MANHOLE_COMPONENTS)
  get_property(_deps GLOBAL PROPERTY MANHOLE_COMPONENT_DEPS_${_c})
  get_property(_pkgs GLOBAL PROPERTY MANHOLE_COMPONENT_PACKAGES_${_c})
  string(APPEND MANHOLE_COMPONENT_DEP_LINES "set(_manhole_deps_${_c} \"${_deps}\")\n")
  string(APPEND MANHOLE_COMPONENT_DEP_LINES "set(_manhole_packages_${_c} \"${_pkgs}\")\n")
endforeach()
# Public structs hold fixed-size vectorizable Eigen members (Frame::pose, Detection::orientation, the
# metadata matrices): their layout follows EIGEN_MAX_STATIC_ALIGN_BYTES, which the compiler flags decide
# (-mavx gives 32 on x86-64, the default 16). The value the library is built with goes into the package
# config, which checks at find_package time that the consumer's flags give the same (docs/integration.md).
set(MANHOLE_EIGEN_MAX_STATIC_ALIGN_BYTES "")
foreach(MANHOLE_PROBE_ALIGN IN ITEMS 16 32 64 8 0)
  configure_file(cmake/eigen_align_probe.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/eigen_align_probe/probe_${MANHOLE_PROBE_ALIGN}.cpp @ONLY)
  try_compile(_manhole_align_ok ${CMAKE_CURRENT_BINARY_DIR}/eigen_align_probe/build_${MANHOLE_PROBE_ALIGN}
    SOURCES ${CMAKE_CURRENT_BINARY_DIR}/eigen_align_probe/probe_${MANHOLE_PROBE_ALIGN}.cpp
    LINK_LIBRARIES Eigen3::Eigen CXX_STANDARD 20)
  if(_manhole_align_ok)
    set(MANHOLE_EIGEN_MAX_STATIC_ALIGN_BYTES ${MANHOLE_PROBE_ALIGN})
    break()
  endif()
endforeach()
if(MANHOLE_EIGEN_MAX_STATIC_ALIGN_BYTES STREQUAL "")
  message(FATAL_ERROR "manhole: cannot tell EIGEN_MAX_STATIC_ALIGN_BYTES for these compiler flags")
endif()
message(STATUS "manhole: Eigen's EIGEN_MAX_STATIC_ALIGN_BYTES is ${MANHOLE_EIGEN_MAX_STATIC_ALIGN_BYTES}")
set(MANHOLE_PROBE_ALIGN "@MANHOLE_EIGEN_MAX_STATIC_ALIGN_BYTES@")  # the consumer's probe expects the built value
configure_file(cmake/eigen_align_probe.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/eigen_align_probe.cpp.in @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/eigen_align_probe.cpp.in DESTINATION ${MANHOLE_INSTALL_CMAKEDIR})
configure_package_config_file(cmake/manholeConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/manholeConfig.cmake
  INSTALL_DESTINATION ${MANHOLE_INSTALL_CMAKEDIR})
# 0.x: a minor version may break the API, so only the same minor version is compatible.
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/manholeConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/manholeConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/manholeConfigVersion.cmake
        DESTINATION ${MANHOLE_INSTALL_CMAKEDIR})
install(FILES LICENSE README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})

if(MANHOLE_BUILD_TESTS)
  # The installed package is checked by scripts/test (it builds examples/consumer against it).
  # Here: asking for a component that does not exist must fail at configure time.
  # The folders are the architecture: flight code does not include the simulator.
  # REQ: MIS-005
  add_test(NAME layering_flight_code_has_no_simulator
    COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/check_layering.cmake)
  # REQ: BLD-005
  add_test(NAME package_refuses_another_eigen_alignment
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cmake/check_eigen_align.sh ${CMAKE_CURRENT_BINARY_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(package_refuses_another_eigen_alignment PROPERTIES PASS_REGULAR_EXPRESSION "eigen alignment check OK")
  # REQ: BLD-001
  add_test(NAME package_unknown_component_fails
    COMMAND ${CMAKE_COMMAND} -DMANHOLE_BUILD_DIR=${CMAKE_CURRENT_BINARY_DIR}
            -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/check_unknown_component.cmake)
  # The API reference: Doxygen over the public headers with warnings as errors (scripts/docs; about 1 s).
  find_program(MANHOLE_DOXYGEN doxygen)
  if(MANHOLE_DOXYGEN)
    # REQ: BLD-007
    add_test(NAME api_reference_has_no_warning COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts/docs)
    set_tests_properties(api_reference_has_no_warning PROPERTIES
      ENVIRONMENT "MANHOLE_DOCS_OUT=${CMAKE_CURRENT_BINARY_DIR}/api-reference" PASS_REGULAR_EXPRESSION "docs: clean")
  endif()
endif()
