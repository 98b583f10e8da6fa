// SPDX-License-Identifier: GPL-3.0-or-later
// The overlay PNG's encoder failures are errors with and without the legend, never an empty PNG as success.
#include <manhole/overlay/overlay.hpp>

#include <gtest/gtest.h>

#include <string>

namespace det = manhole::overlay;  // (re-exports the detection types it draws)

namespace {

/// A 1-row frame `cols` wide, every pixel a 2 m return.
manhole::sensor::Frame wide_frame(int cols) {
  manhole::sensor::Frame f;
  f.rows = 1;
  f.cols = cols;
  f.range_m.assign(f.size(), 2.0f);
  f.valid.assign(f.size(), 1);
  f.xyz.assign(f.size(), Eigen::Vector3f(2.0f, 0.0f, 0.0f));
  return f;
}

}  // namespace

// 62 501 columns x 16 = 1 000 016 pixels: wider than libpng writes (1 000 000), so the encoder fails.
TEST(Overlay, EncoderFailureIsAnErrorWithAndWithoutLegend) {
  const auto f = wide_frame(62501);
  const det::DetectionResult none;
  for (const bool legend : {false, true}) {
    det::OverlayOptions o;
    o.row_scale = 1;
    o.col_scale = 16;
    o.legend = legend;
    const auto png = det::encode_overlay_png(f, none, det::DetectorConfig{}, o);
    EXPECT_FALSE(png.ok()) << "legend " << legend;
    EXPECT_EQ(png.status, det::Status::io_error) << "legend " << legend;
    EXPECT_TRUE(png.value.empty());
    EXPECT_NE(png.message.find("1000016 x "), std::string::npos) << png.message;
    EXPECT_EQ(png.message.find('\n'), std::string::npos) << png.message;
  }
  // The same frame at col_scale 1 encodes.
  det::OverlayOptions fits;
  fits.row_scale = 1;
  fits.legend = false;
  const auto ok = det::encode_overlay_png(f, none, det::DetectorConfig{}, fits);
  ASSERT_TRUE(ok.ok()) << ok.message;
  EXPECT_EQ(ok.value.substr(1, 3), "PNG");
}
