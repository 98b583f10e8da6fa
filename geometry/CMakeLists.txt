# SPDX-License-Identifier: GPL-3.0-or-later
manhole_add_module(geometry
  SOURCES src/version.cpp src/status.cpp src/plane.cpp src/oriented_box.cpp src/obb3.cpp src/pose.cpp src/clearance.cpp
  PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS CGAL::CGAL
  PACKAGES CGAL)
# <manhole/version.hpp> (include/manhole/version.hpp, the project's version) ships with the lowest module:
# every component depends on geometry, so any of them gives manhole::version().
# CGAL's optimal bounding box needs its Eigen support switched on.
target_compile_definitions(manhole_geometry PRIVATE CGAL_EIGEN3_ENABLED)

if(MANHOLE_BUILD_TESTS)
  # Test-only helpers shared by the modules' tests (not installed): the failing operator new.
  add_library(manhole_geometry_testing INTERFACE)
  add_library(manhole::geometry_testing ALIAS manhole_geometry_testing)
  target_include_directories(manhole_geometry_testing INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/testing/include)
  manhole_add_gtest(geometry_tests
    SOURCES tests/plane_test.cpp tests/random_test.cpp tests/oriented_box_test.cpp tests/pose_test.cpp tests/clearance_test.cpp
            tests/degenerate_inputs_test.cpp tests/statistics_test.cpp tests/looking_at_test.cpp tests/status_test.cpp
            tests/input_checks_test.cpp tests/version_test.cpp
    LIBS manhole::geometry)
  target_compile_definitions(geometry_tests PRIVATE MANHOLE_TEST_PROJECT_VERSION="${PROJECT_VERSION}")
endif()
