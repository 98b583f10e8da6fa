// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/io/range_png.hpp>

#include "detail.hpp"
#include "frame_support.hpp"
#include "png_check.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>

namespace manhole::io {
namespace {


std::uint16_t to_mm(float r) {
  if (!(std::isfinite(r) && r > 0.0f)) return 0;
  const double mm = std::round(static_cast<double>(r) * 1000.0);
  return static_cast<std::uint16_t>(std::clamp(mm, 1.0, 65535.0));
}

Result<std::string> encode_png(const cv::Mat& image, const char* what) {
  std::vector<unsigned char> buf;
  // Fixed settings, so that the same image always gives the same bytes.
  if (!cv::imencode(".png", image, buf, {cv::IMWRITE_PNG_COMPRESSION, 6, cv::IMWRITE_PNG_STRATEGY, cv::IMWRITE_PNG_STRATEGY_DEFAULT})) {
    return fail<std::string>(Status::io_error, std::string(what) + ": the PNG encoder failed");
  }
  return succeed(std::string(buf.begin(), buf.end()));
}

Result<std::string> encode_mm(int rows, int cols, const auto& mm_of) {
  cv::Mat image(rows, cols, CV_16UC1);
  for (int r = 0; r < rows; ++r) {
    auto* row = image.ptr<std::uint16_t>(r);
    for (int c = 0; c < cols; ++c) {
      row[c] = mm_of(static_cast<std::size_t>(r) * static_cast<std::size_t>(cols) + static_cast<std::size_t>(c));
    }
  }
  return encode_png(image, "range png");
}

Result<RangeImage> parse(std::string_view bytes) {
  auto header = detail::png_header(bytes, "range png");
  if (!header) return detail::forward_failure<RangeImage>(header);
  const std::uint32_t width = header->width;
  const std::uint32_t height = header->height;
  const std::string dims = std::to_string(width) + " x " + std::to_string(height);
  if (header->depth != 16 || header->colour != 0) {
    return fail<RangeImage>(Status::unsupported, "range png: the image is " + std::to_string(header->depth) + "-bit " +
                                                     detail::png_colour_name(header->colour) +
                                                     "; a range PNG is 16-bit greyscale [mm]");
  }
  if (auto fits = detail::png_chunks_fit(bytes, header.value(), "range png"); !fits) {
    return detail::forward_failure<RangeImage>(fits);
  }
  const std::uint64_t pixels = std::uint64_t{width} * height;
  const cv::Mat encoded(1, static_cast<int>(bytes.size()), CV_8UC1, const_cast<char*>(bytes.data()));
  const cv::Mat image = cv::imdecode(encoded, cv::IMREAD_UNCHANGED);
  if (image.empty()) {
    return fail<RangeImage>(Status::parse_error, "range png: the PNG decoder rejected the data (corrupt or truncated)");
  }
  if (image.type() != CV_16UC1 || image.rows != static_cast<int>(height) || image.cols != static_cast<int>(width)) {
    return fail<RangeImage>(Status::unsupported, "range png: decoded to " + std::to_string(image.channels()) +
                                                     " channel(s) of depth code " + std::to_string(image.depth()) +
                                                     ", not one 16-bit channel of " + dims);
  }
  RangeImage out;
  out.rows = image.rows;
  out.cols = image.cols;
  out.range_m.resize(static_cast<std::size_t>(pixels));
  for (int r = 0; r < image.rows; ++r) {
    const auto* row = image.ptr<std::uint16_t>(r);
    for (int c = 0; c < image.cols; ++c) {
      out.range_m[static_cast<std::size_t>(r) * width + static_cast<std::size_t>(c)] =
          static_cast<float>(static_cast<double>(row[c]) / 1000.0);
    }
  }
  return succeed(std::move(out));
}

}  // namespace

std::string RangeColourMap::validate() const {
  if (!std::isfinite(near_m) || near_m < 0.0) return "near_m must be finite and >= 0, is " + std::to_string(near_m);
  if (!std::isfinite(far_m) || !(far_m > near_m)) {
    return "far_m must be finite and > near_m (" + std::to_string(near_m) + "), is " + std::to_string(far_m);
  }
  return {};
}

Result<std::string> encode_range_png(const sensor::Frame& frame) {
  return detail::guarded<std::string>(
      "range png",
      [&]() -> Result<std::string> {
        if (auto why = detail::check_frame_arrays(frame); !why.empty()) {
          return fail<std::string>(Status::invalid_argument, "range png: " + why);
        }
        return encode_mm(frame.rows, frame.cols,
                         [&](std::size_t i) { return frame.valid[i] != 0 ? to_mm(frame.range_m[i]) : std::uint16_t{0}; });
      },
      Status::io_error);
}

Result<std::string> encode_range_png(const RangeImage& image) {
  return detail::guarded<std::string>(
      "range png",
      [&]() -> Result<std::string> {
        if (image.rows <= 0 || image.cols <= 0 ||
            image.range_m.size() != static_cast<std::size_t>(image.rows) * static_cast<std::size_t>(image.cols)) {
          return fail<std::string>(Status::invalid_argument,
                                   "range png: " + std::to_string(image.range_m.size()) + " ranges for " +
                                       std::to_string(image.rows) + " x " + std::to_string(image.cols) + " pixels");
        }
        return encode_mm(image.rows, image.cols, [&](std::size_t i) { return to_mm(image.range_m[i]); });
      },
      Status::io_error);
}

Result<RangeImage> parse_range_png(std::string_view bytes) {
  return detail::guarded<RangeImage>("range png", [&]() { return parse(bytes); });
}

Result<RangeImage> load_range_png(const std::string& path) {
  auto bytes = sensor::read_file(path);
  if (!bytes) return detail::file_failure<RangeImage>(bytes);
  auto r = parse_range_png(bytes.value());
  if (!r) r.message = path + ": " + r.message;
  return r;
}

Result<std::size_t> save_range_png(const std::string& path, const sensor::Frame& frame) {
  auto bytes = encode_range_png(frame);
  if (!bytes) return detail::forward_failure<std::size_t>(bytes, path + ": ");
  return detail::write_file(path, bytes.value());
}

Result<std::string> encode_range_colour_png(const sensor::Frame& frame, const RangeColourMap& map) {
  return detail::guarded<std::string>(
      "range colour png",
      [&]() -> Result<std::string> {
        if (auto why = map.validate(); !why.empty()) {
          return fail<std::string>(Status::invalid_argument, "range colour png: " + why);
        }
        if (auto why = detail::check_frame_arrays(frame); !why.empty()) {
          return fail<std::string>(Status::invalid_argument, "range colour png: " + why);
        }
        cv::Mat index(frame.rows, frame.cols, CV_8UC1);
        cv::Mat no_return(frame.rows, frame.cols, CV_8UC1);
        const double span = map.far_m - map.near_m;
        for (int r = 0; r < frame.rows; ++r) {
          auto* idx = index.ptr<std::uint8_t>(r);
          auto* none = no_return.ptr<std::uint8_t>(r);
          for (int c = 0; c < frame.cols; ++c) {
            const std::size_t i = frame.index(r, c);
            const float range = frame.range_m[i];
            const bool hit = frame.valid[i] != 0 && std::isfinite(range) && range > 0.0f;
            const double t = hit ? std::clamp((static_cast<double>(range) - map.near_m) / span, 0.0, 1.0) : 0.0;
            idx[c] = static_cast<std::uint8_t>(std::lround(255.0 * t));
            none[c] = hit ? 0 : 255;
          }
        }
        cv::Mat bgr;
        cv::applyColorMap(index, bgr, cv::COLORMAP_TURBO);
        bgr.setTo(cv::Scalar(0, 0, 0), no_return);
        return encode_png(bgr, "range colour png");
      },
      Status::io_error);
}

Result<std::size_t> save_range_colour_png(const std::string& path, const sensor::Frame& frame, const RangeColourMap& map) {
  auto bytes = encode_range_colour_png(frame, map);
  if (!bytes) return detail::forward_failure<std::size_t>(bytes, path + ": ");
  return detail::write_file(path, bytes.value());
}

}  // namespace manhole::io
