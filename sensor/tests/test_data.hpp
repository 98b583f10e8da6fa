// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Where the shared test data (../shared next to the source tree) is, and reading it.

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace manhole::sensor::test {

/// MANHOLE_SHARED_DIR (set by ctest), else MANHOLE_SOURCE_DIR/../shared, else the tree next to this file.
inline std::filesystem::path shared_dir() {
  if (const char* d = std::getenv("MANHOLE_SHARED_DIR"); d != nullptr && *d != '\0') return d;
  if (const char* s = std::getenv("MANHOLE_SOURCE_DIR"); s != nullptr && *s != '\0') {
    return std::filesystem::path(s) / ".." / "shared";
  }
  return std::filesystem::path(__FILE__).parent_path() / ".." / ".." / ".." / "shared";
}

inline std::string rmf_owl_path() { return (shared_dir() / "sensors" / "os0-64-rmf-owl.json").string(); }
inline std::string sample_path(const std::string& name) {
  return (shared_dir() / "data" / "ouster-samples" / name).string();
}

/// Whole file as text; empty if it cannot be read (the test then fails on the content).
inline std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

}  // namespace manhole::sensor::test
