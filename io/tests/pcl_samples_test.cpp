// SPDX-License-Identifier: GPL-3.0-or-later
// PCD files written by PCL itself (../shared/data/pcl-samples/): PCL reads every one, so must we —
// binary and binary_compressed data followed by PCL's zero padding, a VERSION .5 header, an organized
// 640 x 480 depth frame with NaN for no return and a VIEWPOINT rotated 180° about x.
#include <manhole/io/pcd.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <string>

namespace manhole::io {
namespace {

std::string sample(const std::string& name) {
  const char* d = std::getenv("MANHOLE_SHARED_DIR");
  return std::string(d != nullptr ? d : "../shared") + "/data/pcl-samples/" + name;
}

std::size_t finite_points(const sensor::Frame& f) {
  std::size_t n = 0;
  for (const auto& p : f.xyz) n += p.allFinite() ? 1 : 0;
  return n;
}

// REQ: IO-001
TEST(PclSamples, VersionPoint5Ascii) {
  auto c = load_pcd(sample("bunny-v0.5.pcd"));
  ASSERT_TRUE(c) << c.message;
  EXPECT_EQ(c.value().frame.rows, 1);
  EXPECT_EQ(c.value().frame.cols, 397);
  EXPECT_NEAR(c.value().frame.xyz[0].x(), 0.0054216f, 1e-7f);
  EXPECT_TRUE(c.value().frame.pose.isApprox(Eigen::Isometry3d::Identity()));  // no VIEWPOINT: identity
}

TEST(PclSamples, BinaryWithZeroPadding) {
  auto c = load_pcd(sample("curve-binary-padded.pcd"));
  ASSERT_TRUE(c) << c.message;
  EXPECT_EQ(c.value().frame.cols, 110);
  EXPECT_EQ(finite_points(c.value().frame), 110u);
}

// REQ: IO-001
TEST(PclSamples, BinaryCompressedWithZeroPadding) {
  auto c = load_pcd(sample("milk-binary-compressed.pcd"));
  ASSERT_TRUE(c) << c.message;
  EXPECT_EQ(c.value().frame.cols, 13704);
  EXPECT_EQ(finite_points(c.value().frame), 13704u);
}

// REQ: IO-001
TEST(PclSamples, OrganizedDepthFrame) {
  auto c = load_pcd(sample("table-scene-mug-640x480.pcd"));
  ASSERT_TRUE(c) << c.message;
  const auto& f = c.value().frame;
  EXPECT_EQ(f.rows, 480);
  EXPECT_EQ(f.cols, 640);
  const auto n = finite_points(f);
  EXPECT_GT(n, 100000u);
  EXPECT_LT(n, 640u * 480u);  // NaN where the camera saw nothing
  std::size_t valid = 0;
  for (auto v : f.valid) valid += v;
  EXPECT_EQ(valid, n);
  // VIEWPOINT 0 0 0 0 1 0 0: qw = 0, qx = 1, a half turn about x.
  EXPECT_NEAR(f.pose.linear()(1, 1), -1.0, 1e-12);
  EXPECT_NEAR(f.pose.linear()(2, 2), -1.0, 1e-12);
}

}  // namespace
}  // namespace manhole::io
