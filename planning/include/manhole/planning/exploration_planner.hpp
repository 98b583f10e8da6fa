// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// The graph-based local exploration planner (the paper's GBPlanner, local mode; Section IV-C): a random
/// geometric graph of robot positions that are free in the map, shortest paths from the robot
/// (Boost.Graph's Dijkstra), the volumetric gain of every vertex (unknown voxels its sensor would see),
/// and the path of highest accumulated, distance-discounted gain. When every vertex's gain is below
/// Γ_L,th the compartment is explored. docs/planning.md gives every default and its reason.

#include <manhole/planning/export.hpp>
#include <manhole/planning/keep_out.hpp>
#include <manhole/planning/status.hpp>
#include <manhole/planning/volumetric_map.hpp>

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace manhole::planning {

/// The planner's parameters; defaults from the published ballast-tank configuration where it has one.
struct MANHOLE_PLANNING_EXPORT PlannerConfig {
  /// Half extents of the local sampling box around the robot [m] (published: ±7.5 x ±7.5 x ±7); it is
  /// clipped to the map's bounds.
  Eigen::Vector3d local_box_half_m = Eigen::Vector3d(7.5, 7.5, 7.0);
  double edge_min_m = 0.2;          ///< Shortest edge [m] (published 0.2).
  double edge_max_m = 3.0;          ///< Longest edge; a farther sample is pulled in to this [m] (published 3.0).
  double rrg_radius_m = 2.0;        ///< RRG: extra edges to vertices within this [m] (published 2).
  /// RRG: at most this many of them, nearest first. In a 3 x 3.6 m compartment nearly all 400 vertices
  /// are within 2 m of each other: unlimited, one iteration checked ~20 000 edges (240 ms); 10 keeps
  /// the shortest paths within a few % of the dense graph's (docs/planning.md).
  int max_rrg_neighbours = 10;
  int max_vertices = 400;           ///< Vertex limit, the robot's included (published 400).
  int max_samples = 6000;           ///< Sampling attempts per iteration (bounds the time in cluttered maps).
  /// Robot radius [m]: 0.19 m as RMF-Owl. Every vertex and edge keeps this sphere in free voxels.
  double robot_radius_m = 0.19;
  /// Added to the robot radius in the free-space checks [m]: path-following error and the voxels'
  /// coarseness; it also keeps the robot off a 0.6 m manhole's voxels.
  double safety_margin_m = 0.10;
  double gain_range_m = 3.5;        ///< Gain rays' length [m] (published 3.5).
  double gain_azimuth_step_deg = 7.0;     ///< Gain ray grid over azimuth [deg] (published 7°, 360°).
  double gain_elevation_step_deg = 7.0;   ///< Over elevation [deg] (published 7°).
  double gain_elevation_half_fov_deg = 45.0;  ///< Elevations in ±this [deg] (the OS0's 90°).
  /// λ of the path gain Σ Γ · exp(−λ · distance) [1/m] (published 0.04).
  double distance_decay_per_m = 0.04;
  /// Γ_L,th as a share: a vertex whose unknown ray-voxels are at least this fraction of the voxels its
  /// rays pass is a frontier (published 0.005). No frontier vertex = explored.
  double frontier_unknown_fraction = 0.005;
  /// A frontier also needs at least this many unknown voxels, whatever its fraction (a vertex whose rays
  /// mostly end on near walls passes few voxels): with the 663-ray grid, 0.005 of the ~8000 voxels an
  /// open vertex's rays pass is 40.
  int frontier_min_unknown = 40;
  /// The commanded path is cut at this length [m] (the robot re-plans at its end).
  double max_path_length_m = 2.5;
  /// Openings (manholes) may not be passed while exploring: no edge crosses a keep-out opening's
  /// rectangle grown by R = robot radius + safety margin + this, and no vertex lies within R of it [m].
  double keep_out_margin_m = 0.3;
  std::uint64_t seed = 1;           ///< Seed of the vertex sampler.

  /// Empty when valid; otherwise "member = value: why" for the first bad member.
  [[nodiscard]] std::string validate() const;
};


/// Where the robot is, in the map's (SLAM) frame.
struct MANHOLE_PLANNING_EXPORT RobotState {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  ///< Position of the robot's centre [m].
  double yaw_rad = 0.0;                                  ///< Heading about +z [rad]; the path's first waypoint keeps it.
};

/// One waypoint of a commanded path.
struct MANHOLE_PLANNING_EXPORT Waypoint {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  ///< Map frame [m].
  double yaw_rad = 0.0;  ///< Heading to keep on arrival (along the path's last segment).
};

/// A vertex of the last graph, for inspection and pictures.
struct MANHOLE_PLANNING_EXPORT GraphVertex {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  ///< Map frame [m].
  double gain = 0.0;              ///< Γ_L: unknown ray-voxels x voxel volume [m³].
  int unknown = 0;                ///< Unknown ray-voxels.
  double unknown_fraction = 0.0;  ///< unknown / (unknown + free) over all its rays.
  bool frontier = false;          ///< unknown_fraction ≥ frontier_unknown_fraction and unknown ≥ frontier_min_unknown.
  double distance_m = 0.0;        ///< Shortest path length from the robot (∞ unreachable).
  double path_gain = 0.0;         ///< Σ over the path to it of Γ · exp(−λ · distance).
};

/// What one planning iteration decided, and the numbers behind it.
struct MANHOLE_PLANNING_EXPORT PlanResult {
  bool explored = false;         ///< No frontier vertex: the local volume is explored (path empty).
  std::string reason;            ///< E.g. "exploration complete: max unknown fraction 0.0031 < 0.005".
  std::vector<Waypoint> path;    ///< From the robot's position to the chosen vertex, cut at max_path_length_m.
  double path_length_m = 0.0;    ///< Length of `path` (at most max_path_length_m) [m].
  double best_path_gain = 0.0;   ///< path_gain of the chosen vertex (0 when explored).
  double max_unknown_fraction = 0.0;  ///< Over all vertices.
  double explored_volume_m3 = 0.0;    ///< Known (free + occupied) volume of the local region the iteration saw [m³].
  std::size_t frontier_vertices = 0;  ///< Vertices that are frontiers (GraphVertex::frontier).
  std::size_t vertices = 0;           ///< Vertices of the graph, the robot's included.
  std::size_t edges = 0;              ///< Edges of the graph.
  std::size_t samples = 0;            ///< Sampling attempts.
  std::size_t rejected_keep_out = 0;  ///< Vertices or edges refused by a keep-out opening.
  std::size_t rejected_not_free = 0;  ///< Samples whose robot sphere was not all free voxels.
  std::size_t rejected_edge = 0;      ///< Samples whose edge to the nearest vertex was not free.
  double time_ms = 0.0;               ///< Wall time of the iteration (reported, never used to decide).
  /// snapshot_ms: part of time_ms spent on the map snapshot of the local region and its clearance table [ms].
  double snapshot_ms = 0.0, graph_ms = 0.0, gain_ms = 0.0, search_ms = 0.0;  ///< search_ms: Dijkstra and the path gains [ms].
  std::vector<GraphVertex> graph;     ///< Every vertex (0 = the robot).
  std::vector<std::pair<std::size_t, std::size_t>> graph_edges;  ///< Every edge as a pair of indices into `graph`.
};
/// \var PlanResult::graph_ms
/// Part of time_ms spent building the random geometric graph: sampling, vertex and edge checks [ms].
///
/// \var PlanResult::gain_ms
/// Part of time_ms spent computing every vertex's volumetric gain [ms].

/// Built once from a validated config; plan() is called once per iteration. Not thread-safe (it keeps
/// its sampler and gain-ray tables); use one per thread. Deterministic: the same
/// config (seed), the same sequence of maps, states and keep-outs give the same paths.
class MANHOLE_PLANNING_EXPORT ExplorationPlanner {
 public:
  /// invalid_config (the message names the member) unless config.validate() is empty.
  [[nodiscard]] static Result<ExplorationPlanner> create(PlannerConfig config = {});

  ExplorationPlanner();  ///< Default configuration.
  ~ExplorationPlanner();
  /// Takes over `other`'s configuration, sampler and ray tables. The moved-from planner holds nothing: it
  /// may only be destroyed or assigned to (any other call on it is undefined).
  ExplorationPlanner(ExplorationPlanner&&) noexcept;
  /// Takes over `other`'s state (as the move constructor).
  ExplorationPlanner& operator=(ExplorationPlanner&&) noexcept;

  /// One iteration. Errors: invalid_argument (non-finite state), start_not_free (the robot's checked
  /// sphere is not all free voxels), no_vertex (nothing sampled survived), no_path (frontiers exist but
  /// none is reachable with positive gain). `explored` is a success with an empty path.
  [[nodiscard]] Result<PlanResult> plan(const VolumetricMap& map, const RobotState& state,
                                        std::span<const KeepOut> keep_out = {});

  /// The volumetric gain of one position (the same rays and counting as plan(): from the centre of the
  /// voxel holding it, voxel by voxel to gain_range_m, unknown voxels counted until the first occupied
  /// one or the map's bounds) on the map.
  [[nodiscard]] GraphVertex gain_at(const VolumetricMap& map, const Eigen::Vector3d& position_m) const;
  /// The same on a snapshot.
  [[nodiscard]] GraphVertex gain_at(const OccupancyGrid& grid, const Eigen::Vector3d& position_m) const;

  /// With R = robot radius + safety margin + keep_out_margin_m: false when a→b crosses a keep-out
  /// opening's plane inside its rectangle grown by R, or ends within R of that grown rectangle's plane
  /// (inside its outline). A start inside is allowed (on the plane too), so that a robot that came near
  /// an opening before it was detected can back away. A keep-out whose normal has no length is skipped;
  /// one whose width axis has none in the plane keeps out the disc of half its diagonal (+ R).
  [[nodiscard]] bool clear_of_keep_out(const Eigen::Vector3d& a_m, const Eigen::Vector3d& b_m,
                                       std::span<const KeepOut> keep_out) const noexcept;

  /// The (validated) configuration the planner was created with.
  [[nodiscard]] const PlannerConfig& config() const noexcept;
  /// The radius every vertex and edge is checked with: robot_radius_m + safety_margin_m.
  [[nodiscard]] double check_radius_m() const noexcept;

  struct Impl;

 private:
  explicit ExplorationPlanner(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace manhole::planning
