// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/detection/allocator.hpp>

#include <cstdlib>  // defines __GLIBC__ (through features.h) on glibc

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace manhole::detection {

bool keep_heap_for_realtime() noexcept {
#if defined(__GLIBC__)
  const bool trim = mallopt(M_TRIM_THRESHOLD, 256 * 1024 * 1024) == 1;
  const bool mmap = mallopt(M_MMAP_THRESHOLD, 16 * 1024 * 1024) == 1;
  return trim && mmap;
#else
  return false;
#endif
}

}  // namespace manhole::detection
