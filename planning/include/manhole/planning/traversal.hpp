// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// Passing a manhole (Section IV-B): the alignment points p0, p1 on the opening's normal line at ℓ on
/// either side, an OMPL path from the robot to the nearer reachable one, and the straight traversal
/// robot → centre → ℓ beyond, checked against the raw LiDAR points with the geometry core's exact corridor
/// clearance (the map's 0.2 m voxels do not resolve the rim). OMPL stays in the .cpp.

#include <manhole/geometry/clearance.hpp>
#include <manhole/planning/export.hpp>
#include <manhole/planning/keep_out.hpp>
#include <manhole/planning/status.hpp>
#include <manhole/planning/volumetric_map.hpp>

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace manhole::planning {

/// A manhole as the mission knows it: a confirmed tracker set, world frame.
struct MANHOLE_PLANNING_EXPORT Opening {
  Eigen::Vector3d center_m = Eigen::Vector3d::Zero();  ///< Centre of the opening on the rim plane [m].
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();   ///< Plate normal (either sign; normalised here).
  double width_m = 0.6;                                ///< [m].
  double height_m = 0.8;                               ///< [m].
  /// Unit direction in the rim plane along which `width_m` runs (the detection frame's y axis;
  /// TrackedManhole::width_axis); `height_m` runs along normal × width_axis. Zero (the default), or not
  /// in the plane: the orientation is not known, and the rim is taken as the circle of the larger
  /// side's half-length.
  Eigen::Vector3d width_axis = Eigen::Vector3d::Zero();
};

/// p0 = c − ℓ·n and p1 = c + ℓ·n.
struct MANHOLE_PLANNING_EXPORT AlignmentPoints {
  Eigen::Vector3d p0 = Eigen::Vector3d::Zero();  ///< c − ℓ·n: on the side the normal points away from [m].
  Eigen::Vector3d p1 = Eigen::Vector3d::Zero();  ///< c + ℓ·n: on the side the normal points to [m].
};

/// The alignment points at ℓ = `standoff_m` (the paper's ℓ; 1.0 m by default in the mission, the
/// occlusion study's recommendation and the published planner's value). invalid_argument for a
/// non-finite or zero normal, a non-finite centre or ℓ ≤ 0.
[[nodiscard]] MANHOLE_PLANNING_EXPORT Result<AlignmentPoints> alignment_points(const Opening& opening, double standoff_m);

/// OMPL planners the point-to-point planner can run (docs/planning.md compares them).
enum class PointAlgorithm {
  rrt_connect,  ///< Bidirectional RRT, stops at its first solution (the default: see docs/planning.md).
  rrt_star,     ///< Asymptotically optimal RRT*: runs the whole iteration budget, then the best path.
};
/// "rrt_connect" or "rrt_star"; "unknown" for a value outside the enum.
[[nodiscard]] MANHOLE_PLANNING_EXPORT std::string_view to_string(PointAlgorithm algorithm) noexcept;

/// The point-to-point planner's parameters.
struct MANHOLE_PLANNING_EXPORT PointPlannerConfig {
  PointAlgorithm algorithm = PointAlgorithm::rrt_connect;  ///< Which OMPL planner runs.
  double robot_radius_m = 0.19;     ///< RMF-Owl [m].
  /// Added to the radius in the map checks [m]: less than exploration's 0.10 m, because alignment points
  /// sit 1 m from a wall whose rim voxels are occupied and the path must reach them.
  double safety_margin_m = 0.05;
  /// The planner's budget, in OMPL iterations (each a sample and its extension; counted as OMPL's
  /// termination checks, as ob::IterationTerminationCondition counts them): RRTConnect stops at its first
  /// solution or here (then no_path, the message names the budget), RRT* always runs this many and
  /// returns its best path. An iteration count, not a time, so that the same seed and map give the same
  /// path on any machine under any load. In [1, 1 000 000]. The default is about what the former 1 s
  /// cap gave RRTConnect on a goal it cannot reach: 50 000 iterations took 0.15 s (RRTConnect) and
  /// 0.55 s (RRT*) between two closed rooms on a loaded machine (docs/planning.md).
  std::uint32_t max_iterations = 50'000;
  /// A wall-clock safety net far beyond what the iteration budget takes (above) [s]. It should never fire: if it does,
  /// the plan is refused (no_path, the message says the safety-net timeout fired), never cut short into
  /// a path that depends on the machine's load. In (0, 600].
  double safety_timeout_s = 30.0;
  /// Keep-out openings given to plan() are grown by the robot radius, the safety margin and this [m]
  /// (SAF-004; the exploration planner's own keep_out_margin_m is 0.3).
  double keep_out_margin_m = 0.1;
  double range_m = 1.5;             ///< RRTConnect's extension step [m].
  double region_margin_m = 3.0;     ///< The search box: start and goal's box grown by this, within the map bounds [m].
  int shortcut_rounds = 3;          ///< Passes of the deterministic shortcutting after OMPL's collapseCloseVertices.
  std::uint64_t seed = 1;           ///< Seeds the state sampler: the same seed and map give the same path.
  /// Empty when valid; otherwise "member = value: why".
  [[nodiscard]] std::string validate() const;
};

/// A collision-free path in the map.
struct MANHOLE_PLANNING_EXPORT PointPath {
  std::vector<Eigen::Vector3d> waypoints;  ///< Start first, goal last [m].
  double length_m = 0.0;                   ///< Length of the polyline `waypoints` [m].
  double plan_ms = 0.0;                    ///< OMPL's solve time (reported only).
  std::size_t raw_waypoints = 0;           ///< Before simplification.
  std::uint64_t iterations = 0;            ///< OMPL iterations (termination checks) used; 0 when the straight line was free.
};

/// OMPL RRTConnect in R³ (position; the yaw is free for a 360° LiDAR), validity = the robot sphere free
/// in a snapshot of the map (unknown is not free), motions checked with the map's swept-sphere test.
class MANHOLE_PLANNING_EXPORT PointToPointPlanner {
 public:
  /// invalid_config (the message names the member) unless config.validate() is empty.
  [[nodiscard]] static Result<PointToPointPlanner> create(PointPlannerConfig config = {});
  PointToPointPlanner();  ///< Default configuration.
  ~PointToPointPlanner();
  /// Takes over `other`'s configuration and seed sequence. The moved-from planner holds nothing: it may
  /// only be destroyed or assigned to (plan() and config() on it are undefined).
  PointToPointPlanner(PointToPointPlanner&&) noexcept;
  /// Takes over `other`'s configuration and seed sequence (as the move constructor).
  PointToPointPlanner& operator=(PointToPointPlanner&&) noexcept;

  /// Errors: invalid_argument (non-finite input), start_not_free, no_path (the goal's sphere is not free,
  /// no path within the iteration budget, or the safety-net timeout fired; the message says which).
  /// `keep_out`: openings no motion may pass (keep_out_clear, grown by robot radius + safety margin +
  /// keep_out_margin_m), whatever the voxel size (SAF-004); a goal inside one is no_path.
  [[nodiscard]] Result<PointPath> plan(const VolumetricMap& map, const Eigen::Vector3d& start_m, const Eigen::Vector3d& goal_m,
                                       std::span<const KeepOut> keep_out = {});

  /// The (validated) configuration the planner was created with.
  [[nodiscard]] const PointPlannerConfig& config() const noexcept;
  struct Impl;

 private:
  explicit PointToPointPlanner(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// Where to align, or why nowhere.
struct MANHOLE_PLANNING_EXPORT AlignmentPlan {
  bool reachable = false;      ///< False: the manhole is `unreachable` (reason says why for each point).
  int target = -1;             ///< 0 (p0) or 1 (p1).
  AlignmentPoints points;      ///< The opening's p0 and p1.
  PointPath path;              ///< To the target.
  std::string reason;          ///< E.g. "align at p0 (the nearer)", or "unreachable: " and each point's planner message.
};

/// Plans to the nearer of p0 / p1 (straight-line distance), and to the other when the nearer cannot be
/// reached. Errors: invalid_argument (bad opening or ℓ), start_not_free.
[[nodiscard]] MANHOLE_PLANNING_EXPORT Result<AlignmentPlan> plan_alignment(PointToPointPlanner& planner, const VolumetricMap& map,
                                                   const Eigen::Vector3d& start_m, const Opening& opening,
                                                   double standoff_m = 1.0);

/// Where the robot re-detects a manhole from: a pose from which the whole opening lies inside the
/// sensor's beams. A level OS0 sees ±45° in elevation: a wall manhole is in view from its alignment
/// point (on the axis, 1 m away: the rim at ±22°), a deck manhole straight above or below is not, so
/// it is viewed from the side and the robot then moves onto the axis to pass.
struct MANHOLE_PLANNING_EXPORT ViewConfig {
  double standoff_m = 1.0;            ///< ℓ: the alignment points and the end of the traversal [m].
  double min_elevation_deg = -45.0;   ///< The sensor's lowest beam, level sensor [deg] (OS0-64: −45°).
  double max_elevation_deg = 45.0;    ///< Its highest beam [deg].
  double fov_margin_deg = 5.0;        ///< The rim stays this far inside the beams [deg].
  /// Off the axis, distances from the sensor to the opening's centre, in order of preference: the
  /// viewing-angle study detects ≥ 97 % of frames at 1.5-2.0 m, 64-90 % at 1.0 m (docs/ablation.md).
  /// 1.2 m last: in a compartment too small for the others, a pose there still sees the opening from
  /// inside, where the others would look at it through a wall (SAF-002) [m].
  std::vector<double> view_ranges_m{2.0, 1.6, 2.4, 1.2};
  int azimuths = 8;                   ///< Directions around the axis tried at each range.
  /// When the alignment point is in view: poses this far straight above it (below, when negative), in
  /// this order, tried after it [m]. Off the axis, with the alignment point as their approach: the
  /// alignment point of a manhole at floor level lies 0.43 m over the floor, where a sphere of the robot
  /// radius plus the aligner's 0.05 m margin meets the floor's voxels, while the pass itself, checked
  /// with the traversal's 0.03 m, clears it (generated tanks 6, 17, 28, 132, 139 and 152 could not come
  /// home). Only for a wall manhole (a normal within 30° of level); each in [-1, 1] and not 0.
  std::vector<double> axis_lifts_m{0.1, 0.2, -0.1, -0.2};
  /// ... and then, for a wall manhole, on its axis at these distances from the opening, each followed by
  /// its lifts [m]: a pass that ended nearer than ℓ (MissionConfig::pass_standoffs_m) because an obstacle
  /// stands by the point at ℓ leaves that point unusable on the way back (generated tank 7: a whole-cube
  /// voxel 0.14 m from it). Each in (0, 20].
  std::vector<double> axis_standoffs_m{0.9, 0.8, 1.1, 1.2};
  /// Empty when valid; otherwise "member = value: why".
  [[nodiscard]] std::string validate() const;
};

/// One candidate verification pose.
struct MANHOLE_PLANNING_EXPORT ViewPose {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();   ///< Where the robot views from, world frame [m].
  double yaw_rad = 0.0;                                   ///< Facing the opening's centre.
  Eigen::Vector3d approach_m = Eigen::Vector3d::Zero();   ///< The alignment point on the same side: the straight traversal starts here.
  int side = 0;                                           ///< 0: the p0 side (c − ℓn), 1: the p1 side.
  bool on_axis = false;                                   ///< The pose is the alignment point itself.
  double elevation_deg = 0.0;                             ///< Of the line of sight to the centre [deg].
  double range_m = 0.0;                                   ///< To the centre [m].
};

/// True when every point of the opening's rim is inside [min + margin, max − margin] in elevation from a
/// level sensor at `position_m`: its rectangle where the width axis is known (the 4 corners and 3 points
/// on each edge: a 1.2 x 0.6 m deck manhole seen across its short side reaches 0.3 m towards the
/// sensor, not 0.6), else the circle of the larger side's half-length (16 points).
[[nodiscard]] MANHOLE_PLANNING_EXPORT bool opening_in_view(const Opening& opening, const Eigen::Vector3d& position_m, const ViewConfig& config);

/// Candidate verification poses on `side` (0 or 1), best first: the alignment point when the opening is
/// in view from it, then the poses above and below it (ViewConfig::axis_lifts_m) that keep it in view,
/// then (a wall manhole) the points on its axis at ViewConfig::axis_standoffs_m, each with its lifts;
/// otherwise, for each range in `view_ranges_m`, `azimuths` poses around the axis at
/// the steepest line of sight (5° steps) that keeps the opening in view. Errors: invalid_argument (bad
/// opening, side or config).
[[nodiscard]] MANHOLE_PLANNING_EXPORT Result<std::vector<ViewPose>> view_poses(const Opening& opening, int side, const ViewConfig& config);

/// The straight traversal and its check.
struct MANHOLE_PLANNING_EXPORT TraversalCheck {
  std::vector<Eigen::Vector3d> path;  ///< start → (approach →) centre → the point ℓ beyond, on the far side.
  geometry::SweepCheck sweep;         ///< Closest approach to the points and the slack.
  bool clear = false;                 ///< The robot sphere clears every point by the margin.
  std::string reason;                 ///< E.g. "blocked: clearance 0.142 m < 0.19 + 0.03 m at (...)".
};

/// The traversal path from `start_m` through the opening's centre to ℓ beyond it (on the side away from
/// the start), checked with geometry::sphere_sweep_clear against `points_m` (raw LiDAR returns of the
/// latest frames, world frame). Errors: invalid_argument (bad opening, ℓ, radius or margin; a start on
/// the opening's plane), and the geometry core's (empty_input for no points, non_finite_input).
/// With `approach_m` (a view pose off the axis), the path is start → approach → centre → beyond and the
/// side is the approach's.
[[nodiscard]] MANHOLE_PLANNING_EXPORT Result<TraversalCheck> check_traversal(const Eigen::Vector3d& start_m, const Opening& opening,
                                                     double standoff_m, std::span<const Eigen::Vector3d> points_m,
                                                     double robot_radius_m = 0.19, double margin_m = 0.03,
                                                     const std::optional<Eigen::Vector3d>& approach_m = std::nullopt);

}  // namespace manhole::planning
