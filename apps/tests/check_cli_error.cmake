# SPDX-License-Identifier: GPL-3.0-or-later
# Runs `manhole ${ARGS}` (a command line, separated as a shell would) and requires exit code EXPECT_CODE
# (default 1: bad input) with EXPECT_ERROR on exactly one stderr line: no abort, no uncaught exception,
# no "Run with --help" second line.
include(${CMAKE_CURRENT_LIST_DIR}/expect_one_line.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/manhole_command.cmake)
separate_arguments(args UNIX_COMMAND "${ARGS}")
execute_process(COMMAND ${MANHOLE} ${args} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT DEFINED EXPECT_CODE)
  set(EXPECT_CODE 1)
endif()
if(NOT rc STREQUAL "${EXPECT_CODE}")
  message(FATAL_ERROR "manhole ${ARGS}: exit '${rc}', expected ${EXPECT_CODE}; stderr: ${err}")
endif()
manhole_expect_one_line("${err}" "${EXPECT_ERROR}")
