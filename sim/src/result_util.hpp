// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Private helpers to build sim::Result values (geometry::Result::success names geometry::Status, so
// the module's own enum is spelled out here).

#include <manhole/sim/status.hpp>

#include <string>
#include <utility>

namespace manhole::sim::detail {

template <class T>
[[nodiscard]] Result<T> ok(T value) {
  Result<T> r;
  r.status = Status::ok;
  r.value = std::move(value);
  return r;
}

template <class T>
[[nodiscard]] Result<T> fail(Status status, std::string message) {
  Result<T> r;
  r.status = status;
  r.message = std::move(message);
  return r;
}

}  // namespace manhole::sim::detail
