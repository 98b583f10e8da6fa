// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/sim/status.hpp>

namespace manhole::sim {

std::string_view to_string(Status status) noexcept {
  switch (status) {
    case Status::ok: return "ok";
    case Status::io_error: return "io_error";
    case Status::parse_error: return "parse_error";
    case Status::unknown_key: return "unknown_key";
    case Status::missing_field: return "missing_field";
    case Status::invalid_field: return "invalid_field";
    case Status::invalid_scenario: return "invalid_scenario";
    case Status::invalid_argument: return "invalid_argument";
    case Status::size_mismatch: return "size_mismatch";
    case Status::unsupported: return "unsupported";
    case Status::internal_error: return "internal_error";
  }
  return "unknown";
}

}  // namespace manhole::sim
