# SPDX-License-Identifier: GPL-3.0-or-later
# Cross build for aarch64 (the paper's Khadas VIM4: Cortex-A73/A53) against an arm64 Debian 12 root made
# by scripts/test-arm64 (mmdebstrap). ctest runs every test under qemu-aarch64 with that root.
#   cmake -S . -B build/arm64 -DCMAKE_TOOLCHAIN_FILE=cmake/toolchain-aarch64.cmake -DMANHOLE_ARM64_ROOT=<root>
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
if(NOT MANHOLE_ARM64_ROOT)
  set(MANHOLE_ARM64_ROOT "$ENV{MANHOLE_ARM64_ROOT}")
endif()
if(NOT MANHOLE_ARM64_ROOT OR NOT EXISTS "${MANHOLE_ARM64_ROOT}/usr/lib/aarch64-linux-gnu")
  message(FATAL_ERROR "toolchain-aarch64: set MANHOLE_ARM64_ROOT to an arm64 Debian root (scripts/test-arm64 makes one)")
endif()
# try_compile projects get the root too.
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES MANHOLE_ARM64_ROOT)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc-12)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++-12)
set(CMAKE_SYSROOT "${MANHOLE_ARM64_ROOT}")
set(CMAKE_FIND_ROOT_PATH "${MANHOLE_ARM64_ROOT}")
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
# The root's libraries find their own dependencies (libopencv_core -> libblas ...) at link time.
set(_manhole_arm64_lib "${MANHOLE_ARM64_ROOT}/usr/lib/aarch64-linux-gnu")
set(CMAKE_EXE_LINKER_FLAGS_INIT "-Wl,-rpath-link,${_manhole_arm64_lib} -Wl,-rpath-link,${MANHOLE_ARM64_ROOT}/lib/aarch64-linux-gnu")
set(CMAKE_SHARED_LINKER_FLAGS_INIT "${CMAKE_EXE_LINKER_FLAGS_INIT}")
# No fused multiply-add contraction: GCC contracts a*b+c into fmadd on aarch64 by default
# (-ffp-contract=fast), x86-64 without -mfma cannot; off on both, the same frame gives the same bits.
# -Wno-psabi: GCC notes that pair<double, double> is passed as in C++14 since GCC 10.1 (in CGAL); only a note.
set(CMAKE_CXX_FLAGS_INIT "-ffp-contract=off -Wno-psabi")
set(CMAKE_C_FLAGS_INIT "-ffp-contract=off")
# pkg-config (libpcap) looks in the root.
set(ENV{PKG_CONFIG_SYSROOT_DIR} "${MANHOLE_ARM64_ROOT}")
set(ENV{PKG_CONFIG_LIBDIR} "${_manhole_arm64_lib}/pkgconfig:${MANHOLE_ARM64_ROOT}/usr/share/pkgconfig")
# ctest (and gtest_discover_tests) run the aarch64 programs under emulation with the root's libraries.
# MANHOLE_UNDER_EMULATION=1 (qemu passes the environment on to the program) lets a test that cannot
# hold under emulation skip itself (the detector's RLIMIT_AS test).
set(CMAKE_CROSSCOMPILING_EMULATOR "env;MANHOLE_UNDER_EMULATION=1;qemu-aarch64;-L;${MANHOLE_ARM64_ROOT}")
