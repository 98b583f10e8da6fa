# SPDX-License-Identifier: GPL-3.0-or-later
# One libFuzzer target per reader (<target>_fuzzer.cpp, corpus/<target>/, dict/<target>.dict).
#  - MANHOLE_FUZZ=ON with clang: <target>_fuzzer executables built with -fsanitize=fuzzer,address,undefined;
#    manhole_io and manhole_sensor are instrumented too (coverage and sanitizers in the code under test).
#    scripts/fuzz builds and runs them.
#  - With the tests (any compiler): <target>_replay, the same target with a main() that feeds it every
#    file of corpus/<target>/, registered under ctest as fuzz_replay_<target>.
option(MANHOLE_FUZZ "Build the libFuzzer targets (clang only; see scripts/fuzz)" OFF)
set(MANHOLE_FUZZ_TARGETS pcd ply range_png)

if(MANHOLE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "MANHOLE_FUZZ needs clang (libFuzzer), not ${CMAKE_CXX_COMPILER_ID}: "
                        "configure with -DCMAKE_CXX_COMPILER=clang++-14 (scripts/fuzz does)")
  endif()
  set(_manhole_fuzz_san -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  foreach(_lib IN ITEMS manhole_io manhole_sensor)
    target_compile_options(${_lib} PRIVATE -fsanitize=fuzzer-no-link ${_manhole_fuzz_san})
    target_link_options(${_lib} PUBLIC ${_manhole_fuzz_san})
  endforeach()
  foreach(_t IN LISTS MANHOLE_FUZZ_TARGETS)
    add_executable(${_t}_fuzzer ${_t}_fuzzer.cpp)
    target_link_libraries(${_t}_fuzzer PRIVATE manhole::io)
    target_compile_options(${_t}_fuzzer PRIVATE -fsanitize=fuzzer ${_manhole_fuzz_san})
    target_link_options(${_t}_fuzzer PRIVATE -fsanitize=fuzzer ${_manhole_fuzz_san})
    manhole_warnings(${_t}_fuzzer)
  endforeach()
endif()

if(MANHOLE_BUILD_TESTS)
  foreach(_t IN LISTS MANHOLE_FUZZ_TARGETS)
    add_executable(${_t}_replay ${_t}_fuzzer.cpp replay_main.cpp)
    target_link_libraries(${_t}_replay PRIVATE manhole::io)
    manhole_warnings(${_t}_replay)
    add_test(NAME fuzz_replay_${_t} COMMAND ${_t}_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${_t})
  endforeach()
endif()
