# SPDX-License-Identifier: GPL-3.0-or-later
# ctest: configuring a project that asks for an unknown component must fail, and say which.
set(prefix ${MANHOLE_BUILD_DIR}/unknown_component_check)
file(REMOVE_RECURSE ${prefix})
execute_process(COMMAND ${CMAKE_COMMAND} --install ${MANHOLE_BUILD_DIR} --prefix ${prefix}/install
  RESULT_VARIABLE rc OUTPUT_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "install into ${prefix}/install failed")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -S ${SOURCE_DIR}/examples/consumer -B ${prefix}/build
  -DCMAKE_PREFIX_PATH=${prefix}/install -DMANHOLE_CONSUMER_COMPONENTS=geometry\;no_such_module
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc EQUAL 0)
  message(FATAL_ERROR "configure with an unknown component succeeded; it must fail")
endif()
if(NOT err MATCHES "unknown component 'no_such_module'")
  message(FATAL_ERROR "configure failed but did not name the unknown component:\n${err}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -S ${SOURCE_DIR}/examples/consumer -B ${prefix}/build_ok
  -DCMAKE_PREFIX_PATH=${prefix}/install RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "configure with the known component failed:\n${err}")
endif()
message(STATUS "unknown component rejected as expected")
