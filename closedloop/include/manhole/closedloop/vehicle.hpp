// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// The simulated vehicle: a point mass with yaw, limited in speed, acceleration and yaw rate, flown
/// along a commanded waypoint path by a look-ahead path follower. Simulation only (the real robot has
/// its own controller): it lives in closedloop/, above planning/ and sim/.

#include <manhole/closedloop/export.hpp>
#include <manhole/planning/exploration_planner.hpp>

#include <Eigen/Core>

#include <span>
#include <string>
#include <vector>

namespace manhole::closedloop {

/// Limits of a small inspection drone (RMF-Owl-like) and the follower's gains.
struct MANHOLE_CLOSEDLOOP_EXPORT VehicleConfig {
  double max_speed_mps = 0.5;          ///< [m/s]: a cautious inspection speed in a dark, narrow tank.
  double max_accel_mps2 = 0.5;         ///< [m/s²].
  double max_yaw_rate_deg_s = 45.0;    ///< [deg/s].
  double lookahead_m = 0.3;            ///< The follower steers to the path point this far ahead [m].
  double arrive_tolerance_m = 0.05;    ///< The path is done within this of its last waypoint, slow [m].
  double robot_radius_m = 0.19;        ///< Collision sphere (RMF-Owl) [m].
  /// Empty when valid; otherwise "member = value: why".
  [[nodiscard]] std::string validate() const;
};

/// True state (world frame).
struct MANHOLE_CLOSEDLOOP_EXPORT VehicleState {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
};

/// Follows one path at a time. The follower works in the frame the path is given in (the SLAM frame):
/// step() takes the estimated position and applies the command to the true state.
class MANHOLE_CLOSEDLOOP_EXPORT Vehicle {
 public:
  /// A non-finite initial yaw is taken as 0; any finite yaw (1e300 too) is wrapped into [−π, π] by the
  /// first step().
  explicit Vehicle(VehicleConfig config = {}, VehicleState initial = {});

  /// Replaces the path (at least one waypoint; positions in the estimate's frame). A waypoint whose yaw
  /// is not finite asks for no yaw: the vehicle keeps its heading there.
  void set_path(std::span<const planning::Waypoint> path);
  /// Drops the path: the vehicle brakes and hovers.
  void stop();
  /// True when there is no path or its end has been reached (and the vehicle is slow).
  [[nodiscard]] bool idle() const noexcept { return path_.empty(); }

  /// Advances dt seconds. `estimate_offset_m` = estimated − true position (SLAM drift).
  void step(double dt_s, const Eigen::Vector3d& estimate_offset_m = Eigen::Vector3d::Zero());

  [[nodiscard]] const VehicleState& state() const noexcept { return state_; }
  [[nodiscard]] const VehicleConfig& config() const noexcept { return config_; }

 private:
  VehicleConfig config_;
  VehicleState state_;
  std::vector<planning::Waypoint> path_;
  std::size_t segment_ = 0;  // index of the segment being flown (path_[segment_] → path_[segment_+1])
};

}  // namespace manhole::closedloop
