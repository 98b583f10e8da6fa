# SPDX-License-Identifier: GPL-3.0-or-later
include(GenerateExportHeader)
# manhole_add_module(NAME SOURCES ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...] [COMPONENT_DEPS ...] [PACKAGES ...])
# PACKAGES: the packages behind PRIVATE_DEPS (keys of manholeConfig.cmake.in's _manhole_find_package:
# CGAL nlohmann_json OpenCV PCAP yaml-cpp flann octomap Boost ompl embree). A static install's consumer
# must link them too; the package config finds only those of the components asked for.
# One library per module: target manhole_NAME, alias and export name manhole::NAME, headers in
# NAME/include/manhole/NAME, installed with its own export set manhole_NAMETargets.cmake so that the
# package config can tell a known component from an unknown one.
function(manhole_add_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS;COMPONENT_DEPS;PACKAGES" ${ARGN})
  set(target manhole_${name})
  add_library(${target} ${ARG_SOURCES})
  add_library(manhole::${name} ALIAS ${target})
  set_target_properties(${target} PROPERTIES
    EXPORT_NAME ${name}
    OUTPUT_NAME manhole_${name}
    VERSION ${PROJECT_VERSION}
    SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}
    # Installed libraries find each other (io -> sensor -> geometry) without LD_LIBRARY_PATH.
    INSTALL_RPATH "$ORIGIN")
  # Only the public API is exported (MANHOLE_<NAME>_EXPORT from the generated <manhole/NAME/export.hpp>):
  # internals, inline functions and template instantiations (CGAL's, OpenCV's, yaml-cpp's, Eigen's)
  # stay inside the library. Static libraries define MANHOLE_<NAME>_STATIC_DEFINE, PUBLIC so that the
  # library and every consumer (also of the static install) see the macros empty.
  string(TOUPPER ${name} _upper)
  set_target_properties(${target} PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  generate_export_header(${target}
    BASE_NAME MANHOLE_${_upper}
    EXPORT_FILE_NAME ${CMAKE_CURRENT_BINARY_DIR}/include/manhole/${name}/export.hpp)
  get_target_property(_type ${target} TYPE)
  if(_type STREQUAL "STATIC_LIBRARY")
    target_compile_definitions(${target} PUBLIC MANHOLE_${_upper}_STATIC_DEFINE)
  endif()
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_features(${target} PUBLIC cxx_std_20)
  target_link_libraries(${target} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  manhole_warnings(${target})
  install(TARGETS ${target} EXPORT manhole_${name}Targets
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/include/manhole/${name}/export.hpp
    DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/manhole/${name})
  install(EXPORT manhole_${name}Targets NAMESPACE manhole::
    DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/manhole)
  set_property(GLOBAL APPEND PROPERTY MANHOLE_COMPONENTS ${name})
  set_property(GLOBAL PROPERTY MANHOLE_COMPONENT_DEPS_${name} "${ARG_COMPONENT_DEPS}")
  set_property(GLOBAL PROPERTY MANHOLE_COMPONENT_PACKAGES_${name} "${ARG_PACKAGES}")
endfunction()

# -Wall -Wextra -Wpedantic -Wconversion on our code only; third-party headers come in as SYSTEM.
function(manhole_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wconversion -Wshadow)
  if(MANHOLE_WARNINGS_AS_ERRORS)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# manhole_add_gtest(NAME SOURCES ... LIBS ...): one GoogleTest executable registered with ctest.
function(manhole_add_gtest name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  manhole_warnings(${name})
  # One value per property: gtest_discover_tests splits a ';' list into separate property arguments,
  # which left MANHOLE_SHARED_DIR unset (tests fell back to compiled-in paths).
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "MANHOLE_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
               ENVIRONMENT_MODIFICATION "MANHOLE_SHARED_DIR=set:${PROJECT_SOURCE_DIR}/../shared")
endfunction()
