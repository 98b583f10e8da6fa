// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// Routes between compartments: the map's voxels (0.2 m) close a 0.6 m manhole for a 0.19 m robot
/// sphere with its margin, so the point-to-point planner cannot pass one. A manhole the robot has
/// traversed is a portal whose straight corridor was checked against the raw returns and flown. A
/// route is found over the free space's connected components (where the robot sphere fits) joined by
/// portals, then planned leg by leg with the point-to-point planner and passed straight through each
/// portal: a candidate left in an earlier compartment stays reachable.

#include <manhole/planning/export.hpp>
#include <manhole/planning/occupancy_grid.hpp>
#include <manhole/planning/traversal.hpp>
#include <manhole/planning/volumetric_map.hpp>

#include <Eigen/Core>

#include <cstddef>
#include <span>
#include <string>
#include <vector>

namespace manhole::planning {

/// Connected components (6-neighbour) of the voxels whose centre holds a free robot sphere.
class MANHOLE_PLANNING_EXPORT FreeSpaceComponents {
 public:
  FreeSpaceComponents() = default;
  /// Labels the whole map with spheres of `radius_m` (the point planner's radius plus its margin).
  /// Voxels within `radius_m` of a keep-out opening (keep_out_clear) are not labelled: components then
  /// meet only through portals at any voxel size (SAF-004). invalid_argument for a non-finite or
  /// negative radius.
  [[nodiscard]] static Result<FreeSpaceComponents> build(const VolumetricMap& map, double radius_m, std::span<const KeepOut> keep_out = {});

  /// The component of p's voxel, or of the nearest labelled voxel among its 26 neighbours (a state the
  /// planner accepts need not have a free sphere at its voxel centre); -1 when none.
  [[nodiscard]] int at(const Eigen::Vector3d& p_m) const noexcept;
  /// Number of components; their ids are 0 .. count() − 1.
  [[nodiscard]] int count() const noexcept { return count_; }
  /// The sphere radius the components were built with [m].
  [[nodiscard]] double radius_m() const noexcept { return radius_m_; }

 private:
  OccupancyGrid grid_;
  std::vector<int> labels_;  // per voxel of grid_, -1 = the sphere does not fit
  int count_ = 0;
  double radius_m_ = 0.0;
};

/// A traversed manhole: its straight corridor p0 ↔ centre ↔ p1 may be flown again.
struct MANHOLE_PLANNING_EXPORT Portal {
  Opening opening;          ///< The manhole, world frame.
  double standoff_m = 1.0;  ///< ℓ it was traversed with [m].
};

/// A route from start to goal, possibly through portals (see plan_route).
struct MANHOLE_PLANNING_EXPORT Route {
  bool reachable = false;                   ///< A route was found; false: `reason` says why not.
  /// False when no sequence of portals joins the start's and the goal's free-space components: then no
  /// goal in the goal's component is reachable from this start either (a leg that fails is another matter).
  bool joined = true;
  std::vector<Eigen::Vector3d> waypoints;   ///< Start first, goal last [m].
  std::vector<std::size_t> portals;         ///< Indices into the portals passed, in order.
  double length_m = 0.0;                    ///< Length of the polyline `waypoints` (0 when not reachable) [m].
  std::string reason;                       ///< E.g. "direct, 3.2 m" or "via manhole portal 1 0: 9.8 m".
};

/// Plans start → goal. When both lie in one component (or either lies in none: the planner decides),
/// one point-to-point plan. Otherwise the fewest portals that join their components (breadth first),
/// each leg planned to the portal's near alignment point, then straight through it to the far one.
/// `keep_out` (SAF-004) goes to every leg's plan: the legs pass no known opening; the straight passes
/// through the portals are the route's own. Where a wall portal's near alignment point has no room for
/// the planner's sphere, the leg ends at the first point with room straight above or below it
/// (`entry_lifts_m` in order, as ViewConfig::axis_lifts_m), else on its axis at `entry_standoffs_m` (as
/// ViewConfig::axis_standoffs_m) or above or below one of those, and the route goes down (or up) to the
/// axis before the pass.
/// `reachable` is false with the reason when no portal sequence joins them or a leg fails. Errors:
/// invalid_argument (non-finite input), start_not_free.
[[nodiscard]] MANHOLE_PLANNING_EXPORT Result<Route> plan_route(PointToPointPlanner& planner, const VolumetricMap& map,
                                       const FreeSpaceComponents& components, const Eigen::Vector3d& start_m,
                                       const Eigen::Vector3d& goal_m, std::span<const Portal> portals,
                                       std::span<const KeepOut> keep_out = {}, std::span<const double> entry_lifts_m = {},
                                       std::span<const double> entry_standoffs_m = {});

}  // namespace manhole::planning
