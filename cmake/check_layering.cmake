# SPDX-License-Identifier: GPL-3.0-or-later
# Flight code (planning/, mission/) never includes the simulator or the closed loop, and geometry/ no
# other module: integrators link it on the robot without sim/. Run as a ctest (cmake -P) with SOURCE_DIR.
set(_rules
  "geometry|manhole/(sensor|sim|io|detection|planning|mission|closedloop)/"
  "planning|manhole/(sim|io|closedloop|mission)/"
  "mission|manhole/(sim|closedloop)/"
  "detection|manhole/(sim|io|closedloop|planning|mission|overlay)/"
  "overlay|manhole/(sim|io|closedloop|planning|mission)/")
set(_bad "")
foreach(rule IN LISTS _rules)
  string(REPLACE "|" ";" parts "${rule}")
  list(GET parts 0 module)
  list(SUBLIST parts 1 -1 alternatives)
  list(JOIN alternatives "|" pattern)
  file(GLOB_RECURSE files ${SOURCE_DIR}/${module}/include/*.hpp ${SOURCE_DIR}/${module}/src/*.hpp ${SOURCE_DIR}/${module}/src/*.cpp)
  foreach(f IN LISTS files)
    file(STRINGS ${f} lines REGEX "#include <${pattern}")
    if(lines)
      list(APPEND _bad "${f}: ${lines}")
    endif()
  endforeach()
endforeach()
if(_bad)
  list(JOIN _bad "\n" msg)
  message(FATAL_ERROR "layering: flight code includes what it must not link:\n${msg}")
endif()
message(STATUS "layering: ok")
