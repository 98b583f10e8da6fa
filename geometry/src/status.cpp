// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/geometry/points.hpp>
#include <manhole/geometry/status.hpp>

namespace manhole::geometry {

std::string_view to_string(Status status) noexcept {
  switch (status) {
    case Status::ok: return "ok";
    case Status::empty_input: return "empty_input";
    case Status::non_finite_input: return "non_finite_input";
    case Status::too_few_points: return "too_few_points";
    case Status::collinear: return "collinear";
    case Status::coplanar: return "coplanar";
    case Status::invalid_argument: return "invalid_argument";
    case Status::no_consensus: return "no_consensus";
  }
  return "unknown";
}

bool all_finite(PointSpan points) noexcept {
  for (const auto& p : points) {
    if (!p.allFinite()) return false;
  }
  return true;
}

}  // namespace manhole::geometry
