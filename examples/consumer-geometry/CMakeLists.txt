# SPDX-License-Identifier: GPL-3.0-or-later
# The smallest outside project: only the geometry component. Against a static install it must find
# CGAL (geometry's private dependency) and nothing else: no OpenCV, OctoMap or OMPL for a program that
# only fits boxes. scripts/test builds it against the shared and the static install.
#   cmake -S examples/consumer-geometry -B build/consumer-geometry -DCMAKE_PREFIX_PATH=<install prefix>
cmake_minimum_required(VERSION 3.22)
project(manhole_consumer_geometry LANGUAGES CXX)
find_package(manhole 0.1 CONFIG REQUIRED COMPONENTS geometry)
message(STATUS "manhole: packages found for a static install: '${manhole_STATIC_PACKAGES}'")
foreach(_pkg IN LISTS manhole_STATIC_PACKAGES)
  if(NOT _pkg STREQUAL "CGAL")
    message(FATAL_ERROR "COMPONENTS geometry pulled in ${_pkg}")
  endif()
endforeach()
foreach(_other IN ITEMS OpenCV octomap ompl yaml-cpp flann)
  if(${_other}_FOUND)
    message(FATAL_ERROR "COMPONENTS geometry found ${_other}")
  endif()
endforeach()
add_executable(consumer_geometry main.cpp)
target_compile_features(consumer_geometry PRIVATE cxx_std_20)
target_link_libraries(consumer_geometry PRIVATE manhole::geometry)
