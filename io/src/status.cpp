// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/io/status.hpp>

namespace manhole::io {

std::string_view to_string(Status status) noexcept {
  switch (status) {
    case Status::ok: return "ok";
    case Status::io_error: return "io_error";
    case Status::parse_error: return "parse_error";
    case Status::unsupported: return "unsupported";
    case Status::missing_field: return "missing_field";
    case Status::invalid_field: return "invalid_field";
    case Status::size_mismatch: return "size_mismatch";
    case Status::truncated: return "truncated";
    case Status::invalid_value: return "invalid_value";
    case Status::too_large: return "too_large";
    case Status::empty: return "empty";
    case Status::invalid_argument: return "invalid_argument";
  }
  return "unknown";
}

}  // namespace manhole::io
