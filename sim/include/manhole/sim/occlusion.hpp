// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// The robot's own, fixed occlusion of the sensor (a collision-tolerant cage, propeller guards): a
/// per-pixel mask (io::OcclusionMask) or a frame model of cylinders and boxes in the sensor frame that is ray-cast.

#include <manhole/io/occlusion_mask.hpp>
#include <manhole/sim/export.hpp>
#include <manhole/sim/mesh.hpp>
#include <manhole/sim/status.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <string>
#include <vector>

namespace manhole::sim {

/// The per-pixel mask (1 = occluded, no return) and its PNG reader live in io/ (a real-robot input the
/// detector's caller loads without the simulator): io::load_occlusion_mask.
using OcclusionMask = io::OcclusionMask;

/// A strut of the robot: a finite cylinder in the sensor frame.
struct MANHOLE_SIM_EXPORT OccluderCylinder {
  std::string name;                                   ///< E.g. "cage strut 1".
  Eigen::Vector3d a_m = Eigen::Vector3d::Zero();      ///< Centre of one end cap [m].
  Eigen::Vector3d b_m = Eigen::Vector3d::UnitZ();     ///< Centre of the other end cap [m].
  double radius_m = 0.005;                            ///< [m].
};

/// A box-shaped part (battery, arm) in the sensor frame.
struct MANHOLE_SIM_EXPORT OccluderBox {
  std::string name;                                           ///< E.g. "arm front-left".
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();     ///< Box centre and axes in the sensor frame.
  Eigen::Vector3d size_m = Eigen::Vector3d::Constant(0.05);   ///< Full extents along its axes [m].
};

/// Parts of the robot seen by the sensor. Their returns are real (the occluder's range), as the cage
/// struts appear in the real robot's frames.
struct MANHOLE_SIM_EXPORT FrameModel {
  std::vector<OccluderCylinder> cylinders;
  std::vector<OccluderBox> boxes;
  int cylinder_sides = 16;   ///< Polygon sides of each triangulated cylinder (≥ 3).

  [[nodiscard]] bool empty() const noexcept { return cylinders.empty() && boxes.empty(); }
  /// Empty when every entry is finite with positive sizes (and a rigid box pose) and
  /// cylinder_sides ≥ 3; otherwise names the entry.
  [[nodiscard]] std::string validate() const;
  /// The triangulated model (sensor frame), SurfaceKind::occluder.
  [[nodiscard]] TriangleMesh triangulate() const;
};

/// The robot's occlusion: both parts are optional and may be combined.
struct MANHOLE_SIM_EXPORT RobotOcclusion {
  OcclusionMask mask;       ///< Masked pixels have no return.
  FrameModel frame_model;   ///< Ray-cast in the sensor frame; the nearer of occluder and world wins.
};

/// A cage of `struts` vertical cylinders of `radius_m` on a circle of `cage_radius_m` around the
/// sensor, from z = −half_height_m to +half_height_m (sensor frame), the first at azimuth
/// `first_azimuth_deg`. A convenience for tests and the CLI.
[[nodiscard]] MANHOLE_SIM_EXPORT FrameModel cage_frame_model(int struts = 4, double cage_radius_m = 0.25, double radius_m = 0.006,
                                          double half_height_m = 0.2, double first_azimuth_deg = 45.0);

}  // namespace manhole::sim
