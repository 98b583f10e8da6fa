# SPDX-License-Identifier: GPL-3.0-or-later
# manhole_reroot_imported(TARGET...): in a cross build against a sysroot (scripts/test-arm64), some Debian
# package configs name their link dependencies by absolute paths of the target system
# (/usr/lib/aarch64-linux-gnu/liblz4.so in FLANN's), which the sysroot does not re-root. Prefix the
# sysroot to every absolute path of those targets' link and include interfaces that exists only there.
# Does nothing unless cross-compiling with CMAKE_SYSROOT.
function(manhole_reroot_imported)
  if(NOT (CMAKE_CROSSCOMPILING AND CMAKE_SYSROOT))
    return()
  endif()
  foreach(_t IN LISTS ARGN)
    if(NOT TARGET ${_t})
      continue()
    endif()
    foreach(_prop INTERFACE_LINK_LIBRARIES INTERFACE_INCLUDE_DIRECTORIES IMPORTED_LINK_INTERFACE_LIBRARIES
                  IMPORTED_LINK_INTERFACE_LIBRARIES_NONE IMPORTED_LINK_INTERFACE_LIBRARIES_RELEASE
                  IMPORTED_LINK_INTERFACE_LIBRARIES_RELWITHDEBINFO IMPORTED_LINK_DEPENDENT_LIBRARIES_NONE)
      get_target_property(_vals ${_t} ${_prop})
      if(NOT _vals)
        continue()
      endif()
      set(_out "")
      foreach(_p IN LISTS _vals)
        if(IS_ABSOLUTE "${_p}" AND NOT "${_p}" MATCHES "^${CMAKE_SYSROOT}" AND EXISTS "${CMAKE_SYSROOT}${_p}")
          set(_p "${CMAKE_SYSROOT}${_p}")
        endif()
        list(APPEND _out "${_p}")
      endforeach()
      set_target_properties(${_t} PROPERTIES ${_prop} "${_out}")
    endforeach()
  endforeach()
endfunction()
