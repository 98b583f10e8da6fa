// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/overlay/overlay.hpp>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <exception>
#include <vector>

namespace manhole::overlay {

std::string OverlayOptions::validate() const {
  if (row_scale < 1 || row_scale > 16) return "row_scale: must be in [1, 16] (" + std::to_string(row_scale) + ")";
  if (col_scale < 1 || col_scale > 16) return "col_scale: must be in [1, 16] (" + std::to_string(col_scale) + ")";
  return {};
}

std::array<std::uint8_t, 3> reason_colour(Reason reason) noexcept {
  switch (reason) {
    case Reason::accepted: return {0, 230, 0};
    case Reason::duplicate: return {0, 200, 200};
    case Reason::size_mismatch: return {255, 150, 0};
    case Reason::not_open_behind: return {230, 0, 230};
    case Reason::not_planar: return {230, 30, 30};
    case Reason::extent_mismatch: return {170, 170, 0};
    case Reason::too_few_points: return {60, 90, 255};
    case Reason::degenerate: return {140, 70, 200};
    case Reason::too_thick: return {255, 220, 120};
    case Reason::not_on_plate: return {255, 90, 160};
  }
  return {255, 255, 255};
}

namespace {

/// PNG bytes of the picture, or io_error: both imencode's `false` (ignored before without a legend) and
/// its exceptions (OpenCV 4.6 asserts instead, e.g. for a picture wider than libpng's 1 000 000 pixels)
/// are a failure naming the picture's size, never an empty PNG reported as success.
Result<std::string> encode_png(const cv::Mat& picture) {
  using R = Result<std::string>;
  const std::string what = "overlay: the PNG encoder failed for a " + std::to_string(picture.cols) + " x " +
                           std::to_string(picture.rows) + " picture";
  std::vector<std::uint8_t> png;
  try {
    if (!cv::imencode(".png", picture, png) || png.empty()) return R::failure(Status::io_error, what);
  } catch (const std::exception& e) {
    std::string detail = e.what();
    std::replace(detail.begin(), detail.end(), '\n', ' ');  // OpenCV's messages end in a newline: one line
    while (!detail.empty() && detail.back() == ' ') detail.pop_back();
    return R::failure(Status::io_error, what + ": " + detail);
  }
  return R::success(std::string(png.begin(), png.end()));
}

}  // namespace

Result<std::string> encode_overlay_png(const sensor::Frame& f, const DetectionResult& result,
                                       const DetectorConfig& config, const OverlayOptions& o) {
  using R = Result<std::string>;
  if (auto why = o.validate(); !why.empty()) return R::failure(Status::invalid_config, why);
  if (f.rows <= 0 || f.cols <= 0 || f.range_m.size() != f.size() || f.valid.size() != f.size())
    return R::failure(Status::invalid_frame, "overlay: the frame's sizes disagree");
  if (!config.occlusion_mask.empty() && config.occlusion_mask.size() != f.size())
    return R::failure(Status::size_mismatch, "overlay: the occlusion mask has another size than the frame");
  try {
    const int H = f.rows, W = f.cols;
    cv::Mat grey(H, W, CV_8UC3);
    for (int r = 0; r < H; ++r) {
      auto* row = grey.ptr<cv::Vec3b>(r);
      for (int c = 0; c < W; ++c) {
        const std::size_t i = f.index(r, c);
        if (!config.occlusion_mask.empty() && config.occlusion_mask[i]) {
          row[c] = cv::Vec3b(40, 0, 90);  // BGR: the robot's own frame, dark red
          continue;
        }
        const std::uint8_t v = f.valid[i] ? detection::range_to_u8(f.range_m[i], config.image_min_range_m, config.image_max_range_m)
                                          : std::uint8_t{255};
        const auto g = static_cast<std::uint8_t>(f.valid[i] ? 255 - v : 0);  // near = bright, none = black
        row[c] = cv::Vec3b(g, g, g);
      }
    }
    cv::Mat big;
    cv::resize(grey, big, cv::Size(W * o.col_scale, H * o.row_scale), 0, 0, cv::INTER_NEAREST);
    auto paint = [&](std::uint32_t pix, const cv::Vec3b& bgr) {
      const int r = static_cast<int>(pix / static_cast<std::uint32_t>(W));
      const int c = static_cast<int>(pix % static_cast<std::uint32_t>(W));
      cv::rectangle(big, cv::Point(c * o.col_scale, r * o.row_scale),
                    cv::Point((c + 1) * o.col_scale - 1, (r + 1) * o.row_scale - 1), cv::Scalar(bgr[0], bgr[1], bgr[2]),
                    cv::FILLED);
    };
    // Rejected first, accepted on top.
    for (int pass = 0; pass < 2; ++pass) {
      for (const auto& cand : result.candidates) {
        if ((pass == 1) != cand.accepted()) continue;
        const auto rgb = reason_colour(cand.reason);
        const cv::Vec3b bgr(rgb[2], rgb[1], rgb[0]);
        if (!cand.pixels.empty()) {
          for (auto p : cand.pixels)
            if (p < f.size()) paint(p, bgr);
        }
        if (cand.accepted() || cand.pixels.empty()) {
          // The pixel bounds (both pieces when the rim crosses the seam).
          const int y0 = cand.row_min * o.row_scale - 2, y1 = (cand.row_max + 1) * o.row_scale + 1;
          for (int shift : {0, -W}) {
            const int x0 = (cand.col_min + shift) * o.col_scale - 2, x1 = (cand.col_max + 1 + shift) * o.col_scale + 1;
            if (x1 < 0 || x0 >= W * o.col_scale) continue;
            cv::rectangle(big, cv::Point(x0, y0), cv::Point(x1, y1), cv::Scalar(bgr[0], bgr[1], bgr[2]),
                          cand.accepted() ? 2 : 1);
          }
        }
      }
    }
    if (!o.legend) return encode_png(big);
    // The legend wraps onto as many 22-pixel lines as the image width needs (at least 480 px wide).
    const std::array<Reason, 10> reasons{Reason::accepted,        Reason::duplicate,       Reason::size_mismatch,
                                         Reason::not_open_behind, Reason::not_planar,      Reason::extent_mismatch,
                                         Reason::too_few_points,  Reason::degenerate,      Reason::too_thick,
                                         Reason::not_on_plate};
    const int width = std::max(big.cols, 480);
    std::vector<cv::Point> at;
    int x = 6, line = 0;
    for (Reason r : reasons) {
      int base = 0;
      const int w = 22 + cv::getTextSize(std::string(to_string(r)), cv::FONT_HERSHEY_PLAIN, 0.9, 1, &base).width;
      if (x + w > width && x > 6) {
        x = 6;
        ++line;
      }
      at.emplace_back(x, line);
      x += w;
    }
    const int strip = 22 * (line + 1);
    cv::Mat canvas(big.rows + strip, width, CV_8UC3, cv::Scalar(30, 30, 30));
    big.copyTo(canvas(cv::Rect(0, 0, big.cols, big.rows)));
    for (std::size_t k = 0; k < reasons.size(); ++k) {
      const auto rgb = reason_colour(reasons[k]);
      const cv::Scalar bgr(rgb[2], rgb[1], rgb[0]);
      const int y = big.rows + 22 * at[k].y;
      cv::rectangle(canvas, cv::Point(at[k].x, y + 6), cv::Point(at[k].x + 10, y + 16), bgr, cv::FILLED);
      cv::putText(canvas, std::string(to_string(reasons[k])), cv::Point(at[k].x + 14, y + 16), cv::FONT_HERSHEY_PLAIN, 0.9,
                  cv::Scalar(230, 230, 230), 1);
    }
    return encode_png(canvas);
  } catch (const std::exception& e) {
    return R::failure(Status::io_error, std::string("overlay: ") + e.what());
  }
}

}  // namespace manhole::overlay
