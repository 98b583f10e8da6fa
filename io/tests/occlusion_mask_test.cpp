// SPDX-License-Identifier: GPL-3.0-or-later
// The robot's occlusion mask PNG: "non-zero = robot" for every PNG layout a person may save it in (grey,
// grey + alpha, palette, BGR, BGRA; 8- and 16-bit), judged on the colour channels, alpha ignored.
#include <manhole/io/occlusion_mask.hpp>

#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <zlib.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace mio = manhole::io;

namespace {

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("manhole_io_mask_" + name)).string();
}

void put_be32(std::string& out, std::uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out += static_cast<char>((v >> s) & 0xffu);
}

void put_chunk(std::string& out, const char* type, const std::string& data) {
  put_be32(out, static_cast<std::uint32_t>(data.size()));
  const std::string body = std::string(type, 4) + data;
  out += body;
  put_be32(out, static_cast<std::uint32_t>(
                    crc32(0, reinterpret_cast<const Bytef*>(body.data()), static_cast<uInt>(body.size()))));
}

/// A PNG written by hand, for the layouts cv::imwrite cannot write (grey + alpha, palette): `rows`
/// holds each scanline's samples (big endian for 16 bits), without the filter byte.
std::string hand_png(int width, int height, int depth, int colour_type, const std::vector<std::string>& rows,
                     const std::string& palette = {}) {
  std::string out("\x89PNG\r\n\x1a\n", 8);
  std::string ihdr;
  put_be32(ihdr, static_cast<std::uint32_t>(width));
  put_be32(ihdr, static_cast<std::uint32_t>(height));
  ihdr += static_cast<char>(depth);
  ihdr += static_cast<char>(colour_type);
  ihdr += std::string(3, '\0');  // deflate, adaptive filtering, no interlace
  put_chunk(out, "IHDR", ihdr);
  if (!palette.empty()) put_chunk(out, "PLTE", palette);
  std::string raw;
  for (const auto& r : rows) raw += '\0' + r;  // filter type 0 (none)
  uLongf size = compressBound(static_cast<uLong>(raw.size()));
  std::string z(size, '\0');
  EXPECT_EQ(compress(reinterpret_cast<Bytef*>(z.data()), &size, reinterpret_cast<const Bytef*>(raw.data()),
                     static_cast<uLong>(raw.size())),
            Z_OK);
  z.resize(size);
  put_chunk(out, "IDAT", z);
  put_chunk(out, "IEND", {});
  return out;
}

std::string sample(int depth, unsigned v) {
  if (depth == 16) return {static_cast<char>((v >> 8) & 0xffu), static_cast<char>(v & 0xffu)};
  return std::string(1, static_cast<char>(v & 0xffu));
}

void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

std::vector<std::uint8_t> load(const std::string& path, int rows, int cols) {
  auto mask = mio::load_occlusion_mask(path, rows, cols);
  EXPECT_TRUE(mask.ok()) << mio::to_string(mask.status) << ": " << mask.message;
  std::filesystem::remove(path);
  return mask.value().occluded;
}

}  // namespace

// The review's measurement: a dim colour mask (BGR 1,0,0) kept 0 of its robot pixels after cv::cvtColor.
// REQ: IO-003
TEST(OcclusionMask, DimColourPixelsAreRobotIn8And16BitBgrAndBgra) {
  for (const int depth : {CV_8U, CV_16U}) {
    for (const int channels : {3, 4}) {
      // Column c: channel c % 3 set to 1 (the dimmest non-zero value), the others 0; column 3 all zero
      // (with alpha fully opaque in BGRA, so alpha alone does not make a robot pixel).
      cv::Mat image(2, 4, CV_MAKETYPE(depth, channels), cv::Scalar::all(0));
      for (int r = 0; r < 2; ++r) {
        for (int c = 0; c < 4; ++c) {
          cv::Scalar px = cv::Scalar::all(0);
          if (c < 3) px[c] = 1;
          if (channels == 4) px[3] = (depth == CV_8U ? 255 : 65535);
          image.row(r).col(c).setTo(px);
        }
      }
      const std::string path = temp_path("bgr.png");
      ASSERT_TRUE(cv::imwrite(path, image));
      const auto m = load(path, 2, 4);
      SCOPED_TRACE("depth " + std::to_string(depth) + ", " + std::to_string(channels) + " channels");
      EXPECT_EQ(m, (std::vector<std::uint8_t>{1, 1, 1, 0, 1, 1, 1, 0}));
    }
  }
}

TEST(OcclusionMask, BgraAlphaIsIgnored) {
  // Transparent robot pixels are still robot; opaque black is free.
  cv::Mat image(1, 2, CV_8UC4, cv::Scalar(0, 0, 0, 255));
  image.at<cv::Vec4b>(0, 0) = cv::Vec4b(0, 7, 0, 0);
  const std::string path = temp_path("bgra.png");
  ASSERT_TRUE(cv::imwrite(path, image));
  EXPECT_EQ(load(path, 1, 2), (std::vector<std::uint8_t>{1, 0}));
}

// REQ: IO-003
TEST(OcclusionMask, GreyIn8And16BitKeepsEveryNonZeroValue) {
  cv::Mat g8(1, 3, CV_8UC1, cv::Scalar(0));
  g8.at<std::uint8_t>(0, 1) = 1;
  g8.at<std::uint8_t>(0, 2) = 255;
  std::string path = temp_path("g8.png");
  ASSERT_TRUE(cv::imwrite(path, g8));
  EXPECT_EQ(load(path, 1, 3), (std::vector<std::uint8_t>{0, 1, 1}));
  cv::Mat g16(1, 3, CV_16UC1, cv::Scalar(0));
  g16.at<std::uint16_t>(0, 1) = 1;
  g16.at<std::uint16_t>(0, 2) = 65535;
  path = temp_path("g16.png");
  ASSERT_TRUE(cv::imwrite(path, g16));
  EXPECT_EQ(load(path, 1, 3), (std::vector<std::uint8_t>{0, 1, 1}));
}

TEST(OcclusionMask, GreyAlphaIn8And16BitIsJudgedOnGrey) {
  for (const int depth : {8, 16}) {
    SCOPED_TRACE(std::to_string(depth) + "-bit grey + alpha");
    // (grey, alpha): (1, 255) robot, (0, 255) free, (1, 0) robot (alpha ignored), (0, 0) free.
    std::string row;
    for (const auto& [g, a] : std::vector<std::pair<unsigned, unsigned>>{{1, 255}, {0, 255}, {1, 0}, {0, 0}}) {
      row += sample(depth, g) + sample(depth, a);
    }
    const std::string path = temp_path("ga.png");
    write_bytes(path, hand_png(4, 1, depth, 4, {row}));
    EXPECT_EQ(load(path, 1, 4), (std::vector<std::uint8_t>{1, 0, 1, 0}));
  }
}

TEST(OcclusionMask, PaletteIsJudgedOnItsColours) {
  // Index 0 black, 1 dim blue (0, 0, 1 as RGB), 2 black again: the colour decides, not the index.
  const std::string palette("\0\0\0\0\0\1\0\0\0", 9);
  const std::string path = temp_path("palette.png");
  write_bytes(path, hand_png(3, 1, 8, 3, {std::string("\0\1\2", 3)}, palette));
  EXPECT_EQ(load(path, 1, 3), (std::vector<std::uint8_t>{0, 1, 0}));
}

TEST(OcclusionMask, OneBitGrey) {
  const std::string path = temp_path("g1.png");
  write_bytes(path, hand_png(8, 1, 1, 0, {std::string(1, static_cast<char>(0b01000001))}));
  EXPECT_EQ(load(path, 1, 8), (std::vector<std::uint8_t>{0, 1, 0, 0, 0, 0, 0, 1}));
}

TEST(OcclusionMask, Errors) {
  const std::string path = temp_path("small.png");
  ASSERT_TRUE(cv::imwrite(path, cv::Mat(32, 512, CV_16UC1, cv::Scalar(0))));
  auto r = mio::load_occlusion_mask(path, 64, 512);
  EXPECT_EQ(r.status, mio::Status::size_mismatch);
  EXPECT_NE(r.message.find("32 x 512"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("64 x 512"), std::string::npos) << r.message;
  std::filesystem::remove(path);
  EXPECT_EQ(mio::load_occlusion_mask("/nonexistent/mask.png", 64, 512).status, mio::Status::io_error);
  const std::string junk = temp_path("junk.png");
  write_bytes(junk, "not a png");
  EXPECT_EQ(mio::load_occlusion_mask(junk, 64, 512).status, mio::Status::parse_error);
  std::filesystem::remove(junk);
}
