// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// The ballast-tank world built from a validated Scenario: a triangulated surface for ray casting
/// (walls with rectangular or rounded openings split into rectangles and triangles, opening sides,
/// recess pockets, obstacle boxes) and the analytic description it came from, as ground truth.

#include <manhole/sim/export.hpp>
#include <manhole/sim/mesh.hpp>
#include <manhole/sim/scenario.hpp>
#include <manhole/sim/status.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace manhole::sim {

/// Ground truth of one opening (a manhole, or a blind recess that must not be detected as one).
/// Its frame: x = normal, y = width axis, z = height axis = normal × width axis (right-handed; on a
/// vertical plate z points up).
struct MANHOLE_SIM_EXPORT OpeningTruth {
  std::string id;                    ///< Manhole or recess id.
  bool blind = false;                ///< True for a recess (closed at depth_m), false for a manhole.
  std::string from_compartment;      ///< Manhole: between[0]; recess: its compartment.
  std::string to_compartment;        ///< Manhole: between[1]; recess: empty.
  Eigen::Vector3d center_m = Eigen::Vector3d::Zero();       ///< On the plate mid-plane (the box face) [m].
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();        ///< Manhole: from → to; recess: into its compartment.
  Eigen::Vector3d width_axis = Eigen::Vector3d::UnitY();    ///< Unit, along width_m (rotation applied).
  Eigen::Vector3d height_axis = Eigen::Vector3d::UnitZ();   ///< Unit, along height_m.
  double width_m = 0.0;              ///< [m].
  double height_m = 0.0;             ///< [m].
  double corner_radius_m = 0.0;      ///< [m].
  double depth_m = 0.0;              ///< Manhole: the plate thickness; recess: pocket depth behind the surface [m].
  double plate_thickness_m = 0.0;    ///< [m].

  /// Pose of the opening frame in the world (translation = center_m).
  [[nodiscard]] Eigen::Isometry3d pose() const;
  /// Centre of the rim as seen from `compartment` (on its wall surface, half a plate from the
  /// mid-plane, towards that compartment) [m]; center_m for a compartment that is neither side.
  [[nodiscard]] Eigen::Vector3d rim_center_seen_from(const std::string& compartment) const;
};

/// A valid scenario as geometry. Immutable once made.
class MANHOLE_SIM_EXPORT World {
 public:
  /// Validates (validate_scenario) and triangulates. invalid_scenario with the validation message.
  [[nodiscard]] static Result<World> make(Scenario scenario);

  [[nodiscard]] const Scenario& scenario() const noexcept { return scenario_; }
  /// Every triangle of the world, world frame.
  [[nodiscard]] const TriangleMesh& mesh() const noexcept { return mesh_; }
  /// Manholes first (scenario order), then recesses.
  [[nodiscard]] const std::vector<OpeningTruth>& openings() const noexcept { return openings_; }
  /// Index of the compartment whose free interior (inside its wall surfaces) contains `point_m`,
  /// or nullopt (in a plate, an opening's depth, or outside). Obstacles are not subtracted.
  [[nodiscard]] std::optional<std::size_t> compartment_at(const Eigen::Vector3d& point_m) const;
  /// Like compartment_at, as the id ("" when none).
  [[nodiscard]] std::string compartment_id_at(const Eigen::Vector3d& point_m) const;
  /// Inner surface box of compartment i: its box shrunk by half a plate [m]. For an index beyond the
  /// compartments, the empty box (isEmpty(), contains nothing): a value, never an exception.
  [[nodiscard]] Eigen::AlignedBox3d free_box(std::size_t i) const noexcept;
  /// True when the point is inside (or on) an obstacle box.
  [[nodiscard]] bool inside_obstacle(const Eigen::Vector3d& point_m) const;
  /// The scenario start as a pose: translation start_m, identity rotation (sensor x along world x).
  [[nodiscard]] Eigen::Isometry3d start_pose() const;

 private:
  World() = default;  // make() fills it; there is no public empty world
  Scenario scenario_;
  TriangleMesh mesh_;
  std::vector<OpeningTruth> openings_;
};

/// Triangle count of a rounded corner: each quarter circle is approximated by this many segments
/// (the polygon's vertices lie on the true arc, so the opening is at most r·(1 − cos(π/32)) ≈ 0.5 %
/// of r smaller than the rounded rectangle).
inline constexpr int corner_segments = 8;

}  // namespace manhole::sim
