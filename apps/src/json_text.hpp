// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The one way the commands write numbers and vectors into a JSON report and turn the report into text.

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <cmath>
#include <string>

namespace manhole::apps {

/// `v` as a JSON number, or null when it is NaN or infinite: JSON has neither, and the report must stay a
/// valid document (a reader must not meet `NaN`).
inline nlohmann::json json_number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

/// `v` as the array [x, y, z], each through json_number.
inline nlohmann::json json_vector(const Eigen::Vector3d& v) {
  return nlohmann::json::array({json_number(v.x()), json_number(v.y()), json_number(v.z())});
}

/// `j` as indented text with a final newline. Strings that are not UTF-8 (a file name is bytes on Linux)
/// have their invalid bytes replaced by U+FFFD: plain dump() throws type_error 316 on them, and a report
/// must not fail, or throw out of a run, because of a file's name.
inline std::string json_text(const nlohmann::json& j) {
  return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

}  // namespace manhole::apps
