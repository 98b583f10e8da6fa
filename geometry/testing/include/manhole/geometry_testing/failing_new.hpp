// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// Out-of-memory tests: replaces the global operator new so that the k-th allocation made while
/// `g_armed` throws std::bad_alloc (k counted from 0 in `g_countdown`; < 0: none fails), and counts the
/// allocations made while armed in `g_seen`. Include it in exactly one file of its own test program
/// (the replacement is program-wide), never in a library.

#include <algorithm>
#include <cstddef>
#include <cstdlib>
#include <new>

namespace {

/// Allocations left before the one that fails; < 0: none fails. Counted only while `g_armed`.
long g_countdown = -1;
bool g_armed = false;
long g_seen = 0;

void* failing_allocate(std::size_t n) {
  if (g_armed) {
    ++g_seen;
    if (g_countdown >= 0 && g_countdown-- == 0) throw std::bad_alloc();
  }
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}

}  // namespace

// Every form the program may call, so that no allocation comes from the sanitizer's or the runtime's
// own operator new and goes back to std::free here (ASan: alloc-dealloc-mismatch, e.g. the nothrow
// form std::stable_sort's temporary buffer uses).
void* operator new(std::size_t n) { return failing_allocate(n); }
void* operator new[](std::size_t n) { return failing_allocate(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return failing_allocate(n);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept { return operator new(n, t); }
void* operator new(std::size_t n, std::align_val_t a) {
  if (g_armed) {
    ++g_seen;
    if (g_countdown >= 0 && g_countdown-- == 0) throw std::bad_alloc();
  }
  const auto al = static_cast<std::size_t>(a);
  const std::size_t size = std::max<std::size_t>(1, (n + al - 1) / al) * al;  // aligned_alloc wants a multiple of the alignment
  if (void* p = std::aligned_alloc(al, size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n, std::align_val_t a) { return operator new(n, a); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
