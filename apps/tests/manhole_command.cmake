# SPDX-License-Identifier: GPL-3.0-or-later
# Shared by the CLI check scripts: MANHOLE is the tool's path. ctest puts CMAKE_CROSSCOMPILING_EMULATOR in
# front of a target command but not in front of a program that a `cmake -P` script runs, so a cross
# build passes the emulator's command line (space separated) as MANHOLE_EMULATOR and it goes in front of
# MANHOLE here. Every script runs the tool as an unquoted ${MANHOLE}.
if(MANHOLE_EMULATOR)
  separate_arguments(_manhole_emulator UNIX_COMMAND "${MANHOLE_EMULATOR}")
  set(MANHOLE ${_manhole_emulator} ${MANHOLE})
endif()
