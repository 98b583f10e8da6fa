# SPDX-License-Identifier: GPL-3.0-or-later
# Shared by the CLI check scripts: the command's stderr ERR must be exactly one line that contains TEXT
# (no abort trace, no uncaught exception, no "Run with --help" second line).
function(manhole_expect_one_line err text)
  string(STRIP "${err}" e)
  string(FIND "${e}" "\n" nl)
  string(FIND "${e}" "${text}" found)
  if(NOT nl EQUAL -1 OR found EQUAL -1)
    message(FATAL_ERROR "stderr '${e}' is not one line saying '${text}'")
  endif()
endfunction()
