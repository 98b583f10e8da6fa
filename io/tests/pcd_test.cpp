// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/io/lzf.hpp>
#include <manhole/io/pcd.hpp>

#include "test_util.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace mio = manhole::io;
namespace ms = manhole::sensor;
using manhole::io::test::expect_same_frame;
using manhole::io::test::kNaN;
using manhole::io::test::lidar_frame;

namespace {

std::string le32(std::uint32_t v) {
  std::string s;
  for (int i = 0; i < 4; ++i) s += static_cast<char>(static_cast<unsigned char>((v >> (8 * i)) & 0xffu));
  return s;
}
std::string f32(float v) { return le32(std::bit_cast<std::uint32_t>(v)); }

const char* const kHeader3 =
    "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\nPOINTS 2\n";

void expect_error(std::string_view pcd, mio::Status status, const std::string& says) {
  const auto r = mio::parse_pcd(pcd);
  EXPECT_EQ(r.status, status) << mio::to_string(r.status) << ": " << r.message << "\nfor:\n" << pcd.substr(0, 400);
  EXPECT_NE(r.message.find(says), std::string::npos) << "message does not say \"" << says << "\": " << r.message;
}

const std::array<mio::PcdEncoding, 3> kEncodings{mio::PcdEncoding::ascii, mio::PcdEncoding::binary,
                                                 mio::PcdEncoding::binary_compressed};
const char* name(mio::PcdEncoding e) {
  return e == mio::PcdEncoding::ascii ? "ascii" : e == mio::PcdEncoding::binary ? "binary" : "binary_compressed";
}

}  // namespace

// ---- round trips ----

// REQ: IO-001
TEST(PcdRoundTrip, OrganizedFrameIsReadBackBitForBit) {
  const ms::Frame frame = lidar_frame(512);
  ASSERT_EQ(frame.rows, 64);
  for (const auto e : kEncodings) {
    const auto bytes = mio::encode_pcd(frame, {.encoding = e});
    ASSERT_TRUE(bytes.ok()) << bytes.message;
    const auto back = mio::parse_pcd(bytes.value());
    ASSERT_TRUE(back.ok()) << name(e) << ": " << back.message;
    SCOPED_TRACE(name(e));
    expect_same_frame(frame, back.value().frame);
    EXPECT_EQ(back.value().frame.geometry, nullptr);
    EXPECT_TRUE(back.value().intensity.empty());
    EXPECT_TRUE(back.value().ring.empty());
    EXPECT_TRUE(back.value().has_range);
  }
}

TEST(PcdRoundTrip, AnyFloatBitsSurviveEveryEncoding) {
  // Denormals, extremes, negative zero, both NaN signs in invalid pixels.
  ms::Frame f;
  f.rows = 2;
  f.cols = 4;
  const float denorm = std::numeric_limits<float>::denorm_min();
  const float big = std::numeric_limits<float>::max();
  f.xyz = {{denorm, -0.0f, 1e-38f}, {big, -big, 3.0f}, {0.1f, 0.2f, 0.3f}, {kNaN, kNaN, kNaN},
           {-kNaN, -kNaN, -kNaN},   {1.0f / 3.0f, 2e-7f, 7e30f}, {kNaN, kNaN, kNaN}, {123456.789f, -1.5f, 0.0f}};
  f.range_m = {1e-38f, big, 0.374f, 0.0f, kNaN, 7e30f, -kNaN, 123456.8f};
  f.valid = {1, 1, 1, 0, 0, 1, 0, 1};
  f.pose = manhole::io::test::skew_pose();
  f.timestamp_ns = -42;
  const std::vector<float> intensity{0.0f, 1.5f, kNaN, 100.0f, denorm, -3.0f, 1e20f, 7.0f};
  const std::vector<std::uint16_t> ring{0, 1, 2, 3, 65535, 5, 6, 7};
  for (const auto e : kEncodings) {
    const auto bytes = mio::encode_pcd(f, {.encoding = e}, intensity, ring);
    ASSERT_TRUE(bytes.ok()) << bytes.message;
    const auto back = mio::parse_pcd(bytes.value());
    ASSERT_TRUE(back.ok()) << name(e) << ": " << back.message;
    SCOPED_TRACE(name(e));
    expect_same_frame(f, back.value().frame);
    EXPECT_TRUE(manhole::io::test::same_bits(back.value().intensity, intensity)) << "intensity differs";
    EXPECT_EQ(back.value().ring, ring);
  }
}

TEST(PcdRoundTrip, FilesOnDisk) {
  const ms::Frame frame = lidar_frame(512, 11);
  const std::string path = manhole::io::test::temp_path("frame.pcd");
  const auto written = mio::save_pcd(path, frame, {.encoding = mio::PcdEncoding::binary_compressed});
  ASSERT_TRUE(written.ok()) << written.message;
  EXPECT_GT(written.value(), 0u);
  const auto back = mio::load_pcd(path);
  ASSERT_TRUE(back.ok()) << back.message;
  expect_same_frame(frame, back.value().frame);
  std::filesystem::remove(path);
  const auto missing = mio::load_pcd(path + ".does-not-exist");
  EXPECT_EQ(missing.status, mio::Status::io_error);
  EXPECT_NE(missing.message.find("does-not-exist"), std::string::npos) << missing.message;
  const auto directory = mio::load_pcd(std::filesystem::temp_directory_path().string());
  EXPECT_EQ(directory.status, mio::Status::io_error) << directory.message;
  EXPECT_NE(directory.message.find("is a directory"), std::string::npos) << directory.message;  // sensor::read_file
}

TEST(PcdRoundTrip, ValidOnlyWritesAnUnorganizedCloud) {
  const ms::Frame frame = lidar_frame(512);
  const auto bytes = mio::encode_pcd(frame, {.encoding = mio::PcdEncoding::binary, .valid_only = true});
  ASSERT_TRUE(bytes.ok()) << bytes.message;
  const auto back = mio::parse_pcd(bytes.value());
  ASSERT_TRUE(back.ok()) << back.message;
  const ms::Frame& u = back.value().frame;
  EXPECT_EQ(u.rows, 1);
  std::size_t k = 0;
  for (std::size_t i = 0; i < frame.size(); ++i) {
    if (frame.valid[i] == 0) continue;
    ASSERT_LT(k, u.size());
    EXPECT_EQ(u.xyz[k], frame.xyz[i]);
    EXPECT_EQ(u.range_m[k], frame.range_m[i]);
    EXPECT_EQ(u.valid[k], 1);
    ++k;
  }
  EXPECT_EQ(k, u.size());
  EXPECT_TRUE(ms::check_frame(u).ok()) << ms::check_frame(u).message;
}

TEST(PcdRoundTrip, WithoutRangeTheRangeIsTheDistance) {
  const ms::Frame frame = lidar_frame(512);
  const auto bytes = mio::encode_pcd(frame, {.encoding = mio::PcdEncoding::binary, .write_range = false});
  ASSERT_TRUE(bytes.ok()) << bytes.message;
  EXPECT_EQ(bytes.value().find("range"), std::string::npos);
  const auto back = mio::parse_pcd(bytes.value());
  ASSERT_TRUE(back.ok()) << back.message;
  const auto expected = ms::frame_from_organized_points(frame.rows, frame.cols, frame.xyz, frame.pose, frame.timestamp_ns);
  ASSERT_TRUE(expected.ok());
  expect_same_frame(expected.value(), back.value().frame);
  EXPECT_EQ(back.value().frame.valid, frame.valid);
  EXPECT_FALSE(back.value().has_range);  // manhole detect --sensor then measures ranges from the rays' origins
}

TEST(PcdWrite, BadFramesAreRefused) {
  ms::Frame f = lidar_frame(512);
  f.range_m.pop_back();
  EXPECT_EQ(mio::encode_pcd(f).status, mio::Status::invalid_argument);
  ms::Frame g = lidar_frame(512);
  g.pose.matrix()(0, 0) = 2.0;
  const auto r = mio::encode_pcd(g);
  EXPECT_EQ(r.status, mio::Status::invalid_argument);
  EXPECT_NE(r.message.find("pose"), std::string::npos) << r.message;
  ms::Frame h = lidar_frame(512);
  const std::vector<float> short_intensity(10, 1.0f);
  EXPECT_EQ(mio::encode_pcd(h, {}, short_intensity).status, mio::Status::invalid_argument);
  std::fill(h.valid.begin(), h.valid.end(), std::uint8_t{0});
  EXPECT_EQ(mio::encode_pcd(h, {.valid_only = true}).status, mio::Status::empty);
  EXPECT_EQ(mio::encode_pcd(ms::Frame{}).status, mio::Status::invalid_argument);
}

// ---- reading what other programs write ----

TEST(PcdRead, PclStyleAsciiWithPaddingAndUnknownFields) {
  // Fields in another order, an rgb field, PCL's "_" padding, a COUNT 3 field, CRLF line ends, a
  // comment, no POINTS line; range in millimetres as the Ouster driver writes it (U4).
  const std::string pcd =
      "# .PCD v0.7 - Point Cloud Data file format\r\n"
      "VERSION .7\r\n"
      "FIELDS rgb z _ normal y x range ring intensity _\r\n"
      "SIZE 4 8 1 4 4 4 4 2 4 1\r\n"
      "TYPE F F U F F F U U F U\r\n"
      "COUNT 1 1 3 3 1 1 1 1 1 1\r\n"
      "WIDTH 3\r\n"
      "HEIGHT 2\r\n"
      "VIEWPOINT 0 0 0 1 0 0 0\r\n"
      "DATA ascii\r\n"
      "4.2e-38 3.0 0 0 0 0.1 0.2 0.3 2.0 1.0 3742 0 12.5 0\r\n"
      "4.2e-38 nan 0 0 0 0.1 0.2 0.3 nan nan 0 1 0 0\r\n"
      "\r\n"
      "4.2e-38 1.5 1 2 3 nan nan nan -1 -2 2500 2 1e3 9\r\n"
      "4.2e-38 0 0 0 0 0 0 0 0 0 0 3 0 0\r\n"
      "4.2e-38 1 0 0 0 0 0 0 1 1 1 4 0 0\r\n"
      "4.2e-38 0.5 0 0 0 0 0 0 0.5 0.5 866 63 7 0";
  const auto r = mio::parse_pcd(pcd);
  ASSERT_TRUE(r.ok()) << r.message;
  const ms::Frame& f = r.value().frame;
  EXPECT_EQ(f.rows, 2);
  EXPECT_EQ(f.cols, 3);
  EXPECT_EQ(f.xyz[0], Eigen::Vector3f(1.0f, 2.0f, 3.0f));
  EXPECT_FLOAT_EQ(f.range_m[0], 3.742f);
  EXPECT_EQ(f.valid, (std::vector<std::uint8_t>{1, 0, 1, 0, 1, 1}));
  EXPECT_TRUE(f.xyz[1].array().isNaN().all());
  EXPECT_EQ(f.range_m[1], 0.0f);
  EXPECT_FLOAT_EQ(f.range_m[2], 2.5f);
  EXPECT_EQ(f.xyz[2], Eigen::Vector3f(-2.0f, -1.0f, 1.5f));
  // Range 0 with a finite point is no return: the point becomes NaN.
  EXPECT_TRUE(f.xyz[3].array().isNaN().all());
  EXPECT_EQ(r.value().ring, (std::vector<std::uint16_t>{0, 1, 2, 3, 4, 63}));
  EXPECT_EQ(r.value().intensity[2], 1000.0f);
  EXPECT_TRUE(ms::check_frame(f).ok()) << ms::check_frame(f).message;
  EXPECT_TRUE(f.pose.isApprox(Eigen::Isometry3d::Identity(), 0.0));
}

TEST(PcdRead, OrganizedWithoutRangeUsesFrameFromOrganizedPointsSemantics) {
  const std::string pcd = std::string("VERSION 0.7\n") + "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nHEIGHT 2\n" +
                          "DATA ascii\n3 4 0\n0 0 0\nnan nan nan\ninf 1 1\n";
  const auto r = mio::parse_pcd(pcd);
  ASSERT_TRUE(r.ok()) << r.message;
  const ms::Frame& f = r.value().frame;
  EXPECT_EQ(f.valid, (std::vector<std::uint8_t>{1, 0, 0, 0}));
  EXPECT_EQ(f.range_m, (std::vector<float>{5.0f, 0.0f, 0.0f, 0.0f}));
  EXPECT_TRUE(f.xyz[1].array().isNaN().all()) << "a point at the origin is no return";
  EXPECT_TRUE(f.xyz[3].array().isNaN().all());
}

TEST(PcdRead, BinaryWithMixedTypes) {
  // x F8, y I2 (-3), z U1 (7), range I4 millimetres, an unknown F4 COUNT 2 in between.
  std::string data;
  const auto f64 = [&](double v) {
    const auto u = std::bit_cast<std::uint64_t>(v);
    for (int i = 0; i < 8; ++i) data += static_cast<char>(static_cast<unsigned char>((u >> (8 * i)) & 0xffu));
  };
  f64(1.5);
  data += f32(9.0f) + f32(9.0f);
  data += static_cast<char>(0xfd);
  data += static_cast<char>(0xff);  // -3
  data += static_cast<char>(7);
  data += le32(static_cast<std::uint32_t>(7800));
  const std::string pcd = std::string("VERSION 0.7\nFIELDS x extra y z range\nSIZE 8 4 2 1 4\nTYPE F F I U I\n") +
                          "COUNT 1 2 1 1 1\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA binary\n" + data;
  const auto r = mio::parse_pcd(pcd);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.value().frame.xyz[0], Eigen::Vector3f(1.5f, -3.0f, 7.0f));
  EXPECT_FLOAT_EQ(r.value().frame.range_m[0], 7.8f);
}

TEST(PcdRead, BinaryCompressedWrittenByLiblzf) {
  // 4 points, x = 1, y = 2, z = 0.5, field-major, compressed by liblzf 3.6's lzf_compress (as PCL does).
  const int stream[] = {0x04, 0x00, 0x00, 0x80, 0x3f, 0x00, 0xe0, 0x04, 0x03, 0x01, 0x00,
                        0x40, 0xe0, 0x06, 0x03, 0x20, 0x1f, 0xc0, 0x03, 0x01, 0x00, 0x3f};
  std::string block;
  for (const int b : stream) block += static_cast<char>(static_cast<unsigned char>(b));
  const std::string pcd = std::string("VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\n") +
                          "HEIGHT 2\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 4\nDATA binary_compressed\n" +
                          le32(static_cast<std::uint32_t>(block.size())) + le32(48) + block;
  const auto r = mio::parse_pcd(pcd);
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(r.value().frame.size(), 4u);
  for (const auto& p : r.value().frame.xyz) EXPECT_EQ(p, Eigen::Vector3f(1.0f, 2.0f, 0.5f));
  EXPECT_FLOAT_EQ(r.value().frame.range_m[0], std::sqrt(5.25f));
}

// ---- VIEWPOINT ----

TEST(PcdViewpoint, IsReadIntoThePose) {
  const std::string pcd = std::string("VERSION 0.7\n") + kHeader3 +
                          "VIEWPOINT 1 2 3 0.7071067811865476 0 0 0.7071067811865476\nDATA ascii\n1 0 0\n0 1 0\n";
  const auto r = mio::parse_pcd(pcd);
  ASSERT_TRUE(r.ok()) << r.message;
  const Eigen::Isometry3d& pose = r.value().frame.pose;
  EXPECT_TRUE(pose.translation().isApprox(Eigen::Vector3d(1, 2, 3)));
  EXPECT_TRUE((pose.linear() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), 1e-12)) << "90° about z";
  EXPECT_TRUE(ms::check_frame(r.value().frame).ok());
}

TEST(PcdViewpoint, NonUnitQuaternionWithinToleranceIsNormalised) {
  const std::string pcd = std::string("VERSION 0.7\n") + kHeader3 + "VIEWPOINT 0 0 0 0.9999 0 0 0\nDATA ascii\n1 0 0\n0 1 0\n";
  const auto r = mio::parse_pcd(pcd);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_TRUE(r.value().frame.pose.isApprox(Eigen::Isometry3d::Identity(), 1e-15));
}

TEST(PcdViewpoint, IsWrittenFromThePoseAndReadableWithoutOurComment) {
  const ms::Frame frame = lidar_frame(512);
  const auto bytes = mio::encode_pcd(frame, {.encoding = mio::PcdEncoding::ascii});
  ASSERT_TRUE(bytes.ok());
  // Drop our comments: what another program's file would have. The pose comes from VIEWPOINT alone.
  std::string other;
  std::istringstream lines(bytes.value());
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("# manhole", 0) != 0) other += line + "\n";
  }
  const auto r = mio::parse_pcd(other);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_TRUE(r.value().frame.pose.isApprox(frame.pose, 1e-14));
  EXPECT_EQ(r.value().frame.timestamp_ns, 0);
}

TEST(PcdViewpoint, AnEditedViewpointWinsOverAStalePoseComment) {
  const ms::Frame frame = lidar_frame(512);
  auto bytes = mio::encode_pcd(frame, {.encoding = mio::PcdEncoding::ascii});
  ASSERT_TRUE(bytes.ok());
  const std::size_t at = bytes.value().find("VIEWPOINT ");
  const std::size_t end = bytes.value().find('\n', at);
  bytes.value().replace(at, end - at, "VIEWPOINT 5 6 7 1 0 0 0");
  const auto r = mio::parse_pcd(bytes.value());
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_TRUE(r.value().frame.pose.linear().isIdentity(0.0));
  EXPECT_EQ(r.value().frame.pose.translation(), Eigen::Vector3d(5, 6, 7));
}

TEST(PcdViewpoint, BadViewpointsAreErrors) {
  const std::string head = std::string("VERSION 0.7\n") + kHeader3;
  const std::string tail = "\nDATA ascii\n1 0 0\n0 1 0\n";
  expect_error(head + "VIEWPOINT 0 0 nan 1 0 0 0" + tail, mio::Status::invalid_value, "must be finite");
  expect_error(head + "VIEWPOINT 0 0 0 inf 0 0 0" + tail, mio::Status::invalid_value, "must be finite");
  expect_error(head + "VIEWPOINT 0 0 0 0 0 0 0" + tail, mio::Status::invalid_value, "norm 0");
  expect_error(head + "VIEWPOINT 0 0 0 2 0 0 0" + tail, mio::Status::invalid_value, "norm 2");
  expect_error(head + "VIEWPOINT 0 0 0 1 0 0" + tail, mio::Status::size_mismatch, "7 values");
  expect_error(head + "VIEWPOINT 0 0 0 1 0 0 0 0" + tail, mio::Status::size_mismatch, "7 values");
  expect_error(head + "VIEWPOINT 0 0 zero 1 0 0 0" + tail, mio::Status::parse_error, "not a number");
  expect_error(head + "VIEWPOINT 0 0 0 1 0 0 0\nVIEWPOINT 0 0 0 1 0 0 0" + tail, mio::Status::invalid_field,
               "second VIEWPOINT");
}

// ---- malformed headers ----

TEST(PcdMalformed, Headers) {
  const std::string data = "DATA ascii\n1 2 3\n4 5 6\n";
  const std::string v = "VERSION 0.7\n";
  expect_error("", mio::Status::parse_error, "empty input");
  expect_error("\x89PNG\r\n\x1a\n", mio::Status::parse_error, "is this a PCD file");
  expect_error("VERSION 0.8\n" + std::string(kHeader3) + data, mio::Status::unsupported, "v0.5, v0.6 and v0.7 are read");
  expect_error("VERSION 7\n" + std::string(kHeader3) + data, mio::Status::unsupported, "v0.5, v0.6 and v0.7 are read");
  for (const char* old : {"VERSION .5\n", "VERSION 0.5\n", "VERSION .6\n", "VERSION 0.6\n"}) {
    const auto r = mio::parse_pcd(old + std::string(kHeader3) + data);
    EXPECT_TRUE(r.ok()) << old << r.message;
  }
  expect_error(v + kHeader3, mio::Status::missing_field, "no DATA line");
  expect_error(v + "SIZE 4 4 4\nTYPE F F F\nWIDTH 2\nHEIGHT 1\n" + data, mio::Status::missing_field, "no FIELDS");
  expect_error(v + "FIELDS x y z\nTYPE F F F\nWIDTH 2\nHEIGHT 1\n" + data, mio::Status::missing_field, "no SIZE");
  expect_error(v + "FIELDS x y z\nSIZE 4 4 4\nWIDTH 2\nHEIGHT 1\n" + data, mio::Status::missing_field, "no TYPE");
  expect_error(v + "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nHEIGHT 1\n" + data, mio::Status::missing_field, "no WIDTH");
  expect_error(v + "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\n" + data, mio::Status::missing_field, "no HEIGHT");
  expect_error(v + "FIELDS x y\nSIZE 4 4\nTYPE F F\nWIDTH 2\nHEIGHT 1\nDATA ascii\n1 2\n3 4\n", mio::Status::missing_field,
               "no field z (FIELDS x y)");
  expect_error(v + "FIELDS x y z\nSIZE 4 4\nTYPE F F F\nWIDTH 2\nHEIGHT 1\n" + data, mio::Status::size_mismatch,
               "SIZE has 2 entries for 3 FIELDS");
  expect_error(v + "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F F\nWIDTH 2\nHEIGHT 1\n" + data, mio::Status::size_mismatch,
               "TYPE has 4 entries for 3 FIELDS");
  expect_error(v + "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1\nWIDTH 2\nHEIGHT 1\n" + data,
               mio::Status::size_mismatch, "COUNT has 2 entries");
  expect_error(v + "FIELDS x y z\nSIZE 4 3 4\nTYPE F F F\nWIDTH 2\nHEIGHT 1\n" + data, mio::Status::invalid_field,
               "field \"y\": SIZE \"3\"");
  expect_error(v + "FIELDS x y z\nSIZE 4 4 4\nTYPE F Q F\nWIDTH 2\nHEIGHT 1\n" + data, mio::Status::invalid_field,
               "TYPE \"Q\"");
  expect_error(v + "FIELDS x y z\nSIZE 4 2 4\nTYPE F F F\nWIDTH 2\nHEIGHT 1\n" + data, mio::Status::invalid_field,
               "TYPE F needs SIZE 4 or 8");
  expect_error(v + "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 0 1\nWIDTH 2\nHEIGHT 1\n" + data,
               mio::Status::invalid_field, "COUNT 0");
  expect_error(v + "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 3 1 1\nWIDTH 2\nHEIGHT 1\n" + data,
               mio::Status::invalid_field, "field \"x\": COUNT 3");
  expect_error(v + "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 -1 1\nWIDTH 2\nHEIGHT 1\n" + data,
               mio::Status::invalid_field, "COUNT \"-1\"");
  expect_error(v + "FIELDS x y z x\nSIZE 4 4 4 4\nTYPE F F F F\nWIDTH 2\nHEIGHT 1\n" + data, mio::Status::invalid_field,
               "field \"x\": appears twice");
  expect_error(v + "FIELDS x y z\nFIELDS x y z\n" + data, mio::Status::invalid_field, "second FIELDS");
  expect_error(v + "FIELDS\n" + data, mio::Status::invalid_field, "FIELDS line has no entries");
  expect_error(v + "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH -5\nHEIGHT 1\n" + data, mio::Status::invalid_field,
               "WIDTH \"-5\" is negative");
  expect_error(v + "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1e12\nHEIGHT 1\n" + data, mio::Status::invalid_field,
               "WIDTH \"1e12\" is not a non-negative integer");
  expect_error(v + "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2 3\nHEIGHT 1\n" + data, mio::Status::invalid_field,
               "exactly one value");
  expect_error(v + "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 99999999999999999999999\nHEIGHT 1\n" + data,
               mio::Status::too_large, "does not fit in 64 bits");
  expect_error(v + "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1000000000000\nHEIGHT 1\n" + data,
               mio::Status::too_large, "at most 2147483647");
  expect_error(v + "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 100000\nHEIGHT 100000\n" + data, mio::Status::too_large,
               "more than the limit");
  expect_error(v + "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nHEIGHT 0\nPOINTS 0\n" + data, mio::Status::empty,
               "no points");
  expect_error(v + "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nHEIGHT 1\nPOINTS 3\n" + data,
               mio::Status::size_mismatch, "POINTS 3 but WIDTH 2 x HEIGHT 1 = 2");
  expect_error(v + kHeader3 + "DATA binary_lzma\n", mio::Status::unsupported, "DATA \"binary_lzma\"");
  expect_error(v + kHeader3 + "COLOR red\n" + data, mio::Status::parse_error, "unknown header keyword \"COLOR\"");
  expect_error(v + kHeader3 + "# manhole timestamp_ns soon\n" + data, mio::Status::parse_error, "timestamp_ns");
  expect_error(v + kHeader3 + "# manhole pose 1 0 0\n" + data, mio::Status::parse_error, "12 finite numbers");
}

// ---- malformed data ----

TEST(PcdMalformed, AsciiData) {
  const std::string h = std::string("VERSION 0.7\n") + kHeader3 + "DATA ascii\n";
  expect_error(h + "1 2 3\n", mio::Status::truncated, "cannot hold 2 points");  // fewer bytes than 2 x 3 values
  expect_error(h + "1 2 3\n\n\n\n\n\n\n\n", mio::Status::truncated, "1 points, the header declares 2");
  expect_error(h + "1 2 3\n4 5 6\n7 8 9\n", mio::Status::size_mismatch, "line 12: data after the last of POINTS 2");
  expect_error(h + "1 2 3\n4 5\n      \n", mio::Status::size_mismatch, "point 1 has 2 values, the fields need 3");
  expect_error(h + "1 2 3\n4 5 6 7\n", mio::Status::size_mismatch, "point 1 has more than 3 values");
  expect_error(h + "1 2 3\n4 five 6\n", mio::Status::parse_error, "field \"y\" \"five\" is not a F4 value");
  expect_error(h + "1 2 3\n4 0x5 6\n", mio::Status::parse_error, "\"0x5\"");
  expect_error(h + "1 2 3\n4 1e39 6\n", mio::Status::parse_error, "\"1e39\" is not a F4 value");
  const std::string ring = "VERSION 0.7\nFIELDS x y z ring\nSIZE 4 4 4 2\nTYPE F F F U\nWIDTH 2\nHEIGHT 1\nDATA ascii\n";
  expect_error(ring + "1 2 3 0\n4 5 6 nan\n", mio::Status::invalid_value, "\"nan\" is not a U2 value");
  expect_error(ring + "1 2 3 0\n4 5 6 70000\n", mio::Status::parse_error, "\"70000\" is not a U2 value");
  expect_error(ring + "1 2 3 0\n4 5 6 -1\n", mio::Status::parse_error, "\"-1\" is not a U2 value");
  const std::string fring = "VERSION 0.7\nFIELDS x y z ring\nSIZE 4 4 4 4\nTYPE F F F F\nWIDTH 2\nHEIGHT 1\nDATA ascii\n";
  expect_error(fring + "1 2 3 0\n4 5 6 2.5\n", mio::Status::invalid_value, "ring 2.5");
  expect_error(fring + "1 2 3 0\n4 5 6 nan\n", mio::Status::invalid_value, "ring nan");
  expect_error(fring + "1 2 3 0\n4 5 6 70000\n", mio::Status::invalid_value, "not a beam index");
}

TEST(PcdMalformed, BinaryData) {
  const std::string h = std::string("VERSION 0.7\n") + kHeader3 + "DATA binary\n";
  const std::string two = f32(1) + f32(2) + f32(3) + f32(4) + f32(5) + f32(6);
  EXPECT_TRUE(mio::parse_pcd(h + two).ok());
  expect_error(h + two.substr(0, 23), mio::Status::truncated, "need 24 bytes, the file has 23");
  expect_error(h, mio::Status::truncated, "the file has 0");
  expect_error(h + two + "\n", mio::Status::size_mismatch, "1 bytes after the last of 2 points, not all zero");
  // PCL's writers pad with zero bytes: read as PCL reads them.
  const auto padded = mio::parse_pcd(h + two + std::string(4096, '\0'));
  ASSERT_TRUE(padded.ok()) << padded.message;
  EXPECT_EQ(padded.value().frame.xyz[1], Eigen::Vector3f(4, 5, 6));
  expect_error(h + two + std::string(100, '\0') + "x", mio::Status::size_mismatch, "not all zero");
  // A header that claims many points over a few bytes: refused before allocating.
  expect_error("VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 8000\nHEIGHT 8000\nDATA binary\n" + two,
               mio::Status::truncated, "64000000 points");
  // A huge COUNT on an unknown field: the record size is checked against the data.
  expect_error("VERSION 0.7\nFIELDS x y z pad\nSIZE 4 4 4 8\nTYPE F F F U\nCOUNT 1 1 1 4000000000000000000\n"
               "WIDTH 2\nHEIGHT 1\nDATA binary\n" + two,
               mio::Status::too_large, "overflows");
  expect_error("VERSION 0.7\nFIELDS x y z pad\nSIZE 4 4 4 8\nTYPE F F F U\nCOUNT 1 1 1 1000000000\n"
               "WIDTH 2\nHEIGHT 1\nDATA binary\n" + two,
               mio::Status::truncated, "need 16000000024 bytes");
  const std::string ring = "VERSION 0.7\nFIELDS x y z ring\nSIZE 4 4 4 4\nTYPE F F F U\nWIDTH 1\nHEIGHT 1\nDATA binary\n";
  expect_error(ring + f32(1) + f32(2) + f32(3) + le32(70000), mio::Status::invalid_value, "ring 70000");
}

TEST(PcdMalformed, BinaryCompressedData) {
  const std::string h = std::string("VERSION 0.7\n") + kHeader3 + "DATA binary_compressed\n";
  const std::string raw = f32(1) + f32(4) + f32(2) + f32(5) + f32(3) + f32(6);
  const std::string block = mio::lzf_compress(raw);
  const std::string good = h + le32(static_cast<std::uint32_t>(block.size())) + le32(24) + block;
  const auto ok = mio::parse_pcd(good);
  ASSERT_TRUE(ok.ok()) << ok.message;
  EXPECT_EQ(ok.value().frame.xyz[1], Eigen::Vector3f(4, 5, 6));
  expect_error(h + "abc", mio::Status::truncated, "fewer than the 8-byte block header");
  expect_error(h + le32(static_cast<std::uint32_t>(block.size()) + 1) + le32(24) + block, mio::Status::truncated,
               "compressed bytes");
  expect_error(good + "x", mio::Status::size_mismatch, "1 bytes after the compressed block, not all zero");
  const auto padded = mio::parse_pcd(good + std::string(3000, '\0'));
  ASSERT_TRUE(padded.ok()) << padded.message;
  EXPECT_EQ(padded.value().frame.xyz[1], Eigen::Vector3f(4, 5, 6));
  expect_error(h + le32(static_cast<std::uint32_t>(block.size())) + le32(25) + block, mio::Status::size_mismatch,
               "declares 25 uncompressed bytes, but 2 points of 12 bytes are 24");
  expect_error(h + le32(4) + le32(24) + std::string("\x20\x00\x00\x00", 4), mio::Status::parse_error, "before the start");
  // Claims of a large cloud from a tiny block: LZF cannot expand 5 bytes to 12 MB.
  expect_error("VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1000\nHEIGHT 1000\nDATA binary_compressed\n" +
                   le32(5) + le32(12000000) + "\x04" "abcd",
               mio::Status::too_large, "cannot expand");
}

// REQ: IO-002
TEST(PcdMalformed, EveryTruncationOfAValidFileIsAnError) {
  ms::Frame f;
  f.rows = 2;
  f.cols = 3;
  f.xyz = {{1, 2, 3}, {4, 5, 6}, {kNaN, kNaN, kNaN}, {7, 8, 9}, {1, 1, 1}, {2, 2, 2}};
  f.range_m = {3.7f, 8.8f, 0.0f, 13.9f, 1.7f, 3.5f};
  f.valid = {1, 1, 0, 1, 1, 1};
  for (const auto e : kEncodings) {
    const auto bytes = mio::encode_pcd(f, {.encoding = e});
    ASSERT_TRUE(bytes.ok());
    const std::string& s = bytes.value();
    for (std::size_t k = 0; k < s.size(); ++k) {
      const auto prefix = std::string_view(s).substr(0, k);
      // Cutting an ascii file inside its last value leaves a shorter number ("3.5" -> "3."): undetectable.
      if (e == mio::PcdEncoding::ascii && k > s.rfind(' ')) continue;
      EXPECT_FALSE(mio::parse_pcd(prefix).ok()) << name(e) << " prefix of " << k << " / " << s.size() << " bytes";
    }
  }
}

// REQ: IO-002
TEST(PcdMalformed, EveryByteFlipIsHandled) {
  // Not every flip is detectable (a changed coordinate is still a coordinate), but none may crash.
  ms::Frame f = lidar_frame(512);
  f.rows = 1;
  f.cols = 40;
  f.xyz.resize(40);
  f.range_m.resize(40);
  f.valid.resize(40);
  for (const auto e : kEncodings) {
    const auto bytes = mio::encode_pcd(f, {.encoding = e});
    ASSERT_TRUE(bytes.ok()) << bytes.message;
    for (std::size_t k = 0; k < bytes.value().size(); ++k) {
      for (const unsigned x : {0x01u, 0x80u, 0xffu}) {
        std::string s = bytes.value();
        s[k] = static_cast<char>(static_cast<unsigned char>(static_cast<unsigned char>(s[k]) ^ x));
        const auto r = mio::parse_pcd(s);
        if (r.ok()) {
          EXPECT_EQ(r.value().frame.xyz.size(), r.value().frame.size());
        } else {
          EXPECT_FALSE(r.message.empty());
        }
      }
    }
  }
}
