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
