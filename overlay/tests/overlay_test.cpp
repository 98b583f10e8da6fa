// SPDX-License-Identifier: GPL-3.0-or-later
// The overlay PNG's checks: the encoder's failures are errors with and without the legend (never an empty
// PNG as success), and bad options, frames and masks are a status each, never a picture.
#include <manhole/overlay/overlay.hpp>

#include <gtest/gtest.h>

#include <string>
#include <tuple>

namespace det = manhole::overlay;  // (re-exports the detection types it draws)

namespace {

/// A `rows` x `cols` frame, every pixel a 2 m return.
manhole::sensor::Frame small_frame(int rows, int cols) {
  manhole::sensor::Frame f;
  f.rows = rows;
  f.cols = cols;
  f.range_m.assign(f.size(), 2.0f);
  f.valid.assign(f.size(), 1);
  f.xyz.assign(f.size(), Eigen::Vector3f(2.0f, 0.0f, 0.0f));
  return f;
}

}  // namespace

// 62 501 columns x 16 = 1 000 016 pixels: wider than libpng writes (1 000 000), so the encoder fails.
TEST(Overlay, EncoderFailureIsAnErrorWithAndWithoutLegend) {
  const auto f = small_frame(1, 62501);
  const det::DetectionResult none;
  for (const bool legend : {false, true}) {
    det::OverlayOptions o;
    o.row_scale = 1;
    o.col_scale = 16;
    o.legend = legend;
    const auto png = det::encode_overlay_png(f, none, det::DetectorConfig{}, o);
    EXPECT_FALSE(png.ok()) << "legend " << legend;
    EXPECT_EQ(png.status, det::Status::io_error) << "legend " << legend;
    EXPECT_NE(png.message.find("1000016 x "), std::string::npos) << png.message;
    EXPECT_EQ(png.message.find('\n'), std::string::npos) << png.message;
  }
  // The same frame at col_scale 1 encodes.
  det::OverlayOptions fits;
  fits.row_scale = 1;
  fits.legend = false;
  const auto ok = det::encode_overlay_png(f, none, det::DetectorConfig{}, fits);
  ASSERT_TRUE(ok.ok()) << ok.message;
  EXPECT_EQ(ok.value().substr(1, 3), "PNG");
}

// REQ: DET-009
TEST(Overlay, RefusesBadOptionsFramesAndMasks) {
  const auto f = small_frame(4, 8);
  const det::DetectionResult none;
  for (const auto& [rows, cols, member] : {std::tuple{0, 1, "row_scale"}, std::tuple{17, 1, "row_scale"},
                                           std::tuple{4, 0, "col_scale"}, std::tuple{4, 17, "col_scale"}}) {
    det::OverlayOptions o;
    o.row_scale = rows;
    o.col_scale = cols;
    EXPECT_NE(o.validate().find(member), std::string::npos) << o.validate();
    const auto png = det::encode_overlay_png(f, none, det::DetectorConfig{}, o);
    EXPECT_EQ(png.status, det::Status::invalid_config);
    EXPECT_NE(png.message.find(member), std::string::npos) << png.message;
  }
  auto empty = det::encode_overlay_png(small_frame(0, 8), none, det::DetectorConfig{});
  EXPECT_EQ(empty.status, det::Status::invalid_frame);
  EXPECT_NE(empty.message.find("sizes disagree"), std::string::npos) << empty.message;
  auto short_ranges = f;
  short_ranges.range_m.pop_back();
  EXPECT_EQ(det::encode_overlay_png(short_ranges, none, det::DetectorConfig{}).status, det::Status::invalid_frame);
  auto short_valid = f;
  short_valid.valid.resize(3);
  EXPECT_EQ(det::encode_overlay_png(short_valid, none, det::DetectorConfig{}).status, det::Status::invalid_frame);
  det::DetectorConfig masked;
  masked.occlusion_mask.assign(f.size() + 1, 0);
  auto mask = det::encode_overlay_png(f, none, masked);
  EXPECT_EQ(mask.status, det::Status::size_mismatch);
  EXPECT_NE(mask.message.find("occlusion mask"), std::string::npos) << mask.message;
  // A mask of the frame's size is drawn.
  masked.occlusion_mask.assign(f.size(), 0);
  masked.occlusion_mask[3] = 1;
  auto ok = det::encode_overlay_png(f, none, masked);
  ASSERT_TRUE(ok.ok()) << ok.message;
  EXPECT_EQ(ok.value().substr(1, 3), "PNG");
}
