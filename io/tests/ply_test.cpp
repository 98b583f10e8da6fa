// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/io/ply.hpp>

#include "test_util.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <string>
#include <vector>

namespace mio = manhole::io;
namespace ms = manhole::sensor;
using manhole::io::test::kNaN;
using manhole::io::test::lidar_frame;

namespace {

std::string le(std::uint64_t v, int n) {
  std::string s;
  for (int i = 0; i < n; ++i) s += static_cast<char>(static_cast<unsigned char>((v >> (8 * i)) & 0xffu));
  return s;
}
std::string f32(float v) { return le(std::bit_cast<std::uint32_t>(v), 4); }
std::string f64(double v) { return le(std::bit_cast<std::uint64_t>(v), 8); }

void expect_error(std::string_view ply, mio::Status status, const std::string& says) {
  const auto r = mio::parse_ply(ply);
  EXPECT_EQ(r.status, status) << mio::to_string(r.status) << ": " << r.message << "\nfor:\n" << ply.substr(0, 300);
  EXPECT_NE(r.message.find(says), std::string::npos) << "message does not say \"" << says << "\": " << r.message;
}

/// The valid points of a frame, in order.
std::vector<Eigen::Vector3f> valid_points(const ms::Frame& f) {
  std::vector<Eigen::Vector3f> out;
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (f.valid[i] != 0) out.push_back(f.xyz[i]);
  }
  return out;
}

const std::string kAsciiHead = "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
                               "property float z\nend_header\n";
const std::string kBinaryHead = "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\n"
                                "property float y\nproperty float z\nend_header\n";

}  // namespace

TEST(PlyRoundTrip, ValidPointsBitForBitInBothEncodings) {
  const ms::Frame frame = lidar_frame(512);
  const auto expected = valid_points(frame);
  for (const auto e : {mio::PlyEncoding::ascii, mio::PlyEncoding::binary_little_endian}) {
    const auto bytes = mio::encode_ply(frame, {.encoding = e});
    ASSERT_TRUE(bytes.ok()) << bytes.message;
    const auto back = mio::parse_ply(bytes.value());
    ASSERT_TRUE(back.ok()) << back.message;
    EXPECT_EQ(back.value().rows, 1);
    ASSERT_EQ(back.value().size(), expected.size());
    EXPECT_EQ(back.value().xyz, expected);
    EXPECT_TRUE(ms::check_frame(back.value()).ok()) << ms::check_frame(back.value()).message;
  }
  const std::string path = manhole::io::test::temp_path("cloud.ply");
  ASSERT_TRUE(mio::save_ply(path, frame).ok());
  const auto loaded = mio::load_ply(path);
  ASSERT_TRUE(loaded.ok()) << loaded.message;
  EXPECT_EQ(loaded.value().xyz, expected);
  std::filesystem::remove(path);
}

TEST(PlyRead, DoublesOtherPropertiesAndOtherElements) {
  // A face element before the vertices (with lists), normals and colours between x y z, an edge
  // element after; x y z as double.
  std::string data;
  data += le(1, 1) + le(7, 4);                          // face 0: list of 1 int
  data += le(3, 1) + le(0, 4) + le(1, 4) + le(2, 4);    // face 1: list of 3 ints
  for (int v = 0; v < 3; ++v) {
    data += le(200, 1);                                 // red (uchar)
    data += f64(0.5 + v);                               // x
    data += f32(0.0f) + f32(0.0f) + f32(1.0f);          // nx ny nz
    data += le(2, 1) + le(9, 2) + le(9, 2);             // list ushort of 2
    data += f64(-1.25 * v);                             // y
    data += f64(3.0);                                   // z
  }
  data += le(0, 2) + le(1, 2);                          // edge
  const std::string ply =
      "ply\r\nformat binary_little_endian 1.0\r\ncomment made by hand\r\nobj_info test\r\n"
      "element face 2\r\nproperty list uchar int vertex_indices\r\n"
      "element vertex 3\r\nproperty uchar red\r\nproperty double x\r\nproperty float nx\r\nproperty float ny\r\n"
      "property float nz\r\nproperty list uint8 uint16 tags\r\nproperty float64 y\r\nproperty double z\r\n"
      "element edge 1\r\nproperty short a\r\nproperty short b\r\nend_header\r\n" + data;
  const auto r = mio::parse_ply(ply);
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(r.value().size(), 3u);
  EXPECT_EQ(r.value().xyz[0], Eigen::Vector3f(0.5f, 0.0f, 3.0f));
  EXPECT_EQ(r.value().xyz[2], Eigen::Vector3f(2.5f, -2.5f, 3.0f));
  EXPECT_FLOAT_EQ(r.value().range_m[0], std::sqrt(9.25f));
}

TEST(PlyRead, AsciiWithFacesAfterTheVertices) {
  const std::string ply = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                          "property float z\nproperty uchar red\nelement face 1\nproperty list uchar int idx\n"
                          "end_header\n1 0 0 255\n0 1 0 255\n0 0 0 1\n3 0 1 2\n";
  const auto r = mio::parse_ply(ply);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.value().valid, (std::vector<std::uint8_t>{1, 1, 0})) << "a vertex at the origin is not a return";
}

TEST(PlyWrite, BadFramesAreRefused) {
  ms::Frame f = lidar_frame(512);
  f.valid.pop_back();
  EXPECT_EQ(mio::encode_ply(f).status, mio::Status::invalid_argument);
  ms::Frame g = lidar_frame(512);
  std::fill(g.valid.begin(), g.valid.end(), std::uint8_t{0});
  EXPECT_EQ(mio::encode_ply(g).status, mio::Status::empty);
  ms::Frame h = lidar_frame(512);
  h.xyz[0] = Eigen::Vector3f::Constant(kNaN);
  h.valid[0] = 1;
  EXPECT_EQ(mio::encode_ply(h).status, mio::Status::invalid_argument);
}

TEST(PlyMalformed, Headers) {
  const std::string body = "1 2 3\n4 5 6\n";
  expect_error("", mio::Status::parse_error, "does not start with \"ply\"");
  expect_error("PLY\n", mio::Status::parse_error, "does not start with \"ply\"");
  expect_error("ply\nelement vertex 2\nproperty float x\nend_header\n", mio::Status::missing_field, "no format line");
  expect_error("ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\n", mio::Status::missing_field,
               "no end_header");
  expect_error("ply\nformat binary_big_endian 1.0\nend_header\n", mio::Status::unsupported, "binary_big_endian");
  expect_error("ply\nformat ascii 2.0\nend_header\n", mio::Status::unsupported, "only 1.0");
  expect_error("ply\nformat utf8 1.0\nend_header\n", mio::Status::parse_error, "unknown format");
  expect_error("ply\nformat ascii 1.0\nformat ascii 1.0\nend_header\n", mio::Status::invalid_field, "second format");
  expect_error("ply\nformat ascii 1.0\nproperty float x\nend_header\n", mio::Status::parse_error,
               "property before any element");
  expect_error("ply\nformat ascii 1.0\nelement face 1\nproperty list uchar int i\nend_header\n3 0 1 2\n",
               mio::Status::missing_field, "no element vertex");
  expect_error("ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nend_header\n1 2\n3 4\n",
               mio::Status::missing_field, "no property z");
  expect_error("ply\nformat ascii 1.0\nelement vertex -2\nend_header\n", mio::Status::invalid_field, "is negative");
  expect_error("ply\nformat ascii 1.0\nelement vertex 1e12\nend_header\n", mio::Status::parse_error,
               "not a non-negative integer");
  expect_error("ply\nformat ascii 1.0\nelement vertex\nend_header\n", mio::Status::parse_error, "a name and a count");
  expect_error("ply\nformat ascii 1.0\nelement vertex 2\nelement vertex 2\nend_header\n", mio::Status::invalid_field,
               "second element");
  expect_error("ply\nformat ascii 1.0\nelement vertex 2\nproperty quad x\nend_header\n", mio::Status::invalid_field,
               "unknown property type");
  expect_error("ply\nformat ascii 1.0\nelement vertex 2\nproperty list float int x\nend_header\n",
               mio::Status::invalid_field, "a list length cannot be");
  expect_error("ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float x\nend_header\n",
               mio::Status::invalid_field, "second property \"x\"");
  expect_error("ply\nformat ascii 1.0\nelement vertex 2\nproperty int x\nproperty float y\nproperty float z\n"
               "end_header\n" + body,
               mio::Status::unsupported, "x is an integer");
  expect_error("ply\nformat ascii 1.0\nelement vertex 2\nproperty list uchar float x\nproperty float y\n"
               "property float z\nend_header\n" + body,
               mio::Status::invalid_field, "x is a list");
  expect_error("ply\nformat ascii 1.0\nwhatever\nend_header\n", mio::Status::parse_error, "unknown header keyword");
  expect_error("ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\nproperty float z\n"
               "end_header\n",
               mio::Status::empty, "no points");
  expect_error("ply\nformat ascii 1.0\nelement vertex 100000000\nproperty float x\nproperty float y\n"
               "property float z\nend_header\n" + body,
               mio::Status::too_large, "more than the limit");
  expect_error("ply\nformat binary_little_endian 1.0\nelement vertex 1000000\nproperty float x\nproperty float y\n"
               "property float z\nend_header\n" + body,
               mio::Status::truncated, "cannot hold 1000000 vertices");
}

TEST(PlyMalformed, Data) {
  expect_error(kAsciiHead + "1 2 3\n4 5   \n", mio::Status::truncated, "vertex\" 1: property \"z\": the data ends early");
  expect_error(kAsciiHead + "1 2 3\n4 5 6\n7\n", mio::Status::size_mismatch, "after the last element");
  expect_error(kAsciiHead + "1 2 3\n4 five 6\n", mio::Status::parse_error, "\"five\" is not a number");
  expect_error(kAsciiHead + "1 2 3\n4 nan 6\n", mio::Status::invalid_value, "must be finite");
  expect_error(kAsciiHead + "1 2 3\n4 -inf 6\n", mio::Status::invalid_value, "must be finite");
  const std::string two = f32(1) + f32(2) + f32(3) + f32(4) + f32(5) + f32(6);
  EXPECT_TRUE(mio::parse_ply(kBinaryHead + two).ok());
  expect_error(kBinaryHead + two.substr(0, 23), mio::Status::truncated, "cannot hold 2 vertices");
  expect_error(kBinaryHead + two + "x", mio::Status::size_mismatch, "1 bytes of data after the last element");
  expect_error(kBinaryHead + two.substr(0, 20) + f32(kNaN), mio::Status::invalid_value, "must be finite");
  const std::string dbl = "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty double x\n"
                          "property double y\nproperty double z\nend_header\n";
  expect_error(dbl + f64(1) + f64(1e300) + f64(1), mio::Status::invalid_value, "must be finite floats");
  // List lengths: longer than the data, negative.
  const std::string lists = "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\n"
                            "property float y\nproperty float z\nproperty list uint int tags\nend_header\n";
  expect_error(lists + f32(1) + f32(2) + f32(3) + le(4000000000u, 4), mio::Status::truncated, "longer than the rest");
  expect_error(lists + f32(1) + f32(2) + f32(3) + le(2, 4) + le(1, 4), mio::Status::truncated, "the data ends early");
  const std::string signed_lists = "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
                                   "property float y\nproperty float z\nproperty list char int tags\nend_header\n";
  expect_error(signed_lists + "1 2 3 -1 5\n", mio::Status::invalid_value, "has length -1");
  // Element counts that lie: faces declared but absent.
  expect_error(kAsciiHead.substr(0, kAsciiHead.size() - 11) + "element face 5\nproperty list uchar int i\n" +
                   "end_header\n1 2 3\n4 5 6\n3 0 1 2\n",
               mio::Status::truncated, "element \"face\" 1");
}

// REQ: IO-002
TEST(PlyMalformed, EveryTruncationOfAValidFileIsAnError) {
  ms::Frame f = lidar_frame(512);
  f.rows = 1;
  f.cols = 30;
  f.xyz.resize(30);
  f.range_m.resize(30);
  f.valid.resize(30);
  for (const auto e : {mio::PlyEncoding::ascii, mio::PlyEncoding::binary_little_endian}) {
    const auto bytes = mio::encode_ply(f, {.encoding = e});
    ASSERT_TRUE(bytes.ok()) << bytes.message;
    const std::string& s = bytes.value();
    for (std::size_t k = 0; k < s.size(); ++k) {
      if (e == mio::PlyEncoding::ascii && k > s.rfind(' ')) continue;  // inside the last number
      EXPECT_FALSE(mio::parse_ply(std::string_view(s).substr(0, k)).ok()) << "prefix of " << k << " bytes";
    }
    for (std::size_t k = 0; k < s.size(); ++k) {
      std::string flipped = s;
      flipped[k] = static_cast<char>(static_cast<unsigned char>(flipped[k]) ^ 0x5a);
      const auto r = mio::parse_ply(flipped);
      if (!r.ok()) {
        EXPECT_FALSE(r.message.empty());
      }
    }
  }
}
