// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// The library's "nothing thrown" boundary as a function: `guarded` runs a body that returns a
/// `Result` and turns an exception escaping it (memory running out inside OctoMap, OMPL or a vector; a
/// library's own exception) into a failure with a given status. The flight modules' per-frame entry
/// points (map integration, planning, the mission step) run their bodies through it.

#include <manhole/geometry/status.hpp>

#include <exception>
#include <new>
#include <string>
#include <utility>

namespace manhole::geometry {

/// `body()` (which returns `Result<T, S>`), or a failure with `status` when it throws:
/// "WHAT: out of memory" for std::bad_alloc, "WHAT: <what()>" for another std::exception, "WHAT:
/// unknown exception" otherwise. What the body changed before it threw stays changed: callers say in
/// their documentation what a failed call leaves behind. Never throws (building the failure's message
/// needs a few dozen bytes; with none left the process ends, as for any noexcept function).
template <class T, class S, class F>
[[nodiscard]] Result<T, S> guarded(S status, const char* what, F&& body) noexcept {
  try {
    return std::forward<F>(body)();
  } catch (const std::bad_alloc&) {
    return Result<T, S>::failure(status, std::string(what) + ": out of memory");
  } catch (const std::exception& e) {
    return Result<T, S>::failure(status, std::string(what) + ": " + e.what());
  } catch (...) {
    return Result<T, S>::failure(status, std::string(what) + ": unknown exception");
  }
}

}  // namespace manhole::geometry
