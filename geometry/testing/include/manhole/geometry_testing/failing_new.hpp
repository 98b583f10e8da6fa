// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// Out-of-memory tests: replaces the global operator new so that the k-th allocation made while
/// `g_armed` throws std::bad_alloc (k counted from 0 in `g_countdown`; < 0: none fails), and counts the
/// allocations made while armed in `g_seen`. Include it in exactly one file of its own test program
/// (the replacement is program-wide), never in a library.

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

void* operator new(std::size_t n) { return failing_allocate(n); }
void* operator new[](std::size_t n) { return failing_allocate(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
