// SPDX-License-Identifier: GPL-3.0-or-later
#include "detail.hpp"

#include <cerrno>
#include <cstdio>
#include <memory>

namespace manhole::io::detail {
namespace {

struct FileCloser {
  void operator()(std::FILE* f) const noexcept { std::fclose(f); }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

std::string os_error() { return std::strerror(errno); }

}  // namespace

Result<std::string> read_file(const std::string& path, std::size_t max_bytes) {
  return guarded<std::string>(path, [&]() -> Result<std::string> {
    errno = 0;
    File f(std::fopen(path.c_str(), "rb"));
    if (!f) return fail<std::string>(Status::io_error, path + ": cannot open: " + os_error());
    // Read in blocks rather than trusting a seek to the end: works for pipes and growing files, and
    // stops at max_bytes whatever the file claims.
    std::string bytes;
    char block[1 << 16];
    while (true) {
      const std::size_t n = std::fread(block, 1, sizeof block, f.get());
      if (n > 0) {
        if (bytes.size() + n > max_bytes) {
          return fail<std::string>(Status::io_error, path + ": larger than the limit of " +
                                                         std::to_string(max_bytes) + " bytes");
        }
        bytes.append(block, n);
      }
      if (n < sizeof block) break;
    }
    if (std::ferror(f.get()) != 0) return fail<std::string>(Status::io_error, path + ": read error: " + os_error());
    return succeed(std::move(bytes));
  });
}

Result<std::size_t> write_file(const std::string& path, std::string_view bytes) {
  return guarded<std::size_t>(path, [&]() -> Result<std::size_t> {
    errno = 0;
    File f(std::fopen(path.c_str(), "wb"));
    if (!f) return fail<std::size_t>(Status::io_error, path + ": cannot create: " + os_error());
    if (std::fwrite(bytes.data(), 1, bytes.size(), f.get()) != bytes.size()) {
      return fail<std::size_t>(Status::io_error, path + ": write error: " + os_error());
    }
    if (std::fclose(f.release()) != 0) return fail<std::size_t>(Status::io_error, path + ": write error: " + os_error());
    return succeed(bytes.size());
  });
}

}  // namespace manhole::io::detail
