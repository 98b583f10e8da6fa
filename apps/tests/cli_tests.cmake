# SPDX-License-Identifier: GPL-3.0-or-later
# The command as a test bench drives it: exit codes, one-line errors on stderr, the JSON written.
set(_ex ${PROJECT_SOURCE_DIR}/examples)
add_test(NAME cli_fit_example
  COMMAND ${CMAKE_COMMAND} -DMANHOLE=$<TARGET_FILE:manhole> -DIN=${_ex}/rim.xyz -DOUT=${CMAKE_CURRENT_BINARY_DIR}/cli_fit.json
          -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/check_fit_json.cmake)
add_test(NAME cli_help COMMAND manhole --help)
set_tests_properties(cli_help PROPERTIES PASS_REGULAR_EXPRESSION "fit")
add_test(NAME cli_version COMMAND manhole --version)
set_tests_properties(cli_version PROPERTIES PASS_REGULAR_EXPRESSION "manhole ${PROJECT_VERSION}")
add_test(NAME cli_no_subcommand COMMAND manhole)
set_tests_properties(cli_no_subcommand PROPERTIES WILL_FAIL TRUE)

# Bad inputs: non-zero exit and a single clear line (checked by check_fit_error.cmake).
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/cli_inputs)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/cli_inputs/two_points.xyz "0 0 0\n1 0 0\n")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/cli_inputs/bad_line.xyz "0 0 0\n1 zero 0\n0 1 0\n")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/cli_inputs/collinear.xyz "0 0 0\n1 1 1\n2 2 2\n3 3 3\n")
foreach(case IN ITEMS "missing_file|/nonexistent/points.xyz|cannot open file"
                      "too_few|${CMAKE_CURRENT_BINARY_DIR}/cli_inputs/two_points.xyz|3 needed"
                      "unparsable|${CMAKE_CURRENT_BINARY_DIR}/cli_inputs/bad_line.xyz|bad_line.xyz:2: 'zero' is not a finite number"
                      "collinear|${CMAKE_CURRENT_BINARY_DIR}/cli_inputs/collinear.xyz|collinear")
  string(REPLACE "|" ";" parts "${case}")
  list(GET parts 0 name)
  list(GET parts 1 input)
  list(GET parts 2 expect)
  add_test(NAME cli_fit_error_${name}
    COMMAND ${CMAKE_COMMAND} -DMANHOLE=$<TARGET_FILE:manhole> -DIN=${input} -DEXPECT=${expect}
            -DOUT=${CMAKE_CURRENT_BINARY_DIR}/cli_inputs/${name}.json -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/check_fit_error.cmake)
endforeach()
