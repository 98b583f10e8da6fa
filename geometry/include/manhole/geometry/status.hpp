// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// Outcomes as values (after OMPL's status results): every geometry function returns a `Result<T>`
/// whose `status` says whether it holds a value and whose `message` says, for a person, why not.
/// Nothing in this module throws on bad input.

#include <manhole/geometry/export.hpp>

#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>

namespace manhole::geometry {

/// Why a geometry computation did or did not produce a value.
enum class Status {
  ok,                ///< The result holds a value.
  empty_input,       ///< No points (or no path vertices) were given.
  non_finite_input,  ///< A coordinate or parameter is NaN or infinite.
  too_few_points,    ///< Fewer distinct points than the computation needs.
  collinear,         ///< The points lie on one line (within the tolerance model of docs/degeneracy.md).
  coplanar,          ///< The points lie in one plane where a 3-D volume is needed.
  invalid_argument,  ///< A parameter is out of range (negative threshold, zero iterations, ...).
  no_consensus,      ///< A robust fit found no model supported by enough points.
};

/// Stable lower-case name of a status, e.g. "too_few_points" (used in JSON and messages).
[[nodiscard]] MANHOLE_GEOMETRY_EXPORT std::string_view to_string(Status status) noexcept;

namespace detail {
/// What `Result::value()` does on a result without a value: a programming error (the caller did not
/// check `ok()`), like dereferencing an empty std::optional, but never undefined behaviour: one line
/// on stderr naming the status and the failure's message, then std::abort(). Always on, in every build
/// type; it never throws.
[[noreturn]] [[gnu::cold]] [[gnu::noinline]] inline void result_has_no_value(std::string_view status,
                                                                             std::string_view message) noexcept {
  std::fprintf(stderr,
               "manhole: value of a failed Result accessed (status %.*s: %.*s); a programming error: check ok() "
               "before value(), operator* or operator->\n",
               static_cast<int>(status.size()), status.data(), static_cast<int>(message.size()), message.data());
  std::abort();
}
/// A failure built with the status `ok` (which would then read as a success without a value).
[[noreturn]] [[gnu::cold]] [[gnu::noinline]] inline void result_failure_with_ok(std::string_view message) noexcept {
  std::fprintf(stderr, "manhole: Result::failure called with status ok (message: %.*s); a programming error\n",
               static_cast<int>(message.size()), message.data());
  std::abort();
}
}  // namespace detail

/// A value or the reason there is none. Other modules use it with their own status enum (which must
/// have an `ok` enumerator).
///
/// - Built only by `success(value)` / `succeed(value)` (status ok, holds the value) and
///   `failure(status, message)` / `fail<T>(status, message)` (no value). T needs no default
///   constructor: the value is held in a `std::optional<T>`.
/// - `ok()` (and `explicit operator bool`) is `status == ok`; `status` and `message` are plain members.
/// - `value()`, `operator*` and `operator->` give the value. On an rvalue (`std::move(r).value()`,
///   `make().value()`, `*%std::move(r)`) the value is moved out and returned by value, so that
///   `for (auto& x : make().value())` and `const auto& v = make().value();` do not dangle; `r` then
///   holds the moved-from value.
/// - **Precondition** of the three accessors: the result holds a value (`ok()`). Accessing the value
///   of a failure is a programming error, as for std::optional's operator*, but it is checked in
///   every build: the process prints the status and the message on stderr and aborts
///   (detail::result_has_no_value). Nothing here throws.
/// - Assigning `status` by hand neither creates nor removes the value: build results with the
///   factories.
template <class T, class StatusT = Status>
class Result {
 public:
  static_assert(!std::is_reference_v<T>, "Result<T&> is not supported: hold a pointer or a value");

  StatusT status = StatusT::ok;  ///< Outcome.
  std::string message;           ///< Empty when ok; otherwise one line naming what failed and the value.

  /// A success holding `v`.
  [[nodiscard]] static Result success(T v) { return Result(StatusT::ok, std::string{}, std::optional<T>(std::move(v))); }
  /// A failure without a value: `s` must not be `ok` (checked: aborts, as above).
  [[nodiscard]] static Result failure(StatusT s, std::string msg) noexcept {
    if (s == StatusT::ok) detail::result_failure_with_ok(msg);
    return Result(s, std::move(msg), std::nullopt);
  }

  /// Whether the result holds a value (`status == ok`).
  [[nodiscard]] bool ok() const noexcept { return status == StatusT::ok; }
  /// `ok()`: true when the result holds a value.
  explicit operator bool() const noexcept { return ok(); }

  /// The value. Precondition: the result holds one (see the class comment).
  [[nodiscard]] T& value() & noexcept {
    check();
    return *value_;
  }
  /// The value. Precondition: the result holds one.
  [[nodiscard]] const T& value() const& noexcept {
    check();
    return *value_;
  }
  /// The value, moved out of this result. Precondition: the result holds one.
  [[nodiscard]] T value() && noexcept(std::is_nothrow_move_constructible_v<T>) {
    check();
    return std::move(*value_);
  }
  /// The value (`value()`).
  [[nodiscard]] T& operator*() & noexcept { return value(); }
  /// The value (`value()`).
  [[nodiscard]] const T& operator*() const& noexcept { return value(); }
  /// The value moved out (`std::move(*this).value()`).
  [[nodiscard]] T operator*() && noexcept(std::is_nothrow_move_constructible_v<T>) { return std::move(*this).value(); }
  /// The value's members. Precondition: the result holds one.
  [[nodiscard]] T* operator->() noexcept { return &value(); }
  /// The value's members. Precondition: the result holds one.
  [[nodiscard]] const T* operator->() const noexcept { return &value(); }

 private:
  Result(StatusT s, std::string msg, std::optional<T> v) noexcept(std::is_nothrow_move_constructible_v<T>)
      : status(s), message(std::move(msg)), value_(std::move(v)) {}

  void check() const noexcept {
    if (value_.has_value()) [[likely]] return;
    if constexpr (requires(StatusT st) { to_string(st); }) {
      detail::result_has_no_value(to_string(status), message);
    } else {
      detail::result_has_no_value("(unnamed)", message);
    }
  }

  std::optional<T> value_;  // engaged exactly for results built by success()
};

/// A value on its way into a `Result<T, StatusT>` of any status enum: what `succeed` returns. It
/// converts to the function's declared result type, so `return succeed(frame);` works whatever the
/// module's enum (the type must match exactly: `succeed<Ptr>(derived)` to convert first).
template <class T>
struct Success {
  T value;  ///< The result's value.

  /// Moves the value into `Result<T, StatusT>::success(value)`, for the status enum of the function's
  /// declared result type.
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
[[nodiscard]] Result<T, StatusT> fail(StatusT status, std::string message) noexcept {
  return Result<T, StatusT>::failure(status, std::move(message));
}

}  // namespace manhole::geometry
