// SPDX-License-Identifier: GPL-3.0-or-later
#include "test_util.hpp"

#include <manhole/io/detector_frame.hpp>
#include <manhole/io/pcd.hpp>
#include <manhole/sensor/ouster.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

namespace {

namespace io = manhole::io;
namespace sensor = manhole::sensor;

std::shared_ptr<const sensor::SensorGeometry> nominal(int columns) {
  auto meta = sensor::nominal_os0_64(columns);
  EXPECT_TRUE(meta.ok()) << meta.message;
  auto g = sensor::make_geometry(meta.value());
  EXPECT_TRUE(g.ok()) << g.message;
  return g.value();
}

/// A cloud as io::load_pcd gives it: a 3 m sphere seen by `g`, a few pixels without a return.
io::PcdCloud sphere_cloud(const std::shared_ptr<const sensor::SensorGeometry>& g, bool has_range) {
  std::vector<float> ranges(static_cast<std::size_t>(g->rows) * static_cast<std::size_t>(g->cols), 3.0f);
  ranges[5] = 0.0f;
  ranges[77] = std::numeric_limits<float>::quiet_NaN();
  auto f = sensor::frame_from_ranges(g, ranges);
  EXPECT_TRUE(f.ok()) << f.message;
  io::PcdCloud cloud;
  cloud.frame = f.value();
  cloud.frame.geometry = nullptr;  // a PCD has none
  cloud.has_range = has_range;
  return cloud;
}

}  // namespace

// REQ: IO-008
TEST(DetectorFrame, FromTheCloudAloneOrWithItsSensor) {
  const auto g = nominal(512);

  auto alone = io::frame_for_detection(sphere_cloud(g, false), nullptr);
  ASSERT_TRUE(alone.ok()) << alone.message;
  EXPECT_EQ(alone.value().geometry, nullptr);
  EXPECT_NEAR(alone.value().range_m[10], 3.0f, 1e-5f);
  EXPECT_EQ(alone.value().valid[5], 0);
  EXPECT_EQ(alone.value().valid[77], 0);

  for (bool has_range : {false, true}) {
    auto with = io::frame_for_detection(sphere_cloud(g, has_range), g);
    ASSERT_TRUE(with.ok()) << with.message;
    EXPECT_EQ(with.value().geometry, g);
    EXPECT_TRUE(sensor::check_frame(with.value()).ok());
    EXPECT_NEAR(with.value().range_m[10], 3.0f, 1e-5f);
  }

  // Rays of another sensor (the columns turned by 90°): the points do not lie on them.
  auto rotated = std::make_shared<sensor::SensorGeometry>(*g);
  for (auto& ray : rotated->rays) ray.direction = Eigen::Vector3d(-ray.direction.y(), ray.direction.x(), ray.direction.z());
  auto wrong = io::frame_for_detection(sphere_cloud(g, true), rotated);
  ASSERT_FALSE(wrong.ok());
  EXPECT_EQ(wrong.status, sensor::Status::invalid_field);
  EXPECT_NE(wrong.message.find("does not match the sensor metadata"), std::string::npos) << wrong.message;

  auto other_size = io::frame_for_detection(sphere_cloud(g, true), nominal(1024));
  ASSERT_FALSE(other_size.ok());
  EXPECT_EQ(other_size.status, sensor::Status::size_mismatch);
  EXPECT_NE(other_size.message.find("64 x 1024"), std::string::npos) << other_size.message;
  EXPECT_NE(other_size.message.find("64 x 512"), std::string::npos) << other_size.message;

  io::PcdCloud flat;
  flat.frame.rows = 1;
  flat.frame.cols = 3;
  flat.frame.xyz.assign(3, Eigen::Vector3f::UnitX());
  auto unorganized = io::frame_for_detection(flat, nullptr);
  ASSERT_FALSE(unorganized.ok());
  EXPECT_NE(unorganized.message.find("needs an organized cloud (HEIGHT > 1)"), std::string::npos) << unorganized.message;
}

// REQ: IO-008
TEST(DetectorFrame, MetadataIsResampledToTheCloudsColumnsAndMustMatchItsBeams) {
  auto meta = sensor::nominal_os0_64(1024);
  ASSERT_TRUE(meta.ok()) << meta.message;
  auto at512 = io::geometry_for_cloud(meta.value(), 64, 512);
  ASSERT_TRUE(at512.ok()) << at512.message;
  EXPECT_EQ(at512.value()->cols, 512);
  EXPECT_EQ(at512.value()->rows, 64);
  auto beams = io::geometry_for_cloud(meta.value(), 32, 512);
  ASSERT_FALSE(beams.ok());
  EXPECT_EQ(beams.status, sensor::Status::size_mismatch);
  EXPECT_NE(beams.message.find("64 rows (beams)"), std::string::npos) << beams.message;
  EXPECT_NE(beams.message.find("32 x 512"), std::string::npos) << beams.message;
}

// REQ: IO-008
TEST(DetectorFrame, FromFilesWithAndWithoutTheSensorsMetadata) {
  namespace fs = std::filesystem;
  const auto g = nominal(512);
  const std::string pcd = io::test::temp_path("detector_frame.pcd");
  ASSERT_TRUE(io::save_pcd(pcd, sphere_cloud(g, true)).ok());
  // The shared real calibration (an OS0-64 at 1024 columns), resampled to the cloud's 512: its beams are
  // not the nominal model's, so the sphere's points are not on its rays.
  const char* shared = std::getenv("MANHOLE_SHARED_DIR");
  const std::string owl = std::string(shared != nullptr ? shared : "../shared") + "/sensors/os0-64-rmf-owl.json";

  auto alone = io::load_detector_frame(pcd);
  ASSERT_TRUE(alone.ok()) << alone.message;
  EXPECT_EQ(alone.value().rows, 64);
  EXPECT_EQ(alone.value().geometry, nullptr);

  if (fs::exists(owl)) {
    auto other = io::load_detector_frame(pcd, owl);
    ASSERT_FALSE(other.ok());
    EXPECT_EQ(other.status, io::Status::invalid_field);
    EXPECT_EQ(other.message.rfind(pcd + " with " + owl + ": ", 0), 0u) << other.message;
  }

  auto missing_meta = io::load_detector_frame(pcd, "/nonexistent/meta.json");
  ASSERT_FALSE(missing_meta.ok());
  EXPECT_EQ(missing_meta.status, io::Status::io_error);
  EXPECT_EQ(missing_meta.message.rfind("/nonexistent/meta.json: ", 0), 0u) << missing_meta.message;

  auto missing_cloud = io::load_detector_frame("/nonexistent/cloud.pcd");
  ASSERT_FALSE(missing_cloud.ok());
  EXPECT_EQ(missing_cloud.status, io::Status::io_error);

  std::error_code ec;
  fs::remove(pcd, ec);
}
