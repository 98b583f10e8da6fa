// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// For the tests that check "out of memory is a status, not an exception": whether the program runs
// under a user-mode emulator, and a cap of the process's address space just above what it uses.

#include <sys/resource.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <string_view>

namespace manhole::sim_testing {

/// Whether this program runs under a user-mode emulator (qemu-user: scripts/test-arm64) instead of on a
/// CPU of its own architecture. RLIMIT_AS then caps the emulator's own reservation of the guest's
/// address space, not the program's allocations. uname() cannot tell (qemu-user reports the guest's
/// machine), so: MANHOLE_UNDER_EMULATION (set by cmake/toolchain-aarch64.cmake's emulator command),
/// QEMU_LD_PREFIX (qemu's own root variable), or a /proc/cpuinfo of another architecture's kernel
/// (qemu-user passes the host's through: an aarch64 program reading x86's vendor_id is emulated).
inline bool under_emulation() {
  if (const char* e = std::getenv("MANHOLE_UNDER_EMULATION"); e != nullptr && *e != '\0' && std::string_view(e) != "0")
    return true;
  if (std::getenv("QEMU_LD_PREFIX") != nullptr) return true;
  std::ifstream cpuinfo("/proc/cpuinfo");
  for (std::string line; std::getline(cpuinfo, line);) {
#if defined(__x86_64__) || defined(__i386__)
    if (line.rfind("CPU implementer", 0) == 0) return true;  // an ARM kernel's field
#elif defined(__aarch64__) || defined(__arm__)
    if (line.rfind("vendor_id", 0) == 0) return true;  // an x86 kernel's field
#endif
  }
  return false;
}

/// Caps the address space at what the process uses now plus `headroom_bytes` (for a death-test
/// child). False when /proc/self/statm cannot be read or setrlimit fails.
inline bool cap_address_space(unsigned long headroom_bytes) {
  long pages = 0;
  if (FILE* statm = std::fopen("/proc/self/statm", "r")) {
    if (std::fscanf(statm, "%ld", &pages) != 1) pages = 0;
    std::fclose(statm);
  }
  if (pages <= 0) return false;
  const rlim_t cap = static_cast<rlim_t>(pages) * static_cast<rlim_t>(sysconf(_SC_PAGESIZE)) + static_cast<rlim_t>(headroom_bytes);
  const rlimit lim{cap, cap};
  return setrlimit(RLIMIT_AS, &lim) == 0;
}

}  // namespace manhole::sim_testing
