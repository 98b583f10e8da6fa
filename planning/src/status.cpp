// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/planning/status.hpp>

namespace manhole::planning {

std::string_view to_string(Status status) noexcept {
  switch (status) {
    case Status::ok: return "ok";
    case Status::invalid_config: return "invalid_config";
    case Status::invalid_frame: return "invalid_frame";
    case Status::invalid_argument: return "invalid_argument";
    case Status::start_not_free: return "start_not_free";
    case Status::no_vertex: return "no_vertex";
    case Status::no_path: return "no_path";
    case Status::io_error: return "io_error";
    case Status::internal_error: return "internal_error";
  }
  return "unknown";
}

}  // namespace manhole::planning
