// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// Outcomes as values (after OMPL's status results): every geometry function returns a `Result<T>`
/// whose `status` says whether `value` is meaningful and whose `message` says, for a person, why not.
/// Nothing in this module throws on bad input.

#include <string>
#include <string_view>
#include <utility>

namespace manhole::geometry {

/// Why a geometry computation did or did not produce a value.
enum class Status {
  ok,                ///< `value` holds the result.
  empty_input,       ///< No points (or no path vertices) were given.
  non_finite_input,  ///< A coordinate or parameter is NaN or infinite.
  too_few_points,    ///< Fewer distinct points than the computation needs.
  collinear,         ///< The points lie on one line (within the tolerance model of docs/degeneracy.md).
  coplanar,          ///< The points lie in one plane where a 3-D volume is needed.
  invalid_argument,  ///< A parameter is out of range (negative threshold, zero iterations, ...).
  no_consensus,      ///< A robust fit found no model supported by enough points.
};

/// Stable lower-case name of a status, e.g. "too_few_points" (used in JSON and messages).
[[nodiscard]] std::string_view to_string(Status status) noexcept;

/// A value or the reason there is none. `value` is default-constructed unless `ok()`.
/// Other modules use it with their own status enum (which must have an `ok` enumerator).
template <class T, class StatusT = Status>
struct Result {
  StatusT status = StatusT::ok;  ///< Outcome.
  std::string message;         ///< Empty when ok; otherwise one line naming what failed and the value.
  T value{};                   ///< Meaningful only when `ok()`.

  [[nodiscard]] bool ok() const noexcept { return status == StatusT::ok; }
  explicit operator bool() const noexcept { return ok(); }
  const T& operator*() const noexcept { return value; }
  const T* operator->() const noexcept { return &value; }

  static Result success(T v) { return Result{StatusT::ok, {}, std::move(v)}; }
  static Result failure(StatusT s, std::string msg) { return Result{s, std::move(msg), T{}}; }
};

/// A value on its way into a `Result<T, StatusT>` of any status enum: what `succeed` returns. It
/// converts to the function's declared result type, so `return succeed(frame);` works whatever the
/// module's enum (the type must match exactly: `succeed<Ptr>(derived)` to convert first).
template <class T>
struct Success {
  T value;  ///< The result's value.

  template <class StatusT>
  operator Result<T, StatusT>() && {  // NOLINT(google-explicit-constructor): the point of the type
    return Result<T, StatusT>::success(std::move(value));
  }
};

/// The one success helper of every module: `return succeed(std::move(value));` in a function returning
/// `Result<T, AnyStatus>` (modules bring it in with `using geometry::succeed;` next to their `Result`).
template <class T>
[[nodiscard]] Success<T> succeed(T value) {
  return Success<T>{std::move(value)};
}

/// The one failure helper of every module: `Result<T, StatusT>::failure(status, message)` with the status
/// enum deduced from `status`, e.g. `return fail<Frame>(Status::size_mismatch, "...");`.
template <class T, class StatusT>
[[nodiscard]] Result<T, StatusT> fail(StatusT status, std::string message) {
  return Result<T, StatusT>::failure(status, std::move(message));
}

}  // namespace manhole::geometry
