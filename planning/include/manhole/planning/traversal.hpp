// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// Passing a manhole (Section IV-B): the alignment points p0, p1 on the opening's normal line at ℓ on
/// either side, an OMPL path from the robot to the nearer reachable one, and the straight traversal
/// robot → centre → ℓ beyond, checked against the raw LiDAR points with the geometry core's exact corridor
/// clearance (the map's 0.2 m voxels do not resolve the rim). OMPL stays in the .cpp.

#include <manhole/geometry/clearance.hpp>
#include <manhole/planning/status.hpp>
#include <manhole/planning/volumetric_map.hpp>

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace manhole::planning {

/// A manhole as the mission knows it: a confirmed tracker set, world frame.
struct Opening {
  Eigen::Vector3d center_m = Eigen::Vector3d::Zero();  ///< Centre of the opening on the rim plane [m].
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();   ///< Plate normal (either sign; normalised here).
  double width_m = 0.6;                                ///< [m].
  double height_m = 0.8;                               ///< [m].
};

/// p0 = c − ℓ·n and p1 = c + ℓ·n.
struct AlignmentPoints {
  Eigen::Vector3d p0 = Eigen::Vector3d::Zero();
  Eigen::Vector3d p1 = Eigen::Vector3d::Zero();
};

/// The alignment points at ℓ = `standoff_m` (the paper's ℓ; 1.0 m by default in the mission, the
/// occlusion study's recommendation and the published planner's value). invalid_argument for a
/// non-finite or zero normal, a non-finite centre or ℓ ≤ 0.
[[nodiscard]] Result<AlignmentPoints> alignment_points(const Opening& opening, double standoff_m);

/// The point-to-point planner's parameters.
struct PointPlannerConfig {
  double robot_radius_m = 0.19;     ///< RMF-Owl [m].
  /// Added to the radius in the map checks [m]: less than exploration's 0.10 m, because alignment points
  /// sit 1 m from a wall whose rim voxels are occupied and the path must reach them.
  double safety_margin_m = 0.05;
  double time_budget_s = 1.0;       ///< RRTConnect stops at its first solution or at this [s].
  double range_m = 1.5;             ///< RRTConnect's extension step [m].
  double region_margin_m = 3.0;     ///< The search box: start and goal's box grown by this, within the map bounds [m].
  int shortcut_rounds = 3;          ///< Passes of the deterministic shortcutting after OMPL's collapseCloseVertices.
  std::uint64_t seed = 1;           ///< Seeds the state sampler: the same seed and map give the same path.
  /// Empty when valid; otherwise "member = value: why".
  [[nodiscard]] std::string validate() const;
};

/// A collision-free path in the map.
struct PointPath {
  std::vector<Eigen::Vector3d> waypoints;  ///< Start first, goal last [m].
  double length_m = 0.0;
  double plan_ms = 0.0;                    ///< OMPL's solve time (reported only).
  std::size_t raw_waypoints = 0;           ///< Before simplification.
};

/// OMPL RRTConnect in R³ (position; the yaw is free for a 360° LiDAR), validity = the robot sphere free
/// in a snapshot of the map (unknown is not free), motions checked with the map's swept-sphere test.
class PointToPointPlanner {
 public:
  [[nodiscard]] static Result<PointToPointPlanner> create(PointPlannerConfig config = {});
  PointToPointPlanner();
  ~PointToPointPlanner();
  PointToPointPlanner(PointToPointPlanner&&) noexcept;
  PointToPointPlanner& operator=(PointToPointPlanner&&) noexcept;

  /// Errors: invalid_argument (non-finite input), start_not_free, no_path (the goal's sphere is not free,
  /// or no path within the budget; the message says which).
  [[nodiscard]] Result<PointPath> plan(const VolumetricMap& map, const Eigen::Vector3d& start_m, const Eigen::Vector3d& goal_m);

  [[nodiscard]] const PointPlannerConfig& config() const noexcept;
  struct Impl;

 private:
  explicit PointToPointPlanner(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// Where to align, or why nowhere.
struct AlignmentPlan {
  bool reachable = false;      ///< False: the manhole is `unreachable` (reason says why for each point).
  int target = -1;             ///< 0 (p0) or 1 (p1).
  AlignmentPoints points;
  PointPath path;              ///< To the target.
  std::string reason;
};

/// Plans to the nearer of p0 / p1 (straight-line distance), and to the other when the nearer cannot be
/// reached. Errors: invalid_argument (bad opening or ℓ), start_not_free.
[[nodiscard]] Result<AlignmentPlan> plan_alignment(PointToPointPlanner& planner, const VolumetricMap& map,
                                                   const Eigen::Vector3d& start_m, const Opening& opening,
                                                   double standoff_m = 1.0);

/// The straight traversal and its check.
struct TraversalCheck {
  std::vector<Eigen::Vector3d> path;  ///< start → centre → the point ℓ beyond, on the far side.
  geometry::SweepCheck sweep;         ///< Closest approach to the points and the slack.
  bool clear = false;                 ///< The robot sphere clears every point by the margin.
  std::string reason;                 ///< E.g. "blocked: clearance 0.142 m < 0.19 + 0.03 m at (...)".
};

/// The traversal path from `start_m` through the opening's centre to ℓ beyond it (on the side away from
/// the start), checked with geometry::sphere_sweep_clear against `points_m` (raw LiDAR returns of the
/// latest frames, world frame). Errors: invalid_argument (bad opening, ℓ, radius or margin; a start on
/// the opening's plane), and the geometry core's (empty_input for no points, non_finite_input).
[[nodiscard]] Result<TraversalCheck> check_traversal(const Eigen::Vector3d& start_m, const Opening& opening,
                                                     double standoff_m, std::span<const Eigen::Vector3d> points_m,
                                                     double robot_radius_m = 0.19, double margin_m = 0.03);

}  // namespace manhole::planning
