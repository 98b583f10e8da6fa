// SPDX-License-Identifier: GPL-3.0-or-later
// The fuzz seed corpora (written by fuzz/make_seeds.py, an independent writer of the formats) agree
// with the readers: every `ok-*` file parses, every `bad-*` file is an error with a message.
#include <manhole/io/pcd.hpp>
#include <manhole/io/ply.hpp>
#include <manhole/io/range_png.hpp>

#include "test_util.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>

namespace mio = manhole::io;

namespace {

struct Outcome {
  bool ok = false;
  std::string message;
};

void check_corpus(const std::string& target, const std::function<Outcome(const std::string&)>& parse) {
  const auto dir = manhole::io::test::source_dir() / "fuzz" / "corpus" / target;
  ASSERT_TRUE(std::filesystem::is_directory(dir)) << dir;
  int ok = 0;
  int bad = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    std::ifstream in(e.path(), std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const Outcome r = parse(bytes);
    if (name.rfind("ok-", 0) == 0) {
      EXPECT_TRUE(r.ok) << target << "/" << name << ": " << r.message;
      ++ok;
    } else if (name.rfind("bad-", 0) == 0) {
      EXPECT_FALSE(r.ok) << target << "/" << name << " parsed";
      EXPECT_FALSE(r.message.empty()) << target << "/" << name;
      ++bad;
    }
  }
  EXPECT_GE(ok, 3) << "seed corpus " << dir << " has few valid files";
  EXPECT_GE(bad, 3) << "seed corpus " << dir << " has few malformed files";
}

template <class R>
Outcome outcome(const R& r) {
  return {r.ok(), r.message};
}

}  // namespace

TEST(SeedCorpus, Pcd) {
  check_corpus("pcd", [](const std::string& b) { return outcome(mio::parse_pcd(b)); });
}
TEST(SeedCorpus, Ply) {
  check_corpus("ply", [](const std::string& b) { return outcome(mio::parse_ply(b)); });
}
TEST(SeedCorpus, RangePng) {
  check_corpus("range_png", [](const std::string& b) { return outcome(mio::parse_range_png(b)); });
}
