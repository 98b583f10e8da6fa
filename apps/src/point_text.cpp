// SPDX-License-Identifier: GPL-3.0-or-later
#include "point_text.hpp"

#include <manhole/sensor/file.hpp>

#include <charconv>
#include <cmath>
#include <sstream>
#include <string_view>
#include <utility>

namespace manhole::apps {

namespace {
bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }
}  // namespace

PointTextResult read_point_text(std::istream& in, const std::string& name) {
  PointTextResult out;
  std::string line;
  std::size_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    std::string_view s(line);
    if (auto hash = s.find('#'); hash != std::string_view::npos) s = s.substr(0, hash);
    double v[3];
    int count = 0;
    std::size_t i = 0;
    bool bad = false;
    while (i < s.size()) {
      while (i < s.size() && (is_space(s[i]) || s[i] == ',')) ++i;
      if (i >= s.size()) break;
      std::size_t j = i;
      while (j < s.size() && !is_space(s[j]) && s[j] != ',') ++j;
      if (count == 3) { bad = true; break; }
      const char* first = s.data() + i;
      const char* last = s.data() + j;
      if (*first == '+') ++first;  // from_chars does not take a leading '+'
      auto [ptr, ec] = std::from_chars(first, last, v[count]);
      if (ec != std::errc() || ptr != last || !std::isfinite(v[count])) {
        out.message = name + ":" + std::to_string(line_no) + ": '" + std::string(s.substr(i, j - i)) +
                      "' is not a finite number";
        return out;
      }
      ++count;
      i = j;
    }
    if (count == 0 && !bad) continue;
    if (bad || count != 3) {
      out.message = name + ":" + std::to_string(line_no) + ": expected 3 numbers 'x y z', got " +
                    (bad ? std::string("more than 3") : std::to_string(count));
      return out;
    }
    out.points.emplace_back(v[0], v[1], v[2]);
  }
  if (in.bad()) {
    out.message = name + ": read error";
    return out;
  }
  out.ok = true;
  return out;
}

PointTextResult read_point_text_file(const std::string& path) {
  auto text = sensor::read_file(path);
  if (!text) {
    PointTextResult out;
    out.message = std::move(text.message);  // "<path>: cannot open: ...", "<path>: is a directory", ...
    return out;
  }
  std::istringstream in(std::move(text).value());
  return read_point_text(in, path);
}

}  // namespace manhole::apps
