// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/detection/status.hpp>

namespace manhole::detection {

std::string_view to_string(Status status) noexcept {
  switch (status) {
    case Status::ok: return "ok";
    case Status::invalid_frame: return "invalid_frame";
    case Status::invalid_config: return "invalid_config";
    case Status::size_mismatch: return "size_mismatch";
    case Status::parse_error: return "parse_error";
    case Status::unknown_key: return "unknown_key";
    case Status::io_error: return "io_error";
    case Status::not_found: return "not_found";
    case Status::capacity_exceeded: return "capacity_exceeded";
    case Status::internal_error: return "internal_error";
  }
  return "unknown";
}

}  // namespace manhole::detection
