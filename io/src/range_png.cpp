// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/io/range_png.hpp>

#include "detail.hpp"
#include "frame_support.hpp"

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

using detail::fail;
using detail::succeed;

constexpr std::array<unsigned char, 8> kSignature{0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
constexpr std::uint64_t kMaxDeflateRatio = 1032;  // zlib's documented limit for deflate.

std::uint32_t load_be32(const unsigned char* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) | std::uint32_t{p[3]};
}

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

const char* colour_name(unsigned type) {
  switch (type) {
    case 0: return "greyscale";
    case 2: return "RGB";
    case 3: return "palette";
    case 4: return "greyscale + alpha";
    case 6: return "RGBA";
    default: return "unknown colour type";
  }
}

Result<RangeImage> parse(std::string_view bytes) {
  const auto* p = detail::bytes_of(bytes);
  if (bytes.size() < kSignature.size() || !std::equal(kSignature.begin(), kSignature.end(), p)) {
    return fail<RangeImage>(Status::parse_error, "range png: not a PNG file (no PNG signature)");
  }
  // Signature, IHDR length, "IHDR", 13 bytes of header, CRC.
  if (bytes.size() < 8 + 8 + 13 + 4) return fail<RangeImage>(Status::truncated, "range png: the file ends inside IHDR");
  if (load_be32(p + 8) != 13 || std::memcmp(p + 12, "IHDR", 4) != 0) {
    return fail<RangeImage>(Status::parse_error, "range png: the first chunk is not a 13-byte IHDR");
  }
  const std::uint32_t width = load_be32(p + 16);
  const std::uint32_t height = load_be32(p + 20);
  const unsigned depth = p[24];
  const unsigned colour = p[25];
  const std::string dims = std::to_string(width) + " x " + std::to_string(height);
  if (width == 0 || height == 0 || width > 0x7fffffffu || height > 0x7fffffffu) {
    return fail<RangeImage>(Status::invalid_field, "range png: size " + dims + " (PNG allows 1 .. 2^31 - 1)");
  }
  if (depth != 16 || colour != 0) {
    return fail<RangeImage>(Status::unsupported, "range png: the image is " + std::to_string(depth) + "-bit " +
                                                     colour_name(colour) + "; a range PNG is 16-bit greyscale [mm]");
  }
  const std::uint64_t pixels = std::uint64_t{width} * height;
  if (pixels > max_points) {
    return fail<RangeImage>(Status::too_large, "range png: " + dims + " pixels, more than the limit " +
                                                   std::to_string(max_points));
  }
  // Walk the chunks before the decoder does: it allocates each chunk at its declared length, so a
  // length beyond the file would be an allocation the file cannot back (fuzzing found 1.9 GB).
  std::uint64_t idat_bytes = 0;
  bool seen_iend = false;
  for (std::size_t pos = 8; pos < bytes.size() && !seen_iend;) {
    if (bytes.size() - pos < 12) {
      return fail<RangeImage>(Status::truncated, "range png: the file ends inside the chunk at byte " + std::to_string(pos));
    }
    const std::uint32_t length = load_be32(p + pos);
    const std::string type = detail::quote(bytes.substr(pos + 4, 4));
    if (length > 0x7fffffffu) {
      return fail<RangeImage>(Status::invalid_field, "range png: chunk " + type + " at byte " + std::to_string(pos) +
                                                         " declares " + std::to_string(length) +
                                                         " bytes (PNG allows at most 2^31 - 1)");
    }
    if (length > bytes.size() - pos - 12) {
      return fail<RangeImage>(Status::truncated, "range png: chunk " + type + " at byte " + std::to_string(pos) +
                                                     " declares " + std::to_string(length) + " bytes, " +
                                                     std::to_string(bytes.size() - pos - 12) + " follow");
    }
    if (std::memcmp(p + pos + 4, "IDAT", 4) == 0) idat_bytes += length;
    if (std::memcmp(p + pos + 4, "IEND", 4) == 0) seen_iend = true;
    pos += std::size_t{length} + 12;
  }
  if (!seen_iend) return fail<RangeImage>(Status::truncated, "range png: no IEND chunk (the file is cut off)");
  if (idat_bytes == 0) return fail<RangeImage>(Status::parse_error, "range png: no image data (IDAT)");
  // One filter byte per row plus two bytes per pixel must come out of the compressed image data.
  const std::uint64_t raw = std::uint64_t{height} * (1 + 2 * std::uint64_t{width});
  if (raw > kMaxDeflateRatio * idat_bytes) {
    return fail<RangeImage>(Status::too_large, "range png: " + dims + " pixels (" + std::to_string(raw) +
                                                   " bytes) cannot come from " + std::to_string(idat_bytes) +
                                                   " bytes of compressed image data");
  }
  if (bytes.size() > static_cast<std::size_t>(std::numeric_limits<int>::max())) {
    return fail<RangeImage>(Status::too_large, "range png: a file of " + std::to_string(bytes.size()) + " bytes");
  }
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
  auto bytes = detail::read_file(path);
  if (!bytes) return detail::forward_failure<RangeImage>(bytes);
  auto r = parse_range_png(bytes.value);
  if (!r) r.message = path + ": " + r.message;
  return r;
}

Result<std::size_t> save_range_png(const std::string& path, const sensor::Frame& frame) {
  auto bytes = encode_range_png(frame);
  if (!bytes) return detail::forward_failure<std::size_t>(bytes, path + ": ");
  return detail::write_file(path, bytes.value);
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
  return detail::write_file(path, bytes.value);
}

}  // namespace manhole::io
