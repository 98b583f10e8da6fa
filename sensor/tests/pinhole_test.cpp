// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/sensor/frame.hpp>
#include <manhole/sensor/pinhole.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

namespace ms = manhole::sensor;
using Eigen::Vector3d;

namespace {

constexpr double kPi = std::numbers::pi;

/// A small camera with its principal point on a pixel centre.
ms::PinholeIntrinsics small_camera() {
  ms::PinholeIntrinsics k;
  k.width = 81;
  k.height = 61;
  k.fx_px = 40.0;
  k.fy_px = 50.0;
  k.cx_px = 40.0;
  k.cy_px = 30.0;
  return k;
}

std::shared_ptr<const ms::SensorGeometry> geometry_of(const ms::PinholeIntrinsics& k) {
  auto g = ms::make_geometry(k);
  EXPECT_TRUE(g.ok()) << g.message;
  return g.value();
}

}  // namespace

TEST(Pinhole, DefaultIntrinsicsAreValidAndAbout80DegreesWide) {
  const ms::PinholeIntrinsics k;
  EXPECT_EQ(k.validate(), "");
  const auto g = geometry_of(k);
  ASSERT_TRUE(g);
  EXPECT_EQ(g->rows, 480);
  EXPECT_EQ(g->cols, 640);
  EXPECT_FALSE(g->wraps_horizontally);
  EXPECT_EQ(g->name, "pinhole 640x480");
  EXPECT_EQ(g->validate(), "");
  // Horizontal field of view between the outer pixel edges.
  const double fov_deg = 2.0 * std::atan((k.width / 2.0) / k.fx_px) * 180.0 / kPi;
  EXPECT_NEAR(fov_deg, 80.0, 1.0);
  // The left and right border pixels are symmetric about the optical axis (cx = 319.5).
  const Vector3d& left = g->ray(240, 0).direction;
  const Vector3d& right = g->ray(240, 639).direction;
  EXPECT_NEAR(left.y(), -right.y(), 1e-12);
  EXPECT_GT(left.y(), 0.0);
}

TEST(Pinhole, AxesAreXForwardYLeftZUp) {
  const auto k = small_camera();
  const auto g = geometry_of(k);
  ASSERT_TRUE(g);
  // The principal point looks along +x.
  EXPECT_LT((g->ray(30, 40).direction - Vector3d::UnitX()).norm(), 1e-15);
  // u to the right → −y; v down → −z; one focal length away is 45°.
  EXPECT_LT((g->ray(30, 80).direction - Vector3d(1, -1, 0).normalized()).norm(), 1e-12);
  EXPECT_LT((g->ray(30, 0).direction - Vector3d(1, 1, 0).normalized()).norm(), 1e-12);
  EXPECT_LT((g->ray(0, 40).direction - Vector3d(1, 0, 30.0 / 50.0).normalized()).norm(), 1e-12);
  EXPECT_LT((g->ray(60, 40).direction - Vector3d(1, 0, -30.0 / 50.0).normalized()).norm(), 1e-12);
  for (const auto& ray : g->rays) {
    ASSERT_EQ(ray.origin, Vector3d::Zero());
    ASSERT_NEAR(ray.direction.norm(), 1.0, 1e-12);
    ASSERT_GT(ray.direction.x(), 0.0);
  }
}

TEST(Pinhole, ValidateNamesTheMember) {
  const auto bad = [](auto edit) {
    ms::PinholeIntrinsics k;
    edit(k);
    return k.validate();
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_NE(bad([](auto& k) { k.width = 0; }).find("width = 0"), std::string::npos);
  EXPECT_NE(bad([](auto& k) { k.width = 100000; }).find("width = 100000"), std::string::npos);
  EXPECT_NE(bad([](auto& k) { k.height = -4; }).find("height = -4"), std::string::npos);
  EXPECT_NE(bad([&](auto& k) { k.fx_px = nan; }).find("fx_px"), std::string::npos);
  EXPECT_NE(bad([](auto& k) { k.fx_px = 0.0; }).find("fx_px = 0"), std::string::npos);
  EXPECT_NE(bad([](auto& k) { k.fy_px = -385.0; }).find("fy_px = -385"), std::string::npos);
  EXPECT_NE(bad([&](auto& k) { k.fy_px = inf; }).find("fy_px"), std::string::npos);
  EXPECT_NE(bad([&](auto& k) { k.cx_px = inf; }).find("cx_px"), std::string::npos);
  EXPECT_NE(bad([&](auto& k) { k.cy_px = nan; }).find("cy_px"), std::string::npos);
  // A principal point off the image is unusual but valid (a cropped image).
  EXPECT_EQ(bad([](auto& k) { k.cx_px = -100.0; }), "");
  ms::PinholeIntrinsics k;
  k.fx_px = 0.0;
  const auto g = ms::make_geometry(k);
  EXPECT_EQ(g.status, ms::Status::invalid_argument);
  EXPECT_NE(g.message.find("fx_px"), std::string::npos) << g.message;
}

TEST(Pinhole, ZDepthBecomesRangeAlongTheRay) {
  // A wall 2 m ahead: z-depth 2 everywhere. Converted, every point must lie on x = 2.
  auto k = small_camera();
  k.range_along_ray = false;
  const std::size_t n = static_cast<std::size_t>(k.width * k.height);
  std::vector<float> depth(n, 2.0f);
  depth[0] = 0.0f;
  depth[1] = std::numeric_limits<float>::quiet_NaN();
  depth[2] = -1.0f;
  depth[3] = std::numeric_limits<float>::infinity();
  const auto range = ms::depth_image_to_range(k, depth);
  ASSERT_TRUE(range.ok()) << range.message;
  EXPECT_EQ(range->at(0), 0.0f);
  for (std::size_t i : {1u, 2u, 3u}) EXPECT_TRUE(std::isnan(range->at(i))) << i;
  const auto g = geometry_of(k);
  ASSERT_TRUE(g);
  const auto f = ms::frame_from_ranges(g, range.value());
  ASSERT_TRUE(f.ok()) << f.message;
  for (std::size_t i = 4; i < n; ++i) {
    ASSERT_EQ(f->valid[i], 1);
    ASSERT_NEAR(f->xyz[i].x(), 2.0f, 1e-6f) << i;
  }
  // The corner pixel's range is longer than its depth by 1 / cos(angle to the axis).
  const std::size_t corner = n - 1;  // (v, u) = (60, 80)
  EXPECT_NEAR(range->at(corner), 2.0 * std::sqrt(1.0 + 1.0 + 0.36), 1e-5);
  EXPECT_NEAR(range->at(static_cast<std::size_t>(30 * k.width + 40)), 2.0f, 1e-7f);  // on the axis
}

TEST(Pinhole, RangeImagesPassThrough) {
  const auto k = small_camera();  // range_along_ray = true
  std::vector<float> img(static_cast<std::size_t>(k.width * k.height), 3.5f);
  img[5] = -2.0f;
  const auto range = ms::depth_image_to_range(k, img);
  ASSERT_TRUE(range.ok()) << range.message;
  EXPECT_EQ(range->at(0), 3.5f);
  EXPECT_EQ(range->at(img.size() - 1), 3.5f);
  EXPECT_TRUE(std::isnan(range->at(5)));
  const auto f = ms::frame_from_ranges(geometry_of(k), range.value());
  ASSERT_TRUE(f.ok());
  EXPECT_NEAR(f->xyz[0].norm(), 3.5f, 1e-6f);
}

TEST(Pinhole, DepthConversionErrors) {
  auto k = small_camera();
  k.range_along_ray = false;
  EXPECT_EQ(ms::depth_image_to_range(k, std::vector<float>(10, 1.0f)).status, ms::Status::size_mismatch);
  EXPECT_EQ(ms::depth_image_to_range(k, {}).status, ms::Status::size_mismatch);
  k.height = 0;
  EXPECT_EQ(ms::depth_image_to_range(k, {}).status, ms::Status::invalid_argument);
}
