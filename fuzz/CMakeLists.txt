# SPDX-License-Identifier: GPL-3.0-or-later
# One libFuzzer target per reader or per-frame entry point (<target>_fuzzer.cpp, corpus/<target>/,
# dict/<target>.dict).
#  - MANHOLE_FUZZ=ON with clang: <target>_fuzzer executables built with -fsanitize=fuzzer,address,undefined;
#    the libraries under test (io, sensor, geometry, detection) are instrumented too (coverage and
#    sanitizers in the code under test). scripts/fuzz builds and runs them.
#  - With the tests (any compiler): <target>_replay, the same target with a main() that feeds it every
#    file of corpus/<target>/, registered under ctest as fuzz_replay_<target>.
option(MANHOLE_FUZZ "Build the libFuzzer targets (clang only; see scripts/fuzz)" OFF)
set(MANHOLE_FUZZ_TARGETS pcd ply range_png detect_range_image detector_config ouster_pcap)
# The library each target exercises (default manhole::io).
set(_manhole_fuzz_lib_detect_range_image manhole::detection manhole::overlay)
set(_manhole_fuzz_lib_detector_config manhole::detection)

if(MANHOLE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "MANHOLE_FUZZ needs clang (libFuzzer), not ${CMAKE_CXX_COMPILER_ID}: "
                        "configure with -DCMAKE_CXX_COMPILER=clang++-14 (scripts/fuzz does)")
  endif()
  set(_manhole_fuzz_san -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  foreach(_lib IN ITEMS manhole_io manhole_sensor manhole_geometry manhole_detection manhole_overlay)
    target_compile_options(${_lib} PRIVATE -fsanitize=fuzzer-no-link ${_manhole_fuzz_san})
    target_link_options(${_lib} PUBLIC ${_manhole_fuzz_san})
  endforeach()
  foreach(_t IN LISTS MANHOLE_FUZZ_TARGETS)
    add_executable(${_t}_fuzzer ${_t}_fuzzer.cpp)
    if(DEFINED _manhole_fuzz_lib_${_t})
      target_link_libraries(${_t}_fuzzer PRIVATE ${_manhole_fuzz_lib_${_t}})
    else()
      target_link_libraries(${_t}_fuzzer PRIVATE manhole::io)
    endif()
    target_compile_options(${_t}_fuzzer PRIVATE -fsanitize=fuzzer ${_manhole_fuzz_san})
    target_link_options(${_t}_fuzzer PRIVATE -fsanitize=fuzzer ${_manhole_fuzz_san})
    manhole_warnings(${_t}_fuzzer)
  endforeach()
endif()

# REQ: IO-002 [fuzz_replay_p*]
# REQ: IO-002 [fuzz_replay_range_png]
# REQ: IO-006 [fuzz_replay_ouster_pcap]
# REQ: DET-009 [fuzz_replay_detect_range_image]
# REQ: DET-012 [fuzz_replay_detector_config]
if(MANHOLE_BUILD_TESTS)
  foreach(_t IN LISTS MANHOLE_FUZZ_TARGETS)
    add_executable(${_t}_replay ${_t}_fuzzer.cpp replay_main.cpp)
    if(DEFINED _manhole_fuzz_lib_${_t})
      target_link_libraries(${_t}_replay PRIVATE ${_manhole_fuzz_lib_${_t}})
    else()
      target_link_libraries(${_t}_replay PRIVATE manhole::io)
    endif()
    manhole_warnings(${_t}_replay)
    add_test(NAME fuzz_replay_${_t} COMMAND ${_t}_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${_t})
  endforeach()
endif()
