# SPDX-License-Identifier: GPL-3.0-or-later
# The one `manhole` command (fit, simulate, detect, ablation, explore). The point-text reader lives here until io/ takes it over.
find_package(Threads REQUIRED)
add_library(manhole_apps_core STATIC src/data_files.cpp src/point_text.cpp src/fit_command.cpp src/simulate_command.cpp src/detect_command.cpp src/ablation.cpp src/explore_command.cpp src/mission_command.cpp src/mission_picture.cpp src/recording_command.cpp src/campaign_command.cpp)
target_include_directories(manhole_apps_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(manhole_apps_core PUBLIC manhole::geometry manhole::sim manhole::io manhole::detection manhole::overlay manhole::closedloop nlohmann_json::nlohmann_json
                      PRIVATE opencv_core opencv_imgproc opencv_imgcodecs Threads::Threads)
# The studies and the closed loop default to the real OS0-64 calibration. It ships with the tool in
# <prefix>/share/manhole/sensors/ and is found relative to the executable (data_files.cpp): the installed
# tool does not depend on the checkout. The build tree gets the same layout (<build>/share/manhole).
file(RELATIVE_PATH MANHOLE_DATA_FROM_BIN "/${CMAKE_INSTALL_BINDIR}" "/${CMAKE_INSTALL_DATADIR}/manhole")
set(_manhole_calibration "${PROJECT_SOURCE_DIR}/../shared/sensors/os0-64-rmf-owl.json")
if(EXISTS "${_manhole_calibration}")
  configure_file("${_manhole_calibration}" "${CMAKE_CURRENT_BINARY_DIR}/${MANHOLE_DATA_FROM_BIN}/sensors/os0-64-rmf-owl.json" COPYONLY)
  install(FILES "${_manhole_calibration}" DESTINATION ${CMAKE_INSTALL_DATADIR}/manhole/sensors)
else()
  message(STATUS "manhole: ${_manhole_calibration} not found; the tool defaults to the nominal OS0-64")
endif()
set_source_files_properties(src/data_files.cpp PROPERTIES COMPILE_DEFINITIONS "MANHOLE_DATA_FROM_BIN=\"${MANHOLE_DATA_FROM_BIN}\"")
target_compile_definitions(manhole_apps_core PRIVATE MANHOLE_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
manhole_warnings(manhole_apps_core)

add_executable(manhole src/main.cpp)
target_link_libraries(manhole PRIVATE manhole_apps_core CLI11::CLI11)
manhole_warnings(manhole)
set_target_properties(manhole PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
install(TARGETS manhole RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

if(MANHOLE_BUILD_TESTS)
  manhole_add_gtest(apps_tests SOURCES tests/point_text_test.cpp tests/fit_command_test.cpp tests/detect_command_test.cpp tests/ablation_test.cpp tests/report_json_test.cpp tests/campaign_test.cpp LIBS manhole_apps_core manhole::sim_testing)
  include(${CMAKE_CURRENT_SOURCE_DIR}/tests/cli_tests.cmake)
endif()
