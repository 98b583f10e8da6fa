// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/io/occlusion_mask.hpp>

#include "detail.hpp"
#include "png_check.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

namespace manhole::io {
namespace {


constexpr const char* kWhat = "mask png";

/// The depths PNG defines for each colour type (PNG 1.2, table 11.1).
bool valid_depth(unsigned colour, unsigned depth) {
  switch (colour) {
    case 0: return depth == 1 || depth == 2 || depth == 4 || depth == 8 || depth == 16;
    case 3: return depth == 1 || depth == 2 || depth == 4 || depth == 8;
    case 2:
    case 4:
    case 6: return depth == 8 || depth == 16;
    default: return false;
  }
}

template <class T>
void mark(const cv::Mat& image, int colour_channels, OcclusionMask& mask) {
  const int channels = image.channels();
  for (int r = 0; r < image.rows; ++r) {
    const T* row = image.ptr<T>(r);
    for (int c = 0; c < image.cols; ++c) {
      const T* px = row + static_cast<std::ptrdiff_t>(c) * channels;
      bool robot = false;
      for (int k = 0; k < colour_channels; ++k) robot = robot || px[k] != 0;
      mask.occluded[static_cast<std::size_t>(r) * static_cast<std::size_t>(mask.cols) + static_cast<std::size_t>(c)] =
          robot ? 1 : 0;
    }
  }
}

Result<OcclusionMask> parse(std::string_view bytes, int rows, int cols) {
  if (rows <= 0 || cols <= 0) {
    return fail<OcclusionMask>(Status::invalid_argument, std::string(kWhat) + ": the frame size " +
                                                             std::to_string(rows) + " x " + std::to_string(cols) +
                                                             " is not positive");
  }
  auto header = detail::png_header(bytes, kWhat);
  if (!header) return detail::forward_failure<OcclusionMask>(header);
  if (!valid_depth(header->colour, header->depth)) {
    return fail<OcclusionMask>(Status::unsupported, std::string(kWhat) + ": " + std::to_string(header->depth) +
                                                        "-bit " + detail::png_colour_name(header->colour) +
                                                        " (colour type " + std::to_string(header->colour) +
                                                        ") is not a PNG layout");
  }
  // The size is known from IHDR: a mask for another frame is refused before anything is decoded.
  if (header->height != static_cast<std::uint32_t>(rows) || header->width != static_cast<std::uint32_t>(cols)) {
    return fail<OcclusionMask>(Status::size_mismatch, std::string(kWhat) + ": the mask is " +
                                                          std::to_string(header->height) + " x " +
                                                          std::to_string(header->width) + " pixels but the frame is " +
                                                          std::to_string(rows) + " x " + std::to_string(cols));
  }
  if (auto fits = detail::png_chunks_fit(bytes, header.value(), kWhat); !fits) {
    return detail::forward_failure<OcclusionMask>(fits);
  }
  // IMREAD_UNCHANGED keeps the file's depth and samples: no colour-to-grey weighting, which turned a dim
  // colour pixel into 0. libpng expands grey + alpha to BGRA (grey in B, G and R) and palette to BGR(A).
  const cv::Mat encoded(1, static_cast<int>(bytes.size()), CV_8UC1, const_cast<char*>(bytes.data()));
  const cv::Mat image = cv::imdecode(encoded, cv::IMREAD_UNCHANGED);
  if (image.empty()) {
    return fail<OcclusionMask>(Status::parse_error, std::string(kWhat) + ": the PNG decoder rejected the data (corrupt or truncated)");
  }
  const int channels = image.channels();
  if (image.rows != rows || image.cols != cols || channels < 1 || channels > 4 ||
      (image.depth() != CV_8U && image.depth() != CV_16U)) {
    return fail<OcclusionMask>(Status::unsupported, std::string(kWhat) + ": decoded to " +
                                                        std::to_string(image.rows) + " x " + std::to_string(image.cols) +
                                                        " with " + std::to_string(channels) +
                                                        " channel(s) of depth code " + std::to_string(image.depth()));
  }
  // Colour channels: 1 (grey), 1 of 2 (grey + alpha, if a decoder keeps it), 3 (BGR), 3 of 4 (BGRA).
  const int colour_channels = channels == 2 ? 1 : (channels == 4 ? 3 : channels);
  OcclusionMask mask;
  mask.rows = rows;
  mask.cols = cols;
  mask.occluded.assign(static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols), 0);
  if (image.depth() == CV_8U) {
    mark<std::uint8_t>(image, colour_channels, mask);
  } else {
    mark<std::uint16_t>(image, colour_channels, mask);
  }
  return succeed(std::move(mask));
}

}  // namespace

Result<OcclusionMask> parse_occlusion_mask(std::string_view bytes, int rows, int cols) {
  return detail::guarded<OcclusionMask>(kWhat, [&]() { return parse(bytes, rows, cols); });
}

Result<OcclusionMask> load_occlusion_mask(const std::string& path, int rows, int cols) {
  auto bytes = sensor::read_file(path);
  if (!bytes) return detail::file_failure<OcclusionMask>(bytes);
  auto r = parse_occlusion_mask(bytes.value(), rows, cols);
  if (!r) r.message = path + ": " + r.message;
  return r;
}

}  // namespace manhole::io
