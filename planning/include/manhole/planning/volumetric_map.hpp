// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// The volumetric map: an OctoMap occupancy octree fed with LiDAR frames (returns in the world by the
/// frame's pose, free space along each ray), queried for the robot's safety (unknown is never free)
/// and for exploration gain, and written as .bt (octovis), PLY and a top-down PNG. OctoMap's headers
/// stay in the .cpp (pimpl).

#include <manhole/planning/export.hpp>
#include <manhole/planning/occupancy_grid.hpp>
#include <manhole/planning/status.hpp>
#include <manhole/planning/voxel.hpp>
#include <manhole/sensor/frame.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstddef>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace manhole::planning {

/// How a frame's rays become voxel updates (measured in docs/planning.md; the default is the fastest).
enum class Insertion {
  batched,              ///< Ours over OctoMap's key rays: returns de-duplicated per voxel, one ray per end voxel, free-only rays
                        ///< past max_range_m or the bounds; a ray's last 2 voxels free no voxel the map holds occupied.
  point_cloud,          ///< octomap::OcTree::insertPointCloud(..., discretize = false), BBX limit on.
  point_cloud_discrete, ///< octomap::OcTree::insertPointCloud(..., discretize = true), BBX limit on.
};

/// "batched", "point_cloud", "point_cloud_discrete".
[[nodiscard]] MANHOLE_PLANNING_EXPORT std::string_view to_string(Insertion insertion) noexcept;

/// The map's parameters. Probabilities are OctoMap's defaults, which its authors tuned for LiDAR.
struct MANHOLE_PLANNING_EXPORT MapConfig {
  /// Voxel edge [m]. 0.2 as the paper's Voxblox map: at it a 0.6 x 0.8 m manhole is mostly not free
  /// space (the paper's premise for detecting it explicitly). 0.05 ≤ res ≤ 1.
  double resolution_m = 0.2;
  /// Returns farther than this are not integrated as occupied; the ray up to it is free [m]. 5 m as the
  /// published detector's range image: compartments are 2.4-3.6 m across.
  double max_range_m = 5.0;
  /// Returns closer than this are the robot itself and are skipped [m]. The cage struts stand 0.25 m out
  /// and ±0.2 m high, up to 0.32 m from the sensor; with the beams' 28 mm offset and σ 1.5 cm range noise
  /// a strut return reached 0.364 m (0.35 let 11 of 100 first frames put the cage in the map, where a ray
  /// never takes an occupied voxel back). 0.45 as mission::MissionConfig::own_returns_radius_m.
  double min_range_m = 0.45;
  /// The mapped volume [m]: nothing outside is stored; rays stop at its faces. Set it to the tank's
  /// envelope; the default is a 40 x 40 x 15 m box around the origin.
  Eigen::Vector3d bounds_min_m = Eigen::Vector3d(-20.0, -20.0, -5.0);
  Eigen::Vector3d bounds_max_m = Eigen::Vector3d(20.0, 20.0, 10.0);  ///< Upper corner of the mapped volume [m].
  double probability_hit = 0.7;       ///< Occupancy probability of a return's voxel (OctoMap default).
  double probability_miss = 0.4;      ///< Of a voxel a ray passes (OctoMap default).
  double clamping_min = 0.1192;       ///< Lower clamp (OctoMap default).
  double clamping_max = 0.971;        ///< Upper clamp (OctoMap default).
  double occupied_threshold = 0.5;    ///< Probability at or above which a voxel is occupied.
  Insertion insertion = Insertion::batched;  ///< How rays are inserted.

  /// Occupied voxels that know their surface (docs/planning.md "Surface voxels", docs/safety.md SAF-001).
  /// The map keeps, per voxel, the moments of the returns that fell in it (count, sum, sum of outer
  /// products, sum of the unit vectors towards the sensor). A voxel whose returns lie on one plane seen
  /// from one side (the tests below) is occupied only behind that plane (VoxelSurface): the robot's
  /// sphere queries (sphere_free, segment_free, the snapshot's, path_seen_free) let a sphere come within
  /// the margin of a floor instead of stopping at its voxel's top face. Every other occupied voxel, and
  /// every unknown one, is a whole cube; box_free and cast() always use whole cubes. false: whole cubes.
  bool surface_voxels = true;
  /// A voxel's returns are one surface when their σ along its normal (√ of the covariance's smallest
  /// eigenvalue) is at most this [m]: a corner, a plate seen from both sides with a thick gap, mixed
  /// pixels are not. (0, 0.1].
  double surface_max_sigma_m = 0.02;
  /// ... and they spread at least this far across it (√ of the middle eigenvalue, also at least twice
  /// their σ along the normal) [m]: the returns of one beam's ring (a line) or of one point give no
  /// normal. 0.02 m: returns over ~7 cm of the plane in every direction. (0, 1].
  double surface_min_spread_m = 0.02;
  /// δ: the occupied part reaches this far in front of the farther of the returns' frontmost extent
  /// along the normal and their mean plane moved out by twice their σ and the normal's uncertainty over
  /// the voxel [m] (range noise: the surface between the returns). [0, 1].
  double surface_margin_m = 0.03;
  /// n_min: returns a voxel needs before its surface is used [1]. [3, 1000000].
  int surface_min_returns = 5;

  /// Empty when valid; otherwise "member = value: why" for the first bad member.
  [[nodiscard]] std::string validate() const;
};

/// What one integrate() call did.
struct MANHOLE_PLANNING_EXPORT IntegrationStats {
  std::size_t returns = 0;          ///< Valid returns in the frame.
  std::size_t too_close = 0;        ///< Skipped: closer than min_range_m (the robot itself).
  std::size_t beyond_range = 0;     ///< Past max_range_m or leaving the bounds: free up to there only.
  std::size_t end_voxels = 0;       ///< Distinct voxels holding returns (rays cast in `batched` mode).
  std::size_t occupied_updates = 0; ///< Voxel hit updates.
  std::size_t free_updates = 0;     ///< Voxel miss updates.
  std::size_t surface_updates = 0;  ///< Voxels whose return moments changed (their surface recomputed; 0 without surface_voxels).
};

/// Counts over the bounded volume.
struct MANHOLE_PLANNING_EXPORT MapStatistics {
  std::size_t free_voxels = 0;       ///< Leaf voxels at full resolution (pruned nodes counted by volume).
  std::size_t occupied_voxels = 0;   ///< Occupied voxels at full resolution (pruned nodes counted by volume).
  double free_volume_m3 = 0.0;       ///< free_voxels · res³ [m³].
  double occupied_volume_m3 = 0.0;   ///< occupied_voxels · res³ [m³].
  double known_volume_m3 = 0.0;      ///< Free + occupied: the explored volume [m³].
  std::size_t memory_bytes = 0;      ///< OctoMap's own estimate (the surface moments not included).
  std::size_t surface_voxels = 0;    ///< Occupied voxels with a surface (MapConfig::surface_voxels).
  /// Occupied voxels without one of their own that take the surface of the voxel behind them (a noise
  /// tail in front of a surface just past a voxel face; docs/planning.md "Surface voxels").
  std::size_t borrowed_surface_voxels = 0;
};

/// Not thread-safe for writes; const queries may run concurrently with each other.
class MANHOLE_PLANNING_EXPORT VolumetricMap {
 public:
  /// invalid_config (message names the member) unless config.validate() is empty.
  [[nodiscard]] static Result<VolumetricMap> create(MapConfig config = {});

  VolumetricMap();  ///< Default configuration.
  ~VolumetricMap();
  /// Takes over `other`'s octree and configuration. The moved-from map holds nothing: it may only be
  /// destroyed or assigned to (any other call on it is undefined).
  VolumetricMap(VolumetricMap&&) noexcept;
  /// Takes over `other`'s octree and configuration (as the move constructor).
  VolumetricMap& operator=(VolumetricMap&&) noexcept;
  VolumetricMap(const VolumetricMap&) = delete;
  VolumetricMap& operator=(const VolumetricMap&) = delete;

  /// Integrates a frame: each valid return, moved into the world by frame.pose, with the sensor origin
  /// (pose translation) as every ray's origin. invalid_frame for a frame sensor::check_frame refuses;
  /// internal_error when memory runs out inside OctoMap (the map may then hold part of the frame).
  /// Never throws, like every Result-returning call of this module.
  [[nodiscard]] Result<IntegrationStats> integrate(const sensor::Frame& frame);
  /// The same for world-frame returns seen from `origin_m` (invalid_argument for a non-finite origin;
  /// non-finite points are skipped and not counted as returns).
  [[nodiscard]] Result<IntegrationStats> integrate_points(const Eigen::Vector3d& origin_m,
                                                          std::span<const Eigen::Vector3d> points_m);
  /// Marks every voxel within `radius_m` of `center_m` free (inside the bounds) that is not already
  /// occupied: the space the robot stands in at take-off, which its sensor's minimum range cannot see;
  /// a return already integrated there is kept. Returns the voxels marked. invalid_argument for a
  /// non-finite centre, one farther than 1e6 m, or a radius outside [0, 10] m.
  [[nodiscard]] Result<std::size_t> set_free_sphere(const Eigen::Vector3d& center_m, double radius_m);
  /// Empties the map.
  void clear();

  /// The (validated) configuration the map was created with.
  [[nodiscard]] const MapConfig& config() const noexcept;
  /// Voxel edge, config().resolution_m [m].
  [[nodiscard]] double resolution_m() const noexcept;
  /// Bounds as a box [m].
  [[nodiscard]] Eigen::AlignedBox3d bounds() const noexcept;

  /// State of the voxel containing p (unknown outside the bounds or for a non-finite p).
  [[nodiscard]] VoxelState state(const Eigen::Vector3d& p_m) const noexcept;
  /// The surface of the occupied voxel containing p (MapConfig::surface_voxels): empty when the voxel is
  /// not occupied, its returns are not one surface seen from one side, or surface voxels are off.
  [[nodiscard]] std::optional<VoxelSurface> surface(const Eigen::Vector3d& p_m) const noexcept;
  /// See OccupancyGrid: the same queries on the octree. Every voxel whose cube comes within `radius_m`
  /// of `center_m` is free, or occupied with a surface the sphere stays in front of (VoxelSurface; false
  /// for a non-finite or negative input).
  [[nodiscard]] bool sphere_free(const Eigen::Vector3d& center_m, double radius_m) const noexcept;
  /// Every voxel whose cube meets the axis-aligned box `center_m` ± `half_extents_m` is free (false for a
  /// non-finite input or a negative half extent).
  [[nodiscard]] bool box_free(const Eigen::Vector3d& center_m, const Eigen::Vector3d& half_extents_m) const noexcept;
  /// The robot sphere of `radius_m` swept from a to b stays in free voxels or in front of occupied voxels'
  /// surfaces (as OccupancyGrid::segment_free;
  /// false for a non-finite input or a negative radius).
  [[nodiscard]] bool segment_free(const Eigen::Vector3d& a_m, const Eigen::Vector3d& b_m, double radius_m) const noexcept;
  /// Walks the ray origin + t · direction, t ∈ [0, range_m] (direction need not be unit), as
  /// OccupancyGrid::cast; an empty RayCount (counts 0, flags false) for a non-finite input, a zero
  /// direction or a negative range.
  [[nodiscard]] RayCount cast(const Eigen::Vector3d& origin_m, const Eigen::Vector3d& direction, double range_m) const noexcept;

  /// Dense copy of the voxels meeting `region` ∩ bounds, with the occupied voxels' surfaces (empty grid
  /// when they do not meet).
  [[nodiscard]] OccupancyGrid snapshot(const Eigen::AlignedBox3d& region) const;

  /// Voxel counts and volumes of the bounded volume, and OctoMap's memory estimate.
  [[nodiscard]] MapStatistics statistics() const;
  /// Centres of the occupied voxels at full resolution, in key order [m].
  [[nodiscard]] std::vector<Eigen::Vector3d> occupied_centers() const;

  /// OctoMap binary .bt (opens in octovis). io_error when it cannot be written.
  [[nodiscard]] Result<bool> write_bt(const std::string& path) const;
  /// Occupied voxel centres as an ASCII PLY (x y z float). io_error when it cannot be written.
  [[nodiscard]] Result<bool> write_occupied_ply(const std::string& path) const;
  /// Top-down PNG over the bounds, one pixel per voxel column (x right, y up), for the slab
  /// z ∈ [z_min_m, z_max_m]: occupied anywhere in the column = dark grey, else free anywhere = white,
  /// else unknown = mid grey. `path_xy` (world, optional) is drawn in red, `marks_xy` as blue dots.
  /// `scale` pixels per voxel (1..16). io_error / invalid_argument.
  [[nodiscard]] Result<bool> write_top_down_png(const std::string& path, double z_min_m, double z_max_m,
                                                std::span<const Eigen::Vector3d> path_xy = {},
                                                std::span<const Eigen::Vector3d> marks_xy = {}, int scale = 4) const;

  struct Impl;

 private:
  explicit VolumetricMap(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace manhole::planning
