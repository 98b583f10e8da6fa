// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// What a `manhole` subcommand returns to main(): the exit code, the one-line error, the stdout summary.
#include <string>
#include <utility>

namespace manhole::apps {

struct CommandOutcome {
  int exit_code = 1;     ///< 0 ok, 1 bad input, 2 a file that cannot be read or written.
  std::string message;   ///< Why not, one line.
  std::string summary;   ///< One line for stdout on success.

  [[nodiscard]] static CommandOutcome failure(int code, std::string why) {
    CommandOutcome o;
    o.exit_code = code;
    o.message = std::move(why);
    return o;
  }
  [[nodiscard]] static CommandOutcome success(std::string summary_line) {
    CommandOutcome o;
    o.exit_code = 0;
    o.summary = std::move(summary_line);
    return o;
  }
};

}  // namespace manhole::apps
