// SPDX-License-Identifier: GPL-3.0-or-later
#include "data_files.hpp"

#include <cstdlib>
#include <filesystem>
#include <system_error>
#include <vector>

#ifndef MANHOLE_DATA_FROM_BIN
#define MANHOLE_DATA_FROM_BIN "../share/manhole"
#endif

namespace manhole::apps {

std::string data_dir() {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);  // Linux: the running executable
  if (ec || exe.empty()) return {};
  return (exe.parent_path() / MANHOLE_DATA_FROM_BIN).lexically_normal().string();
}

std::string default_sensor_path() {
  namespace fs = std::filesystem;
  std::vector<std::string> tries;
  if (const char* d = std::getenv("MANHOLE_SHARED_DIR"); d != nullptr && *d != '\0')
    tries.push_back(std::string(d) + "/sensors/os0-64-rmf-owl.json");
  if (const std::string dd = data_dir(); !dd.empty()) tries.push_back(dd + "/sensors/os0-64-rmf-owl.json");
  for (const auto& t : tries) {
    std::error_code ec;
    if (fs::is_regular_file(t, ec)) return t;
  }
  return {};
}

}  // namespace manhole::apps
