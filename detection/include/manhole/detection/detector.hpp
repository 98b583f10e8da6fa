// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// The single-frame manhole detector: Algorithm 1 of the paper (Section IV-A), step by step, with the
/// additions the paper lacks (360° seam, deck manholes, several sizes, through-opening check, edge
/// refinement of the size and centre). Every candidate contour is reported with the reason it was
/// accepted or rejected. Nothing on the per-frame path throws; defaults and their reasons are in
/// docs/detector.md.

#include <manhole/detection/detection.hpp>
#include <manhole/detection/export.hpp>
#include <manhole/detection/status.hpp>
#include <manhole/sensor/frame.hpp>

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace manhole::detection {

/// One accepted manhole size (the opening, not the rim). Order of the two sides does not matter: a
/// rim matches when its shorter side matches the shorter of the two and its longer the longer.
struct MANHOLE_DETECTION_EXPORT ManholeSize {
  double width_m = 0.6;    ///< One side [m].
  double height_m = 0.8;   ///< The other side [m].
};

/// Whether the image's last column is adjacent to its first (a 360° LiDAR).
enum class WrapMode {
  automatic,   ///< From the frame's geometry (SensorGeometry::wraps); without one, from the points' azimuths.
  wrap,        ///< Always treat column W-1 as adjacent to column 0.
  no_wrap,     ///< Never (a camera, a cropped field of view).
};

/// Every parameter of the detector. Units in the names; defaults and why: docs/detector.md.
struct MANHOLE_DETECTION_EXPORT DetectorConfig {
  // Step 1: robot-frame occlusion.
  std::vector<std::uint8_t> occlusion_mask;  ///< rows · cols entries (frame layout), non-zero = the robot; empty = none.

  // Step 2: range image → 8-bit → Canny → closed contours.
  double image_min_range_m = 0.3;    ///< Range mapped to 8-bit 0 [m] (the log mapping starts here).
  double image_max_range_m = 20.0;   ///< Range mapped to 254 [m]; farther returns are 254, no return is 255.
  int fill_missing_returns = 6;      ///< A pixel without a return with at least this many of its 8 neighbours
                                     ///< returning takes their median 8-bit value, so an isolated lost return
                                     ///< draws no Canny ring in the plate (prepare.hpp); 9 = off.
  double canny_low = 20.0;           ///< Canny hysteresis low threshold (Sobel 3x3 L1 magnitude of the 8-bit image).
  double canny_high = 60.0;          ///< Canny high threshold (3 x low as the published detector).
  bool close_edge_gaps = true;       ///< 3x3 morphological closing of the Canny edges (bridges 1-pixel gaps).
  WrapMode wrap = WrapMode::automatic;  ///< The 360° seam.
  int min_contour_pixels = 16;       ///< Closed contours with fewer pixels are too small to be a rim.
  int max_contour_pixels = 20000;    ///< And with more, too large (bounds the per-contour work).

  // Step 3-4: contour pixels → 3-D (closest return in the 3x3 window) → plane, outliers beyond d_thp.
  int min_rim_points = 20;           ///< Fewer distinct 3-D rim points than this: too_few_points.
  double plane_distance_m = 0.10;    ///< d_thp: rim points farther from the plane are outliers [m].
  double min_inlier_fraction = 0.6;  ///< Fewer inliers than this share of the rim points: not_planar.
  double max_plane_rms_m = 0.04;     ///< Larger RMS of the inliers: not_planar [m].
  double max_support_rms_m = 0.022;  ///< Larger RMS of the plate returns of the rim's 3x3 windows about the
                                     ///< refitted plane (refit_plane_to_windows): not_planar [m]. A flat plate
                                     ///< gives the range noise: at most 1.67 cm over 8400 simulated detections
                                     ///< at σ = 1.5 cm; a car door's window 2.77 cm (docs/detector.md).
  bool refit_plane_to_windows = true;  ///< Refit the plane to every return of the rim's 3x3 windows near
                                       ///< it (removes the closest-return bias towards the sensor).
  int ransac_max_iterations = 200;   ///< RANSAC bound per contour (it stops earlier at 99.9 % confidence).
  std::uint64_t seed = 1;            ///< RANSAC seed (the same frame gives the same result).

  // Step 5: minimal box and sizes.
  std::vector<ManholeSize> sizes{{0.6, 0.8}, {0.5, 0.7}, {0.6, 1.2}, {0.6, 1.3}};  ///< Accepted openings [m].
  double size_tolerance_m = 0.10;    ///< |measured side − nominal side| allowed on each side [m].
  double max_thickness_m = 0.25;     ///< Largest extent of the rim inliers along the normal [m].
  bool refine_edges = true;          ///< Estimate the edge between the last plate return and the first
                                     ///< return through the opening (else: the raw box of the rim).
  double plate_thickness_m = 0.012;  ///< Thickness of the plates the manholes are cut in [m] (ballast tank
                                     ///< plates: 10-20 mm). A ray that crosses the near surface within
                                     ///< t · tan(incidence) of the far edge meets the opening's side face and
                                     ///< returns as plate: the edge refinement moves the far sides' brackets
                                     ///< out by that much. 0 = a thin plate; in [0, 0.05].

  // Step 5b: the rim lies on the plate around it.
  /// The returns whose rays meet the rim plane 3-12 cm outside the estimated opening are the plate
  /// around it: their dominant plane (seeded RANSAC) must be within this angle of the rim plane and
  /// pass within 5 cm of the opening's centre. A contour that mixes plate returns with an object behind
  /// the opening (a pipe, a girder) gets a tilted plane that the plate does not follow (not_on_plate).
  /// 0 turns the check off [deg].
  double max_plate_around_angle_deg = 10.0;
  /// A rim plane seen more obliquely than this (angle between its normal and the line of sight to the
  /// opening) is refused as edge-on (not_on_plate): a plane through a plate edge and an object behind
  /// the opening lies along the line of sight. The viewing-angle study detects reliably to 75° [deg].
  double max_incidence_deg = 75.0;

  // Step 6: through-opening check.
  bool require_open_behind = true;   ///< Reject rims with no free space behind (blind recess, flat patch).
  double min_depth_behind_m = 0.4;   ///< A return at least this far behind the rim plane looks through it [m].
  double min_open_fraction = 0.6;    ///< Share of inside returns that must look through (missing ones excluded).
  int min_open_pixels = 3;           ///< And at least this many inside returns must look through.

  // Step 7: one detection per manhole.
  double duplicate_radius_m = 0.3;   ///< Accepted rims closer than this (and parallel within 30°) are one [m].
  bool keep_contour_pixels = true;   ///< Keep each candidate's contour pixels (for the overlay).

  /// Empty when every member is in range; otherwise "member: why (value)".
  [[nodiscard]] std::string validate() const;
};

/// Why a candidate contour is not a detection (or `accepted`).
enum class Reason {
  accepted,            ///< A detection.
  too_few_points,      ///< Fewer distinct 3-D rim points than min_rim_points.
  extent_mismatch,     ///< The rim's 3-D extent cannot be any configured size (checked before the plane).
  not_planar,          ///< No plane, too few inliers, or RMS too large.
  degenerate,          ///< The inliers are collinear or the box failed.
  too_thick,           ///< The inliers' extent along the normal exceeds max_thickness_m.
  size_mismatch,       ///< The measured opening matches no configured size.
  not_on_plate,        ///< The returns around the opening do not lie on the rim's plane (an object behind it).
  not_open_behind,     ///< Returns inside the rim lie on or just behind the plate (blind recess, flat patch).
  duplicate,           ///< Another accepted contour is the same manhole (kept: the more confident).
};

/// Stable lower-case name of a reason, e.g. "not_planar" (used in JSON and messages); "unknown" for a
/// value outside the enum.
[[nodiscard]] MANHOLE_DETECTION_EXPORT std::string_view to_string(Reason reason) noexcept;

/// One closed contour considered by the detector, whatever became of it.
struct MANHOLE_DETECTION_EXPORT Candidate {
  Reason reason = Reason::accepted;  ///< Outcome.
  std::string detail;                ///< Measured values behind the outcome, e.g. "0.83 x 0.41 m".
  bool hole = false;                 ///< The contour is a hole of an edge component (else its outer border).
  int contour_pixels = 0;            ///< Pixels of the contour.
  int rim_points = 0;                ///< Distinct 3-D rim points (closest return in each 3x3 window).
  int inliers = 0;                   ///< Rim points within d_thp of the plane.
  double plane_rms_m = 0.0;          ///< RMS distance of the rim inliers from the RANSAC plane's TLS fit [m].
  /// RMS of the refit to every return of the rim's 3x3 windows near the plane (refit_plane_to_windows),
  /// 0 without it [m].
  double support_rms_m = 0.0;
  Eigen::Vector2d raw_size_m = Eigen::Vector2d::Zero();   ///< Minimal box of the rim inliers: long, short [m].
  Eigen::Vector2d size_m = Eigen::Vector2d::Zero();       ///< Estimated opening: long, short [m].
  Eigen::Vector2d matched_size_m = Eigen::Vector2d::Zero();  ///< The catalogue size it matched: long, short [m] (0 if none).
  int edge_pairs = 0;                ///< Plate/through pixel pairs used by the edge refinement.
  double open_fraction = 0.0;        ///< Share of the returns inside the rim that look through.
  int inside_pixels = 0;             ///< Pixels whose rays cross the estimated opening (less a 4 cm margin).
  double plate_around_angle_deg = -1.0;  ///< Angle between the plate around the opening and the rim plane (-1: not checked) [deg].
  /// row_min: top row of the contour's pixels (pixel bounds, inclusive).
  int row_min = 0, row_max = 0;      ///< row_max: bottom row of the contour's pixels (inclusive).
  /// col_min: leftmost column of the contour's pixels (inclusive).
  int col_min = 0, col_max = 0;      ///< col_max: rightmost column (inclusive), unwrapped: may exceed W-1 across the seam.
  Eigen::Vector3d center_sensor_m = Eigen::Vector3d::Zero();  ///< Opening centre in the sensor frame [m] (once boxed).
  /// Unit normal of the rim's plane, facing the sensor, sensor frame (once boxed; zero before).
  Eigen::Vector3d normal_sensor = Eigen::Vector3d::Zero();
  Eigen::Vector3d inlier_centroid_sensor_m = Eigen::Vector3d::Zero();  ///< The paper's position: mean of the rim
                                                                        ///< inliers, sensor frame [m] (for comparison).
  std::vector<std::uint32_t> pixels; ///< Contour pixel indices (row · W + col), if keep_contour_pixels.
  /// Two size-mismatched rims merged into this candidate (an opening split by an object behind it),
  /// as indices of `candidates`; {-1, -1} for a contour of its own.
  std::array<int, 2> merged_from{-1, -1};
  /// Whether the candidate is a detection (`reason == Reason::accepted`).
  bool accepted() const noexcept { return reason == Reason::accepted; }
};

/// Wall-clock time of each step of one detect() call [ms].
struct MANHOLE_DETECTION_EXPORT StageTimings {
  double prepare_ms = 0.0;     ///< Frame check, mask, range → 8-bit image (with the seam padding).
  double canny_ms = 0.0;       ///< cv::Canny.
  double contours_ms = 0.0;    ///< cv::findContours and the seam de-duplication.
  double candidates_ms = 0.0;  ///< 3-D points, planes, boxes, size and through checks of every contour.
  double total_ms = 0.0;       ///< The whole call.
};

/// What one frame gave.
struct MANHOLE_DETECTION_EXPORT DetectionResult {
  std::vector<Detection> detections;   ///< Accepted manholes, world frame, most confident first.
  std::vector<Candidate> candidates;   ///< Every closed contour, in image order.
  StageTimings timings;                ///< Where the time went.
  bool wrapped = false;                ///< Whether the seam was treated as adjacent columns.
  int valid_pixels = 0;                ///< Returns used (after the mask).
  int filled_pixels = 0;               ///< Isolated missing returns filled in the 8-bit image (fill_missing_returns).
};

/// A detector with its buffers: reuse one across frames (no allocation after the first frame of a size,
/// apart from the result). Not thread-safe; use one per thread.
class MANHOLE_DETECTION_EXPORT Detector {
 public:
  /// invalid_config (the message names the member) unless config.validate() is empty.
  [[nodiscard]] static Result<Detector> create(DetectorConfig config = {});

  /// Algorithm 1 on one frame. Errors: invalid_frame (zero size, arrays of the wrong size, a valid pixel
  /// with a non-finite or non-positive range or point, a non-rigid or non-finite pose, no valid return
  /// at all), size_mismatch (an occlusion mask of another size than the frame), internal_error (memory
  /// ran out, or OpenCV raised an error: caught here, never thrown).
  [[nodiscard]] Result<DetectionResult> detect(const sensor::Frame& frame) noexcept;

  /// The (validated) configuration the detector was created with.
  [[nodiscard]] const DetectorConfig& config() const noexcept { return config_; }

  ~Detector();
  /// Takes over `other`'s configuration and buffers; the moved-from detector has no buffers, and its
  /// detect() fails with invalid_config ("not created").
  Detector(Detector&&) noexcept;
  /// Takes over `other`'s configuration and buffers (as the move constructor).
  Detector& operator=(Detector&&) noexcept;

 private:
  Detector();  // create() fills it; a moved-from detector has no buffers either (detect() says so)
  struct Scratch;
  [[nodiscard]] Result<DetectionResult> detect_frame(const sensor::Frame& frame);
  DetectorConfig config_;
  std::unique_ptr<Scratch> scratch_;
};

/// One-shot convenience: Detector::create(config) then detect(frame).
[[nodiscard]] MANHOLE_DETECTION_EXPORT Result<DetectionResult> detect(const sensor::Frame& frame, const DetectorConfig& config = {});

/// The documented range → 8-bit mapping of step 2 (fixed, so one far return changes nothing):
/// 255 for no return; otherwise round(254 · ln(r / r_min) / ln(r_max / r_min)) clamped to [0, 254].
[[nodiscard]] MANHOLE_DETECTION_EXPORT std::uint8_t range_to_u8(float range_m, double min_range_m, double max_range_m) noexcept;

}  // namespace manhole::detection
