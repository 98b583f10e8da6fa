# SPDX-License-Identifier: GPL-3.0-or-later
# The command as a test bench drives it: exit codes, one-line errors on stderr, the JSON written.
set(_ex ${PROJECT_SOURCE_DIR}/examples)
# The generated check scripts below include the shared stderr check from beside them.
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/tests/expect_one_line.cmake ${CMAKE_CURRENT_BINARY_DIR}/expect_one_line.cmake COPYONLY)
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/tests/manhole_command.cmake ${CMAKE_CURRENT_BINARY_DIR}/manhole_command.cmake COPYONLY)
# The tool as the check scripts get it: its path and, in a cross build, the emulator that runs it
# (tests/manhole_command.cmake puts it in front); shell commands put ${_emulator} in front themselves.
set(_manhole -DMANHOLE=$<TARGET_FILE:manhole>)
set(_emulator "")
if(CMAKE_CROSSCOMPILING AND CMAKE_CROSSCOMPILING_EMULATOR)
  list(JOIN CMAKE_CROSSCOMPILING_EMULATOR " " _emulator)
  list(APPEND _manhole "-DMANHOLE_EMULATOR=${_emulator}")
endif()
# REQ: APP-001
add_test(NAME cli_fit_example
  COMMAND ${CMAKE_COMMAND} ${_manhole} -DIN=${_ex}/rim.xyz -DOUT=${CMAKE_CURRENT_BINARY_DIR}/cli_fit.json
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
                      "collinear|${CMAKE_CURRENT_BINARY_DIR}/cli_inputs/collinear.xyz|collinear"
                      # 1 um wide over 3.7 m after rounding to 6 decimals: below the default tolerances
                      "collinear_6_decimals|${CMAKE_CURRENT_SOURCE_DIR}/tests/data/line_6_decimals.xyz|m of a line (tolerance 3.7e-06 m)")
  string(REPLACE "|" ";" parts "${case}")
  list(GET parts 0 name)
  list(GET parts 1 input)
  list(GET parts 2 expect)
  add_test(NAME cli_fit_error_${name}
    COMMAND ${CMAKE_COMMAND} ${_manhole} -DIN=${input} -DEXPECT=${expect}
            -DOUT=${CMAKE_CURRENT_BINARY_DIR}/cli_inputs/${name}.json -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/check_fit_error.cmake)
endforeach()

# ---- manhole simulate: an organized 64 x W PCD with the pose in VIEWPOINT, the range PNG, one-line errors.
# The check script is written here (into the build dir) so that it sits next to its outputs.
set(_sim_out ${CMAKE_CURRENT_BINARY_DIR}/cli_simulate)
file(MAKE_DIRECTORY ${_sim_out})
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/check_simulate.cmake [=[
# SPDX-License-Identifier: GPL-3.0-or-later
include(${CMAKE_CURRENT_LIST_DIR}/expect_one_line.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/manhole_command.cmake)
# Runs `manhole simulate ${ARGS}`; with EXPECT_ERROR it must fail with that text on one stderr line and
# write nothing; otherwise OUT must be a PCD of HEIGHT 64, WIDTH ${WIDTH}, VIEWPOINT ${VIEWPOINT}.
file(REMOVE ${OUT} ${PNG})
separate_arguments(args UNIX_COMMAND "${ARGS}")
execute_process(COMMAND ${MANHOLE} simulate ${args} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(DEFINED EXPECT_ERROR)
  if(rc EQUAL 0)
    message(FATAL_ERROR "manhole simulate ${ARGS} succeeded; expected '${EXPECT_ERROR}'")
  endif()
  manhole_expect_one_line("${err}" "${EXPECT_ERROR}")
  if(EXISTS ${OUT})
    message(FATAL_ERROR "an output file was written for bad input")
  endif()
  return()
endif()
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "manhole simulate ${ARGS} failed (${rc}): ${err}")
endif()
file(STRINGS ${OUT} header LIMIT_COUNT 16)
foreach(line "HEIGHT 64" "WIDTH ${WIDTH}" "POINTS ${POINTS}" "VIEWPOINT ${VIEWPOINT}" "FIELDS x y z range" "DATA binary")
  list(FIND header "${line}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "${OUT}: no header line '${line}' in: ${header}")
  endif()
endforeach()
file(SIZE ${OUT} bytes)
math(EXPR min_bytes "${POINTS} * 16")
if(bytes LESS min_bytes)
  message(FATAL_ERROR "${OUT} has ${bytes} bytes, fewer than ${POINTS} points of 16 bytes")
endif()
if(DEFINED PNG AND NOT EXISTS ${PNG})
  message(FATAL_ERROR "no range PNG ${PNG}")
endif()
message(STATUS "${out}")
]=])
set(_check_sim ${CMAKE_CURRENT_BINARY_DIR}/check_simulate.cmake)
# REQ: APP-001
add_test(NAME cli_simulate_straight
  COMMAND ${CMAKE_COMMAND} ${_manhole} -DOUT=${_sim_out}/straight.pcd -DPNG=${_sim_out}/straight.png
          "-DARGS=--scenario builtin:straight --pose 1,1.8,1.2,0,0,0 --seed 3 --out ${_sim_out}/straight.pcd --range-png ${_sim_out}/straight.png"
          -DWIDTH=1024 -DPOINTS=65536 "-DVIEWPOINT=1 1.8 1.2 1 0 0 0" -P ${_check_sim})
# The real calibration at 2048 columns, the pose defaulting to the scenario start (1.5 1.8 1.2 in realistic).
add_test(NAME cli_simulate_real_sensor_default_pose
  COMMAND ${CMAKE_COMMAND} ${_manhole} -DOUT=${_sim_out}/realistic.pcd
          "-DARGS=--scenario ${PROJECT_SOURCE_DIR}/sim/scenarios/realistic.yaml --sensor ${PROJECT_SOURCE_DIR}/../shared/sensors/os0-64-rmf-owl.json --columns 2048 --out ${_sim_out}/realistic.pcd"
          -DWIDTH=2048 -DPOINTS=131072 "-DVIEWPOINT=1.5 1.8 1.2 1 0 0 0" -P ${_check_sim})
# The cage frame model: 4 struts ray-cast around the sensor (their returns are real points, the frame keeps its size).
add_test(NAME cli_simulate_cage
  COMMAND ${CMAKE_COMMAND} ${_manhole} -DOUT=${_sim_out}/cage.pcd
          "-DARGS=--scenario builtin:single-manhole --cage 4 --cage-radius-m 0.3 --out ${_sim_out}/cage.pcd"
          -DWIDTH=1024 -DPOINTS=65536 "-DVIEWPOINT=2 2 1.2 1 0 0 0" -P ${_check_sim})
add_test(NAME cli_simulate_help COMMAND manhole simulate --help)
set_tests_properties(cli_simulate_help PROPERTIES PASS_REGULAR_EXPRESSION "default: the scenario's start")
foreach(case IN ITEMS "unknown_builtin|--scenario builtin:curved|unknown built-in scenario 'curved'"
                      "missing_scenario|--scenario /nonexistent/tank.yaml|/nonexistent/tank.yaml: cannot open file"
                      "bad_pose|--scenario builtin:straight --pose 1,2,3|6 needed"
                      "pose_not_a_number|--scenario builtin:straight --pose 1,2,x,0,0,0|'x' is not a finite number"
                      "pose_outside|--scenario builtin:straight --pose 20,1,1,0,0,0|not inside a compartment"
                      "missing_sensor|--scenario builtin:straight --sensor /nonexistent/meta.json|/nonexistent/meta.json"
                      "missing_mask|--scenario builtin:straight --mask /nonexistent/mask.png|--mask: /nonexistent/mask.png"
                      "negative_cage|--scenario builtin:straight --cage -1|--cage: the strut count must be >= 0"
                      "cage_zero_radius|--scenario builtin:straight --cage 4 --cage-strut-radius-m 0|--cage: ")
  string(REPLACE "|" ";" parts "${case}")
  list(GET parts 0 name)
  list(GET parts 1 args)
  list(GET parts 2 expect)
  add_test(NAME cli_simulate_error_${name}
    COMMAND ${CMAKE_COMMAND} ${_manhole} -DOUT=${_sim_out}/${name}.pcd
            "-DARGS=${args} --out ${_sim_out}/${name}.pcd" "-DEXPECT_ERROR=${expect}" -P ${_check_sim})
endforeach()

# ---- manhole generate (issue 26): a seeded 30-compartment tank, the same bytes as the documented example,
# read back by manhole simulate (its start, the middle of c1, is the frame's VIEWPOINT); bad K in one line.
set(_gen_out ${CMAKE_CURRENT_BINARY_DIR}/cli_generate)
file(MAKE_DIRECTORY ${_gen_out})
set(_gen_cmd ${_manhole} -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/check_command.cmake)
add_test(NAME cli_generate_30
  COMMAND ${CMAKE_COMMAND} "-DARGS=generate --seed 1 --compartments 30 --out ${_gen_out}/tank.yaml" -DFILES=${_gen_out}/tank.yaml
          "-DSTDOUT=30 compartments" ${_gen_cmd})
set_tests_properties(cli_generate_30 PROPERTIES FIXTURES_SETUP generated_tank)
add_test(NAME cli_generate_30_is_the_documented_example
  COMMAND ${CMAKE_COMMAND} -E compare_files ${_gen_out}/tank.yaml ${PROJECT_SOURCE_DIR}/docs/examples/generated-30.yaml)
set_tests_properties(cli_generate_30_is_the_documented_example PROPERTIES FIXTURES_REQUIRED generated_tank)
add_test(NAME cli_simulate_generated
  COMMAND ${CMAKE_COMMAND} ${_manhole} -DOUT=${_sim_out}/generated.pcd
          "-DARGS=--scenario ${_gen_out}/tank.yaml --out ${_sim_out}/generated.pcd"
          -DWIDTH=1024 -DPOINTS=65536 "-DVIEWPOINT=1.213 1.451 0.932 1 0 0 0" -P ${_check_sim})
set_tests_properties(cli_simulate_generated PROPERTIES FIXTURES_REQUIRED generated_tank)
foreach(case IN ITEMS "k_3|--seed 1 --compartments 3|generate: compartments: 3 is outside 4..30"
                      "k_31|--seed 1 --compartments 31|generate: compartments: 31 is outside 4..30"
                      "negative_seed|--seed -1 --compartments 8|--seed: '-1' is not an integer"
                      "unwritable|--seed 1 --compartments 8 --out /nonexistent/dir/tank.yaml|cannot write /nonexistent/dir/tank.yaml")
  string(REPLACE "|" ";" parts "${case}")
  list(GET parts 0 name)
  list(GET parts 1 args)
  list(GET parts 2 expect)
  set(_exit 1)
  if(name STREQUAL "unwritable")
    set(_exit 2)
  else()
    string(APPEND args " --out ${_gen_out}/${name}.yaml")
  endif()
  add_test(NAME cli_generate_error_${name}
    COMMAND ${CMAKE_COMMAND} "-DARGS=generate ${args}" "-DEXPECT_ERROR=${expect}" -DEXPECT_EXIT=${_exit} ${_gen_cmd})
endforeach()

# ---- manhole detect: a simulated frame (fixture), the manhole found where the scenario has it, the files
# written, one-line errors with exit 1 (bad input) or 2 (unreadable or unwritable file).
set(_det ${CMAKE_CURRENT_BINARY_DIR}/cli_detect)
file(MAKE_DIRECTORY ${_det})
set(_check_det ${CMAKE_CURRENT_SOURCE_DIR}/tests/check_detect.cmake)
set(_owl ${PROJECT_SOURCE_DIR}/../shared/sensors/os0-64-rmf-owl.json)
# builtin:single-manhole from its start pose, 2 m in front of the 0.6 x 0.8 m manhole centred at (3.995, 2, 1.2).
add_test(NAME cli_detect_setup_single_manhole
  COMMAND ${CMAKE_COMMAND} ${_manhole} -DOUT=${_det}/single.pcd -DPNG=${_det}/single.png
          "-DARGS=--scenario builtin:single-manhole --sensor ${_owl} --columns 1024 --out ${_det}/single.pcd --range-png ${_det}/single.png"
          -DWIDTH=1024 -DPOINTS=65536 "-DVIEWPOINT=2 2 1.2 1 0 0 0" -P ${_check_sim})
set_tests_properties(cli_detect_setup_single_manhole PROPERTIES FIXTURES_SETUP detect_single_manhole)
# The nominal sensor at 512 columns: its range PNG is a mask of the wrong size, its rays are not the real sensor's.
add_test(NAME cli_detect_setup_nominal_512
  COMMAND ${CMAKE_COMMAND} ${_manhole} -DOUT=${_det}/nominal512.pcd -DPNG=${_det}/nominal512.png
          "-DARGS=--scenario builtin:single-manhole --columns 512 --out ${_det}/nominal512.pcd --range-png ${_det}/nominal512.png"
          -DWIDTH=512 -DPOINTS=32768 "-DVIEWPOINT=2 2 1.2 1 0 0 0" -P ${_check_sim})
set_tests_properties(cli_detect_setup_nominal_512 PROPERTIES FIXTURES_SETUP detect_nominal_512)

# REQ: APP-001
add_test(NAME cli_detect_single_manhole
  COMMAND ${CMAKE_COMMAND} ${_manhole} -DOUT=${_det}/single.json -DOVERLAY=${_det}/single_overlay.png
          "-DARGS=--cloud ${_det}/single.pcd --overlay ${_det}/single_overlay.png" -DDETECTIONS=1
          "-DPOSITION=3.995;2.0;1.2" -P ${_check_det})
add_test(NAME cli_detect_single_manhole_with_sensor
  COMMAND ${CMAKE_COMMAND} ${_manhole} -DOUT=${_det}/single_sensor.json
          "-DARGS=--cloud ${_det}/single.pcd --sensor ${_owl}" -DDETECTIONS=1 "-DPOSITION=3.995;2.0;1.2" -P ${_check_det})
# REQ: PERF-001
add_test(NAME cli_detect_repeat
  COMMAND ${CMAKE_COMMAND} ${_manhole} -DOUT=${_det}/repeat.json
          "-DARGS=--cloud ${_det}/single.pcd --repeat 5" -DRUNS=5 "-DPOSITION=3.995;2.0;1.2" -P ${_check_det})
# --threads 1: one OpenCV thread (the flight setting), said in the JSON, the same detection.
add_test(NAME cli_detect_one_thread
  COMMAND ${CMAKE_COMMAND} ${_manhole} -DOUT=${_det}/one_thread.json
          "-DARGS=--cloud ${_det}/single.pcd --threads 1 --repeat 3" -DRUNS=3 -DTHREADS=1 "-DPOSITION=3.995;2.0;1.2"
          -P ${_check_det})
file(WRITE ${_det}/plane_distance.yaml "plane_distance_m: 0.12\nwrap: wrap\n")
add_test(NAME cli_detect_config
  COMMAND ${CMAKE_COMMAND} ${_manhole} -DOUT=${_det}/config.json
          "-DARGS=--cloud ${_det}/single.pcd --config ${_det}/plane_distance.yaml"
          "-DCONFIG=plane_distance_m=0.12;wrap=wrap;occlusion_mask_pixels=0" -P ${_check_det})
set_tests_properties(cli_detect_single_manhole cli_detect_single_manhole_with_sensor cli_detect_repeat cli_detect_config
  cli_detect_one_thread PROPERTIES FIXTURES_REQUIRED detect_single_manhole)
add_test(NAME cli_detect_print_config COMMAND manhole detect --print-config --config ${_det}/plane_distance.yaml)
set_tests_properties(cli_detect_print_config PROPERTIES PASS_REGULAR_EXPRESSION "plane_distance_m: 0.12[0-9]*\nmin_inlier_fraction: ")
add_test(NAME cli_detect_help COMMAND manhole detect --help)
set_tests_properties(cli_detect_help PROPERTIES PASS_REGULAR_EXPRESSION "--repeat")

file(WRITE ${_det}/unorganized.pcd "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n1 0 0\n0 1 0\n0 0 1\n")
file(WRITE ${_det}/bad_key.yaml "canny_low: 20\ncanny_lo: 3\n")
foreach(case IN ITEMS "missing_cloud|--cloud /nonexistent/frame.pcd|2|/nonexistent/frame.pcd: cannot open"
                      "unorganized|--cloud ${_det}/unorganized.pcd|1|the detector needs an organized cloud (HEIGHT > 1)"
                      "bad_config_key|--cloud ${_det}/single.pcd --config ${_det}/bad_key.yaml|1|canny_lo: unknown key"
                      "missing_config|--cloud ${_det}/single.pcd --config /nonexistent/detector.yaml|2|/nonexistent/detector.yaml"
                      "mask_wrong_size|--cloud ${_det}/single.pcd --mask ${_det}/nominal512.png|1|64 x 512 pixels but the frame is 64 x 1024"
                      "missing_mask|--cloud ${_det}/single.pcd --mask /nonexistent/mask.png|2|--mask: /nonexistent/mask.png"
                      "repeat_zero|--cloud ${_det}/single.pcd --repeat 0|1|--repeat: must be >= 1, not 0"
                      "threads_zero|--cloud ${_det}/single.pcd --threads 0|1|--threads: Value 0 not in range 1 to 256"
                      "sensor_mismatch|--cloud ${_det}/nominal512.pcd --sensor ${_owl}|1|does not match the sensor metadata"
                      "missing_sensor|--cloud ${_det}/single.pcd --sensor /nonexistent/meta.json|2|/nonexistent/meta.json"
                      "unwritable_overlay|--cloud ${_det}/single.pcd --overlay /nonexistent/overlay.png|2|/nonexistent/overlay.png: cannot write")
  string(REPLACE "|" ";" parts "${case}")
  list(GET parts 0 name)
  list(GET parts 1 args)
  list(GET parts 2 code)
  list(GET parts 3 expect)
  add_test(NAME cli_detect_error_${name}
    COMMAND ${CMAKE_COMMAND} ${_manhole} -DOUT=${_det}/${name}.json
            "-DARGS=${args}" "-DEXPECT_ERROR=${expect}" -DEXPECT_EXIT=${code} -P ${_check_det})
  set_tests_properties(cli_detect_error_${name} PROPERTIES FIXTURES_REQUIRED "detect_single_manhole;detect_nominal_512")
endforeach()
# --json missing (checked by run_detect, so that --print-config needs no files), and unwritable.
add_test(NAME cli_detect_error_no_json
  COMMAND ${CMAKE_COMMAND} ${_manhole} -DOUT=${_det}/no_json.json -DNO_JSON_ARG=1
          "-DARGS=--cloud ${_det}/single.pcd" "-DEXPECT_ERROR=--json is required" -P ${_check_det})
add_test(NAME cli_detect_error_unwritable_json
  COMMAND ${CMAKE_COMMAND} ${_manhole} -DOUT=/nonexistent/out.json
          "-DARGS=--cloud ${_det}/single.pcd" "-DEXPECT_ERROR=/nonexistent/out.json: cannot write" -DEXPECT_EXIT=2
          -P ${_check_det})
set_tests_properties(cli_detect_error_no_json cli_detect_error_unwritable_json PROPERTIES FIXTURES_REQUIRED detect_single_manhole)

# ---- manhole ablation: the quick grids write their files; bad input is one line on stderr.
# REQ: APP-003
add_test(NAME cli_ablation_viewing_angle_quick
  COMMAND manhole ablation --study viewing-angle --quick --jobs 2 --out ${CMAKE_CURRENT_BINARY_DIR}/cli_ablation/va)
set_tests_properties(cli_ablation_viewing_angle_quick PROPERTIES
  PASS_REGULAR_EXPRESSION "viewing_angle_heatmap.png" ENVIRONMENT "MANHOLE_SHARED_DIR=${PROJECT_SOURCE_DIR}/../shared")
add_test(NAME cli_ablation_occlusion_quick
  COMMAND manhole ablation --study occlusion --quick --frames 2 --out ${CMAKE_CURRENT_BINARY_DIR}/cli_ablation/oc)
set_tests_properties(cli_ablation_occlusion_quick PROPERTIES
  PASS_REGULAR_EXPRESSION "occlusion_topdown.png" ENVIRONMENT "MANHOLE_SHARED_DIR=${PROJECT_SOURCE_DIR}/../shared")
add_test(NAME cli_ablation_error_unknown_manhole
  COMMAND manhole ablation --study viewing-angle --quick --manhole m7 --out ${CMAKE_CURRENT_BINARY_DIR}/cli_ablation/bad)
set_tests_properties(cli_ablation_error_unknown_manhole PROPERTIES WILL_FAIL TRUE)
add_test(NAME cli_ablation_error_message
  COMMAND ${CMAKE_COMMAND} -E env sh -c "${_emulator} $<TARGET_FILE:manhole> ablation --study viewing-angle --quick --manhole m7 --out ${CMAKE_CURRENT_BINARY_DIR}/cli_ablation/bad 2>&1 || true")
set_tests_properties(cli_ablation_error_message PROPERTIES PASS_REGULAR_EXPRESSION "no manhole 'm7'")

# ---- Bad numbers on the command line, of every subcommand: one line on stderr naming the option and the
# token, exit 1 (no abort from an uncaught std::stod exception, no partial parse of "0x" as 0, no negative
# seed wrapped to 2^64 - 1).
set(_bad_out ${CMAKE_CURRENT_BINARY_DIR}/cli_bad_numbers)
foreach(case IN ITEMS
    "ablation_azimuth_word|ablation --study viewing-angle --azimuth a 0 10 --out ${_bad_out}|--azimuth: 'a' is not a finite number"
    "ablation_azimuth_overflow|ablation --study viewing-angle --azimuth -70 1e400 10 --out ${_bad_out}|--azimuth: '1e400' is not a finite number"
    "ablation_azimuth_nan|ablation --study viewing-angle --azimuth -70 0 nan --out ${_bad_out}|--azimuth: 'nan' is not a finite number"
    "ablation_elevation_partial|ablation --study viewing-angle --elevation 0x 40 10 --out ${_bad_out}|--elevation: '0x' is not a finite number"
    "ablation_distance_trailing|ablation --study occlusion --distance 0.5 3m 0.5 --out ${_bad_out}|--distance: '3m' is not a finite number"
    "ablation_frames_fraction|ablation --study viewing-angle --frames 2.5 --out ${_bad_out}|--frames"
    "ablation_seed_negative|ablation --study viewing-angle --seed -1 --out ${_bad_out}|--seed: '-1' is not an integer in [0, 18446744073709551615]"
    "fit_seed_word|fit --in points.xyz --json f.json --seed abc|--seed: 'abc' is not an integer in [0, 18446744073709551615]"
    "fit_distance_trailing|fit --in points.xyz --json f.json --plane-distance-m 0.1x|--plane-distance-m"
    "simulate_noise_word|simulate --scenario builtin:straight --out ${_bad_out}/x.pcd --noise-sigma-m abc|--noise-sigma-m"
    "simulate_seed_overflow|simulate --scenario builtin:straight --out ${_bad_out}/x.pcd --seed 18446744073709551616|--seed: '18446744073709551616'"
    "explore_seed_negative|explore --report ${_bad_out}/r.json --seed -1|--seed: '-1'"
    "mission_time_word|mission --report ${_bad_out}/r.json --max-sim-time-s abc|--max-sim-time-s")
  string(REPLACE "|" ";" parts "${case}")
  list(GET parts 0 name)
  list(GET parts 1 args)
  list(GET parts 2 expect)
  add_test(NAME cli_bad_number_${name}
    COMMAND ${CMAKE_COMMAND} ${_manhole} "-DARGS=${args}" "-DEXPECT_ERROR=${expect}"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/check_cli_error.cmake)
endforeach()

# ---- manhole explore: the closed loop as a person runs it. One run to completion with every output
# (report fields, trajectory header, .bt, PLY, PNG), then bad inputs: one line on stderr, no report.
set(_ex_out ${CMAKE_CURRENT_BINARY_DIR}/cli_explore)
file(MAKE_DIRECTORY ${_ex_out})
file(WRITE ${_ex_out}/start_in_wall.yaml [=[
version: 1
name: start-in-wall
compartments:
  - {id: c1, min: [0.0, 0.0, 0.0], max: [3.0, 3.0, 2.5]}
start: [0.1, 1.5, 1.2]
]=])
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/check_explore.cmake [=[
# SPDX-License-Identifier: GPL-3.0-or-later
include(${CMAKE_CURRENT_LIST_DIR}/expect_one_line.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/manhole_command.cmake)
# Runs `manhole explore ${ARGS} --report ${OUT}/r.json`; with EXPECT_ERROR it must fail with that text on
# one stderr line and write no report; otherwise the report, trajectory and map files must be there.
file(REMOVE ${OUT}/r.json ${OUT}/t.csv ${OUT}/m.bt ${OUT}/occ.ply ${OUT}/top.png)
separate_arguments(args UNIX_COMMAND "${ARGS}")
if(DEFINED EXPECT_ERROR)
  execute_process(COMMAND ${MANHOLE} explore ${args} --report ${OUT}/r.json RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(rc EQUAL 0)
    message(FATAL_ERROR "manhole explore ${ARGS} succeeded; expected '${EXPECT_ERROR}'")
  endif()
  if(DEFINED EXPECT_CODE AND NOT rc EQUAL EXPECT_CODE)
    message(FATAL_ERROR "exit code ${rc}, expected ${EXPECT_CODE}")
  endif()
  manhole_expect_one_line("${err}" "${EXPECT_ERROR}")
  if(EXISTS ${OUT}/r.json)
    message(FATAL_ERROR "a report was written for bad input")
  endif()
  return()
endif()
execute_process(COMMAND ${MANHOLE} explore ${args} --report ${OUT}/r.json --trajectory ${OUT}/t.csv --map-out ${OUT}/m.bt
                        --map-points ${OUT}/occ.ply --map-png ${OUT}/top.png
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "manhole explore ${ARGS} failed (${rc}): ${err}")
endif()
if(NOT err MATCHES "explore: t = ")
  message(FATAL_ERROR "no progress line on stderr: ${err}")
endif()
file(READ ${OUT}/r.json report)
foreach(key result sim_time_s wall_time_s path_length_m planner_iterations explored_volume_m3 min_clearance_m collisions)
  string(JSON v ERROR_VARIABLE e GET "${report}" ${key})
  if(e)
    message(FATAL_ERROR "report has no '${key}'")
  endif()
endforeach()
string(JSON result GET "${report}" result)
string(JSON collisions GET "${report}" collisions)
string(JSON median GET "${report}" timings_ms integrate median)
string(JSON p99 GET "${report}" timings_ms plan p99)
if(NOT result STREQUAL "explored" OR NOT collisions EQUAL 0)
  message(FATAL_ERROR "result '${result}', collisions ${collisions}")
endif()
file(STRINGS ${OUT}/t.csv rows)
list(GET rows 0 header)
list(GET rows 1 first)
if(NOT header STREQUAL "t,x,y,z,yaw,phase" OR NOT first MATCHES "^0,.*,explore$")
  message(FATAL_ERROR "trajectory CSV: '${header}' / '${first}'")
endif()
file(READ ${OUT}/m.bt bt LIMIT 40)
if(NOT bt MATCHES "^# Octomap OcTree binary file")
  message(FATAL_ERROR "m.bt is not an OctoMap binary tree: '${bt}'")
endif()
file(STRINGS ${OUT}/occ.ply ply LIMIT_COUNT 1)
file(READ ${OUT}/top.png png LIMIT 4 HEX)
if(NOT ply STREQUAL "ply" OR NOT png STREQUAL "89504e47")
  message(FATAL_ERROR "PLY or PNG not written")
endif()
]=])
add_test(NAME cli_explore_single_manhole
  COMMAND ${CMAKE_COMMAND} ${_manhole} -DOUT=${_ex_out}
          "-DARGS=--scenario builtin:single-manhole --seed 2" -P ${CMAKE_CURRENT_BINARY_DIR}/check_explore.cmake)
set_tests_properties(cli_explore_single_manhole PROPERTIES ENVIRONMENT "MANHOLE_SHARED_DIR=${PROJECT_SOURCE_DIR}/../shared")
foreach(case IN ITEMS "unknown_scenario|--scenario builtin:nope|unknown built-in scenario|1"
                      "start_in_wall|--scenario ${_ex_out}/start_in_wall.yaml|does not fit|1"
                      "unreadable_sensor|--sensor /nonexistent/os0.json|--sensor:|2"
                      "bad_drift|--drift -1|--drift|1")
  string(REPLACE "|" ";" parts "${case}")
  list(GET parts 0 name)
  list(GET parts 1 args)
  list(GET parts 2 expect)
  list(GET parts 3 code)
  add_test(NAME cli_explore_error_${name}
    COMMAND ${CMAKE_COMMAND} ${_manhole} -DOUT=${_ex_out}/${name} "-DARGS=${args}"
            "-DEXPECT_ERROR=${expect}" -DEXPECT_CODE=${code} -P ${CMAKE_CURRENT_BINARY_DIR}/check_explore.cmake)
endforeach()

# ---- manhole mission: bad input is one line on stderr and no report (the closed-loop run itself is
# MissionRun.StraightLayoutIsCompleted).
foreach(case IN ITEMS "unknown_scenario|--scenario builtin:nope|unknown built-in scenario"
                      "bad_drift|--drift 2|--drift"
                      "unreadable_sensor|--sensor /nonexistent/os0.json|--sensor:"
                      "bad_sizes|--manhole-sizes 0.6by0.8|--manhole-sizes: '0.6by0.8' is not WxH"
                      "zero_size|--manhole-sizes 0.6x0.8,0x0.5|--manhole-sizes: '0x0.5' is not WxH")
  string(REPLACE "|" ";" parts "${case}")
  list(GET parts 0 name)
  list(GET parts 1 args)
  list(GET parts 2 expect)
  separate_arguments(_args UNIX_COMMAND "${args}")
  add_test(NAME cli_mission_error_${name} COMMAND manhole mission ${_args} --report ${_ex_out}/mission_${name}.json)
  set_tests_properties(cli_mission_error_${name} PROPERTIES WILL_FAIL TRUE)
  add_test(NAME cli_mission_error_${name}_message COMMAND manhole mission ${_args} --report ${_ex_out}/mission_${name}.json)
  set_tests_properties(cli_mission_error_${name}_message PROPERTIES FAIL_REGULAR_EXPRESSION "^$" PASS_REGULAR_EXPRESSION "${expect}")
endforeach()

# ---- Ouster recordings: manhole convert, detect --pcap, simulate --pcap-out, replay (issue 12).
set(_rec ${PROJECT_SOURCE_DIR}/../shared/data/ouster-samples)
set(_rec_out ${CMAKE_CURRENT_BINARY_DIR}/cli_recordings)
file(MAKE_DIRECTORY ${_rec_out})
set(_cmd ${_manhole} -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/check_command.cmake)
# REQ: APP-004
add_test(NAME cli_convert_street
  COMMAND ${CMAKE_COMMAND} "-DARGS=convert --pcap ${_rec}/os0-128-street-1024x10.pcap --sensor ${_rec}/os0-128-street-1024x10.json --out ${_rec_out}/street.pcd --range-png ${_rec_out}/street.png"
          "-DFILES=${_rec_out}/street.pcd;${_rec_out}/street.png" "-DSTDOUT=1 frame" ${_cmd})
add_test(NAME cli_convert_all_frames
  COMMAND ${CMAKE_COMMAND} "-DARGS=convert --pcap ${_rec}/os1-128-with-imu-1024x10.pcap --sensor ${_rec}/os1-128-with-imu-1024x10.json --all --out ${_rec_out}/imu.pcd"
          "-DFILES=${_rec_out}/imu-000000.pcd;${_rec_out}/imu-000002.pcd" "-DSTDOUT=3 frames" ${_cmd})
add_test(NAME cli_convert_empty_recording
  COMMAND ${CMAKE_COMMAND} "-DARGS=convert --pcap ${_rec}/empty.pcap --sensor ${_rec}/empty.json --out ${_rec_out}/empty.pcd"
          "-DEXPECT_ERROR=no frame 0" ${_cmd})
add_test(NAME cli_convert_missing_recording
  COMMAND ${CMAKE_COMMAND} "-DARGS=convert --pcap /nonexistent.pcap --sensor ${_rec}/empty.json --out ${_rec_out}/x.pcd"
          "-DEXPECT_ERROR=nonexistent.pcap" -DEXPECT_EXIT=2 ${_cmd})
# The converted street frame: a real manhole-free frame (cars, windows): the detector finds nothing.
# REQ: DET-006
add_test(NAME cli_detect_converted_street
  COMMAND ${CMAKE_COMMAND} ${_manhole}
          "-DARGS=--cloud ${_rec_out}/street.pcd --sensor ${_rec}/os0-128-street-1024x10.json" -DDETECTIONS=0
          -DOUT=${_rec_out}/street_detect.json -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/check_detect.cmake)
set_tests_properties(cli_detect_converted_street PROPERTIES DEPENDS cli_convert_street)
foreach(rec IN ITEMS os0-32-hall-1024x10 os0-128-street-1024x10 os1-32-legacy-1024x10)
  add_test(NAME cli_detect_pcap_${rec}
    COMMAND ${CMAKE_COMMAND} ${_manhole}
            "-DARGS=--pcap ${_rec}/${rec}.pcap --sensor ${_rec}/${rec}.json" -DDETECTIONS=0
            -DOUT=${_rec_out}/${rec}_detect.json -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/check_detect.cmake)
  add_test(NAME cli_replay_${rec}
    COMMAND ${CMAKE_COMMAND} "-DARGS=replay --pcap ${_rec}/${rec}.pcap --sensor ${_rec}/${rec}.json --rate 0 --passes 3 --track --quiet --report ${_rec_out}/${rec}_replay.json"
            "-DFILES=${_rec_out}/${rec}_replay.json" -DJSON=${_rec_out}/${rec}_replay.json
            "-DJSON_KEYS=latency_ms.p50;latency_ms.p99;latency_ms.max;deadline_misses.10hz_100ms;deadline_misses.20hz_50ms;platform.cpu_model;platform.cores;platform.build_type;platform.library_version;detections_per_frame.mean"
            "-DJSON_EQUAL=frames=3;frames_incomplete=0;detections_per_frame.max=0" ${_cmd})
endforeach()
# REQ: APP-004
add_test(NAME cli_detect_pcap_no_such_frame
  COMMAND ${CMAKE_COMMAND} ${_manhole}
          "-DARGS=--pcap ${_rec}/os1-128-with-imu-1024x10.pcap --sensor ${_rec}/os1-128-with-imu-1024x10.json --frame 3"
          "-DEXPECT_ERROR=no frame 3 (the recording has 3 frames" -DOUT=${_rec_out}/none.json
          -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/check_detect.cmake)
add_test(NAME cli_detect_pcap_and_cloud
  COMMAND ${CMAKE_COMMAND} ${_manhole}
          "-DARGS=--pcap ${_rec}/empty.pcap --cloud ${_rec_out}/street.pcd --sensor ${_rec}/empty.json"
          "-DEXPECT_ERROR=one of --cloud or --pcap" -DOUT=${_rec_out}/none2.json
          -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/check_detect.cmake)
# Simulated frames through the recording path: the manhole 1.5 m ahead is found in the recording's
# frame (sensor frame: no pose in a pcap), and the replay runs on the simulated recording.
set(_sensor ${PROJECT_SOURCE_DIR}/../shared/sensors/os0-64-rmf-owl.json)
# REQ: IO-007
add_test(NAME cli_simulate_pcap_out
  COMMAND ${CMAKE_COMMAND} "-DARGS=simulate --scenario builtin:single-manhole --sensor ${_sensor} --pose 2.5,2.0,1.2,0,0,0 --out ${_rec_out}/sim.pcd --pcap-out ${_rec_out}/sim.pcap --pcap-frames 3 --pcap-profile RNG19_RFL8_SIG16_NIR16_DUAL"
          "-DFILES=${_rec_out}/sim.pcap;${_rec_out}/sim.pcap.json" "-DSTDOUT=RNG19_RFL8_SIG16_NIR16_DUAL packets" ${_cmd})
# REQ: IO-007
add_test(NAME cli_detect_simulated_pcap
  COMMAND ${CMAKE_COMMAND} ${_manhole}
          "-DARGS=--pcap ${_rec_out}/sim.pcap --sensor ${_rec_out}/sim.pcap.json --frame 2" -DDETECTIONS=1
          "-DPOSITION=1.5;0;0" -DTOLERANCE_M=0.03 -DOUT=${_rec_out}/sim_detect.json
          -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/check_detect.cmake)
add_test(NAME cli_replay_simulated
  COMMAND ${CMAKE_COMMAND} "-DARGS=replay --pcap ${_rec_out}/sim.pcap --sensor ${_rec_out}/sim.pcap.json --rate 0 --track --quiet --report ${_rec_out}/sim_replay.json"
          -DJSON=${_rec_out}/sim_replay.json "-DJSON_KEYS=latency_ms.p99;confirmed_manholes"
          "-DJSON_EQUAL=frames=3;detections_per_frame.max=1" ${_cmd})

# ---- manhole explore --vary [--no-stiffeners]: the variation, with or without stiffener layouts, is
# recorded in the report (2 s simulated are enough: it is drawn before the flight).
# REQ: SIM-006
add_test(NAME cli_explore_vary
  COMMAND ${CMAKE_COMMAND} "-DARGS=explore --scenario builtin:single-manhole --seed 3 --vary --time-limit-s 2 --quiet --report ${_ex_out}/vary.json"
          -DJSON=${_ex_out}/vary.json "-DJSON_EQUAL=vary=ON;variation.seed=3;variation.stiffeners.drawn=ON" ${_cmd})
add_test(NAME cli_explore_vary_no_stiffeners
  COMMAND ${CMAKE_COMMAND} "-DARGS=explore --scenario builtin:single-manhole --seed 3 --vary --no-stiffeners --time-limit-s 2 --quiet --report ${_ex_out}/vary_flat.json"
          -DJSON=${_ex_out}/vary_flat.json "-DJSON_EQUAL=vary=ON;variation.seed=3;variation.stiffeners.drawn=OFF;variation.stiffeners.count=0" ${_cmd})
set_tests_properties(cli_detect_simulated_pcap cli_replay_simulated PROPERTIES DEPENDS cli_simulate_pcap_out)
add_test(NAME cli_simulate_pcap_out_needs_sensor
  COMMAND ${CMAKE_COMMAND} "-DARGS=simulate --scenario builtin:single-manhole --out ${_rec_out}/x.pcd --pcap-out ${_rec_out}/x.pcap"
          "-DEXPECT_ERROR=--pcap-out needs --sensor" ${_cmd})

# Tests made in loops above: every bad number, every detect error, every replay.
# REQ: APP-002 [cli_bad_number_*]
# REQ: APP-001 [cli_detect_error_*]
# REQ: APP-004 [cli_replay_*]

# The traceability matrix (docs/requirements.md): consistent both ways, and the check catches orphans.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME trace_matrix COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/trace --check --build-dir ${PROJECT_BINARY_DIR})
  add_test(NAME trace_matrix_reports_orphans COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/trace --self-test --build-dir ${PROJECT_BINARY_DIR})
endif()

# ---- manhole campaign (issue 13 §3-4): 2 missions with 2 jobs, the same as 2 shards merged, byte for byte,
# each run a seeded variation of the tank (--vary), which its report records.
set(_cp ${CMAKE_CURRENT_BINARY_DIR}/cli_campaign)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/check_campaign.cmake [=[
# SPDX-License-Identifier: GPL-3.0-or-later
include(${CMAKE_CURRENT_LIST_DIR}/manhole_command.cmake)
if(MANHOLE_EMULATOR)
  # The campaign starts its missions as child processes of its own executable; under user-mode qemu
  # without binfmt_misc the kernel cannot run an aarch64 child (posix_spawn: exit 127).
  message(STATUS "skipped under emulation: the campaign's child missions cannot be started")
  return()
endif()
file(REMOVE_RECURSE ${OUT})
set(common campaign --scenario builtin:single-manhole --seeds 1-2 --vary --max-sim-time-s 400 --quiet)
execute_process(COMMAND ${MANHOLE} ${common} --jobs 2 --out ${OUT}/all RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "unsharded campaign: ${rc} ${err}")
endif()
foreach(i 0 1)
  execute_process(COMMAND ${MANHOLE} ${common} --jobs 1 --shard ${i}/2 --out ${OUT}/shard${i} RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "shard ${i}: ${rc} ${err}")
  endif()
endforeach()
execute_process(COMMAND ${MANHOLE} campaign merge ${OUT}/shard0 ${OUT}/shard1 --out ${OUT}/merged RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "merge: ${rc} ${err}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${OUT}/all/summary.json ${OUT}/merged/summary.json RESULT_VARIABLE same)
if(NOT same EQUAL 0)
  message(FATAL_ERROR "the merged summary differs from the unsharded one")
endif()
file(GLOB runs RELATIVE ${OUT}/all/runs ${OUT}/all/runs/*.json)
list(LENGTH runs n)
if(NOT n EQUAL 2)
  message(FATAL_ERROR "expected 2 run reports, got ${n}")
endif()
foreach(r IN LISTS runs)
  execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${OUT}/all/runs/${r} ${OUT}/merged/runs/${r} RESULT_VARIABLE same)
  if(NOT same EQUAL 0)
    message(FATAL_ERROR "run ${r} differs between --jobs 2 and the shards")
  endif()
  file(READ ${OUT}/all/runs/${r} report)
  string(JSON vary_seed ERROR_VARIABLE no_variation GET "${report}" variation seed)
  string(JSON scale_x ERROR_VARIABLE no_scale GET "${report}" variation scale 0)
  if(no_variation OR no_scale OR scale_x EQUAL 1)
    message(FATAL_ERROR "run ${r}: no variation recorded (--vary): ${no_variation} ${no_scale}")
  endif()
  # The drawn stiffener layout: a row per wall of each of the 2 compartments, and its boxes.
  string(JSON drawn ERROR_VARIABLE no_stiffeners GET "${report}" variation stiffeners drawn)
  string(JSON n_walls ERROR_VARIABLE no_walls LENGTH "${report}" variation stiffeners walls)
  string(JSON n_boxes ERROR_VARIABLE no_boxes LENGTH "${report}" variation stiffeners boxes)
  string(JSON count ERROR_VARIABLE no_count GET "${report}" variation stiffeners count)
  if(no_stiffeners OR no_walls OR no_boxes OR no_count OR NOT drawn OR NOT n_walls EQUAL 8 OR n_boxes EQUAL 0 OR NOT count EQUAL n_boxes)
    message(FATAL_ERROR "run ${r}: no stiffener layout recorded: drawn ${drawn}, ${n_walls} walls, ${n_boxes} boxes, count ${count} ${no_stiffeners}${no_walls}${no_boxes}")
  endif()
endforeach()
file(READ ${OUT}/all/summary.json s)
string(JSON runs_n GET "${s}" runs)
string(JSON lower GET "${s}" success_rate_ci95_lower)
if(NOT runs_n EQUAL 2)
  message(FATAL_ERROR "summary: runs ${runs_n}")
endif()
]=])
# REQ: CMP-001 CMP-002 CMP-003 CMP-004 SIM-005
add_test(NAME cli_campaign_sharded_equals_unsharded
  COMMAND ${CMAKE_COMMAND} ${_manhole} -DOUT=${_cp}/sharded -P ${CMAKE_CURRENT_BINARY_DIR}/check_campaign.cmake)
set_tests_properties(cli_campaign_sharded_equals_unsharded PROPERTIES TIMEOUT 1200
                     SKIP_REGULAR_EXPRESSION "skipped under emulation")
# The mission report lists the tracker's and the glimpses' association sets (issue 26: what was seen and
# never confirmed); a 3 s mission, wiring only.
add_test(NAME cli_mission_report_lists_the_sets
  COMMAND ${CMAKE_COMMAND} "-DARGS=mission --scenario builtin:straight --max-sim-time-s 3 --quiet --report ${_cp}/mission_sets.json"
          -DJSON=${_cp}/mission_sets.json "-DJSON_KEYS=tracker_sets;glimpse_sets;manholes;home_reached" ${_cmd})
set_tests_properties(cli_mission_report_lists_the_sets PROPERTIES TIMEOUT 300)
# Generated tanks (issue 26): one per seed, K drawn in 4-5, 3 s missions (wiring only: the runs end incomplete);
# the summary counts the compartments visited against those reachable. Child missions: not under emulation.
if(NOT _emulator)
  add_test(NAME cli_campaign_generated
    COMMAND ${CMAKE_COMMAND} "-DARGS=campaign --generated 4-5 --seeds 1-2 --max-sim-time-s 3 --quiet --out ${_cp}/generated"
            -DFILES=${_cp}/generated/scenarios/generated-4-5-seed-1.yaml -DJSON=${_cp}/generated/summary.json
            "-DJSON_KEYS=reachable.compartments;reachable.visited;reachable.runs_all_visited;scenarios.generated:4-5.reachable;safety.home_reached;safety.runs_not_failed"
            "-DJSON_EQUAL=runs=2;reachable.runs=2;reachable.visited_unreachable=0;safety.invariant_violations=0;safety.true_manholes_called_false=0" ${_cmd})
  set_tests_properties(cli_campaign_generated PROPERTIES TIMEOUT 300)
  # CI's small sharded campaign over generated tanks (issue 26): 4 whole missions (K drawn in 4-6) as 2
  # shards, merged; the safety goals hold: 0 collisions, 0 monitor violations, no true manhole false.
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/check_campaign_generated.cmake [=[
include(${CMAKE_CURRENT_LIST_DIR}/manhole_command.cmake)
file(REMOVE_RECURSE ${OUT})
foreach(i 0 1)
  execute_process(COMMAND ${MANHOLE} campaign --generated 4-6 --seeds 1-4 --shard ${i}/2 --quiet --out ${OUT}/shard${i}
                  RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "shard ${i}: ${rc} ${err}")
  endif()
endforeach()
execute_process(COMMAND ${MANHOLE} campaign merge ${OUT}/shard0 ${OUT}/shard1 --out ${OUT}/merged RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "merge: ${rc} ${err}")
endif()
file(READ ${OUT}/merged/summary.json s)
foreach(kv "runs=4" "collisions=0" "safety.invariant_violations=0" "safety.true_manholes_called_false=0" "reachable.visited_unreachable=0")
  string(REPLACE "=" ";" kvl "${kv}")
  list(GET kvl 0 key)
  list(GET kvl 1 want)
  string(REPLACE "." ";" path "${key}")
  string(JSON got ERROR_VARIABLE e GET "${s}" ${path})
  if(e OR NOT got EQUAL want)
    message(FATAL_ERROR "merged summary: ${key} = ${got} (want ${want}) ${e}")
  endif()
endforeach()
]=])
  # REQ: SAF-001 SAF-003 CMP-002
  add_test(NAME cli_campaign_generated_sharded
    COMMAND ${CMAKE_COMMAND} ${_manhole} -DOUT=${_cp}/generated_sharded -P ${CMAKE_CURRENT_BINARY_DIR}/check_campaign_generated.cmake)
  set_tests_properties(cli_campaign_generated_sharded PROPERTIES TIMEOUT 1200)
endif()
add_test(NAME cli_campaign_error_generated_and_vary
  COMMAND ${CMAKE_COMMAND} "-DARGS=campaign --generated 4-8 --vary --seeds 1 --out ${_cp}/bad" "-DEXPECT_ERROR=--generated and --vary" ${_cmd})
add_test(NAME cli_campaign_error_bad_seeds
  COMMAND ${CMAKE_COMMAND} "-DARGS=campaign --scenario builtin:straight --seeds 5-1 --out ${_cp}/bad" "-DEXPECT_ERROR=--seeds: '5-1'" ${_cmd})
add_test(NAME cli_campaign_error_bad_shard
  COMMAND ${CMAKE_COMMAND} "-DARGS=campaign --scenario builtin:straight --seeds 1 --shard 3/3 --out ${_cp}/bad" "-DEXPECT_ERROR=out of range" ${_cmd})

# The installed tool, moved to another prefix, runs from any directory without the checkout.
# REQ: BLD-002
add_test(NAME package_installed_tool_is_relocatable
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/check_relocated_install.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR} "${_emulator}")
set_tests_properties(package_installed_tool_is_relocatable PROPERTIES PASS_REGULAR_EXPRESSION "relocated install OK")
