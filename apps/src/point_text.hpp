// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Whitespace-separated "x y z" text points (one point a line; '#' starts a comment; blank lines are
// skipped). Moves to io/ with the PCD and PLY readers.

#include <manhole/geometry/points.hpp>

#include <istream>
#include <string>

namespace manhole::apps {

struct PointTextResult {
  bool ok = false;
  std::string message;          ///< "FILE:LINE: what is wrong" when not ok.
  geometry::Points3 points;     ///< The points read [m].
};

/// Parses a stream; `name` is used in messages. Rejects lines that are not exactly three finite
/// numbers (NaN/inf are input errors here: the file format has no "no return" marker).
PointTextResult read_point_text(std::istream& in, const std::string& name);
/// Opens and parses a file.
PointTextResult read_point_text_file(const std::string& path);

}  // namespace manhole::apps
