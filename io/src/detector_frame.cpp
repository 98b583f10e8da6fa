// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/io/detector_frame.hpp>

#include <cstddef>
#include <utility>
#include <vector>

namespace manhole::io {
namespace {

std::string size_text(int rows, int cols) { return std::to_string(rows) + " x " + std::to_string(cols); }

Status from_sensor(sensor::Status s) {
  switch (s) {
    case sensor::Status::ok: return Status::ok;
    case sensor::Status::io_error: return Status::io_error;
    case sensor::Status::parse_error: return Status::parse_error;
    case sensor::Status::missing_field: return Status::missing_field;
    case sensor::Status::invalid_field: return Status::invalid_field;
    case sensor::Status::size_mismatch: return Status::size_mismatch;
    case sensor::Status::invalid_argument: return Status::invalid_argument;
  }
  return Status::invalid_argument;
}

}  // namespace

sensor::Result<sensor::Frame> frame_for_detection(const PcdCloud& cloud, std::shared_ptr<const sensor::SensorGeometry> geometry) {
  using R = sensor::Result<sensor::Frame>;
  const sensor::Frame& f = cloud.frame;
  if (f.rows <= 1)
    return R::failure(sensor::Status::invalid_argument,
                      "the detector needs an organized cloud (HEIGHT > 1); this one is HEIGHT " + std::to_string(f.rows) +
                          ", WIDTH " + std::to_string(f.cols));
  if (!geometry) return sensor::frame_from_organized_points(f.rows, f.cols, f.xyz, f.pose, f.timestamp_ns);
  if (geometry->rows != f.rows || geometry->cols != f.cols)
    return R::failure(sensor::Status::size_mismatch, "the sensor is " + size_text(geometry->rows, geometry->cols) +
                                                         " pixels but the cloud is " + size_text(f.rows, f.cols));
  const std::size_t n = f.size();
  if (f.xyz.size() != n || f.valid.size() != n || f.range_m.size() != n || geometry->rays.size() != n)
    return R::failure(sensor::Status::size_mismatch, "the cloud's arrays do not have rows x cols entries");
  std::vector<float> ranges(n, 0.0f);
  for (std::size_t i = 0; i < n; ++i) {
    if (f.valid[i] == 0) continue;
    ranges[i] = cloud.has_range ? f.range_m[i]
                                : static_cast<float>((f.xyz[i].cast<double>() - geometry->rays[i].origin).norm());
  }
  auto built = sensor::frame_from_ranges(geometry, std::move(ranges), f.pose, f.timestamp_ns);
  if (!built) return built;
  // The cloud's own points must lie on the rays at those ranges, or the metadata is another sensor's
  // (or another column count, or the cloud is not destaggered).
  sensor::Frame as_read = built.value();
  for (std::size_t i = 0; i < n; ++i)
    if (as_read.valid[i] != 0) as_read.xyz[i] = f.xyz[i];
  const auto agrees = sensor::check_frame(as_read);
  if (!agrees)
    return R::failure(sensor::Status::invalid_field, "the cloud does not match the sensor metadata (" + agrees.message + ")");
  return built;
}

sensor::Result<std::shared_ptr<const sensor::SensorGeometry>> geometry_for_cloud(const sensor::OusterMetadata& metadata, int rows,
                                                                                int cols) {
  using R = sensor::Result<std::shared_ptr<const sensor::SensorGeometry>>;
  if (metadata.pixels_per_column != rows)
    return R::failure(sensor::Status::size_mismatch, "the sensor has " + std::to_string(metadata.pixels_per_column) +
                                                         " rows (beams) but the cloud is " + size_text(rows, cols));
  if (metadata.columns_per_frame == cols) return sensor::make_geometry(metadata);
  auto resampled = sensor::with_columns(metadata, cols);
  if (!resampled)
    return R::failure(resampled.status, "cannot resample its " + std::to_string(metadata.columns_per_frame) +
                                            " columns to the cloud's " + std::to_string(cols) + ": " + resampled.message);
  return sensor::make_geometry(resampled.value());
}

Result<sensor::Frame> load_detector_frame(const std::string& pcd_path, const std::string& metadata_path) {
  auto cloud = load_pcd(pcd_path);
  if (!cloud) return fail<sensor::Frame>(cloud.status, cloud.message);
  const int rows = cloud.value().frame.rows, cols = cloud.value().frame.cols;
  std::shared_ptr<const sensor::SensorGeometry> geometry;
  if (!metadata_path.empty()) {
    auto meta = sensor::load_ouster_metadata(metadata_path);
    if (!meta) return fail<sensor::Frame>(from_sensor(meta.status), metadata_path + ": " + meta.message);
    if (rows > 1) {  // an unorganized cloud is refused below, with its own message
      auto made = geometry_for_cloud(meta.value(), rows, cols);
      if (!made) return fail<sensor::Frame>(from_sensor(made.status), metadata_path + ": " + made.message + " (" + pcd_path + ")");
      geometry = std::move(made).value();
    }
  }
  auto frame = frame_for_detection(cloud.value(), geometry);
  if (!frame)
    return fail<sensor::Frame>(from_sensor(frame.status),
                               pcd_path + (geometry ? " with " + metadata_path : std::string()) + ": " + frame.message);
  return succeed(std::move(frame).value());
}

}  // namespace manhole::io
