// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// Opt-in allocator tuning for flight software (process-wide, so the library never does it by itself).
///
/// OpenCV's Canny, morphology and findContours allocate and free image-sized scratch buffers (80-200 kB
/// for a 64 x 1024 frame) on every call. With glibc's defaults (trim threshold 128 kB, dynamic mmap
/// threshold) the freed top of the heap is returned to the kernel after every frame and faulted back in,
/// zeroed, on the next: measured on this machine, detect() on a 64 x 1024 frame takes 1.04 ms median with
/// the defaults and 0.40 ms with the heap kept (bench/detection_bench, BM_DetectLatency*). Real-time
/// programs usually keep their heap anyway (with mlockall).

#include <manhole/detection/export.hpp>

namespace manhole::detection {

/// Sets glibc's M_TRIM_THRESHOLD to 256 MiB and M_MMAP_THRESHOLD to 16 MiB (mallopt), so that buffers of
/// up to 16 MiB come from the heap and the heap is not shrunk after each frame. Call once at start-up,
/// before the threads that detect. Returns false (and changes nothing) where the C library is not glibc.
MANHOLE_DETECTION_EXPORT bool keep_heap_for_realtime() noexcept;

}  // namespace manhole::detection
