// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// A recorded PCD cloud (and, optionally, the Ouster metadata of the sensor that took it) turned into the
/// frame the detector runs on: what `manhole detect --cloud F.pcd --sensor S.json` does, for
/// integrators who read clouds themselves. No function here throws; every failure is a status and one
/// line naming the file and the reason.
#include <manhole/io/export.hpp>
#include <manhole/io/pcd.hpp>
#include <manhole/io/status.hpp>
#include <manhole/sensor/frame.hpp>
#include <manhole/sensor/ouster.hpp>
#include <manhole/sensor/sensor_geometry.hpp>

#include <memory>
#include <string>

namespace manhole::io {

/// The frame the detector sees, from a cloud read by load_pcd.
///  - No geometry: sensor::frame_from_organized_points (range = |xyz|, no rays).
///  - With a geometry of the cloud's size: sensor::frame_from_ranges with the PCD's `range` field when it
///    has one (PcdCloud::has_range), else the distance from each pixel's ray origin to its point; the
///    cloud's points must lie on those rays (sensor::check_frame), else invalid_field "does not match the
///    sensor metadata" (another sensor, another column count, or a cloud that is not destaggered).
/// Errors: HEIGHT 1 (invalid_argument: the detector needs an organized cloud), a geometry of another size
/// (size_mismatch, both sizes named).
[[nodiscard]] MANHOLE_IO_EXPORT sensor::Result<sensor::Frame> frame_for_detection(const PcdCloud& cloud,
                                                                std::shared_ptr<const sensor::SensorGeometry> geometry);

/// The per-pixel rays of `metadata` for a cloud of `rows` x `cols`: the beams must match the rows; the
/// columns are resampled (sensor::with_columns) when the cloud has another width. Errors name both sizes.
[[nodiscard]] MANHOLE_IO_EXPORT sensor::Result<std::shared_ptr<const sensor::SensorGeometry>> geometry_for_cloud(const sensor::OusterMetadata& metadata,
                                                                                              int rows, int cols);

/// Reads `pcd_path` and, unless `metadata_path` is empty, the Ouster metadata JSON at `metadata_path`, and
/// returns the detector's frame (frame_for_detection with geometry_for_cloud). Statuses: io_error for a
/// file that cannot be read, the PCD reader's statuses for the cloud, invalid_field / size_mismatch /
/// invalid_argument for metadata that does not fit the cloud. The message starts with the file it is about.
[[nodiscard]] MANHOLE_IO_EXPORT Result<sensor::Frame> load_detector_frame(const std::string& pcd_path, const std::string& metadata_path = {});

}  // namespace manhole::io
