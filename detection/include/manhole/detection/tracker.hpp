// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// Association of detections over time: the paper's set H (Section IV-A, last paragraph). Each new
/// detection joins the nearest set whose mean is within λ_th and whose mean normal is within θ_th
/// (normals compared modulo the 180° flip), or starts a new set; a set with at least n_min members is
/// a confirmed manhole. The re-detection step of the traversal (Section IV-B) counts the members that
/// arrived in a window [t0, t0 + t_v].
///
/// Association rule, exactly (the index below never changes it):
///   - a set S passes when ‖p − μ_S‖ ≤ λ_th ("within a distance λ_th") and
///     angle_mod_flip(n, ν_S) < θ_th ("an angle less than θ_th"), with μ_S and ν_S the set's current
///     mean position and mean normal (and n·ν_S ≠ 0: a normal exactly perpendicular to ν_S, whose flip
///     is undefined, never joins, even with θ_th = 90°);
///   - of the passing sets the one with the smallest ‖p − μ_S‖ wins; ties go to the lowest id;
///   - no passing set: a new set (or capacity_exceeded once there are max_sets sets).
/// The gates are checked against the current means only (as the paper's implementation does): a set
/// whose mean has moved may keep early members that are now farther than λ_th from it.
///
/// Nearest-set search (FLANN). A kd-tree (flann::KDTreeSingleIndex, exact, no randomness) holds one
/// point per set: the set's mean *as it was when the tree was last built* (q_S). Joining a detection
/// moves μ_S away from q_S; the tracker keeps an upper bound δ ≥ max_S ‖μ_S − q_S‖ (the largest drift
/// seen since the last build). By the triangle inequality every set with ‖p − μ_S‖ ≤ λ_th has
/// ‖p − q_S‖ ≤ λ_th + δ, so a radius search of λ_th + δ (plus a margin far above rounding error)
/// returns a superset of the passing sets; each candidate is then verified exactly against its
/// current mean. Correctness therefore never depends on the tree being fresh, only its cost does:
///   - a new set is appended with addPoints at its own position (drift 0; FLANN 1.9's single kd-tree
///     rebuilds itself on addPoints, so a new set costs O(S log S) for S sets);
///   - when δ exceeds TrackerConfig::rebuild_drift_m, every q_S is reset to μ_S, the tree is rebuilt
///     and δ = 0, so the search radius never exceeds λ_th + rebuild_drift_m.
/// Same detections in the same order → same sets, bit for bit (the tree only proposes candidates).

#include <manhole/detection/detection.hpp>
#include <manhole/detection/export.hpp>
#include <manhole/detection/status.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace manhole::detection {

/// Parameters of the association step. Every member has a default; validate() names a bad one.
struct MANHOLE_DETECTION_EXPORT TrackerConfig {
  /// λ_th: largest distance from a set's mean position for a detection to join it [m]. 0.6 m as the
  /// published detector: the narrowest standard opening is 0.6 m wide, so two distinct manholes in
  /// one plate have centres farther apart than that (opening plus the steel between them), while
  /// repeated detections of one manhole scatter by centimetres to a few decimetres (partial rims).
  double lambda_th_m = 0.6;
  /// θ_th: largest angle (< θ_th, modulo the 180° flip) between a detection's normal and a set's mean
  /// normal [deg]. The published detector has no such gate; with it a deck manhole and a wall manhole
  /// closer than λ_th (e.g. near a corner) stay two sets. 30° is well above the normal noise of a
  /// fitted rim plane (a few degrees) and well below the 90° between deck and wall.
  double theta_th_deg = 30.0;
  /// n_min: members a set needs to be a confirmed manhole (and detections the re-detection step
  /// needs within t_v). 4 as the published detector.
  std::size_t n_min = 4;
  /// Most sets kept; a detection that would start one more is refused (capacity_exceeded). Bounds
  /// memory and the cost of a tree rebuild (O(S log S)). False detections start sets too.
  std::size_t max_sets = 1024;
  /// Rebuild the kd-tree when a set mean may have moved farther than this from where the tree has
  /// it [m]. Larger: fewer rebuilds, a larger search radius (λ_th + this) and more candidates to
  /// verify. A quarter of λ_th by default.
  double rebuild_drift_m = 0.15;

  /// Empty when every member is in range; otherwise "member = value: why" for the first bad one.
  [[nodiscard]] std::string validate() const;
};

/// One element H^i of the set H: the detections of one (candidate) manhole, summarised.
struct MANHOLE_DETECTION_EXPORT TrackedManhole {
  std::uint64_t id = 0;      ///< Stable; ids increase with creation and are never reused by a Tracker.
  std::size_t count = 0;     ///< Members (detections that joined, the first included).
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  ///< μ: mean of the members' positions, world [m].
  /// ν: unit mean normal, the normalised mean of the members' normals, each flipped into ±90° of ν
  /// as it was before that member joined. Sign: that of the set's first detection (facing the sensor
  /// that first saw the manhole); flipping the first detection's normal negates ν exactly, flipping
  /// any other member's normal changes nothing.
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  ///< orientation_from_normal(normal).
  /// Unit direction of `width_m` in the plane ⊥ ν: the mean of the members' width axes (their detection
  /// frames' y axes, each flipped into ±90° of the mean before it joined), made perpendicular to ν. A
  /// member whose orientation is not finite, or whose y axis is not within 60° of its plane, adds
  /// orientation_from_normal(its normal)'s y axis.
  Eigen::Vector3d width_axis = Eigen::Vector3d::UnitY();
  double width_m = 0.0;      ///< Mean of the members' width_m [m].
  double height_m = 0.0;     ///< Mean of the members' height_m [m].
  double rms_distance_m = 0.0;  ///< RMS distance of the members' positions from μ [m].
  /// RMS angle of the members' (flipped) normals from ν [deg], chordal form: 2·asin(c/2) with c the
  /// RMS of the chords |f_i − ν|; equals the RMS of the angles to within O(angle³).
  double rms_angle_deg = 0.0;
  std::int64_t first_seen_ns = 0;  ///< Smallest member timestamp [ns].
  std::int64_t last_seen_ns = 0;   ///< Largest member timestamp [ns].
  bool confirmed = false;          ///< count ≥ n_min.
  std::vector<std::int64_t> timestamps_ns;  ///< Every member's timestamp, ascending [ns].
};

/// What add() did with one detection.
struct MANHOLE_DETECTION_EXPORT AddResult {
  std::uint64_t id = 0;          ///< The set the detection joined or started.
  bool created = false;          ///< It started a new set.
  bool confirmed_now = false;    ///< The set reached n_min members with this detection.
  std::size_t count = 0;         ///< The set's members, this detection included.
  double distance_m = 0.0;       ///< ‖p − μ‖ to the joined set's mean before joining (0 when created) [m].
  double angle_deg = 0.0;        ///< Angle (mod flip) to its mean normal before joining (0 when created) [deg].
  std::size_t candidates = 0;    ///< Sets the kd-tree proposed and were verified exactly.
  std::uint64_t nearest_rejected_id = 0;   ///< Nearest proposed set that failed a gate (0: none).
  double nearest_rejected_distance_m = 0.0;  ///< Its ‖p − μ‖ (failed when > λ_th) [m].
  double nearest_rejected_angle_deg = 0.0;   ///< Its angle (failed when ≥ θ_th) [deg].
};

/// The association step. Not thread-safe; copyable (a copy rebuilds its own kd-tree and associates
/// exactly as the original would).
class MANHOLE_DETECTION_EXPORT Tracker {
 public:
  /// invalid_config (the message names the member) unless config.validate() is empty.
  [[nodiscard]] static Result<Tracker> create(TrackerConfig config = {});

  Tracker();  ///< Default configuration.
  ~Tracker();
  /// A copy of `other`'s configuration, sets, ids and running moments, with its own kd-tree built over
  /// the copied sets (it associates exactly as `other` would).
  Tracker(const Tracker& other);
  /// Replaces this tracker's state with a copy of `other`'s (as the copy constructor).
  Tracker& operator=(const Tracker& other);
  /// Takes over `other`'s configuration, sets and kd-tree; `other` is left empty but usable (its next
  /// set's id continues after the ids it had given).
  Tracker(Tracker&& other) noexcept;
  /// Takes over `other`'s state (as the move constructor).
  Tracker& operator=(Tracker&& other) noexcept;

  /// Associates one detection (position_m, normal, width_m, height_m, timestamp_ns are used; the normal need not
  /// be unit). Errors, with the tracker's sets unchanged: invalid_frame (a non-finite position or normal, a zero
  /// normal, a non-finite or negative width or height), capacity_exceeded (it matches no set and there are
  /// max_sets sets already), internal_error (memory ran out; never an exception: the index is rebuilt next call).
  [[nodiscard]] Result<AddResult> add(const Detection& detection);

  /// add() on each detection in order; one result per detection (a refused one does not stop the rest).
  /// Error: internal_error when the result list cannot be allocated; then no detection was added.
  [[nodiscard]] Result<std::vector<Result<AddResult>>> add_all(std::span<const Detection> detections);

  /// Every set, in id order. References are invalidated by add() and clear().
  [[nodiscard]] const std::vector<TrackedManhole>& sets() const noexcept { return sets_; }

  /// Copies of the confirmed sets (count ≥ n_min), in id order. Error: internal_error when the copies
  /// cannot be allocated (`sets()` and each set's `confirmed` flag give the same without copying).
  [[nodiscard]] Result<std::vector<TrackedManhole>> confirmed() const;

  /// The set with this id, or nullptr. Invalidated by add() and clear().
  [[nodiscard]] const TrackedManhole* find(std::uint64_t id) const noexcept;

  /// Members of set `id` with timestamp in [t0_ns, t0_ns + t_v_ns], both ends included (the
  /// re-detection window t_v; the end saturates at INT64_MAX; t_v_ns < 0 is an empty window).
  /// Error: not_found for an unknown id.
  [[nodiscard]] Result<std::size_t> count_in_window(std::uint64_t id, std::int64_t t0_ns, std::int64_t t_v_ns) const;

  /// Forgets every set (ids keep increasing: a stale id is not_found, never another set).
  void clear() noexcept;

  /// The configuration the tracker was created with.
  [[nodiscard]] const TrackerConfig& config() const noexcept { return config_; }

  /// Full kd-tree rebuilds caused by drift so far (diagnostics; appends by addPoints not counted).
  [[nodiscard]] std::size_t index_rebuilds() const noexcept;

 private:
  struct State;  // Running moments of each set and the FLANN kd-tree (tracker.cpp).

  explicit Tracker(TrackerConfig config);
  State& state();

  TrackerConfig config_;
  std::vector<TrackedManhole> sets_;
  std::uint64_t first_id_ = 1;  // id of sets_[0]: ids are contiguous since the last clear()
  std::uint64_t next_id_ = 1;
  std::unique_ptr<State> state_;  // null only in a moved-from tracker (recreated on use)
};

}  // namespace manhole::detection
