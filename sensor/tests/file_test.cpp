// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/sensor/file.hpp>

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

namespace ms = manhole::sensor;
namespace fs = std::filesystem;

namespace {

fs::path scratch_dir() {
  const fs::path dir = fs::temp_directory_path() / ("manhole_file_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

/// Removes the scratch directory after the suite.
class ScratchCleanup : public ::testing::Environment {
 public:
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(scratch_dir(), ec);
  }
};
[[maybe_unused]] ::testing::Environment* const kCleanup = ::testing::AddGlobalTestEnvironment(new ScratchCleanup);

fs::path write(const fs::path& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

TEST(ReadFile, ReadsEveryByteOfAFile) {
  std::string bytes(200'000, '\0');  // more than one 64 KiB block, with NULs and high bytes
  for (std::size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<char>(i * 7 % 256);
  const auto path = write(scratch_dir() / "bytes.bin", bytes);
  const auto r = ms::read_file(path.string());
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.value(), bytes);
  EXPECT_TRUE(r.message.empty());

  const auto empty = ms::read_file(write(scratch_dir() / "empty.bin", "").string());
  ASSERT_TRUE(empty.ok()) << empty.message;
  EXPECT_TRUE(empty.value().empty());
}

// REQ: SEN-004
TEST(ReadFile, MissingFileIsNotFound) {
  const auto r = ms::read_file("/nonexistent/dir/file.yaml");
  EXPECT_EQ(r.status, ms::FileStatus::not_found);
  EXPECT_EQ(r.message.rfind("/nonexistent/dir/file.yaml: cannot open file: ", 0), 0u) << r.message;
  EXPECT_EQ(ms::read_file("").status, ms::FileStatus::not_found);
}

// REQ: SEN-004
TEST(ReadFile, DirectoryIsNamedAsSuch) {
  const auto dir = scratch_dir();
  const auto r = ms::read_file(dir.string());
  EXPECT_EQ(r.status, ms::FileStatus::is_directory);
  EXPECT_EQ(r.message, dir.string() + ": is a directory");
}

// REQ: SEN-004
TEST(ReadFile, LimitIsInclusiveAndClamped) {
  const auto path = write(scratch_dir() / "ten.txt", "0123456789").string();
  EXPECT_TRUE(ms::read_file(path, 10).ok());
  const auto r = ms::read_file(path, 9);
  EXPECT_EQ(r.status, ms::FileStatus::too_large);
  EXPECT_EQ(r.message, path + ": larger than the limit of 9 bytes");
  EXPECT_EQ(ms::read_file(path, 0).status, ms::FileStatus::too_large);
  EXPECT_TRUE(ms::read_file(path, std::size_t(-1)).ok());  // clamped to max_file_bytes, not an overflow
}

TEST(ReadFile, UnreadableFileCannotBeOpened) {
  if (::geteuid() == 0) GTEST_SKIP() << "root reads files whatever their mode";
  const auto path = write(scratch_dir() / "secret.txt", "x");
  fs::permissions(path, fs::perms::none);
  const auto r = ms::read_file(path.string());
  fs::permissions(path, fs::perms::owner_all);
  EXPECT_EQ(r.status, ms::FileStatus::cannot_open) << r.message;
}

TEST(ReadFile, StatusNames) {
  EXPECT_EQ(ms::to_string(ms::FileStatus::ok), "ok");
  EXPECT_EQ(ms::to_string(ms::FileStatus::not_found), "not_found");
  EXPECT_EQ(ms::to_string(ms::FileStatus::is_directory), "is_directory");
  EXPECT_EQ(ms::to_string(ms::FileStatus::cannot_open), "cannot_open");
  EXPECT_EQ(ms::to_string(ms::FileStatus::too_large), "too_large");
  EXPECT_EQ(ms::to_string(ms::FileStatus::read_error), "read_error");
  EXPECT_EQ(ms::to_string(ms::FileStatus::out_of_memory), "out_of_memory");
}

}  // namespace
