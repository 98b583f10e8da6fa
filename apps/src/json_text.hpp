// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The one way the commands turn a JSON report into text.

#include <nlohmann/json.hpp>

#include <string>

namespace manhole::apps {

/// `j` as indented text with a final newline. Strings that are not UTF-8 (a file name is bytes on Linux)
/// have their invalid bytes replaced by U+FFFD: plain dump() throws type_error 316 on them, and a report
/// must not fail, or throw out of a run, because of a file's name.
inline std::string json_text(const nlohmann::json& j) {
  return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

}  // namespace manhole::apps
