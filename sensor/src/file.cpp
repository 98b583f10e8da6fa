// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/sensor/file.hpp>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <memory>
#include <new>
#include <string>
#include <system_error>
#include <utility>

namespace manhole::sensor {
namespace {

using FileResult = geometry::Result<std::string, FileStatus>;

struct FileCloser {
  void operator()(std::FILE* f) const noexcept { std::fclose(f); }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

std::string os_error(int error) { return std::strerror(error); }

FileResult read_unguarded(const std::string& path, std::size_t max_bytes) {
  std::error_code ec;
  // Asked first because fopen opens a directory on Linux and only the first read fails (EISDIR).
  if (std::filesystem::is_directory(path, ec)) {
    return geometry::fail<std::string>(FileStatus::is_directory, path + ": is a directory");
  }
  errno = 0;
  File f(std::fopen(path.c_str(), "rb"));
  if (!f) {
    const int error = errno;
    return geometry::fail<std::string>(error == ENOENT || error == ENOTDIR ? FileStatus::not_found
                                                                           : FileStatus::cannot_open,
                                       path + ": cannot open file: " + os_error(error));
  }
  // Blocks rather than a seek to the end: works for pipes and growing files, and stops at max_bytes
  // whatever the file claims.
  std::string bytes;
  char block[1 << 16];
  while (true) {
    errno = 0;
    const std::size_t n = std::fread(block, 1, sizeof block, f.get());
    if (n > 0) {
      if (n > max_bytes - bytes.size()) {
        return geometry::fail<std::string>(FileStatus::too_large, path + ": larger than the limit of " +
                                                                      std::to_string(max_bytes) + " bytes");
      }
      bytes.append(block, n);
    }
    if (n < sizeof block) break;
  }
  if (std::ferror(f.get()) != 0) {
    const int error = errno;
    return geometry::fail<std::string>(FileStatus::read_error, path + ": read error: " + os_error(error));
  }
  return geometry::succeed(std::move(bytes));
}

}  // namespace

std::string_view to_string(FileStatus status) noexcept {
  switch (status) {
    case FileStatus::ok: return "ok";
    case FileStatus::not_found: return "not_found";
    case FileStatus::is_directory: return "is_directory";
    case FileStatus::cannot_open: return "cannot_open";
    case FileStatus::too_large: return "too_large";
    case FileStatus::read_error: return "read_error";
    case FileStatus::out_of_memory: return "out_of_memory";
  }
  return "unknown";
}

geometry::Result<std::string, FileStatus> read_file(const std::string& path, std::size_t max_bytes) noexcept {
  // The message is built inside the try as well: when memory is short even that can throw, and then
  // the status alone is returned.
  try {
    try {
      return read_unguarded(path, std::min(max_bytes, max_file_bytes));
    } catch (const std::bad_alloc&) {
      return geometry::fail<std::string>(FileStatus::out_of_memory, path + ": out of memory");
    } catch (const std::exception& e) {  // nothing above throws anything else; kept so that nothing escapes
      return geometry::fail<std::string>(FileStatus::read_error, path + ": read error: " + e.what());
    }
  } catch (...) {
    return FileResult::failure(FileStatus::out_of_memory, {});
  }
}

}  // namespace manhole::sensor
