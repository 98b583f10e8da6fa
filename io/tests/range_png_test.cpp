// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/io/range_png.hpp>

#include "test_util.hpp"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <string>
#include <vector>

namespace mio = manhole::io;
namespace ms = manhole::sensor;
using manhole::io::test::kNaN;
using manhole::io::test::lidar_frame;

namespace {

std::string png_of(const cv::Mat& image) {
  std::vector<unsigned char> buf;
  EXPECT_TRUE(cv::imencode(".png", image, buf));
  return {buf.begin(), buf.end()};
}

void expect_error(std::string_view png, mio::Status status, const std::string& says) {
  const auto r = mio::parse_range_png(png);
  EXPECT_EQ(r.status, status) << mio::to_string(r.status) << ": " << r.message;
  EXPECT_NE(r.message.find(says), std::string::npos) << "message does not say \"" << says << "\": " << r.message;
}

cv::Mat decode(const std::string& png) {
  const cv::Mat bytes(1, static_cast<int>(png.size()), CV_8UC1, const_cast<char*>(png.data()));
  return cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
}

mio::RangeImage image_of(std::vector<float> r, int rows, int cols) { return {rows, cols, std::move(r)}; }

cv::Vec3b turbo(int index) {
  cv::Mat one(1, 1, CV_8UC1, cv::Scalar(index));
  cv::Mat bgr;
  cv::applyColorMap(one, bgr, cv::COLORMAP_TURBO);
  return bgr.at<cv::Vec3b>(0, 0);
}

}  // namespace

TEST(RangePng, EveryMillimetreValueRoundTripsExactly) {
  // 65536 pixels: 0 .. 65535 mm.
  std::vector<float> r(65536);
  for (std::size_t mm = 0; mm < r.size(); ++mm) r[mm] = static_cast<float>(static_cast<double>(mm) / 1000.0);
  const auto png = mio::encode_range_png(image_of(r, 256, 256));
  ASSERT_TRUE(png.ok()) << png.message;
  const auto back = mio::parse_range_png(png.value());
  ASSERT_TRUE(back.ok()) << back.message;
  EXPECT_EQ(back.value().rows, 256);
  EXPECT_EQ(back.value().cols, 256);
  EXPECT_EQ(back.value().range_m, r);
  // The PNG itself holds the millimetres.
  const cv::Mat raw = decode(png.value());
  ASSERT_EQ(raw.type(), CV_16UC1);
  EXPECT_EQ(raw.at<std::uint16_t>(0, 0), 0);
  EXPECT_EQ(raw.at<std::uint16_t>(12, 34), 12 * 256 + 34);
}

TEST(RangePng, QuantisationRoundsSaturatesAndKeepsReturns) {
  const std::vector<float> r{1.2344f, 1.2346f, 0.0004f, 0.0f, kNaN, -2.0f, 65.535f, 70.0f, INFINITY, 3.0006f};
  const auto png = mio::encode_range_png(image_of(r, 2, 5));
  ASSERT_TRUE(png.ok()) << png.message;
  const auto back = mio::parse_range_png(png.value());
  ASSERT_TRUE(back.ok()) << back.message;
  const std::vector<float> expected{1.234f, 1.235f, 0.001f, 0.0f, 0.0f, 0.0f, 65.535f, 65.535f, 0.0f, 3.001f};
  ASSERT_EQ(back.value().range_m.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(back.value().range_m[i], expected[i]) << "pixel " << i << " written as " << r[i];
  }
}

TEST(RangePng, FrameRoundTripWithinHalfAMillimetre) {
  const ms::Frame frame = lidar_frame(512);
  const std::string path = manhole::io::test::temp_path("range.png");
  const auto saved = mio::save_range_png(path, frame);
  ASSERT_TRUE(saved.ok()) << saved.message;
  const auto back = mio::load_range_png(path);
  ASSERT_TRUE(back.ok()) << back.message;
  std::filesystem::remove(path);
  ASSERT_EQ(back.value().rows, frame.rows);
  ASSERT_EQ(back.value().cols, frame.cols);
  for (std::size_t i = 0; i < frame.size(); ++i) {
    if (frame.valid[i] == 0) {
      EXPECT_EQ(back.value().range_m[i], 0.0f);
    } else {
      EXPECT_NEAR(back.value().range_m[i], frame.range_m[i], 0.0005 + 1e-6);
    }
  }
  // Back to a frame through the same geometry.
  const auto f = ms::frame_from_ranges(frame.geometry, back.value().range_m, frame.pose);
  ASSERT_TRUE(f.ok()) << f.message;
  EXPECT_EQ(f.value().valid, frame.valid);
}

TEST(RangePng, WritersRefuseBadFrames) {
  ms::Frame f = lidar_frame(512);
  f.range_m.resize(3);
  EXPECT_EQ(mio::encode_range_png(f).status, mio::Status::invalid_argument);
  EXPECT_EQ(mio::encode_range_colour_png(f).status, mio::Status::invalid_argument);
  EXPECT_EQ(mio::encode_range_png(image_of({1.0f}, 1, 2)).status, mio::Status::invalid_argument);
  EXPECT_EQ(mio::encode_range_png(image_of({}, 0, 0)).status, mio::Status::invalid_argument);
  const ms::Frame g = lidar_frame(512);
  EXPECT_EQ(mio::encode_range_colour_png(g, {.near_m = 5.0, .far_m = 5.0}).status, mio::Status::invalid_argument);
  EXPECT_NE(mio::RangeColourMap{.near_m = -1.0}.validate().find("near_m"), std::string::npos);
  EXPECT_NE(mio::RangeColourMap{.far_m = NAN}.validate().find("far_m"), std::string::npos);
  EXPECT_TRUE(mio::RangeColourMap{}.validate().empty());
}

TEST(RangePng, ColourMapUsesAFixedScale) {
  ms::Frame f;
  f.rows = 1;
  f.cols = 5;
  f.range_m = {0.0f, 2.5f, 5.0f, 20.0f, kNaN};
  f.xyz = {Eigen::Vector3f::Constant(kNaN), {2.5f, 0, 0}, {5, 0, 0}, {20, 0, 0}, Eigen::Vector3f::Constant(kNaN)};
  f.valid = {0, 1, 1, 1, 0};
  const mio::RangeColourMap map{.near_m = 0.0, .far_m = 10.0};
  const auto png = mio::encode_range_colour_png(f, map);
  ASSERT_TRUE(png.ok()) << png.message;
  const cv::Mat bgr = decode(png.value());
  ASSERT_EQ(bgr.type(), CV_8UC3);
  EXPECT_EQ(bgr.at<cv::Vec3b>(0, 0), cv::Vec3b(0, 0, 0)) << "no return is black";
  EXPECT_EQ(bgr.at<cv::Vec3b>(0, 1), turbo(64)) << "2.5 m of 0..10 m: index round(255 * 0.25) = 64";
  EXPECT_EQ(bgr.at<cv::Vec3b>(0, 2), turbo(128));
  EXPECT_EQ(bgr.at<cv::Vec3b>(0, 3), turbo(255)) << "beyond far_m: the last colour";
  EXPECT_EQ(bgr.at<cv::Vec3b>(0, 4), cv::Vec3b(0, 0, 0));
  // The same range has the same colour whatever else is in the frame.
  f.range_m[3] = 3.0f;
  f.xyz[3] = {3, 0, 0};
  const auto other = mio::encode_range_colour_png(f, map);
  ASSERT_TRUE(other.ok());
  const cv::Mat bgr2 = decode(other.value());
  EXPECT_EQ(bgr2.at<cv::Vec3b>(0, 1), bgr.at<cv::Vec3b>(0, 1));
  for (int i = 0; i < 256; ++i) EXPECT_NE(turbo(i), cv::Vec3b(0, 0, 0)) << "Turbo never draws black";
  const std::string path = manhole::io::test::temp_path("colour.png");
  EXPECT_TRUE(mio::save_range_colour_png(path, f, map).ok());
  std::filesystem::remove(path);
}

TEST(RangePngMalformed, NotARangePng) {
  expect_error("", mio::Status::parse_error, "not a PNG");
  expect_error("P6\n1 1\n255\nabc", mio::Status::parse_error, "not a PNG");
  const std::string gray16 = png_of(cv::Mat(3, 4, CV_16UC1, cv::Scalar(1000)));
  ASSERT_TRUE(mio::parse_range_png(gray16).ok());
  expect_error(gray16.substr(0, 20), mio::Status::truncated, "ends inside IHDR");
  expect_error(png_of(cv::Mat(3, 4, CV_8UC1, cv::Scalar(10))), mio::Status::unsupported, "8-bit greyscale");
  expect_error(png_of(cv::Mat(3, 4, CV_8UC3, cv::Scalar(1, 2, 3))), mio::Status::unsupported, "8-bit RGB");
  expect_error(png_of(cv::Mat(3, 4, CV_16UC3, cv::Scalar(1, 2, 3))), mio::Status::unsupported, "16-bit RGB");
  expect_error(png_of(cv::Mat(3, 4, CV_16UC4, cv::Scalar(1, 2, 3, 4))), mio::Status::unsupported, "16-bit RGBA");
}

// REQ: IO-002
TEST(RangePngMalformed, HeaderLiesAndCorruption) {
  const std::string good = png_of(cv::Mat(3, 4, CV_16UC1, cv::Scalar(1000)));
  const auto with_size = [&](std::uint32_t w, std::uint32_t h) {
    std::string s = good;
    for (int i = 0; i < 4; ++i) {
      s[static_cast<std::size_t>(16 + i)] = static_cast<char>((w >> (24 - 8 * i)) & 0xffu);
      s[static_cast<std::size_t>(20 + i)] = static_cast<char>((h >> (24 - 8 * i)) & 0xffu);
    }
    return s;
  };
  expect_error(with_size(0, 3), mio::Status::invalid_field, "size 0 x 3");
  expect_error(with_size(0x80000000u, 1), mio::Status::invalid_field, "PNG allows");
  expect_error(with_size(100000, 100000), mio::Status::too_large, "more than the limit");
  expect_error(with_size(4000, 4000), mio::Status::too_large, "cannot come from");
  // A plausible size with a stale CRC: the decoder refuses it.
  expect_error(with_size(40, 30), mio::Status::parse_error, "PNG decoder rejected");
  // A chunk that declares more bytes than the file has (fuzzing: the decoder allocated 1.9 GB for it).
  std::string lying = good.substr(0, 33) + std::string("\x74\x45\x58\x74tEXtComment", 15) + good.substr(33);
  expect_error(lying, mio::Status::truncated, "declares 1950701684 bytes");
  expect_error(good.substr(0, good.size() - 12), mio::Status::truncated, "no IEND");
  std::string chunk = good;
  chunk[12] = 'X';
  expect_error(chunk, mio::Status::parse_error, "not a 13-byte IHDR");
  for (std::size_t k = 0; k < good.size(); ++k) {
    const auto r = mio::parse_range_png(std::string_view(good).substr(0, k));
    EXPECT_FALSE(r.ok()) << "prefix of " << k << " bytes";
    std::string flipped = good;
    flipped[k] = static_cast<char>(static_cast<unsigned char>(flipped[k]) ^ 0x21);
    const auto f = mio::parse_range_png(flipped);
    if (f.ok()) {
      EXPECT_EQ(f.value().range_m.size(), static_cast<std::size_t>(f.value().rows) * static_cast<std::size_t>(f.value().cols));
    }
  }
}
