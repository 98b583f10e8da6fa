// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/closedloop/vehicle.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

namespace manhole::closedloop {

std::string VehicleConfig::validate() const {
  auto bad = [](const char* m, double v, const char* why) {
    std::ostringstream s;
    s << m << " = " << v << ": " << why;
    return s.str();
  };
  auto pos = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!pos(max_speed_mps)) return bad("max_speed_mps", max_speed_mps, "must be finite and > 0");
  if (!pos(max_accel_mps2)) return bad("max_accel_mps2", max_accel_mps2, "must be finite and > 0");
  if (!pos(max_yaw_rate_deg_s)) return bad("max_yaw_rate_deg_s", max_yaw_rate_deg_s, "must be finite and > 0");
  if (!pos(lookahead_m)) return bad("lookahead_m", lookahead_m, "must be finite and > 0");
  if (!pos(arrive_tolerance_m)) return bad("arrive_tolerance_m", arrive_tolerance_m, "must be finite and > 0");
  if (!pos(robot_radius_m)) return bad("robot_radius_m", robot_radius_m, "must be finite and > 0");
  return {};
}

Vehicle::Vehicle(VehicleConfig config, VehicleState initial) : config_(config), state_(initial) {
  if (!std::isfinite(state_.yaw_rad)) state_.yaw_rad = 0.0;
}

void Vehicle::set_path(std::span<const planning::Waypoint> path) {
  path_.assign(path.begin(), path.end());
  segment_ = 0;
}

void Vehicle::stop() {
  path_.clear();
  segment_ = 0;
}

namespace {
// Into [-π, π] in O(1) (std::remainder is exact): the loop of ±2π it replaces never ended for
// |a| ≳ 1e16, where a step of 2π no longer changes the double, and made ~1e299 steps at 1e300.
// A non-finite angle gives NaN; callers keep such a yaw out of the state.
double wrap(double a) { return std::remainder(a, 2.0 * std::numbers::pi); }

// A waypoint's yaw, or the current heading when the waypoint's is not finite (no yaw to turn to).
double yaw_or(double waypoint_yaw, double current) { return std::isfinite(waypoint_yaw) ? waypoint_yaw : current; }
}  // namespace

void Vehicle::step(double dt, const Eigen::Vector3d& offset) {
  if (!(dt > 0.0) || !std::isfinite(dt)) return;
  const Eigen::Vector3d est = state_.position_m + offset;
  Eigen::Vector3d v_des = Eigen::Vector3d::Zero();
  double yaw_des = state_.yaw_rad;
  if (!path_.empty()) {
    // Advance past segments whose end has been reached (or passed).
    while (segment_ + 1 < path_.size()) {
      const Eigen::Vector3d a = path_[segment_].position_m, b = path_[segment_ + 1].position_m;
      const Eigen::Vector3d ab = b - a;
      const double len2 = ab.squaredNorm();
      const double t = len2 > 0.0 ? (est - a).dot(ab) / len2 : 1.0;
      if (len2 == 0.0 || t >= 1.0 || (b - est).norm() < config_.arrive_tolerance_m) ++segment_; else break;
    }
    if (segment_ + 1 >= path_.size()) {
      // Last waypoint: hold it until there and slow, then the path is done.
      const Eigen::Vector3d goal = path_.back().position_m;
      const Eigen::Vector3d dir = goal - est;
      // Done when there, slow, and facing the last waypoint's yaw (the mission aligns the sensor so that
      // the cage's struts do not cover the manhole; a vehicle that stopped turning on arrival left one
      // strut in front of it).
      if (dir.norm() < config_.arrive_tolerance_m && state_.velocity_mps.norm() < 0.05 &&
          std::abs(wrap(yaw_or(path_.back().yaw_rad, state_.yaw_rad) - state_.yaw_rad)) < 3.0 * std::numbers::pi / 180.0) {
        path_.clear();
      } else {
        const double speed = std::min(config_.max_speed_mps, std::sqrt(2.0 * config_.max_accel_mps2 * dir.norm()));
        if (dir.norm() > 1e-9) v_des = dir.normalized() * std::min(speed, dir.norm() / dt);
        yaw_des = yaw_or(path_.back().yaw_rad, state_.yaw_rad);
      }
    } else {
      // Steer to the point `lookahead` ahead on the current segment (never past its end), and brake for
      // its end unless the path goes on nearly straight (< 20° turn): the robot stays on the segments
      // the planner checked instead of cutting corners.
      const Eigen::Vector3d a = path_[segment_].position_m, b = path_[segment_ + 1].position_m;
      const Eigen::Vector3d ab = b - a;
      const double len = ab.norm();
      const double t = std::clamp((est - a).dot(ab) / (len * len), 0.0, 1.0);
      const Eigen::Vector3d target = a + ab * (std::min(len, t * len + config_.lookahead_m) / len);
      double brake = (b - est).norm();
      for (std::size_t i = segment_ + 1; i + 1 < path_.size(); ++i) {
        const Eigen::Vector3d d0 = (path_[i].position_m - path_[i - 1].position_m).normalized();
        const Eigen::Vector3d d1 = path_[i + 1].position_m - path_[i].position_m;
        if (d1.norm() < 1e-9 || d0.dot(d1.normalized()) < std::cos(20.0 * std::numbers::pi / 180.0)) break;
        brake += d1.norm();
      }
      // Half the deceleration the vehicle has: the accel-limited velocity lags the profile by a step.
      const double speed = std::min(config_.max_speed_mps, std::sqrt(config_.max_accel_mps2 * brake) + 0.02);
      const Eigen::Vector3d dir = target - est;
      if (dir.norm() > 1e-9) v_des = dir.normalized() * speed;
      yaw_des = yaw_or(path_[segment_ + 1].yaw_rad, state_.yaw_rad);
    }
  }
  Eigen::Vector3d dv = v_des - state_.velocity_mps;
  const double max_dv = config_.max_accel_mps2 * dt;
  if (dv.norm() > max_dv) dv *= max_dv / dv.norm();
  const Eigen::Vector3d v0 = state_.velocity_mps;
  state_.velocity_mps += dv;
  if (state_.velocity_mps.norm() > config_.max_speed_mps) state_.velocity_mps *= config_.max_speed_mps / state_.velocity_mps.norm();
  state_.position_m += 0.5 * (v0 + state_.velocity_mps) * dt;
  const double max_dyaw = config_.max_yaw_rate_deg_s * std::numbers::pi / 180.0 * dt;
  state_.yaw_rad = wrap(state_.yaw_rad + std::clamp(wrap(yaw_des - state_.yaw_rad), -max_dyaw, max_dyaw));
}

}  // namespace manhole::closedloop
