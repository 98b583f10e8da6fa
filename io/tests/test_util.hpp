// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Frames for the io tests and bitwise comparisons.

#include <manhole/sensor/frame.hpp>
#include <manhole/sensor/ouster.hpp>

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <unistd.h>

namespace manhole::io::test {

inline constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

/// A pose that is not the identity: rotation about a skew axis plus a translation [m].
inline Eigen::Isometry3d skew_pose() {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1.0, -2.0, 0.5).normalized()).toRotationMatrix();
  pose.translation() = Eigen::Vector3d(1.25, -3.5, 0.8);
  return pose;
}

/// A nominal OS0-64 frame (64 x `columns`) with seeded ranges 0.3..12 m, some 0 and some NaN returns.
inline sensor::Frame lidar_frame(int columns = 512, unsigned seed = 7) {
  auto meta = sensor::nominal_os0_64(columns);
  EXPECT_TRUE(meta.ok()) << meta.message;
  auto geometry = sensor::make_geometry(meta.value());
  EXPECT_TRUE(geometry.ok()) << geometry.message;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> range(0.3f, 12.0f);
  std::vector<float> r(geometry.value()->rays.size());
  for (std::size_t i = 0; i < r.size(); ++i) {
    const auto k = rng() % 10;
    r[i] = k == 0 ? 0.0f : k == 1 ? kNaN : range(rng);
  }
  auto f = sensor::frame_from_ranges(geometry.value(), std::move(r), skew_pose(), 1'700'000'000'123'456'789);
  EXPECT_TRUE(f.ok()) << f.message;
  return f.value();
}

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

/// Every member a PCD carries, bit for bit (the geometry is not stored in a PCD).
inline void expect_same_frame(const sensor::Frame& a, const sensor::Frame& b) {
  EXPECT_EQ(a.rows, b.rows);
  EXPECT_EQ(a.cols, b.cols);
  EXPECT_TRUE(same_bits(a.range_m, b.range_m)) << "range_m differs";
  ASSERT_EQ(a.xyz.size(), b.xyz.size());
  EXPECT_TRUE(std::memcmp(a.xyz.data(), b.xyz.data(), a.xyz.size() * sizeof(Eigen::Vector3f)) == 0) << "xyz differs";
  EXPECT_TRUE(same_bits(a.valid, b.valid)) << "valid differs";
  EXPECT_TRUE(std::memcmp(a.pose.matrix().data(), b.pose.matrix().data(), 16 * sizeof(double)) == 0)
      << "pose differs:\n" << a.pose.matrix() << "\nvs\n" << b.pose.matrix();
  EXPECT_EQ(a.timestamp_ns, b.timestamp_ns);
}

/// The source tree (MANHOLE_SOURCE_DIR, set by ctest; else relative to this file).
inline std::filesystem::path source_dir() {
  if (const char* s = std::getenv("MANHOLE_SOURCE_DIR"); s != nullptr && *s != '\0') return s;
  return std::filesystem::path(__FILE__).parent_path() / ".." / "..";
}

/// A fresh temporary file path for this test.
inline std::string temp_path(const std::string& name) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const auto dir = std::filesystem::temp_directory_path() / "manhole_io_tests";
  std::filesystem::create_directories(dir);
  // The process id keeps concurrent test runs (other build directories) apart.
  return (dir / (std::string(info->test_suite_name()) + "." + info->name() + "." + std::to_string(::getpid()) + "." +
                 name)).string();
}

}  // namespace manhole::io::test
