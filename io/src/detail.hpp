// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Shared by the readers and writers (not installed): results, overflow-checked sizes, text scanning,
// number parsing and printing that round-trips exactly, little-endian bytes, whole-file I/O
// (reading: sensor::read_file).

#include <manhole/io/status.hpp>
#include <manhole/sensor/file.hpp>

#include <bit>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <limits>
#include <new>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <utility>

namespace manhole::io::detail {

// Results are built with io::succeed / io::fail (geometry/status.hpp, the project's one definition).
/// The same failure with another value type.
template <class T, class U>
Result<T> forward_failure(const Result<U>& r, const std::string& prefix = {}) {
  return Result<T>::failure(r.status, prefix + r.message);
}

/// Runs `body` (returning Result<T>) and turns any exception into a value: readers and writers never
/// throw, even when an allocation the limits allowed still fails (too_large) or a library they call
/// throws (`on_exception`).
template <class T, class F>
Result<T> guarded(std::string_view what, F&& body, Status on_exception = Status::parse_error) noexcept {
  try {
    return body();
  } catch (const std::bad_alloc&) {
    try {
      return fail<T>(Status::too_large, std::string(what) + ": out of memory");
    } catch (...) {
      return Result<T>::failure(Status::too_large, {});
    }
  } catch (const std::exception& e) {
    try {
      return fail<T>(on_exception, std::string(what) + ": " + e.what());
    } catch (...) {
      return Result<T>::failure(on_exception, {});
    }
  } catch (...) {
    return Result<T>::failure(on_exception, {});
  }
}

// ---- overflow-checked arithmetic on sizes ----
inline std::optional<std::uint64_t> mul(std::uint64_t a, std::uint64_t b) {
  std::uint64_t r = 0;
  if (__builtin_mul_overflow(a, b, &r)) return std::nullopt;
  return r;
}
inline std::optional<std::uint64_t> add(std::uint64_t a, std::uint64_t b) {
  std::uint64_t r = 0;
  if (__builtin_add_overflow(a, b, &r)) return std::nullopt;
  return r;
}

// ---- text ----
inline bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

/// Splits a buffer into lines ('\n'; a trailing '\r' is dropped) without copying.
class LineReader {
 public:
  explicit LineReader(std::string_view text, std::size_t pos = 0) : text_(text), pos_(pos) {}
  /// Next line, or nullopt at the end; `pos()` is then just past its '\n'.
  std::optional<std::string_view> next() {
    if (pos_ >= text_.size()) return std::nullopt;
    const std::size_t nl = text_.find('\n', pos_);
    const std::size_t end = nl == std::string_view::npos ? text_.size() : nl;
    std::string_view line = text_.substr(pos_, end - pos_);
    pos_ = nl == std::string_view::npos ? text_.size() : nl + 1;
    ++line_number_;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    return line;
  }
  [[nodiscard]] std::size_t pos() const { return pos_; }
  [[nodiscard]] std::size_t line_number() const { return line_number_; }  ///< 1-based, of the last line.

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
  std::size_t line_number_ = 0;
};

/// Whitespace-separated tokens of a string, without copying.
class Tokens {
 public:
  explicit Tokens(std::string_view text) : text_(text) {}
  std::optional<std::string_view> next() {
    while (pos_ < text_.size() && (is_blank(text_[pos_]) || text_[pos_] == '\n')) ++pos_;
    if (pos_ >= text_.size()) return std::nullopt;
    const std::size_t start = pos_;
    while (pos_ < text_.size() && !is_blank(text_[pos_]) && text_[pos_] != '\n') ++pos_;
    return text_.substr(start, pos_ - start);
  }
  [[nodiscard]] std::size_t pos() const { return pos_; }

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
};

/// At most `max` characters of `s`, non-printable bytes as '?', for messages.
inline std::string quote(std::string_view s, std::size_t max = 40) {
  std::string out = "\"";
  for (std::size_t i = 0; i < s.size() && i < max; ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    out += (c >= 0x20 && c < 0x7f) ? static_cast<char>(c) : '?';
  }
  if (s.size() > max) out += "...";
  out += '"';
  return out;
}

// ---- numbers ----
/// A whole token as a number of type T (integers: decimal; floating point: the general format, also
/// nan / inf). A leading '+' is accepted. Out-of-range values and trailing characters fail.
template <class T>
std::optional<T> parse_number(std::string_view token) {
  if (token.size() > 1 && token.front() == '+' && token[1] != '-') token.remove_prefix(1);
  T value{};
  const char* first = token.data();
  const char* last = token.data() + token.size();
  std::from_chars_result r{};
  if constexpr (std::is_floating_point_v<T>) {
    r = std::from_chars(first, last, value, std::chars_format::general);
  } else {
    r = std::from_chars(first, last, value, 10);
  }
  if (r.ec != std::errc{} || r.ptr != last || token.empty()) return std::nullopt;
  return value;
}

/// Shortest decimal that parses back to exactly `v` ("nan", "-nan", "inf" for the special values).
template <class T>
void append_number(std::string& out, T v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

/// double -> float without undefined behaviour: beyond the float range gives +-inf, NaN stays NaN.
inline float to_float(double v) {
  constexpr double kMax = static_cast<double>(std::numeric_limits<float>::max());
  if (v > kMax) {
    // Values that round to FLT_MAX (within half an ulp) are representable; the rest overflow.
    return v < kMax * (1.0 + 0x1p-25) ? std::numeric_limits<float>::max() : std::numeric_limits<float>::infinity();
  }
  if (v < -kMax) {
    return v > -kMax * (1.0 + 0x1p-25) ? -std::numeric_limits<float>::max() : -std::numeric_limits<float>::infinity();
  }
  return static_cast<float>(v);
}

// ---- little-endian bytes (explicit, so that the files are the same on any host) ----
inline std::uint64_t load_le(const unsigned char* p, unsigned size) {
  std::uint64_t v = 0;
  for (unsigned i = 0; i < size; ++i) v |= std::uint64_t{p[i]} << (8 * i);
  return v;
}
inline void append_le(std::string& out, std::uint64_t v, unsigned size) {
  for (unsigned i = 0; i < size; ++i) out += static_cast<char>(static_cast<unsigned char>((v >> (8 * i)) & 0xffu));
}
inline void append_f32(std::string& out, float v) { append_le(out, std::bit_cast<std::uint32_t>(v), 4); }
inline const unsigned char* bytes_of(std::string_view s, std::size_t offset = 0) {
  return reinterpret_cast<const unsigned char*>(s.data()) + offset;
}

// ---- files ----
// Files are read whole with sensor::read_file (the project's one reader); file_failure turns its failure
// into an io result.
/// A failed sensor::read_file as an io result, message kept: out of memory is too_large (as every
/// allocation failure in io), every other file failure io_error.
template <class T>
Result<T> file_failure(const geometry::Result<std::string, sensor::FileStatus>& r) {
  return Result<T>::failure(r.status == sensor::FileStatus::out_of_memory ? Status::too_large : Status::io_error, r.message);
}
/// Writes `bytes` to `path` (truncating); io_error naming the path otherwise. The value is the size.
Result<std::size_t> write_file(const std::string& path, std::string_view bytes);

}  // namespace manhole::io::detail
