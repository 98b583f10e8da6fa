// SPDX-License-Identifier: GPL-3.0-or-later
// The detector on real frames without a manhole: every frame of the Ouster sample recordings (a hall,
// a street with cars and windows, three OS1-128 frames, an OS1-32, an OS1-64 of firmware 2.0) and PCL's
// organized 640 x 480 depth frame. Each must come back with a status of ok and no detection.
#include <manhole/detection/detector.hpp>
#include <manhole/io/ouster_pcap.hpp>
#include <manhole/io/pcd.hpp>
#include <manhole/sensor/ouster.hpp>
#include <manhole/sim_testing/sim_frames.hpp>  // shared_dir()

#include <gtest/gtest.h>

#include <string>

namespace manhole::detection {
namespace {

std::string shared() { return sim_testing::shared_dir(); }

class RealOusterFrames : public ::testing::TestWithParam<const char*> {};

// REQ: DET-006
TEST_P(RealOusterFrames, NoManholeIsFound) {
  const std::string base = shared() + "/data/ouster-samples/" + GetParam();
  auto meta = sensor::load_ouster_metadata(base + ".json");
  ASSERT_TRUE(meta) << meta.message;
  io::PcapStats stats;
  auto scans = io::read_ouster_pcap(base + ".pcap", meta.value(), {}, &stats);
  ASSERT_TRUE(scans) << scans.message;
  ASSERT_FALSE(scans.value().empty());
  auto detector = Detector::create();
  ASSERT_TRUE(detector) << detector.message;
  for (const auto& s : scans.value()) {
    EXPECT_TRUE(s.complete) << GetParam() << " frame " << s.index;
    auto r = detector.value().detect(s.frame);
    ASSERT_TRUE(r) << r.message;
    EXPECT_TRUE(r.value().wrapped);  // a 360° sensor: the seam is handled
    EXPECT_EQ(r.value().detections.size(), 0u) << GetParam() << " frame " << s.index << ": "
                                              << (r.value().detections.empty() ? "" : r.value().candidates[static_cast<std::size_t>(r.value().detections[0].candidate_index)].detail);
  }
}

INSTANTIATE_TEST_SUITE_P(Samples, RealOusterFrames,
                         ::testing::Values("os0-32-hall-1024x10", "os0-128-street-1024x10", "os1-128-with-imu-1024x10",
                                           "os1-32-legacy-1024x10", "os1-64-fw20-1024x10"),
                         [](const auto& param_info) {
                           std::string n = param_info.param;
                           for (auto& ch : n)
                             if (ch == '-') ch = '_';
                           return n;
                         });

// PCL's organized depth frame (no sensor model: range = |xyz|), a table with a mug: nothing to find.
// REQ: DET-006
TEST(RealDepthFrame, NoManholeOnPclsTableScene) {
  auto c = io::load_pcd(shared() + "/data/pcl-samples/table-scene-mug-640x480.pcd");
  ASSERT_TRUE(c) << c.message;
  const auto& f = c.value().frame;
  auto frame = sensor::frame_from_organized_points(f.rows, f.cols, f.xyz);
  ASSERT_TRUE(frame) << frame.message;
  auto r = detect(frame.value());
  ASSERT_TRUE(r) << r.message;
  EXPECT_FALSE(r.value().wrapped);
  EXPECT_EQ(r.value().detections.size(), 0u);
  EXPECT_GT(r.value().valid_pixels, 100000);
}

}  // namespace
}  // namespace manhole::detection
