// SPDX-License-Identifier: GPL-3.0-or-later
// The detector on simulated frames of the real OS0-64 calibration (../shared/sensors/), and on bad input.
// Bounds here are looser than the measured quality in docs/detector.md, so that the tests are not flaky.

#include "../src/prepare.hpp"
#include "../src/stamps.hpp"

#include <manhole/detection/detector.hpp>
#include <manhole/overlay/overlay.hpp>
#include <manhole/detection/tracker.hpp>
#include <manhole/geometry/pose.hpp>
#include <manhole/geometry/rigid_pose.hpp>
#include <manhole/sim/occlusion.hpp>
#include <manhole/sim_testing/capped_memory.hpp>
#include <manhole/sim_testing/sim_frames.hpp>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <sys/resource.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <string_view>

using namespace manhole;
using detection::Reason;
namespace test = manhole::sim_testing;  // the shared simulated-frame setup (sim/testing/)
using test::SimWorld;

namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

const SimWorld& single() {
  static const SimWorld w = SimWorld::from("builtin:single-manhole");
  return w;
}

const std::shared_ptr<const sensor::SensorGeometry>& real1024() {
  static const auto g = test::real_geometry(1024);
  return g;
}

detection::DetectionResult run(const sensor::Frame& f, const detection::DetectorConfig& c = {}) {
  auto r = detection::detect(f, c);
  EXPECT_TRUE(r) << r.message;
  return r.value();
}

// A seeded view of single-manhole's m1 from c1: 1-3 m, azimuth and elevation within ±30°, the sensor
// inside the compartment between 0.2 and 2.8 m high (DET-002's views).
Eigen::Isometry3d random_view(std::mt19937_64& rng, std::uniform_real_distribution<double>& U) {
  const auto& o = single().opening("m1");
  Eigen::Isometry3d pose;
  do {
    pose = test::in_front_of(o, "c1", 1.0 + 2.0 * U(rng), -30.0 + 60.0 * U(rng), -30.0 + 60.0 * U(rng));
  } while (!single().world->compartment_at(pose.translation()) || pose.translation().z() < 0.2 || pose.translation().z() > 2.8);
  return pose;
}

std::string describe(const detection::DetectionResult& r) {
  std::string s;
  for (const auto& c : r.candidates)
    s += std::string(detection::to_string(c.reason)) + " (" + std::to_string(c.contour_pixels) + " px): " + c.detail + "\n";
  return s;
}



}  // namespace

TEST(RangeToU8, FixedLogMappingIndependentOfTheFrame) {
  EXPECT_EQ(detection::range_to_u8(0.0f, 0.3, 20.0), 255);
  EXPECT_EQ(detection::range_to_u8(std::numeric_limits<float>::quiet_NaN(), 0.3, 20.0), 255);
  EXPECT_EQ(detection::range_to_u8(0.1f, 0.3, 20.0), 0);
  EXPECT_EQ(detection::range_to_u8(20.0f, 0.3, 20.0), 254);
  EXPECT_EQ(detection::range_to_u8(500.0f, 0.3, 20.0), 254);
  int last = -1;
  for (float r = 0.3f; r < 20.0f; r += 0.01f) {
    const int v = detection::range_to_u8(r, 0.3, 20.0);
    EXPECT_GE(v, last);
    last = v;
  }
  // Equal range ratios give equal steps: 1 → 2 m and 5 → 10 m differ by the same number of levels (±1).
  const int a = detection::range_to_u8(2.0f, 0.3, 20.0) - detection::range_to_u8(1.0f, 0.3, 20.0);
  const int b = detection::range_to_u8(10.0f, 0.3, 20.0) - detection::range_to_u8(5.0f, 0.3, 20.0);
  EXPECT_NEAR(a, b, 1);
}

// REQ: DET-001
TEST(Detector, FrontalManholeAt1p5mRealCalibration) {
  const auto& o = single().opening("m1");
  const auto pose = test::in_front_of(o, "c1", 1.5);
  const auto r = run(single().frame(real1024(), pose, 7));
  ASSERT_EQ(r.detections.size(), 1u) << describe(r);
  const auto& d = r.detections[0];
  const Eigen::Vector3d truth = o.rim_center_seen_from("c1");
  EXPECT_LT((d.position_m - truth).norm(), 0.04) << d.position_m.transpose();
  EXPECT_LT(geometry::angle_rad(d.normal, -o.normal) * kDeg, 4.0) << d.normal.transpose();  // faces the sensor
  EXPECT_NEAR(d.width_m, 0.6, 0.05);
  EXPECT_NEAR(d.height_m, 0.8, 0.05);
  EXPECT_GT(d.confidence, 0.3);
  EXPECT_LE(d.confidence, 1.0);
  EXPECT_GT(d.open_fraction, 0.8);
  EXPECT_TRUE(r.wrapped);
  // The orientation's x axis is the normal, its z axis the vertical (height) edge.
  const Eigen::Matrix3d rot = d.orientation.toRotationMatrix();
  EXPECT_LT((rot.col(0) - d.normal).norm(), 1e-9);
  EXPECT_GT(rot.col(2).z(), 0.99);
  EXPECT_GE(d.orientation.w(), 0.0);
  // The accepted candidate is reported, with the numbers behind it.
  ASSERT_GE(d.candidate_index, 0);
  EXPECT_TRUE(r.candidates[static_cast<std::size_t>(d.candidate_index)].accepted());
}

TEST(Detector, EdgeRefinementRemovesTheRimOverstatement) {
  const auto& o = single().opening("m1");
  const auto f = single().frame(real1024(), test::in_front_of(o, "c1", 1.5), 3);
  detection::DetectorConfig raw;
  raw.refine_edges = false;
  raw.size_tolerance_m = 0.25;  // the raw box is far off: let it through to compare
  const auto a = run(f);
  const auto b = run(f, raw);
  ASSERT_EQ(a.detections.size(), 1u) << describe(a);
  ASSERT_EQ(b.detections.size(), 1u) << describe(b);
  const double err_refined = std::abs(a.detections[0].height_m - 0.8) + std::abs(a.detections[0].width_m - 0.6);
  const double err_raw = std::abs(b.detections[0].height_m - 0.8) + std::abs(b.detections[0].width_m - 0.6);
  EXPECT_LT(err_refined, err_raw);
  EXPECT_GT(b.detections[0].height_m, 0.8);  // the raw rim box lies outside the opening
}

// REQ: DET-011
TEST(Detector, SameFrameSameResult) {
  const auto& o = single().opening("m1");
  const auto f = single().frame(real1024(), test::in_front_of(o, "c1", 2.0, -20.0, 10.0), 11);
  const auto a = run(f);
  const auto b = run(f);
  ASSERT_EQ(a.detections.size(), b.detections.size());
  ASSERT_EQ(a.candidates.size(), b.candidates.size());
  for (std::size_t i = 0; i < a.detections.size(); ++i) {
    EXPECT_EQ(a.detections[i].position_m, b.detections[i].position_m);
    EXPECT_EQ(a.detections[i].width_m, b.detections[i].width_m);
  }
}

// The per-pixel pass runs in stripes on OpenCV's threads when it has more than one: the result is the
// one-thread result, field for field, and a bad pixel in the last stripe gets the same message.
// REQ: DET-011
TEST(Detector, OpenCvThreadCountDoesNotChangeTheResult) {
  const auto& o = single().opening("m1");
  const auto f = single().frame(real1024(), test::in_front_of(o, "c1", 1.5, 10.0, 0.0), 12);
  auto bad = f;
  bad.xyz[bad.size() - 3].y() = std::numeric_limits<float>::quiet_NaN();
  bad.valid[bad.size() - 3] = 1;
  std::vector<detection::DetectionResult> results;
  std::vector<std::string> messages;
  for (int threads : {1, 2, 3}) {
    cv::setNumThreads(threads);
    auto d = detection::Detector::create();
    ASSERT_TRUE(d) << d.message;
    auto r = d.value().detect(f);
    ASSERT_TRUE(r) << r.message;
    results.push_back(r.value());
    auto rb = d.value().detect(bad);
    EXPECT_FALSE(rb);
    messages.push_back(rb.message);
  }
  cv::setNumThreads(-1);
  ASSERT_EQ(results[0].detections.size(), 1u);
  for (std::size_t k = 1; k < results.size(); ++k) {
    const auto& a = results[0];
    const auto& b = results[k];
    EXPECT_EQ(a.valid_pixels, b.valid_pixels);
    EXPECT_EQ(a.filled_pixels, b.filled_pixels);
    ASSERT_EQ(a.detections.size(), b.detections.size());
    for (std::size_t i = 0; i < a.detections.size(); ++i) {
      EXPECT_EQ(a.detections[i].position_m, b.detections[i].position_m);
      EXPECT_EQ(a.detections[i].width_m, b.detections[i].width_m);
      EXPECT_EQ(a.detections[i].height_m, b.detections[i].height_m);
    }
    ASSERT_EQ(a.candidates.size(), b.candidates.size());
    for (std::size_t i = 0; i < a.candidates.size(); ++i) {
      EXPECT_EQ(a.candidates[i].reason, b.candidates[i].reason);
      EXPECT_EQ(a.candidates[i].contour_pixels, b.candidates[i].contour_pixels);
      EXPECT_EQ(a.candidates[i].inside_pixels, b.candidates[i].inside_pixels);
      EXPECT_EQ(a.candidates[i].size_m, b.candidates[i].size_m);
    }
    EXPECT_EQ(messages[k], messages[0]);
  }
  EXPECT_NE(messages[0].find("is valid but its range or point is not finite"), std::string::npos) << messages[0];
}

// REQ: DET-003
TEST(Detector, ManholeAcrossThe360Seam) {
  const auto& o = single().opening("m1");
  const auto& g = real1024();
  // The seam's azimuth in the sensor frame: between column W-1 and column 0 of the middle row.
  const int mid = g->rows / 2;
  const Eigen::Vector3d seam = g->ray(mid, 0).direction + g->ray(mid, g->cols - 1).direction;
  const double seam_az = std::atan2(seam.y(), seam.x());
  const Eigen::Vector3d c = o.rim_center_seen_from("c1");
  const Eigen::Vector3d p = c - 1.5 * o.normal;
  // Level and facing the centre, then turned so that the seam's azimuth points at it.
  Eigen::Isometry3d pose = geometry::looking_at(p, c, geometry::LookPitch::level);
  pose.linear() = pose.linear() * Eigen::AngleAxisd(-seam_az, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const auto f = single().frame(g, pose, 5);
  // The rim really is split: returns from the plate at both ends of the image.
  const auto r = run(f);
  ASSERT_EQ(r.detections.size(), 1u) << describe(r);
  EXPECT_LT((r.detections[0].position_m - c).norm(), 0.05);
  const auto& cand = r.candidates[static_cast<std::size_t>(r.detections[0].candidate_index)];
  EXPECT_LT(cand.col_min, g->cols);
  EXPECT_GE(cand.col_max, g->cols);  // the contour runs past column W-1 into the repeated columns
  // Without the seam handling (as the published detector) it is missed.
  detection::DetectorConfig nowrap;
  nowrap.wrap = detection::WrapMode::no_wrap;
  EXPECT_EQ(run(f, nowrap).detections.size(), 0u);
}

TEST(Detector, OrganizedCloudWithoutSensorModelGivesTheSameManhole) {
  const auto& o = single().opening("m1");
  const auto f = single().frame(real1024(), test::in_front_of(o, "c1", 1.8, 15.0, 0.0), 2);
  auto cloud = sensor::frame_from_organized_points(f.rows, f.cols, f.xyz, f.pose, f.timestamp_ns);
  ASSERT_TRUE(cloud) << cloud.message;
  const auto a = run(f);
  const auto b = run(cloud.value());
  ASSERT_EQ(a.detections.size(), 1u) << describe(a);
  ASSERT_EQ(b.detections.size(), 1u) << describe(b);
  EXPECT_TRUE(b.wrapped);  // decided from the points' azimuths
  EXPECT_LT((a.detections[0].position_m - b.detections[0].position_m).norm(), 0.02);
}

// REQ: DET-005
TEST(Detector, TallManholeAndSeveralSizes) {
  const SimWorld w = SimWorld::from(test::tall_manhole_yaml());
  const auto& o = w.opening("m1");
  const auto f = w.frame(real1024(), test::in_front_of(o, "c1", 1.8), 4);
  const auto r = run(f);
  ASSERT_EQ(r.detections.size(), 1u) << describe(r);
  EXPECT_NEAR(r.detections[0].height_m, 1.2, 0.06);
  EXPECT_NEAR(r.detections[0].width_m, 0.6, 0.06);
  // With only the 0.6 x 0.8 size configured, it is rejected as a size mismatch.
  detection::DetectorConfig only;
  only.sizes = {{0.6, 0.8}};
  const auto s = run(f, only);
  EXPECT_EQ(s.detections.size(), 0u);
  bool size_rejected = false;
  for (const auto& c : s.candidates) size_rejected |= c.reason == Reason::size_mismatch;
  EXPECT_TRUE(size_rejected) << describe(s);
}

// REQ: DET-004
TEST(Detector, DeckManholeSeenFromBelow) {
  const auto& w = []() -> const SimWorld& {
    static const SimWorld s = SimWorld::from("builtin:realistic");
    return s;
  }();
  const auto& o = w.opening("m3");  // in the deck of c2, 0.6 x 0.8
  const Eigen::Vector3d c = o.rim_center_seen_from("c2");
  // The robot 1.3 m below the deck, 1.2 m to the side, the sensor pitched up 40° towards the manhole.
  const Eigen::Vector3d p = c + Eigen::Vector3d(0.0, -1.2, -1.3);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = p;
  pose.linear() = (Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitZ()) *
                   Eigen::AngleAxisd(-40.0 / kDeg, Eigen::Vector3d::UnitY()))
                      .toRotationMatrix();
  const auto r = run(w.frame(real1024(), pose, 9));
  const detection::Detection* deck = nullptr;
  for (const auto& d : r.detections)
    if (std::abs(d.normal.z()) > 0.9) deck = &d;
  ASSERT_NE(deck, nullptr) << describe(r);
  EXPECT_LT((deck->position_m - c).norm(), 0.06);
  EXPECT_LT(deck->normal.z(), -0.98);  // faces down, towards the robot
  EXPECT_NEAR(std::max(deck->width_m, deck->height_m), 0.8, 0.07);
  EXPECT_NEAR(std::min(deck->width_m, deck->height_m), 0.6, 0.07);
}

// REQ: DET-006
TEST(Detector, NoFalsePositiveInAManholeFreeCompartment) {
  const SimWorld w = SimWorld::from("builtin:manhole-free");
  int frames = 0;
  for (double x : {0.8, 1.5, 2.2}) {
    for (double yaw : {0.0, 90.0, 200.0}) {
      Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
      pose.translation() = Eigen::Vector3d(x, 1.2, 1.1);
      pose.linear() = Eigen::AngleAxisd(yaw / kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      const auto r = run(w.frame(real1024(), pose, static_cast<std::uint64_t>(frames + 1)));
      EXPECT_EQ(r.detections.size(), 0u) << "x " << x << " yaw " << yaw << "\n" << describe(r);
      for (const auto& c : r.candidates) EXPECT_FALSE(c.detail.empty());
      ++frames;
    }
  }
}

// A manhole-sized panel standing 0.35 m proud of a wall: its outline is a rim of the right size in a plane,
// but the returns inside it lie on that plane, and the wall around it lies 0.35 m behind. Two checks
// reject it, each on its own: the plate around the opening, and the through-opening check. (A blind
// recess seen frontally has no range discontinuity at all: its side walls ramp; see docs/detector.md.)
// REQ: DET-007
TEST(Detector, SolidRectangleIsRejectedByTheThroughOpeningCheck) {
  const SimWorld w = SimWorld::from(R"(version: 1
name: panel
compartments:
  - {id: c1, min: [0.0, 0.0, 0.0], max: [3.0, 3.6, 2.5]}
obstacles:
  - {id: panel, min: [2.60, 1.5, 0.6], max: [2.65, 2.1, 1.4]}
start: [1.5, 1.8, 1.0]
)");
  const auto f = w.frame(real1024(), geometry::looking_at({1.6, 1.8, 1.0}, {2.6, 1.8, 1.0}, geometry::LookPitch::level), 6);
  const auto r = run(f);
  EXPECT_EQ(r.detections.size(), 0u) << describe(r);
  bool not_on_plate = false;
  for (const auto& c : r.candidates) not_on_plate |= c.reason == Reason::not_on_plate;
  EXPECT_TRUE(not_on_plate) << describe(r);
  detection::DetectorConfig through_only;
  through_only.max_plate_around_angle_deg = 0.0;
  const auto t = run(f, through_only);
  EXPECT_EQ(t.detections.size(), 0u) << describe(t);
  bool rejected = false;
  for (const auto& c : t.candidates) rejected |= c.reason == Reason::not_open_behind;
  EXPECT_TRUE(rejected) << describe(t);
  // Without both checks, the panel passes every other step of Algorithm 1.
  detection::DetectorConfig off;
  off.require_open_behind = false;
  off.max_plate_around_angle_deg = 0.0;
  const auto solid = run(f, off);
  ASSERT_EQ(solid.detections.size(), 1u) << describe(solid);
  EXPECT_LT((solid.detections[0].position_m - Eigen::Vector3d(2.6, 1.8, 1.0)).norm(), 0.06);
}

// REQ: DET-013
TEST(Detector, OcclusionMaskOverTheManholeHidesIt) {
  const auto& o = single().opening("m1");
  const auto f = single().frame(real1024(), test::in_front_of(o, "c1", 1.5), 8);
  ASSERT_EQ(run(f).detections.size(), 1u);
  detection::DetectorConfig c;
  c.occlusion_mask.assign(f.size(), 0);
  // Mask the sector in front of the sensor (the manhole).
  for (int r = 0; r < f.rows; ++r)
    for (int col = 0; col < f.cols; ++col) {
      const auto& d = f.geometry->ray(r, col).direction;
      if (d.x() > 0.5) c.occlusion_mask[f.index(r, col)] = 1;
    }
  EXPECT_EQ(run(f, c).detections.size(), 0u);
  c.occlusion_mask.resize(10);
  auto bad = detection::detect(f, c);
  EXPECT_EQ(bad.status, detection::Status::size_mismatch);
}

TEST(Detector, TwoManholesInOneFrameGiveTwoDetections) {
  const SimWorld w = SimWorld::from("builtin:realistic");
  // In c2, between m1 (west wall) and m2 (east wall, 1.2 x 0.6).
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d(4.5, 1.8, 1.1);
  const auto r = run(w.frame(real1024(), pose, 12));
  int west = 0, east = 0;
  for (const auto& d : r.detections) {
    if ((d.position_m - w.opening("m1").rim_center_seen_from("c2")).norm() < 0.1) ++west;
    if ((d.position_m - w.opening("m2").rim_center_seen_from("c2")).norm() < 0.1) ++east;
  }
  EXPECT_EQ(west, 1) << describe(r);
  EXPECT_EQ(east, 1) << describe(r);
}

// REQ: DET-009
TEST(Detector, InvalidFramesAreErrorsNotCrashes) {
  const auto& o = single().opening("m1");
  const auto good = single().frame(real1024(), test::in_front_of(o, "c1", 1.5), 1);
  using detection::Status;
  {
    sensor::Frame f;
    EXPECT_EQ(detection::detect(f).status, Status::invalid_frame);
  }
  {
    auto f = good;
    f.range_m.pop_back();
    EXPECT_EQ(detection::detect(f).status, Status::invalid_frame);
  }
  {
    auto f = good;
    f.rows = 32;  // the geometry says 64
    f.range_m.resize(f.size());
    f.xyz.resize(f.size());
    f.valid.resize(f.size());
    EXPECT_EQ(detection::detect(f).status, Status::invalid_frame);
  }
  {
    auto f = good;
    const auto i = f.index(30, 500);
    f.valid[i] = 1;
    f.xyz[i].x() = std::numeric_limits<float>::quiet_NaN();
    auto r = detection::detect(f);
    EXPECT_EQ(r.status, Status::invalid_frame);
    EXPECT_NE(r.message.find("(30, 500)"), std::string::npos) << r.message;
  }
  {
    auto f = good;
    f.range_m[f.index(3, 3)] = -1.0f;
    f.valid[f.index(3, 3)] = 1;
    EXPECT_EQ(detection::detect(f).status, Status::invalid_frame);
  }
  {
    auto f = good;
    std::fill(f.valid.begin(), f.valid.end(), std::uint8_t{0});
    auto r = detection::detect(f);
    EXPECT_EQ(r.status, Status::invalid_frame);
    EXPECT_NE(r.message.find("no valid return"), std::string::npos);
  }
  {
    auto f = good;
    f.pose.matrix()(0, 0) = std::numeric_limits<double>::infinity();
    EXPECT_EQ(detection::detect(f).status, Status::invalid_frame);
  }
  {
    auto f = good;
    f.pose.linear() *= 2.0;
    EXPECT_EQ(detection::detect(f).status, Status::invalid_frame);
  }
  {
    auto f = good;
    f.valid[0] = 7;
    EXPECT_EQ(detection::detect(f).status, Status::invalid_frame);
  }
  // Tiny frames of any content do not crash.
  for (int rows : {1, 2, 3}) {
    for (int cols : {1, 2, 5}) {
      std::vector<Eigen::Vector3f> pts(static_cast<std::size_t>(rows * cols), Eigen::Vector3f(1, 0, 0));
      auto f = sensor::frame_from_organized_points(rows, cols, pts);
      ASSERT_TRUE(f);
      auto r = detection::detect(f.value());
      EXPECT_TRUE(r) << r.message;
    }
  }
}

// REQ: DET-010
TEST(Detector, EveryRejectedCandidateHasAReasonAndDetail) {
  const SimWorld w = SimWorld::from("builtin:realistic");
  const auto r = run(w.frame(real1024(), w.world->start_pose(), 1));
  ASSERT_FALSE(r.candidates.empty());
  int rejected = 0;
  for (const auto& c : r.candidates) {
    EXPECT_FALSE(c.detail.empty());
    EXPECT_NE(detection::to_string(c.reason), "unknown");
    rejected += c.accepted() ? 0 : 1;
  }
  EXPECT_GT(rejected, 0);
  for (const auto& d : r.detections) EXPECT_TRUE(r.candidates[static_cast<std::size_t>(d.candidate_index)].accepted());
}

TEST(Overlay, PngOfTheExpectedSize) {
  const auto& o = single().opening("m1");
  const auto f = single().frame(real1024(), test::in_front_of(o, "c1", 1.5), 1);
  const auto r = run(f);
  auto png = overlay::encode_overlay_png(f, r, {});
  ASSERT_TRUE(png) << png.message;
  ASSERT_GT(png.value().size(), 24u);
  EXPECT_EQ(png.value().substr(1, 3), "PNG");
  // IHDR: width and height, big endian, at bytes 16 and 20.
  auto be32 = [&](std::size_t at) {
    const auto* b = reinterpret_cast<const unsigned char*>(png.value().data() + at);
    return (b[0] << 24) | (b[1] << 16) | (b[2] << 8) | b[3];
  };
  EXPECT_EQ(be32(16), 1024);
  const int legend = be32(20) - 64 * 4;  // whole 22-pixel lines of legend below the image
  EXPECT_GE(legend, 22);
  EXPECT_EQ(legend % 22, 0);
  // A 512-column frame: the legend wraps onto more lines instead of running off the picture.
  const auto f512 = single().frame(test::real_geometry(512), test::in_front_of(o, "c1", 1.5), 1);
  auto png512 = overlay::encode_overlay_png(f512, run(f512), {});
  ASSERT_TRUE(png512) << png512.message;
  const auto* b512 = reinterpret_cast<const unsigned char*>(png512.value().data());
  EXPECT_EQ((b512[16] << 24) | (b512[17] << 16) | (b512[18] << 8) | b512[19], 512);
  EXPECT_GE(((b512[20] << 24) | (b512[21] << 16) | (b512[22] << 8) | b512[23]) - 64 * 4, 44);
  overlay::OverlayOptions bad;
  bad.row_scale = 0;
  EXPECT_EQ(overlay::encode_overlay_png(f, r, {}, bad).status, detection::Status::invalid_config);
}

// The rate of docs/detector.md's table on fewer frames, with a looser bound (measured: 99 of 100).
// REQ: DET-002
TEST(DetectorQuality, DetectionRateOverSeededViewsWithin30DegreesAnd1To3m) {
  const auto& o = single().opening("m1");
  std::mt19937_64 rng(20241214);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  int found = 0;
  const int frames = 30;
  for (int i = 0; i < frames; ++i) {
    const Eigen::Isometry3d pose = random_view(rng, U);
    const auto r = run(single().frame(real1024(), pose, 100 + static_cast<std::uint64_t>(i)));
    for (const auto& d : r.detections)
      if ((d.position_m - o.rim_center_seen_from("c1")).norm() < 0.1) {
        ++found;
        break;
      }
  }
  EXPECT_GE(found, 27);
}

// Detector and tracker together: ten frames flown along the straight tank's first compartment confirm the
// first manhole once, and every confirmed set is a real opening.
TEST(DetectorAndTracker, AFlightConfirmsTheManholeAheadOnce) {
  static const SimWorld w = SimWorld::from("builtin:straight");
  auto tracker = detection::Tracker::create();
  ASSERT_TRUE(tracker) << tracker.message;
  auto detector = detection::Detector::create();
  ASSERT_TRUE(detector) << detector.message;
  for (int i = 0; i < 10; ++i) {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.translation() = Eigen::Vector3d(0.8 + 0.15 * i, 1.6 + 0.04 * i, 1.1);
    pose.linear() = Eigen::AngleAxisd((10.0 - 2.0 * i) / kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const auto f = w.frame(real1024(), pose, 40 + static_cast<std::uint64_t>(i), 0.015, static_cast<std::uint64_t>(i));
    auto r = detector.value().detect(f);
    ASSERT_TRUE(r) << r.message;
    for (const auto& d : r.value().detections) ASSERT_TRUE(tracker.value().add(d));
  }
  const Eigen::Vector3d m1 = w.opening("m1").rim_center_seen_from("c1");
  int at_m1 = 0;
  const auto confirmed = tracker.value().confirmed();
  ASSERT_TRUE(confirmed) << confirmed.message;
  for (const auto& s : *confirmed) {
    bool real = false;
    for (const auto& o : w.world->openings())
      for (const auto& side : {o.from_compartment, o.to_compartment})
        real |= (s.position_m - o.rim_center_seen_from(side)).norm() < 0.1;
    EXPECT_TRUE(real) << s.position_m.transpose();
    if ((s.position_m - m1).norm() < 0.05) {
      ++at_m1;
      EXPECT_GE(s.count, 8u);
      auto in_window = tracker.value().count_in_window(s.id, 0, 1'000'000'000);
      ASSERT_TRUE(in_window);
      EXPECT_EQ(in_window.value(), s.count);  // all ten frames lie within the first second
    }
  }
  EXPECT_EQ(at_m1, 1);
}

// plane_rms_m is documented as the RMS of the rim inliers: the refit to the windows' support set has
// its own member and must not overwrite it.
TEST(Detector, PlaneRmsIsTheRimInliersWhetherOrNotThePlaneIsRefit) {
  const auto& o = single().opening("m1");
  const auto frame = single().frame(real1024(), test::in_front_of(o, "c1", 1.5), 7);
  detection::DetectorConfig with, without;
  without.refit_plane_to_windows = false;
  const auto a = run(frame, with), b = run(frame, without);
  ASSERT_EQ(a.detections.size(), 1u) << describe(a);
  ASSERT_EQ(b.detections.size(), 1u) << describe(b);
  // The same contours in the same order; up to the refit each is treated alike.
  ASSERT_EQ(a.candidates.size(), b.candidates.size());
  int compared = 0;
  for (std::size_t i = 0; i < a.candidates.size(); ++i) {
    const auto& ca = a.candidates[i];
    const auto& cb = b.candidates[i];
    ASSERT_EQ(ca.contour_pixels, cb.contour_pixels);
    if (ca.inliers == 0 || cb.inliers == 0) continue;
    ++compared;
    EXPECT_DOUBLE_EQ(ca.plane_rms_m, cb.plane_rms_m) << i;
    EXPECT_EQ(cb.support_rms_m, 0.0);
    if (ca.support_rms_m > 0.0) {
      EXPECT_NE(ca.support_rms_m, ca.plane_rms_m);
    }
  }
  EXPECT_GE(compared, 1);
  const auto& acc = a.candidates[static_cast<std::size_t>(a.detections[0].candidate_index)];
  EXPECT_DOUBLE_EQ(a.detections[0].plane_rms_m, acc.plane_rms_m);
  EXPECT_GT(acc.support_rms_m, 0.0);
}

#if !defined(__SANITIZE_ADDRESS__)
using test::under_emulation;

// Out of memory inside detect() is a status, never an exception out of the library: in a child process
// whose address space is capped just above what it uses, a 2048 x 2048 frame's buffers cannot be had.
[[noreturn]] void detect_with_capped_memory() {
  std::vector<Eigen::Vector3f> xyz(2048u * 2048u);
  for (int r = 0; r < 2048; ++r)
    for (int c = 0; c < 2048; ++c)
      xyz[static_cast<std::size_t>(r) * 2048u + static_cast<std::size_t>(c)] =
          Eigen::Vector3f(2.0f, 0.001f * static_cast<float>(c - 1024), 0.001f * static_cast<float>(1024 - r));
  auto f = sensor::frame_from_organized_points(2048, 2048, std::move(xyz));
  auto d = detection::Detector::create();
  if (!f || !d) std::_Exit(3);
  if (!test::cap_address_space(4u << 20)) std::_Exit(5);
  auto r = d.value().detect(f.value());
  std::_Exit(r.status == detection::Status::internal_error ? 0 : 6);
}

// REQ: DET-009
TEST(DetectorDeathTest, OutOfMemoryIsAStatusNotATermination) {
  if (under_emulation()) {
    GTEST_SKIP() << "under emulation (qemu-user): RLIMIT_AS would cap the emulator's own reservation of the "
                    "guest address space, not the detector's allocations; run natively (on the board)";
  }
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(detect_with_capped_memory(), ::testing::ExitedWithCode(0), "");
}
#endif

TEST(DetectorStamps, ANewGenerationNeverMatchesAStaleStamp) {
  std::vector<std::uint32_t> stamp = {7u, std::numeric_limits<std::uint32_t>::max(), 1u, 0u};
  std::uint32_t generation = std::numeric_limits<std::uint32_t>::max() - 1;
  EXPECT_EQ(detection::detail::next_generation(stamp, generation), std::numeric_limits<std::uint32_t>::max());
  // The counter would wrap: every stamp is cleared first, so generation 1 is not the stale stamp 1.
  EXPECT_EQ(detection::detail::next_generation(stamp, generation), 1u);
  for (auto v : stamp) EXPECT_EQ(v, 0u);
  EXPECT_EQ(detection::detail::next_generation(stamp, generation), 2u);
}

// Seen through the manhole, a pipe 0.3 m behind it splits the opening in the range image: a vertical one
// into two separate rims (each the wrong size), a horizontal one into rims whose contours mix plate and
// pipe returns (tilted planes that once passed as 0.5 x 0.7 m manholes). The true manhole, and only it,
// is found: split rims on one plate are merged, and a rim the plate around it does not follow is
// not_on_plate.
// REQ: DET-008
TEST(Detector, APipeBehindTheOpeningGivesTheManholeAndNoPhantom) {
  for (const char* pipe : {"{id: pipe, min: [4.26, 1.96, 0.0], max: [4.34, 2.04, 3.0]}",     // vertical, 8 cm
                           "{id: pipe, min: [4.26, 0.0, 1.16], max: [4.34, 4.0, 1.24]}"}) {  // horizontal
    const SimWorld w = SimWorld::from(test::obstacle_behind_manhole_yaml(pipe));
    const auto& o = w.opening("m1");
    const Eigen::Vector3d truth = o.rim_center_seen_from("c1");
    for (double d : {1.0, 1.5, 2.0}) {
      const auto r = run(w.frame(real1024(), test::in_front_of(o, "c1", d), 3));
      ASSERT_EQ(r.detections.size(), 1u) << pipe << " at " << d << " m:\n" << describe(r);
      const auto& det = r.detections[0];
      EXPECT_LT((det.position_m - truth).norm(), 0.03) << pipe << " at " << d << " m";
      EXPECT_LT(geometry::angle_rad(det.normal, -o.normal) * kDeg, 3.0) << pipe << " at " << d << " m";
      EXPECT_NEAR(det.width_m, 0.6, 0.05);
      EXPECT_NEAR(det.height_m, 0.8, 0.05);
    }
  }
}

// The catalogue size an opening matched is reported beside the measured one.
// REQ: DET-005
TEST(Detector, TheMatchedCatalogueSizeIsReported) {
  const auto& o = single().opening("m1");
  const auto r = run(single().frame(real1024(), test::in_front_of(o, "c1", 1.5), 7));
  ASSERT_EQ(r.detections.size(), 1u) << describe(r);
  EXPECT_DOUBLE_EQ(r.detections[0].matched_width_m, 0.6);
  EXPECT_DOUBLE_EQ(r.detections[0].matched_height_m, 0.8);
  const auto& cand = r.candidates[static_cast<std::size_t>(r.detections[0].candidate_index)];
  EXPECT_DOUBLE_EQ(cand.matched_size_m.x(), 0.8);
  EXPECT_DOUBLE_EQ(cand.matched_size_m.y(), 0.6);
}

// Issue 11 §5: one rule set for input poses (geometry/rigid_pose.hpp); a pose with a wrong bottom row
// (its rotation and translation fine) is refused by every caller: the rule itself, the frame check, the
// simulator (sensor pose and occluder box pose) and the detector.
// REQ: GEO-009
TEST(RigidPose, WrongBottomRowIsRefusedByEveryCaller) {
  const auto& o = single().opening("m1");
  const Eigen::Isometry3d good_pose = test::in_front_of(o, "c1", 1.5);
  Eigen::Isometry3d bad_pose = good_pose;
  bad_pose.matrix()(3, 0) = 0.5;
  EXPECT_EQ(geometry::check_rigid_pose(good_pose), geometry::PoseProblem::none);
  EXPECT_EQ(geometry::check_rigid_pose(bad_pose), geometry::PoseProblem::bottom_row);
  EXPECT_TRUE(geometry::is_rigid(bad_pose, geometry::kRigidPoseTolerance));  // the rotation alone is fine

  auto frame = single().frame(real1024(), good_pose, 1);
  ASSERT_TRUE(sensor::check_frame(frame));
  ASSERT_TRUE(detection::detect(frame));
  frame.pose = bad_pose;
  const auto checked = sensor::check_frame(frame);
  EXPECT_FALSE(checked);
  EXPECT_NE(checked.message.find("pose: bottom row must be 0 0 0 1"), std::string::npos) << checked.message;
  EXPECT_EQ(detection::detect(frame).status, detection::Status::invalid_frame);

  const auto simulated = single().simulator.simulate(real1024(), bad_pose, sim::SensorConfig{}, 0);
  EXPECT_FALSE(simulated);
  EXPECT_NE(simulated.message.find("not a finite rigid transform"), std::string::npos) << simulated.message;

  sim::FrameModel model;
  model.boxes.push_back({"arm", Eigen::Isometry3d::Identity(), Eigen::Vector3d::Constant(0.05)});
  EXPECT_EQ(model.validate(), "");
  model.boxes[0].pose.matrix()(3, 2) = 1.0;
  EXPECT_NE(model.validate().find("boxes[0] (arm): the pose must be rigid"), std::string::npos) << model.validate();
}

// Issue 11 §2: the opening's centre to 1 cm, measured before the change at 1.1-3.0 cm on these views
// (docs/detector.md, "The vertical bias"). The catalogue rectangle fitted to both opposite sides'
// plate/through brackets constrains the centre where each edge alone falls between two beams.
namespace {

const SimWorld& realistic_tank() {
  static const SimWorld w = SimWorld::from("builtin:realistic");
  return w;
}

const SimWorld& tall_manhole() {
  static const SimWorld w = SimWorld::from(test::tall_manhole_yaml());
  return w;
}

// The detection closest to `truth` whose normal is within 25° of `normal` (either sign), or null.
const detection::Detection* closest(const detection::DetectionResult& r, const Eigen::Vector3d& truth, const Eigen::Vector3d& normal) {
  const detection::Detection* best = nullptr;
  for (const auto& d : r.detections) {
    if (std::abs(d.normal.dot(normal)) < 0.9) continue;
    if (!best || (d.position_m - truth).norm() < (best->position_m - truth).norm()) best = &d;
  }
  return best;
}

}  // namespace

// The realistic tank's deck manhole m3 (0.6 x 0.8 m, corner radius 0.1 m, 12 mm plate) seen from below,
// the line of sight 30° above the horizontal as the mission sees it, the sensor level. Before: 1.4-2.9 cm.
// REQ: DET-004
// Centred to 2 cm (measured 1.6 cm at worst in these views). Before the catalogue-rectangle centre:
// 1.3-3.0 cm. Keeping only through ends on the far side gave < 1 cm here but 3.2 cm in the mission's
// re-estimate from 2 m (MissionRun.RealisticTankWithADeckManholeIsCompleted), so it is not used.
TEST(Detector, DeckManholeSeenFromTheSideAt30DegreesIsCentredToTwoCentimetres) {
  const auto& w = realistic_tank();
  const auto& o = w.opening("m3");
  const Eigen::Vector3d c = o.rim_center_seen_from("c2");
  struct View {
    double distance_m, azimuth_deg;  // the viewpoint's horizontal direction from the manhole (0 = +x)
  };
  const double el = 30.0 / kDeg;
  std::uint64_t seed = 21;
  for (const View& view : {View{1.0, -135.0}, View{1.0, -45.0}, View{1.5, -90.0}}) {
    const double az = view.azimuth_deg / kDeg;
    const Eigen::Vector3d p =
        c + view.distance_m * (std::cos(el) * Eigen::Vector3d(std::cos(az), std::sin(az), 0.0) - std::sin(el) * Eigen::Vector3d::UnitZ());
    const auto r = run(w.frame(real1024(), geometry::looking_at(p, c, geometry::LookPitch::level), seed++));
    const auto* d = closest(r, c, o.normal);
    ASSERT_NE(d, nullptr) << view.distance_m << " m, azimuth " << view.azimuth_deg << "\n" << describe(r);
    EXPECT_LT((d->position_m - c).norm(), 0.02) << view.distance_m << " m, azimuth " << view.azimuth_deg << ": "
                                                << (d->position_m - c).transpose();
    // The measured size: the plate's thickness hides 2 cm of the far side from 30°, the beams are 5-7 cm
    // apart along the line of sight there.
    EXPECT_NEAR(std::min(d->width_m, d->height_m), 0.6, 0.04) << view.distance_m << " m, azimuth " << view.azimuth_deg;
    EXPECT_NEAR(std::max(d->width_m, d->height_m), 0.8, 0.09) << view.distance_m << " m, azimuth " << view.azimuth_deg;
    EXPECT_DOUBLE_EQ(std::max(d->matched_width_m, d->matched_height_m), 0.8);
  }
}

// REQ: DET-004
// The plate's thickness (plate_thickness_m): seen from below at 25-35°, the 12 mm deck's side face hides
// t · tan(incidence) (2-2.6 cm) of the far side, and the opening looked 1.7-2.4 cm short with the centre
// pulled towards the sensor (the accuracy study, docs/detector.md). With the far sides' brackets moved
// out by that much, the sizes are unbiased and the centre is within 1 cm on average.
TEST(Detector, ThePlatesThicknessNoLongerShortensTheDeckOpening) {
  const auto& w = realistic_tank();
  const auto& o = w.opening("m3");
  const Eigen::Vector3d c = o.rim_center_seen_from("c2");
  auto measure = [&](double thickness_m, double& size_bias_m, double& position_mean_m) {
    detection::DetectorConfig config;
    config.plate_thickness_m = thickness_m;
    double bias = 0.0, pos = 0.0;
    int n = 0;
    std::uint64_t seed = 4100;
    for (double d : {1.0, 1.5, 2.0})
      for (double e : {25.0, 30.0, 35.0})
        for (double a : {-45.0, -135.0}) {
          const double az = a / kDeg, el = e / kDeg;
          const Eigen::Vector3d p =
              c + d * (std::cos(el) * Eigen::Vector3d(std::cos(az), std::sin(az), 0.0) - std::sin(el) * Eigen::Vector3d::UnitZ());
          const auto r = run(w.frame(real1024(), geometry::looking_at(p, c, geometry::LookPitch::level), seed++), config);
          const auto* det = closest(r, c, o.normal);
          if (det == nullptr || (det->position_m - c).norm() > 0.1) continue;
          bias += (std::min(det->width_m, det->height_m) - 0.6) + (std::max(det->width_m, det->height_m) - 0.8);
          pos += (det->position_m - c).norm();
          n += 2;
        }
    ASSERT_GE(n, 2 * 16);
    size_bias_m = bias / n;
    position_mean_m = 2.0 * pos / n;
  };
  double bias_thin = 0.0, pos_thin = 0.0, bias = 0.0, pos = 0.0;
  measure(0.0, bias_thin, pos_thin);
  measure(detection::DetectorConfig{}.plate_thickness_m, bias, pos);
  EXPECT_LT(bias_thin, -0.01) << "as a thin plate: the opening looks short";
  EXPECT_LT(std::abs(bias), 0.006) << "mean signed size error " << bias;
  EXPECT_LT(pos, 0.005) << "as a thin plate: " << pos_thin;
  EXPECT_LT(pos, pos_thin);
}

// REQ: DET-004
// A deck frame of the accuracy study (m3 from 2 m, the viewpoint at azimuth -45°, the line of sight 25°
// above the horizontal; its seed) where the rim's outer border ran on along the deck for three more
// rows: its box, 1.22 x 0.57 m, matched 0.6 x 1.2 and was accepted 21 cm from the manhole. A side of the
// box without plate/through brackets is where the rim points end, not an edge of an opening.
TEST(Detector, ARimThatRunsOnAlongThePlateIsNoOpening) {
  const auto& w = realistic_tank();
  const auto& o = w.opening("m3");
  const Eigen::Vector3d c = o.rim_center_seen_from("c2");
  const double az = -45.0 / kDeg, el = 25.0 / kDeg;
  const Eigen::Vector3d p = c + 2.0 * (std::cos(el) * Eigen::Vector3d(std::cos(az), std::sin(az), 0.0) - std::sin(el) * Eigen::Vector3d::UnitZ());
  sim::SensorConfig sc;
  sc.seed = 1302805;  // detection_quality's seed of that frame
  const auto r = run(w.frame(real1024(), geometry::looking_at(p, c, geometry::LookPitch::level), sc));
  for (const auto& d : r.detections) {
    if (std::abs(d.normal.dot(o.normal)) < 0.9) continue;  // another manhole of the tank, on a wall
    EXPECT_LT((d.position_m - c).norm(), 0.1) << d.width_m << " x " << d.height_m << " at " << d.position_m.transpose() << "\n" << describe(r);
  }
  int refused = 0;
  for (const auto& cand : r.candidates)
    if (cand.reason == Reason::size_mismatch && cand.detail.find("plate/through brackets") != std::string::npos) ++refused;
  EXPECT_GE(refused, 1) << describe(r);
}

// A 0.6 x 1.2 m wall manhole (corner radius 0.1 m) seen obliquely at 2-3 m. Before: 1.7-3.0 cm.
// REQ: DET-005
TEST(Detector, TallManholeSeenObliquelyIsCentredToOneCentimetre) {
  const auto& w = tall_manhole();
  const auto& o = w.opening("m1");
  const Eigen::Vector3d c = o.rim_center_seen_from("c1");
  struct View {
    double distance_m, azimuth_deg, elevation_deg;
  };
  std::uint64_t seed = 31;
  for (const View& view : {View{3.0, 15.0, 0.0}, View{3.0, -15.0, 0.0}, View{3.0, 15.0, 20.0}, View{2.0, 0.0, 20.0}, View{2.0, 0.0, -20.0}}) {
    const auto r = run(w.frame(real1024(), test::in_front_of(o, "c1", view.distance_m, view.azimuth_deg, view.elevation_deg), seed++));
    const auto* d = closest(r, c, o.normal);
    ASSERT_NE(d, nullptr) << view.distance_m << " m, " << view.azimuth_deg << " / " << view.elevation_deg << " deg\n" << describe(r);
    EXPECT_LT((d->position_m - c).norm(), 0.01) << view.distance_m << " m, " << view.azimuth_deg << " / " << view.elevation_deg
                                                << " deg: " << (d->position_m - c).transpose();
    EXPECT_NEAR(d->width_m, 0.6, 0.015) << view.distance_m << " m, " << view.azimuth_deg << " / " << view.elevation_deg << " deg";
    EXPECT_NEAR(d->height_m, 1.2, 0.04) << view.distance_m << " m, " << view.azimuth_deg << " / " << view.elevation_deg << " deg";
  }
}

// REQ: DET-011
TEST(EdgeStage, DerivativesInOnePassGiveCannyOnTheImage) {
  // The detector feeds Canny with cv::spatialGradient's derivatives (one pass, replicated border):
  // the edges must be those of Canny on the 8-bit image itself, as docs/detector.md says. A range image
  // with noise, a bright opening, a step and a one-pixel-wide stripe, at a padded seam width.
  cv::Mat img(64, 1280, CV_8UC1);
  std::mt19937_64 rng(7);
  for (int y = 0; y < img.rows; ++y) {
    for (int x = 0; x < img.cols; ++x) {
      int v = 90 + static_cast<int>((x / 7 + y) % 5) + static_cast<int>(rng() % 7);
      if (x > 500 && x < 560 && y > 15 && y < 45) v = 230;
      if (x > 900) v += 40;
      if (x == 1100) v = 250;
      img.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(std::min(v, 254));
    }
  }
  cv::Mat dx, dy, ours, theirs;
  cv::spatialGradient(img, dx, dy, 3, cv::BORDER_REPLICATE);
  cv::Canny(dx, dy, ours, 20.0, 60.0, false);
  cv::Canny(img, theirs, 20.0, 60.0, 3, false);
  ASSERT_EQ(ours.size(), theirs.size());
  EXPECT_GT(cv::countNonZero(theirs), 200);
  EXPECT_EQ(cv::countNonZero(ours != theirs), 0);
}

// REQ: DET-009
// The preparation pass works four pixels at a time (vector lanes) with a scalar tail: on random frames
// of odd widths, with masks of arbitrary non-zero bytes, NaN points where there is no return and one
// bad pixel anywhere (a lane or the tail), it gives what a plain pixel-by-pixel reference gives.
TEST(PreparePixels, TheVectorPassEqualsAPlainReference) {
  std::mt19937_64 rng(20261218);
  auto draw = [&rng](std::uint64_t n) { return static_cast<int>(rng() % n); };
  const float lut_scale = 100.0f;
  std::vector<std::uint8_t> lut(2002);
  for (std::size_t i = 0; i + 1 < lut.size(); ++i) lut[i] = static_cast<std::uint8_t>(i * 254 / (lut.size() - 2));
  lut.back() = 255;
  int bad_frames = 0, masked_frames = 0;
  ::testing::Test::RecordProperty("wide_pass", detection::detail::prepare_has_wide_pass() ? "yes" : "no");
  for (int trial = 0; trial < 300; ++trial) {
    const int H = 1 + draw(4);
    // Every remainder of 8 and 4 (tails of 0-7 pixels), and now and then a width past one 256-column chunk.
    const int W = draw(10) == 0 ? 250 + draw(20) : 1 + draw(23);
    const int pad = draw(2) == 0 ? 0 : std::max(1, W / 4);
    sensor::Frame f;
    f.rows = H;
    f.cols = W;
    const auto n = static_cast<std::size_t>(H * W);
    f.valid.resize(n);
    f.range_m.resize(n);
    f.xyz.resize(n);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (std::size_t i = 0; i < n; ++i) {
      f.valid[i] = draw(5) == 0 ? 0 : 1;
      // ranges beyond the table (20 m at 100 per metre) clamp to its last range entry
      f.range_m[i] = f.valid[i] != 0 ? 0.05f + static_cast<float>(draw(2500)) * 0.01f : (draw(2) == 0 ? 0.0f : nan);
      f.xyz[i] = f.valid[i] != 0 ? Eigen::Vector3f(f.range_m[i], 0.5f, -0.25f) : Eigen::Vector3f(nan, nan, nan);
    }
    std::vector<std::uint8_t> mask;
    if (draw(2) == 0) {
      ++masked_frames;
      mask.resize(n);
      for (auto& m : mask) m = draw(3) == 0 ? static_cast<std::uint8_t>(1 + draw(255)) : 0;  // any non-zero byte
    }
    if (draw(3) == 0) {  // one bad valid pixel: a NaN or inf coordinate, a bad range, or a flag of 2
      ++bad_frames;
      const auto i = static_cast<std::size_t>(draw(n));
      f.valid[i] = 1;
      f.range_m[i] = 1.0f;
      f.xyz[i] = Eigen::Vector3f(1.0f, 0.0f, 0.0f);
      switch (draw(6)) {
        case 0: f.xyz[i].x() = nan; break;
        case 1: f.xyz[i].y() = std::numeric_limits<float>::infinity(); break;
        case 2: f.xyz[i].z() = -std::numeric_limits<float>::infinity(); break;
        case 3: f.range_m[i] = 0.0f; break;
        case 4: f.range_m[i] = std::numeric_limits<float>::infinity(); break;
        default: f.valid[i] = 2; break;
      }
    }
    // The reference.
    bool ref_bad = false;
    int ref_count = 0;
    std::vector<std::uint8_t> ref_usable(n), ref_image(static_cast<std::size_t>(H * (W + pad)));
    for (std::size_t i = 0; i < n; ++i) {
      const bool v = f.valid[i] != 0;
      if (v && (f.valid[i] != 1 || !(f.range_m[i] > 0.0f) || !std::isfinite(f.range_m[i]) || !f.xyz[i].allFinite()))
        ref_bad = true;
      const bool use = f.valid[i] == 1 && (mask.empty() || mask[i] == 0);
      ref_usable[i] = use ? 1 : 0;
      ref_count += use ? 1 : 0;
      const auto q = std::min(static_cast<std::size_t>(f.range_m[i] * lut_scale), lut.size() - 2);
      const std::size_t r = i / static_cast<std::size_t>(W), c = i % static_cast<std::size_t>(W);
      ref_image[r * static_cast<std::size_t>(W + pad) + c] = use ? lut[q] : 255;
    }
    for (int r = 0; r < H; ++r)
      for (int c = 0; c < pad; ++c) {
        const auto row = static_cast<std::size_t>(r * (W + pad));
        ref_image[row + static_cast<std::size_t>(W + c)] = ref_image[row + static_cast<std::size_t>(c)];
      }
    std::vector<std::uint8_t> usable(n, 9), image(ref_image.size(), 9);
    const auto got = detection::detail::prepare_pixels(f, mask.empty() ? nullptr : mask.data(), lut.data(), lut.size(),
                                                       lut_scale, pad, image.data(), static_cast<std::size_t>(W + pad),
                                                       usable.data());
    ASSERT_EQ(!got.problem.empty(), ref_bad) << "trial " << trial << ": " << got.problem;
    // The four-lane pass (where the automatic one is wider, e.g. AVX2): the same in every respect.
    std::vector<std::uint8_t> usable4(n, 9), image4(ref_image.size(), 9);
    const auto got4 = detection::detail::prepare_pixels(f, mask.empty() ? nullptr : mask.data(), lut.data(), lut.size(),
                                                        lut_scale, pad, image4.data(), static_cast<std::size_t>(W + pad),
                                                        usable4.data(), detection::detail::PassWidth::baseline);
    ASSERT_EQ(got4.problem, got.problem) << "trial " << trial;
    if (!ref_bad) {
      EXPECT_EQ(got4.usable, ref_count) << "trial " << trial;
      EXPECT_EQ(usable4, ref_usable) << "trial " << trial;
      EXPECT_EQ(image4, ref_image) << "trial " << trial;
    }
    // The same pass in two stripes of rows (as the detector runs it on OpenCV's threads), the lower one
    // first: the same image, flags and count, and a bad pixel found in whichever stripe holds it.
    const int cut = draw(H + 1);
    std::vector<std::uint8_t> usable2(n, 9), image2(ref_image.size(), 9);
    bool ok2 = true;
    int count2 = 0;
    for (const auto& [b, e] : {std::pair{cut, H}, std::pair{0, cut}}) {
      const auto part = detection::detail::prepare_rows(f, mask.empty() ? nullptr : mask.data(), lut.data(), lut.size(), lut_scale,
                                                        pad, image2.data(), static_cast<std::size_t>(W + pad), usable2.data(), b, e);
      ok2 = ok2 && part.ok;
      count2 += part.usable;
    }
    ASSERT_EQ(ok2, !ref_bad) << "trial " << trial << ": rows split at " << cut;
    if (ref_bad) {
      EXPECT_EQ(detection::detail::describe_problem(f), got.problem) << "trial " << trial;
      continue;
    }
    EXPECT_EQ(got.usable, ref_count) << "trial " << trial;
    EXPECT_EQ(usable, ref_usable) << "trial " << trial;
    EXPECT_EQ(image, ref_image) << "trial " << trial;
    EXPECT_EQ(count2, ref_count) << "trial " << trial << ": rows split at " << cut;
    EXPECT_EQ(usable2, ref_usable) << "trial " << trial << ": rows split at " << cut;
    EXPECT_EQ(image2, ref_image) << "trial " << trial << ": rows split at " << cut;
  }
  EXPECT_GT(bad_frames, 50);
  EXPECT_GT(masked_frames, 100);
}

// The fill of isolated missing returns, on a hand-made image: a lone hole in a plate takes its
// neighbours' median, the edge of a region without returns keeps its 255, and the seam is one.
TEST(FillIsolatedHoles, ALoneHoleIsFilledTheEdgeOfANoReturnRegionIsNot) {
  const int H = 6, W = 8, pad = 2, WE = W + pad;
  std::vector<std::uint8_t> usable(static_cast<std::size_t>(H * W), 1), filled(usable.size(), 7);
  std::vector<std::uint8_t> image(static_cast<std::size_t>(H * WE), 100);
  for (int r = 0; r < H; ++r)
    for (int c = 0; c < W; ++c) image[static_cast<std::size_t>(r * WE + c)] = static_cast<std::uint8_t>(100 + c);
  auto at = [&](int r, int c) -> std::uint8_t& { return image[static_cast<std::size_t>(r * WE + c)]; };
  auto hole = [&](int r, int c) {
    usable[static_cast<std::size_t>(r * W + c)] = 0;
    at(r, c) = 255;
  };
  hole(2, 3);  // alone in the plate
  for (int r = 1; r < H; ++r) hole(r, 6);  // columns 6-7 rows 1-5: a region without returns
  for (int r = 1; r < H; ++r) hole(r, 7);
  hole(3, 0);  // next to the seam: its left neighbours are column 7's, holes too
  hole(0, 1);  // in the first row: never filled (no row above), but its entry is written
  for (int r = 0; r < H; ++r)
    for (int c = 0; c < pad; ++c) at(r, W + c) = at(r, c);
  // Without the seam, column 0 has no left neighbour: nothing there is filled.
  const int n = detection::detail::fill_isolated_holes(H, W, false, pad, 6, usable.data(), filled.data(), image.data(),
                                                       static_cast<std::size_t>(WE));
  EXPECT_EQ(n, 1);
  EXPECT_EQ(at(2, 3), 103);  // the median of 102, 103, 104 (above and below), 102, 104
  EXPECT_EQ(filled[static_cast<std::size_t>(2 * W + 3)], 1);
  EXPECT_EQ(filled[static_cast<std::size_t>(1)], 0);  // every other pixel without a return is written 0
  EXPECT_EQ(filled[static_cast<std::size_t>(W)], 7);  // a usable pixel's entry is not written (no clearing per frame)
  for (int r = 1; r < H; ++r) {
    EXPECT_EQ(at(r, 6), 255) << r;
    EXPECT_EQ(filled[static_cast<std::size_t>(r * W + 6)], 0) << r;
  }
  EXPECT_EQ(at(3, 0), 255);
  // With the seam, (3, 0) has 5 returning neighbours (column 7 has none): filled at 5, not at 6, and the
  // pad column repeats it. At 5 the region's top corners (5 returning neighbours) are filled too; the
  // lone hole again; nothing inside the region (at most 3).
  EXPECT_EQ(detection::detail::fill_isolated_holes(H, W, true, pad, 6, usable.data(), filled.data(), image.data(),
                                                   static_cast<std::size_t>(WE)),
            1);
  EXPECT_EQ(at(3, 0), 255);
  const int m = detection::detail::fill_isolated_holes(H, W, true, pad, 5, usable.data(), filled.data(), image.data(),
                                                       static_cast<std::size_t>(WE));
  EXPECT_EQ(m, 4);
  for (const auto& [r, c] : {std::pair{2, 3}, std::pair{3, 0}, std::pair{1, 6}, std::pair{1, 7}})
    EXPECT_EQ(filled[static_cast<std::size_t>(r * W + c)], 1) << r << ", " << c;
  EXPECT_NE(at(3, 0), 255);
  EXPECT_EQ(at(3, W), at(3, 0));
  EXPECT_EQ(at(2, 6), 255);
}

// REQ: DET-014
// On the sensor model calibrated on the real OS0 recordings (1.6 % isolated missing returns, σ(range,
// incidence), mixed pixels) the detector keeps DET-002's rate and the 2 cm accuracy. Without the fill the
// same views gave 7 of 30, with it 30 of 30 (measured).
TEST(DetectorQuality, CalibratedSensorModelKeepsTheRateAndTheAccuracy) {
  const auto& o = single().opening("m1");
  const Eigen::Vector3d truth = o.rim_center_seen_from("c1");
  std::mt19937_64 rng(20261217);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  detection::DetectorConfig no_fill;
  no_fill.fill_missing_returns = 9;
  int found = 0, found_without_fill = 0, filled_frames = 0;
  const int frames = 30;
  for (int i = 0; i < frames; ++i) {
    const Eigen::Isometry3d pose = random_view(rng, U);
    sim::SensorConfig sc;
    sc.model = sim::SensorModel::calibrated;
    sc.seed = 300 + static_cast<std::uint64_t>(i);
    const auto f = single().frame(real1024(), pose, sc);
    const auto r = run(f);
    filled_frames += r.filled_pixels > 0 ? 1 : 0;
    for (const auto& d : r.detections)
      if ((d.position_m - truth).norm() < 0.02) {
        ++found;
        break;
      }
    for (const auto& d : run(f, no_fill).detections)
      if ((d.position_m - truth).norm() < 0.02) {
        ++found_without_fill;
        break;
      }
  }
  std::printf("calibrated model: %d of %d within 2 cm, %d without the fill\n", found, frames, found_without_fill);
  EXPECT_EQ(filled_frames, frames);
  EXPECT_GE(found, 27);
  EXPECT_LT(found_without_fill, found);
}

// REQ: DET-014
// Mixed pixels along a horizontal edge (calibrated model, the manhole 30° above the line of sight, the
// sensor aimed at it, 2.5 and 3 m): every bracket of such a side spans the same two beam rows, and the
// side is the middle of that gap. A plate pixel whose footprint crosses the edge returns part-way to the
// surface behind; taken for a ray through the opening, its brackets tipped the side's median by half a
// gap outward, and the long side measured 0.89-0.94 m for 0.8 (the size gate ends at 0.9): the viewing-
// angle study lost 10 of 20 frames there at 2.5 m and 5 of 20 at 3 m. Such a return, less than half as deep
// behind the plate as its deepest neighbour, now makes no bracket: the side is where the uniform model
// puts it (0.863 m, one beam gap's quantisation). Measured: 13 of 20 found before (the found ones up to
// 0.899 m), 20 of 20 now, up to 0.865 m.
TEST(DetectorQuality, MixedPixelsDoNotWidenTheOpening) {
  const auto& o = single().opening("m1");
  const Eigen::Vector3d truth = o.rim_center_seen_from("c1");
  int found = 0, frames = 0;
  double longest = 0.0;
  for (const double distance : {2.5, 3.0}) {
    const Eigen::Vector3d c = truth;
    const double el = 30.0 * std::numbers::pi / 180.0;
    const Eigen::Vector3d toward = o.from_compartment == "c1" ? -o.normal : o.normal;
    const Eigen::Vector3d p = c + distance * (std::cos(el) * toward + std::sin(el) * o.height_axis);
    const Eigen::Isometry3d pose = geometry::looking_at(p, c, geometry::LookPitch::toward_target);
    for (int k = 0; k < 10; ++k, ++frames) {
      sim::SensorConfig sc;
      sc.model = sim::SensorModel::calibrated;
      sc.seed = 700 + static_cast<std::uint64_t>(frames);
      const auto r = run(single().frame(real1024(), pose, sc));
      for (const auto& d : r.detections)
        if ((d.position_m - truth).norm() < 0.03) {
          ++found;
          longest = std::max(longest, std::max(d.width_m, d.height_m));
          break;
        }
    }
  }
  std::printf("mixed pixels at 30 deg: %d of %d found, long side up to %.3f m\n", found, frames, longest);
  EXPECT_EQ(found, frames);
  EXPECT_LT(longest, 0.88);
}

// At 1 m, 30° to the side and 20° above (calibrated sensor model), an edge of the compartment behind,
// seen through the opening, joins the rim's contour: the closest returns of its windows lie metres
// behind the plate. The rim's extent is a robust one (the 90th percentile of the distances from the
// median point), so those few points no longer make the contour `extent_mismatch` (before: 15 of 20
// found, the largest distance 4.5-5.4 m), and RANSAC leaves them out of the plate.
// REQ: DET-014
TEST(DetectorQuality, AnEdgeSeenThroughTheOpeningDoesNotHideTheRim) {
  const auto& o = single().opening("m1");
  const Eigen::Vector3d c = o.rim_center_seen_from("c1");
  const double az = -30.0 * std::numbers::pi / 180.0, el = 20.0 * std::numbers::pi / 180.0;
  const Eigen::Vector3d dir =
      std::cos(el) * (std::cos(az) * -o.normal + std::sin(az) * o.width_axis) + std::sin(el) * o.height_axis;
  const Eigen::Isometry3d pose = geometry::looking_at(c + 1.0 * dir, c, geometry::LookPitch::toward_target);
  int found = 0, extent_rejected = 0;
  for (int k = 1; k <= 20; ++k) {
    sim::SensorConfig sc;
    sc.model = sim::SensorModel::calibrated;
    sc.seed = 1000 + static_cast<std::uint64_t>(k);
    const auto r = run(single().frame(real1024(), pose, sc));
    bool hit = false;
    for (const auto& d : r.detections) hit = hit || (d.position_m - c).norm() < 0.03;
    found += hit ? 1 : 0;
    for (const auto& cand : r.candidates) extent_rejected += cand.reason == detection::Reason::extent_mismatch && cand.contour_pixels > 300;
  }
  std::printf("1 m, -30 deg, 20 deg: %d of 20 found, %d large contours rejected by their extent\n", found, extent_rejected);
  EXPECT_GE(found, 19);
  EXPECT_EQ(extent_rejected, 0);
}
