// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// The mission of Fig. 2 as an explicit state machine: explore → (exploration complete) → select the
/// closest not-yet-traversed confirmed manhole → align → re-detect for t_v → traverse → explore the next
/// compartment → … → land when no untraversed confirmed manhole remains. Flight code: an integrator
/// drives it with real frames (or detections) and SLAM poses; time is an input, never read from a clock.
/// Every transition is recorded with its reason; nothing throws; a bad frame is a status and the mission
/// keeps its state.

#include <manhole/detection/detection.hpp>
#include <manhole/detection/detector.hpp>
#include <manhole/detection/tracker.hpp>
#include <manhole/mission/export.hpp>
#include <manhole/planning/exploration_planner.hpp>
#include <manhole/planning/route.hpp>
#include <manhole/planning/traversal.hpp>
#include <manhole/planning/volumetric_map.hpp>
#include <manhole/sensor/frame.hpp>

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace manhole::mission {

enum class Status {
  ok,
  invalid_config,    ///< A member is out of range (named).
  invalid_input,     ///< A bad frame, pose or time (the mission kept its state).
};
[[nodiscard]] MANHOLE_MISSION_EXPORT std::string_view to_string(Status status) noexcept;
template <class T>
using Result = geometry::Result<T, Status>;

/// The states of Fig. 2.
enum class Phase { explore, align, verify, traverse, land };
[[nodiscard]] MANHOLE_MISSION_EXPORT std::string_view to_string(Phase phase) noexcept;

/// What became of a confirmed manhole.
enum class ManholeStatus { candidate, traversed, false_manhole, blocked, unreachable };
[[nodiscard]] MANHOLE_MISSION_EXPORT std::string_view to_string(ManholeStatus status) noexcept;

struct MANHOLE_MISSION_EXPORT MissionConfig {
  planning::MapConfig map;                 ///< Set its bounds to the tank's envelope.
  planning::PlannerConfig explorer;        ///< Exploration (robot radius shared with `aligner`).
  planning::PointPlannerConfig aligner;    ///< Paths to the alignment points.
  detection::DetectorConfig detector;
  detection::TrackerConfig tracker;        ///< Its n_min confirms a manhole and its re-detection.
  double standoff_m = 1.0;                 ///< ℓ: alignment points and the end of the traversal [m] (also view.standoff_m).
  /// Where re-detection is done from: a wall manhole from its alignment point, a deck manhole from the
  /// side, where the whole opening is inside the sensor's beams (planning::view_poses).
  planning::ViewConfig view;
  /// Take view.min/max_elevation_deg from the first frame's sensor geometry (its lowest and highest
  /// ray); off, the configured limits are used (an integrator passing detections has no frames).
  bool fov_from_frames = true;
  int max_route_attempts = 6;              ///< View poses tried per candidate before it is unreachable.
  double verify_time_s = 3.0;              ///< t_v: re-detection window after aligning [s] (30 frames at 10 Hz).
  double traverse_margin_m = 0.03;         ///< The robot sphere must clear every raw point by this [m].
  int clearance_frames = 5;                ///< Raw points of this many latest frames are checked.
  /// Returns closer than this to the sensor are the robot's own (its cage at 0.25-0.32 m, plus range
  /// noise) and are not obstacles to the traversal [m].
  double own_returns_radius_m = 0.45;
  int completion_rounds = 2;               ///< Consecutive `explored` answers that end an exploration.
  double retry_after_s = 0.5;              ///< Hover this long after a planner failure [s].
  int max_consecutive_failures = 40;       ///< Then the exploration of that compartment is given up.
  int keep_out_min_detections = 2;         ///< Tracker sets this large are keep-outs while exploring.
  double start_free_radius_m = 0.5;        ///< Marked free at take-off [m].
  /// Empty when valid; otherwise names the member (the sub-configs' own messages included).
  [[nodiscard]] std::string validate() const;
};

/// One step's input: the time, the SLAM pose and, when a frame arrived, either the frame (the mission
/// runs the detector) or its detections and world points (an integrator with its own detector, or a
/// test). `path_done`: the vehicle finished the last commanded path.
struct MANHOLE_MISSION_EXPORT StepInput {
  std::int64_t time_ns = 0;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
  bool path_done = true;
  const sensor::Frame* frame = nullptr;                    ///< Integrated and detected when set.
  std::span<const detection::Detection> detections = {};   ///< Used when frame is null.
  std::span<const Eigen::Vector3d> points_m = {};          ///< World returns, with `detections`.
  Eigen::Vector3d points_origin_m = Eigen::Vector3d::Zero();  ///< Where `points_m` were seen from.
};

/// What the vehicle should do now.
struct MANHOLE_MISSION_EXPORT Command {
  enum class Kind { hover, follow, land } kind = Kind::hover;
  std::vector<planning::Waypoint> path;   ///< For follow.
  bool new_path = false;                  ///< This step commanded a new path.
};

struct MANHOLE_MISSION_EXPORT Transition {
  double t_s = 0.0;
  Phase from = Phase::explore;
  Phase to = Phase::explore;
  std::string reason;
};

struct MANHOLE_MISSION_EXPORT MissionManhole {
  std::uint64_t tracker_id = 0;
  planning::Opening opening;              ///< Re-estimated from the re-detection when verified.
  ManholeStatus status = ManholeStatus::candidate;
  std::size_t verify_detections = 0;      ///< Fresh detections within t_v.
  double clearance_m = 0.0;               ///< Measured before traversal (0 when not checked).
  std::string reason;
  bool view_on_axis = true;               ///< Re-detected from its alignment point (false: from the side).
};

/// The exploration's keep-outs: every tracker set with at least `min_detections` members, as a square
/// of its larger side (a set has no width axis), so the exploration never passes a manhole.
[[nodiscard]] MANHOLE_MISSION_EXPORT std::vector<planning::KeepOut> keep_outs(const detection::Tracker& tracker, std::size_t min_detections);

class MANHOLE_MISSION_EXPORT Mission {
 public:
  [[nodiscard]] static Result<Mission> create(MissionConfig config);
  ~Mission();
  Mission(Mission&&) noexcept;
  Mission& operator=(Mission&&) noexcept;

  /// One step. invalid_input for a non-finite pose, time going backwards, or a frame the map or the
  /// detector refuses (the state is kept).
  [[nodiscard]] Result<Command> step(const StepInput& input);

  [[nodiscard]] Phase phase() const noexcept;
  [[nodiscard]] bool landed() const noexcept;
  [[nodiscard]] const std::vector<Transition>& transitions() const noexcept;
  [[nodiscard]] const std::vector<MissionManhole>& manholes() const noexcept;
  [[nodiscard]] const planning::VolumetricMap& map() const noexcept;
  [[nodiscard]] const detection::Tracker& tracker() const noexcept;
  [[nodiscard]] const MissionConfig& config() const noexcept;
  /// The traversed manholes, in order: the portals routes may pass again.
  [[nodiscard]] const std::vector<planning::Portal>& portals() const noexcept;

  struct Impl;

 private:
  explicit Mission(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace manhole::mission
