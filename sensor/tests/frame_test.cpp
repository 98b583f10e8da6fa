// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/sensor/frame.hpp>
#include <manhole/sensor/ouster.hpp>

#include "test_data.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace ms = manhole::sensor;
namespace mt = manhole::sensor::test;
using Eigen::Vector3d;
using Eigen::Vector3f;

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

std::shared_ptr<const ms::SensorGeometry> nominal(int columns = 512) {
  auto m = ms::nominal_os0_64(columns);
  EXPECT_TRUE(m.ok()) << m.message;
  auto g = ms::make_geometry(m.value());
  EXPECT_TRUE(g.ok()) << g.message;
  return g.value();
}

std::shared_ptr<const ms::SensorGeometry> real() {
  auto m = ms::load_ouster_metadata(mt::rmf_owl_path());
  EXPECT_TRUE(m.ok()) << m.message;
  auto g = ms::make_geometry(m.value());
  EXPECT_TRUE(g.ok()) << g.message;
  return g.value();
}

/// A consistent frame: every pixel at 2 m except a few no-returns.
ms::Frame good_frame() {
  auto g = real();
  std::vector<float> r(g->rays.size(), 2.0f);
  r[3] = 0.0f;
  r[4] = kNaN;
  auto f = ms::frame_from_ranges(g, std::move(r));
  EXPECT_TRUE(f.ok()) << f.message;
  return f.value();
}

void expect_bad(const ms::Frame& f, ms::Status status, const std::string& names) {
  const auto r = ms::check_frame(f);
  EXPECT_EQ(r.status, status) << ms::to_string(r.status) << ": " << r.message;
  EXPECT_NE(r.message.find(names), std::string::npos) << "message does not name " << names << ": " << r.message;
}

}  // namespace

TEST(FrameFromRanges, PointsLieOnTheRays) {
  const auto g = real();
  std::vector<float> r(g->rays.size());
  for (std::size_t i = 0; i < r.size(); ++i) r[i] = 0.5f + static_cast<float>(i % 97) * 0.25f;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translate(Vector3d(1, 2, 3)).rotate(Eigen::AngleAxisd(0.3, Vector3d::UnitZ()));
  const auto f = ms::frame_from_ranges(g, r, pose, 123456789);
  ASSERT_TRUE(f.ok()) << f.message;
  EXPECT_EQ(f->rows, 64);
  EXPECT_EQ(f->cols, 512);
  EXPECT_EQ(f->size(), g->rays.size());
  EXPECT_EQ(f->timestamp_ns, 123456789);
  EXPECT_TRUE(f->pose.isApprox(pose));
  EXPECT_EQ(f->geometry, g);
  for (std::size_t i = 0; i < r.size(); ++i) {
    ASSERT_EQ(f->valid[i], 1);
    ASSERT_EQ(f->range_m[i], r[i]);
    const Vector3d expected = g->rays[i].origin + static_cast<double>(r[i]) * g->rays[i].direction;
    ASSERT_LT((f->xyz[i].cast<double>() - expected).norm(), 1e-5);
  }
  EXPECT_TRUE(ms::check_frame(f.value()).ok()) << ms::check_frame(f.value()).message;
  // index() and point() agree with the layout.
  EXPECT_EQ(f->index(2, 5), 2u * 512u + 5u);
  EXPECT_LT((g->point(2, 5, r[f->index(2, 5)]) - f->xyz[f->index(2, 5)].cast<double>()).norm(), 1e-5);
}

TEST(FrameFromRanges, NoReturnsAreInvalidWithNaNPoints) {
  const auto g = nominal();
  std::vector<float> r(g->rays.size(), 3.0f);
  r[0] = 0.0f;
  r[1] = kNaN;
  r[2] = kInf;
  r[3] = -kInf;
  r[4] = -1.0f;
  const auto f = ms::frame_from_ranges(g, r);
  ASSERT_TRUE(f.ok()) << f.message;
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(f->valid[i], 0) << i;
    EXPECT_TRUE(f->xyz[i].array().isNaN().all()) << i;
  }
  EXPECT_EQ(f->range_m[0], 0.0f);  // 0 stays 0; the other no-returns become NaN
  for (std::size_t i = 1; i < 5; ++i) EXPECT_TRUE(std::isnan(f->range_m[i])) << i;
  EXPECT_EQ(f->valid[5], 1);
  EXPECT_TRUE(ms::check_frame(f.value()).ok());
  // A frame with no return at all is still a frame.
  const auto empty = ms::frame_from_ranges(g, std::vector<float>(g->rays.size(), 0.0f));
  ASSERT_TRUE(empty.ok());
  EXPECT_TRUE(ms::check_frame(empty.value()).ok());
}

TEST(FrameFromRanges, BadInputsAreErrors) {
  const auto g = nominal();
  EXPECT_EQ(ms::frame_from_ranges(nullptr, std::vector<float>(10, 1.0f)).status, ms::Status::invalid_argument);
  auto r = ms::frame_from_ranges(g, std::vector<float>(g->rays.size() - 1, 1.0f));
  EXPECT_EQ(r.status, ms::Status::size_mismatch);
  EXPECT_NE(r.message.find("64 x 512"), std::string::npos) << r.message;
  EXPECT_EQ(ms::frame_from_ranges(g, {}).status, ms::Status::size_mismatch);
  auto broken = std::make_shared<ms::SensorGeometry>(*g);
  broken->rays.pop_back();
  r = ms::frame_from_ranges(broken, std::vector<float>(g->rays.size(), 1.0f));
  EXPECT_EQ(r.status, ms::Status::invalid_argument);
  EXPECT_NE(r.message.find("rays"), std::string::npos) << r.message;
  auto unnormalised = std::make_shared<ms::SensorGeometry>(*g);
  unnormalised->rays[7].direction *= 2.0;
  r = ms::frame_from_ranges(unnormalised, std::vector<float>(g->rays.size(), 1.0f));
  EXPECT_EQ(r.status, ms::Status::invalid_argument);
  EXPECT_NE(r.message.find("rays[7]"), std::string::npos) << r.message;
}

TEST(FrameFromOrganizedPoints, RangeIsTheDistanceFromTheOrigin) {
  std::vector<Vector3f> p = {{3, 4, 0}, {0, 0, 0}, {kNaN, 1, 1}, {1, kInf, 1}, {0, 0, -2}, {1e30f, 1e30f, 1e30f}};
  const auto f = ms::frame_from_organized_points(2, 3, p, Eigen::Isometry3d::Identity(), 42);
  ASSERT_TRUE(f.ok()) << f.message;
  EXPECT_EQ(f->rows, 2);
  EXPECT_EQ(f->cols, 3);
  EXPECT_EQ(f->geometry, nullptr);
  EXPECT_EQ(f->timestamp_ns, 42);
  EXPECT_EQ(f->valid, (std::vector<std::uint8_t>{1, 0, 0, 0, 1, 1}));
  EXPECT_FLOAT_EQ(f->range_m[0], 5.0f);
  EXPECT_FLOAT_EQ(f->range_m[4], 2.0f);
  EXPECT_FLOAT_EQ(f->range_m[5], 1.7320508e30f);  // |p| in double: no float overflow
  EXPECT_EQ(f->xyz[0], Vector3f(3, 4, 0));
  for (std::size_t i : {1u, 2u, 3u}) {
    EXPECT_EQ(f->range_m[i], 0.0f);
    EXPECT_TRUE(f->xyz[i].array().isNaN().all()) << i;
  }
  EXPECT_TRUE(ms::check_frame(f.value()).ok()) << ms::check_frame(f.value()).message;
}

TEST(FrameFromOrganizedPoints, BadSizesAreErrors) {
  EXPECT_EQ(ms::frame_from_organized_points(0, 3, {}).status, ms::Status::invalid_argument);
  EXPECT_EQ(ms::frame_from_organized_points(2, -3, {}).status, ms::Status::invalid_argument);
  EXPECT_EQ(ms::frame_from_organized_points(2, 3, std::vector<Vector3f>(5, Vector3f::Ones())).status,
            ms::Status::size_mismatch);
  EXPECT_EQ(ms::frame_from_organized_points(2, 3, {}).status, ms::Status::size_mismatch);
}

TEST(CheckFrame, EmptyAndMissizedFramesAreRefused) {
  expect_bad(ms::Frame{}, ms::Status::invalid_argument, "rows and cols must be > 0");
  ms::Frame f = good_frame();
  f.rows = 0;
  expect_bad(f, ms::Status::invalid_argument, "size 0 x 512");
  f = good_frame();
  f.range_m.pop_back();
  expect_bad(f, ms::Status::size_mismatch, "range_m has 32767 entries");
  f = good_frame();
  f.xyz.push_back(Vector3f::Zero());
  expect_bad(f, ms::Status::size_mismatch, "xyz has 32769 entries");
  f = good_frame();
  f.valid.clear();
  expect_bad(f, ms::Status::size_mismatch, "valid has 0 entries");
  f = good_frame();
  f.rows = 32;
  f.cols = 1024;  // same pixel count, wrong shape for the geometry
  expect_bad(f, ms::Status::size_mismatch, "is 64 x 512 but the frame is 32 x 1024");
}

// REQ: SEN-003
TEST(CheckFrame, ValidPixelsMustHaveFinitePositiveRangesAndPoints) {
  ms::Frame f = good_frame();
  ASSERT_TRUE(ms::check_frame(f).ok()) << ms::check_frame(f).message;
  const std::size_t i = f.index(10, 20);
  for (float bad : {kNaN, kInf, 0.0f, -2.0f}) {
    f = good_frame();
    f.range_m[i] = bad;
    expect_bad(f, ms::Status::invalid_field, "pixel 5140 (row 10, col 20): valid but range_m");
  }
  f = good_frame();
  f.xyz[i].x() = kNaN;
  expect_bad(f, ms::Status::invalid_field, "(row 10, col 20): valid but xyz is not finite");
  f = good_frame();
  f.xyz[i].z() = kInf;
  expect_bad(f, ms::Status::invalid_field, "valid but xyz is not finite");
  f = good_frame();
  f.valid[i] = 2;
  expect_bad(f, ms::Status::invalid_field, "valid = 2");
  // An invalid pixel may hold anything.
  f = good_frame();
  f.valid[i] = 0;
  f.range_m[i] = -5.0f;
  f.xyz[i] = Vector3f::Constant(kInf);
  EXPECT_TRUE(ms::check_frame(f).ok()) << ms::check_frame(f).message;
}

// REQ: SEN-003
TEST(CheckFrame, PointsMustLieOnTheGeometrysRays) {
  ms::Frame f = good_frame();
  const std::size_t i = f.index(30, 300);
  f.xyz[i] += Vector3f(0.0f, 0.0f, 0.01f);
  expect_bad(f, ms::Status::invalid_field, "pixel 15660 (row 30, col 300): xyz is ");
  expect_bad(f, ms::Status::invalid_field, "m from its ray's point at range_m = 2");
  // Float rounding is not a mismatch; without a geometry there is nothing to compare with.
  f = good_frame();
  f.xyz[i] += Vector3f(0.0f, 0.0f, 1e-4f);
  EXPECT_TRUE(ms::check_frame(f).ok());
  f.xyz[i] += Vector3f(0.5f, 0.0f, 0.0f);
  f.geometry = nullptr;
  EXPECT_TRUE(ms::check_frame(f).ok());
}

// REQ: SEN-003
TEST(CheckFrame, PoseMustBeFiniteAndRigid) {
  ms::Frame f = good_frame();
  f.pose.translation().x() = std::numeric_limits<double>::quiet_NaN();
  expect_bad(f, ms::Status::invalid_field, "pose has a NaN or infinite entry");
  f = good_frame();
  f.pose.linear()(0, 0) = std::numeric_limits<double>::infinity();
  expect_bad(f, ms::Status::invalid_field, "pose has a NaN");
  f = good_frame();
  f.pose.linear() *= 2.0;
  expect_bad(f, ms::Status::invalid_field, "pose: rotation is not orthonormal");
  f = good_frame();
  f.pose.linear() = Eigen::Matrix3d(Eigen::Vector3d(1, 1, -1).asDiagonal());  // a reflection
  expect_bad(f, ms::Status::invalid_field, "pose: rotation is not orthonormal");
  f = good_frame();
  f.pose.matrix()(3, 0) = 1.0;
  expect_bad(f, ms::Status::invalid_field, "pose: bottom row");
  f = good_frame();
  f.pose = Eigen::Translation3d(4, 5, 6) * Eigen::AngleAxisd(1.0, Vector3d(1, 2, 3).normalized());
  EXPECT_TRUE(ms::check_frame(f).ok()) << ms::check_frame(f).message;
}

TEST(CheckFrame, AnInvalidGeometryIsReported) {
  ms::Frame f = good_frame();
  auto broken = std::make_shared<ms::SensorGeometry>(*f.geometry);
  broken->rays[9].origin.x() = std::numeric_limits<double>::quiet_NaN();
  f.geometry = broken;
  expect_bad(f, ms::Status::invalid_field, "rays[9] (row 0, col 9): origin is not finite");
}

TEST(SensorGeometryValidate, NamesTheMember) {
  ms::SensorGeometry g;
  EXPECT_NE(g.validate().find("rows = 0"), std::string::npos);
  g.rows = 2;
  EXPECT_NE(g.validate().find("cols = 0"), std::string::npos);
  g.cols = 3;
  EXPECT_NE(g.validate().find("rays: 0 rays for 2 x 3 = 6 pixels"), std::string::npos);
  g.rays.resize(6);
  EXPECT_EQ(g.validate(), "");
  g.rays[4].direction = Vector3d(0, 0, 0);
  EXPECT_NE(g.validate().find("rays[4] (row 1, col 1): direction has norm 0"), std::string::npos) << g.validate();
  g.rays[4].direction = Vector3d(0, std::numeric_limits<double>::infinity(), 0);
  EXPECT_NE(g.validate().find("rays[4] (row 1, col 1): direction is not finite"), std::string::npos) << g.validate();
}

TEST(StatusNames, AreStable) {
  EXPECT_EQ(ms::to_string(ms::Status::ok), "ok");
  EXPECT_EQ(ms::to_string(ms::Status::io_error), "io_error");
  EXPECT_EQ(ms::to_string(ms::Status::parse_error), "parse_error");
  EXPECT_EQ(ms::to_string(ms::Status::missing_field), "missing_field");
  EXPECT_EQ(ms::to_string(ms::Status::invalid_field), "invalid_field");
  EXPECT_EQ(ms::to_string(ms::Status::size_mismatch), "size_mismatch");
  EXPECT_EQ(ms::to_string(ms::Status::invalid_argument), "invalid_argument");
}
