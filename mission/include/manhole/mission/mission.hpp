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
#include <manhole/planning/seen_free.hpp>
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

/// Why a mission call did or did not produce a value.
enum class Status {
  ok,                ///< `value()` holds the result.
  invalid_config,    ///< A member is out of range (named).
  invalid_input,     ///< A bad frame, pose or time (the mission kept its state).
  internal_error,    ///< Memory ran out or a library failed inside a step; the message says which.
};
/// Stable lower-case name of a status, e.g. "invalid_input"; "unknown" for a value outside the enum.
[[nodiscard]] MANHOLE_MISSION_EXPORT std::string_view to_string(Status status) noexcept;
/// A value of type T or the mission Status (and message) saying why there is none (geometry::Result).
template <class T>
using Result = geometry::Result<T, Status>;

/// The states of Fig. 2: `explore` the current compartment; `align`: fly to a manhole's view pose;
/// `verify`: re-detect it for t_v; `traverse`: fly the checked straight path through it; `home`: the
/// last leg back to the start (GBPlanner's return-to-home; the traversed manholes on the way are
/// aligned to, re-detected and passed like any other); `land` (final): at home, or in place when no
/// way home is left, with `return_home` off, or after an internal error.
enum class Phase { explore, align, verify, traverse, land, home };
/// The phase's name, e.g. "verify"; "unknown" for a value outside the enum.
[[nodiscard]] MANHOLE_MISSION_EXPORT std::string_view to_string(Phase phase) noexcept;

/// What became of a confirmed manhole: `candidate` (not yet tried), `traversed`, `false_manhole` (fewer
/// than n_min re-detections within t_v from a pose that sees it, and the returns at its place met a
/// plate in n_min frames), `blocked` (the traversal check failed against the raw points),
/// `unreachable` (no view pose could be reached, directly or through traversed manholes, or passing a
/// traversed manhole on the way to it failed), `unverified` (re-detection failed, but from no pose that
/// had the opening in view and in line of sight, or the returns looked through its place, or no plate
/// was shown there: it is not called false; SAF-003), `off_catalogue` (re-detection failed, but the detector found a rim at the opening's place in
/// n_min or more frames and refused it only for its size: an opening of a size outside the catalogue,
/// never traversed and never called false; SAF-003).
enum class ManholeStatus { candidate, traversed, false_manhole, blocked, unreachable, unverified, off_catalogue, duplicate };
/// The status's name, e.g. "false_manhole"; "unknown" for a value outside the enum.
[[nodiscard]] MANHOLE_MISSION_EXPORT std::string_view to_string(ManholeStatus status) noexcept;

/// The mission's parameters: the sub-modules' configurations and the state machine's own.
struct MANHOLE_MISSION_EXPORT MissionConfig {
  planning::MapConfig map;                 ///< Set its bounds to the tank's envelope.
  planning::PlannerConfig explorer;        ///< Exploration (robot radius shared with `aligner`).
  planning::PointPlannerConfig aligner;    ///< Paths to the alignment points.
  detection::DetectorConfig detector;     ///< The detector run on every frame given to step().
  detection::TrackerConfig tracker;        ///< Its n_min confirms a manhole and its re-detection.
  double standoff_m = 1.0;                 ///< ℓ: alignment points and the end of the traversal [m] (also view.standoff_m).
  /// Where re-detection is done from: a wall manhole from its alignment point, a deck manhole from the
  /// side, where the whole opening is inside the sensor's beams (planning::view_poses).
  planning::ViewConfig view;
  /// Take view.min/max_elevation_deg from the first frame's sensor geometry (its lowest and highest
  /// ray); off, the configured limits are used (an integrator passing detections has no frames).
  bool fov_from_frames = true;
  int max_route_attempts = 6;              ///< View poses tried per candidate before it is unreachable.
  /// A selection whose route fails because the robot's own position is not free in the map (SAF-005: a
  /// transient, not the candidate's fault) goes back to exploring and selects again, this many times in
  /// a row before the candidate is `unreachable`.
  int transient_retries = 5;
  double verify_time_s = 3.0;              ///< t_v: re-detection window after aligning [s] (30 frames at 10 Hz); in (0, 60].
  /// During t_v the robot rises and sinks this much about its view pose and returns to it, so that the
  /// beam rows (1.4° apart) fall on the opening's edges at different places and the mean of the fresh
  /// detections is not one view's beam-gap quantisation (docs/mission.md) [m]. A controller counts a
  /// waypoint reached within its tolerance (5 cm for closedloop::Vehicle), so the swept height is this
  /// less that tolerance on each side. The robot hovers instead where the map does not hold the robot
  /// sphere (aligner radius and margin) free over the whole sweep. 0: hover.
  double verify_sweep_m = 0.10;
  double traverse_margin_m = 0.03;         ///< The robot sphere must clear every raw point by this [m].
  /// When the pass from ℓ to ℓ is refused, these standoffs of its far end (and, from a view pose off
  /// the axis, of the point where it joins the axis) are tried, in order, each checked exactly as ℓ is
  /// (raw returns and seen free): a whole-cube voxel of a pipe 0.23 m from the alignment point, a plate
  /// 1.2 m beyond the opening, refused passes the raw returns cleared by 0.29 m (generated tanks 58,
  /// 132) [m]. Each in [0.5, 3]; empty: ℓ only.
  std::vector<double> pass_standoffs_m{0.9, 0.8, 1.1, 1.2};
  int clearance_frames = 5;                ///< Raw points of this many latest frames are checked.
  /// Returns closer than this to the sensor are the robot's own (its cage at 0.25-0.32 m, plus range
  /// noise) and are not obstacles to the traversal [m].
  double own_returns_radius_m = 0.45;
  int completion_rounds = 2;               ///< Consecutive `explored` answers that end an exploration.
  double retry_after_s = 0.5;              ///< Hover this long after a planner failure [s]; in [0, 60].
  int max_consecutive_failures = 40;       ///< Then the exploration of that compartment is given up.
  int keep_out_min_detections = 2;         ///< Tracker sets this large are keep-outs while exploring.
  double start_free_radius_m = 0.5;        ///< Marked free at take-off, where not seen occupied [m]; in [0, 2].
  /// When the space beyond an opening is not observed (a deck manhole viewed from the side: a level
  /// OS0's ±45° beams cannot see the column over it), the robot flies to the alignment point on its side
  /// and hovers this long, so that its sensors (an upward or downward depth camera, StepInput::map_frames)
  /// observe it, then checks again; still unknown: `blocked: beyond not observed` (SAF-001) [s].
  double observe_beyond_s = 1.0;
  /// SAF-003: a rim of a catalogue size at the place of the manhole being re-detected, refused only
  /// because too few of its inside returns look through (detection::Reason::not_open_behind), with at
  /// least this share looking through, is an opening with something near beyond it (a wall 0.1-0.3 m past
  /// a deck manhole seen at 30°), not a plate: in n_min frames it sends the robot to another view pose,
  /// never to `false_manhole`. A plate or a blind recess shallower than detector.min_depth_behind_m is
  /// open ~0 % (range noise aside). In [0, detector.min_open_fraction).
  double partly_open_fraction = 0.25;
  /// Glimpses (SAF-003, no real manhole left unseen): the rims the detector saw and did not confirm (an
  /// accepted detection of a set below n_min, a rim of a catalogue size refused as open in part, or one
  /// refused for its size within twice detector.size_tolerance_m of a catalogue size) gather in a tracker
  /// of their own (glimpses()). When no candidate is left, each glimpse set of at least this many frames
  /// that lies on no known manhole's opening becomes a candidate, viewed like one (a deck manhole glimpsed
  /// at the edge of the beams or with something near beyond it while exploring, never confirmed: generated
  /// tanks 81, 99, 118). The real ones missed there gathered 90-355 frames over their missions, the sets
  /// that were no manhole mostly 2-20 (a set lasts the whole mission): 20 frames (2 s of 10 Hz frames)
  /// keeps the flight spent on nothing small. 0: off.
  int glimpse_min_frames = 20;
  /// View poses a glimpse is re-detected from before it is `unverified` (it is never `false_manhole`:
  /// nothing claimed it was a manhole). In [1, 20].
  int glimpse_views = 2;
  /// SAF-003: from the side a rim refused for its size is an opening outside the catalogue only when two
  /// side views measure the same size (within detector.size_tolerance_m on both sides): a deck manhole
  /// 3 cm from a wall measured 0.82 x 0.48 m from one side view and 1.21 x 0.48 m from the next
  /// (generated tank 84, a 0.8 x 0.6 m manhole called off the catalogue). Side views that disagree are
  /// tried up to this many, then it is `unverified`. In [2, 20].
  int off_catalogue_side_views = 4;
  /// Home again: when no untraversed confirmed manhole is left (or the flight time runs short), fly back
  /// to the start through the traversed manholes, re-detecting each before passing it, and land within
  /// `home_tolerance_m` of it. Off (`manhole mission --land-in-place`): land where the last
  /// exploration ended, as the paper does.
  bool return_home = true;
  double home_tolerance_m = 0.5;           ///< Landed this close to the start counts as home [m].
  /// Flight-time budget [s] (0: none). The robot turns home when the time flown plus the estimated
  /// time home plus `home_margin_s` reaches it; what it had not explored then is left for the next
  /// flight (the candidates keep their status, with the reason).
  double flight_time_s = 0.0;
  double home_margin_s = 60.0;             ///< Reserve kept on top of the estimated time home [s].
  /// Speed assumed for the estimate of the time home [m/s]. The estimate retraces every traversed
  /// manhole in reverse order from the robot (an upper bound: the route home passes a subset) and adds
  /// t_v plus the 2ℓ straight pass for each.
  double route_speed_mps = 0.4;
  /// Empty when valid; otherwise names the member (the sub-configs' own messages included).
  [[nodiscard]] std::string validate() const;
};

/// One step's input: the time, the SLAM pose and, when a frame arrived, either the frame (the mission
/// runs the detector) or its detections and world points (an integrator with its own detector, or a
/// test). `path_done`: the vehicle finished the last commanded path.
struct MANHOLE_MISSION_EXPORT StepInput {
  std::int64_t time_ns = 0;                                ///< Time of the step; never decreasing [ns].
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();    ///< Robot position from SLAM, map frame [m].
  double yaw_rad = 0.0;                                    ///< Robot heading from SLAM [rad].
  bool path_done = true;                                   ///< The vehicle finished the last commanded path.
  const sensor::Frame* frame = nullptr;                    ///< Integrated and detected when set.
  std::span<const detection::Detection> detections = {};   ///< Used when frame is null.
  std::span<const Eigen::Vector3d> points_m = {};          ///< World returns, with `detections`.
  Eigen::Vector3d points_origin_m = Eigen::Vector3d::Zero();  ///< Where `points_m` were seen from.
  /// Further frames of this step (e.g. depth cameras looking up and down), each with its own pose,
  /// integrated into the map only: not run through the detector, not in the traversal's raw returns.
  std::span<const sensor::Frame> map_frames = {};
};

/// What the vehicle should do now.
struct MANHOLE_MISSION_EXPORT Command {
  /// What to do: `hover` (hold position), `follow` (fly `path`), `land`.
  enum class Kind { hover, follow, land } kind = Kind::hover;  ///< What to do now.
  std::vector<planning::Waypoint> path;   ///< For follow.
  bool new_path = false;                  ///< This step commanded a new path.
};

/// One change of phase, as recorded by the mission.
struct MANHOLE_MISSION_EXPORT Transition {
  double t_s = 0.0;               ///< StepInput::time_ns of the step that made it, in seconds [s].
  Phase from = Phase::explore;    ///< The phase left.
  Phase to = Phase::explore;      ///< The phase entered.
  std::string reason;             ///< Why, with the numbers behind it (e.g. the planner's or the check's message).
};

/// A confirmed manhole (a tracker set with n_min members) and what the mission made of it.
struct MANHOLE_MISSION_EXPORT MissionManhole {
  std::uint64_t tracker_id = 0;           ///< Id of its set in tracker().
  planning::Opening opening;              ///< Re-estimated from the re-detection when verified.
  ManholeStatus status = ManholeStatus::candidate;  ///< What became of it so far.
  std::size_t verify_detections = 0;      ///< Fresh detections within t_v.
  double clearance_m = 0.0;               ///< Measured before traversal (0 when not checked).
  std::string reason;                     ///< Why it has its status: the verification's, check's or route's message (empty until tried).
  bool view_on_axis = true;               ///< Re-detected from its alignment point (false: from the side).
  /// View poses from which re-detection failed without the opening in line of sight: not used again.
  std::vector<Eigen::Vector3d> views_refused;
  /// Side views (off the axis) that had the opening in view and in line of sight and saw nothing: the
  /// second makes it `false_manhole`.
  int side_views_blank = 0;
  /// Frames of the last re-detection (within t_v) in which the detector found a rim at the opening's place
  /// (within detector.duplicate_radius_m of its centre) and refused it only for its size (size_mismatch).
  std::size_t verify_off_catalogue = 0;
  /// Side views in which the rim at its place was refused only for its size: the second (or a frontal
  /// view) makes it `off_catalogue`; an oblique view measures a deck manhole's far side poorly.
  int side_views_off_catalogue = 0;
  /// Median size (long, short) of the rims refused for their size in the last such side view [m].
  Eigen::Vector2d off_catalogue_size_m = Eigen::Vector2d::Zero();
  /// Frames of the last re-detection in which the rim at the opening's place was of a catalogue size and
  /// refused only as not open behind, open in part (MissionConfig::partly_open_fraction).
  std::size_t verify_partly_open = 0;
  /// Frames of the last re-detection in which the returns through the opening's place (planning::
  /// look_through) went on beyond its plane (open fraction >= detector.min_open_fraction): n_min of them
  /// are an opening, whatever the detector made of its rim.
  std::size_t verify_looked_through = 0;
  /// Frames of the last re-detection in which they met a plate there (open fraction < partly_open_fraction):
  /// `false_manhole` needs n_min of them (SAF-003).
  std::size_t verify_closed = 0;
  /// Views that saw it in part (a re-detection, fewer than n_min, or n_min frames of a rim at its place
  /// refused for its size or as open in part): evidence of an opening that a later blank view does not
  /// undo. While > 0 it is never `false_manhole` (SAF-003).
  int views_in_part = 0;
  /// Made a candidate from a glimpse set (MissionConfig::glimpse_min_frames), not from a confirmed tracker
  /// set: never `false_manhole`, `unverified` after MissionConfig::glimpse_views failed views.
  bool from_glimpse = false;
  /// `tracker_id` is still the id of its set in glimpses(); once a tracker set at its place is confirmed
  /// (by the re-detection) it takes that set's id and this is false.
  bool glimpse = false;
};

/// The exploration's keep-outs: every tracker set with at least `min_detections` members, as a square
/// of its larger side (a set has no width axis), so the exploration never passes a manhole.
[[nodiscard]] MANHOLE_MISSION_EXPORT std::vector<planning::KeepOut> keep_outs(const detection::Tracker& tracker, std::size_t min_detections);

/// The mission state machine (see the file comment). Not thread-safe; step() is called once per
/// frame (or per detections update) with the current time and SLAM pose.
class MANHOLE_MISSION_EXPORT Mission {
 public:
  /// Builds the map, planners, detector and tracker. Before validation, aligner.robot_radius_m is set to
  /// explorer.robot_radius_m and view.standoff_m to standoff_m. invalid_config (the message names the
  /// member) unless config.validate() is empty.
  [[nodiscard]] static Result<Mission> create(MissionConfig config);
  ~Mission();
  /// Takes over `other`'s state. The moved-from mission holds nothing: it may only be destroyed or
  /// assigned to (any other call on it is undefined).
  Mission(Mission&&) noexcept;
  /// Takes over `other`'s state (as the move constructor).
  Mission& operator=(Mission&&) noexcept;

  /// One step. invalid_input for a non-finite pose, time going backwards, or a frame the map or the
  /// detector refuses (the state is kept); internal_error when memory runs out or a library fails inside
  /// the step: the map may then hold part of the frame, so the mission lands (failed() is true, every
  /// later step commands land; SAF-006). Never throws. Every path commanded was checked seen free
  /// first (SAF-001).
  [[nodiscard]] Result<Command> step(const StepInput& input);

  /// The current phase.
  [[nodiscard]] Phase phase() const noexcept;
  /// Whether the mission has decided to land (every later step() commands land).
  [[nodiscard]] bool landed() const noexcept;
  /// It landed because of an internal error (SAF-006): the reason is the last transition's.
  [[nodiscard]] bool failed() const noexcept;
  /// The manhole being aligned to, verified or traversed (null in explore and land).
  [[nodiscard]] const MissionManhole* target() const noexcept;
  /// Paths a planner produced that the seen-free check (SAF-001) refused before they were commanded.
  [[nodiscard]] std::size_t refused_paths() const noexcept;
  /// Every phase change so far, in order.
  [[nodiscard]] const std::vector<Transition>& transitions() const noexcept;
  /// Every confirmed manhole so far, in the order they were confirmed.
  [[nodiscard]] const std::vector<MissionManhole>& manholes() const noexcept;
  /// The volumetric map built from the frames (or points) given so far.
  [[nodiscard]] const planning::VolumetricMap& map() const noexcept;
  /// The tracker the detections are associated by.
  [[nodiscard]] const detection::Tracker& tracker() const noexcept;
  /// The glimpses' tracker (MissionConfig::glimpse_min_frames): every rim seen and not confirmed.
  [[nodiscard]] const detection::Tracker& glimpses() const noexcept;
  /// The configuration in use: as given to create(), with the radius and standoff it copies and, with
  /// fov_from_frames, view's elevation limits taken from the first frame with a sensor geometry (when
  /// those limits validate).
  [[nodiscard]] const MissionConfig& config() const noexcept;
  /// The traversed manholes, in order: the portals routes may pass again.
  [[nodiscard]] const std::vector<planning::Portal>& portals() const noexcept;

  struct Impl;

 private:
  explicit Mission(std::unique_ptr<Impl> impl);
  [[nodiscard]] Result<Command> step_guarded(const StepInput& input);
  std::unique_ptr<Impl> impl_;
};

}  // namespace manhole::mission
