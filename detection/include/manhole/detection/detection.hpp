// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// One detected manhole in one frame: what the detector reports and what the tracker consumes.

#include <manhole/detection/export.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstddef>
#include <cstdint>

namespace manhole::detection {

/// A manhole found in a single frame, in the world frame (the frame's pose applied).
///
/// Frame of the detection (`orientation`): x = `normal`, the plate normal pointing towards the sensor
/// (into the compartment the robot is in); y and z run along the opening's edges, z being the edge
/// closest to orientation_from_normal(normal)'s z axis (for a wall manhole: up), so `width_m` is the
/// extent along y (horizontal on a wall) and `height_m` the extent along z.
struct MANHOLE_DETECTION_EXPORT Detection {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();   ///< Centre of the opening on the rim plane, world [m].
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();      ///< Unit plate normal, facing the sensor, world.
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  ///< Detection frame in the world (w ≥ 0).
  double width_m = 0.0;                 ///< Estimated opening extent along the frame's y axis [m].
  double height_m = 0.0;                ///< Estimated opening extent along the frame's z axis [m].
  double matched_width_m = 0.0;         ///< The catalogue size it matched, along y [m].
  double matched_height_m = 0.0;        ///< And along z [m].
  std::size_t inliers = 0;              ///< Rim points within d_thp of the rim plane.
  double plane_rms_m = 0.0;             ///< RMS distance of the rim inliers from the plane [m].
  double confidence = 0.0;              ///< In [0, 1]; see docs/detector.md.
  double open_fraction = 0.0;           ///< Share of the pixels inside the rim that look through the plate.
  double range_m = 0.0;                 ///< Distance from the sensor to the opening centre [m].
  std::int64_t timestamp_ns = 0;        ///< The frame's timestamp [ns].
  int candidate_index = -1;             ///< Index of the candidate it came from in DetectionResult::candidates.
};

}  // namespace manhole::detection
