// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/io/lzf.hpp>

#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <string>
#include <vector>

namespace mio = manhole::io;

namespace {

std::string bytes(std::initializer_list<int> b) {
  std::string s;
  for (const int v : b) s += static_cast<char>(static_cast<unsigned char>(v));
  return s;
}

// Streams produced by liblzf 3.6 (Debian liblzf1, lzf_compress), i.e. what PCL writes.
const std::string kLiblzfText = bytes({0x08, 0x6d, 0x61, 0x6e, 0x68, 0x6f, 0x6c, 0x65, 0x20, 0x6d, 0xe0, 0x06, 0x07,
                                       0x02, 0x72, 0x69, 0x6d, 0xe0, 0x00, 0x03, 0x09, 0x30, 0x31, 0x32, 0x33, 0x34,
                                       0x35, 0x36, 0x37, 0x38, 0x39, 0xe0, 0x00, 0x0a, 0x01, 0x38, 0x39});
const std::string kText = "manhole manhole manhole rim rim rim 0123456789 0123456789";

}  // namespace

TEST(Lzf, DecompressesAStreamWrittenByLiblzf) {
  const auto r = mio::lzf_decompress(kLiblzfText, kText.size());
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.value(), kText);
}

TEST(Lzf, HandWrittenTokens) {
  // Literal "ab", then a back reference of length 3 one byte back... of the 'b': "abbbb" + 'x'.
  //  0x01 'a' 'b'         literal run of 2
  //  0x20 0x00            L = 1 + 2 = 3, D = 0 + 0 + 1 = 1: "bbb" (overlapping copy)
  //  0x00 'x'             literal run of 1
  const auto r = mio::lzf_decompress(bytes({0x01, 'a', 'b', 0x20, 0x00, 0x00, 'x'}), 6);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.value(), "abbbbx");
  // Long reference: c >> 5 == 7 takes the next byte: L = 7 + 10 + 2 = 19, D = 1.
  const auto run = mio::lzf_decompress(bytes({0x00, 'z', 0xe0, 10, 0x00}), 20);
  ASSERT_TRUE(run.ok()) << run.message;
  EXPECT_EQ(run.value(), std::string(20, 'z'));
}

TEST(Lzf, RoundTripsAnyBytes) {
  std::mt19937 rng(3);
  for (const std::size_t n : {std::size_t{0}, std::size_t{1}, std::size_t{2}, std::size_t{3}, std::size_t{31},
                              std::size_t{32}, std::size_t{33}, std::size_t{1000}, std::size_t{100000}}) {
    for (int mode = 0; mode < 3; ++mode) {
      std::string in(n, '\0');
      for (std::size_t i = 0; i < n; ++i) {
        in[i] = static_cast<char>(mode == 0 ? rng() : mode == 1 ? rng() % 3 : (i / 500) % 2);
      }
      const std::string c = mio::lzf_compress(in);
      if (mode == 0) {
        EXPECT_LE(c.size(), n + n / 32 + 1) << "incompressible data grows at most 1/32";
      }
      if (mode == 2 && n >= 1000) {
        EXPECT_LT(c.size(), n / 10) << "runs compress";
      }
      const auto r = mio::lzf_decompress(c, n);
      ASSERT_TRUE(r.ok()) << "n " << n << " mode " << mode << ": " << r.message;
      EXPECT_EQ(r.value(), in);
    }
  }
}

TEST(Lzf, CompressionIsDeterministic) {
  std::string in;
  for (int i = 0; i < 5000; ++i) in += std::to_string(i % 77);
  EXPECT_EQ(mio::lzf_compress(in), mio::lzf_compress(in));
}

TEST(Lzf, MalformedStreamsAreErrors) {
  struct Case {
    const char* name;
    std::string stream;
    std::size_t size;
    mio::Status status;
    const char* says;
  };
  const std::vector<Case> cases{
      {"literal cut off", bytes({0x05, 'a', 'b'}), 6, mio::Status::truncated, "literal run of 6"},
      {"reference without offset", bytes({0x00, 'a', 0x20}), 4, mio::Status::truncated, "cut off"},
      {"long reference without length", bytes({0x00, 'a', 0xe0}), 20, mio::Status::truncated, "cut off"},
      {"reference before the start", bytes({0x00, 'a', 0x20, 0x05}), 4, mio::Status::parse_error, "before the start"},
      {"reference at the very start", bytes({0x20, 0x00}), 3, mio::Status::parse_error, "before the start"},
      {"expands beyond the size", bytes({0x02, 'a', 'b', 'c'}), 2, mio::Status::size_mismatch, "more than the declared 2"},
      {"expands to less", bytes({0x02, 'a', 'b', 'c'}), 4, mio::Status::size_mismatch, "expands to 3 bytes"},
      {"impossible ratio", bytes({0x00, 'a'}), 1000, mio::Status::too_large, "cannot expand"},
      {"empty stream, size 1", std::string(), 1, mio::Status::too_large, "cannot expand"},
  };
  for (const auto& c : cases) {
    const auto r = mio::lzf_decompress(c.stream, c.size);
    EXPECT_EQ(r.status, c.status) << c.name << ": " << mio::to_string(r.status) << " " << r.message;
    EXPECT_NE(r.message.find(c.says), std::string::npos) << c.name << ": " << r.message;
  }
  EXPECT_TRUE(mio::lzf_decompress("", 0).ok());
}

TEST(Lzf, EveryTruncationOfAStreamIsAnError) {
  const std::string c = mio::lzf_compress(kText + kText);
  for (std::size_t k = 0; k < c.size(); ++k) {
    const auto r = mio::lzf_decompress(std::string_view(c).substr(0, k), 2 * kText.size());
    EXPECT_FALSE(r.ok()) << "prefix of " << k << " bytes";
  }
}
