// SPDX-License-Identifier: GPL-3.0-or-later
// Algorithm 1 on one frame. The steps are numbered as in detector.hpp and docs/detector.md.

#include <manhole/detection/detector.hpp>
#include <manhole/detection/config_members.hpp>

#include <manhole/geometry/oriented_box.hpp>
#include <manhole/geometry/plane.hpp>
#include <manhole/geometry/pose.hpp>
#include <manhole/geometry/rigid_pose.hpp>
#include <manhole/geometry/statistics.hpp>

#include "edges.hpp"
#include "frame_view.hpp"
#include "prepare.hpp"
#include "stamps.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <sstream>
#include <utility>

namespace manhole::detection {
namespace {

using Clock = std::chrono::steady_clock;
using R = Result<DetectionResult>;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

bool finite(double v) { return std::isfinite(v); }

std::string fmt(const char* format, double a, double b = 0.0, double c = 0.0, double d = 0.0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, format, a, b, c, d);
  return buf;
}

/// Wrap decision for a frame without a sensor model: the columns cover 360° of azimuth and the seam
/// step is like any other step.
bool points_wrap(const sensor::Frame& f) {
  if (f.cols < 8) return false;
  std::vector<double> steps;
  std::vector<double> seams;
  auto az = [&](int r, int c) -> double {
    const auto& p = f.xyz[f.index(r, c)];
    return std::atan2(static_cast<double>(p.y()), static_cast<double>(p.x()));
  };
  auto ok = [&](int r, int c) { return f.valid[f.index(r, c)] != 0; };
  auto diff = [](double a, double b) {
    double d = a - b;
    while (d > std::numbers::pi) d -= 2 * std::numbers::pi;
    while (d < -std::numbers::pi) d += 2 * std::numbers::pi;
    return std::abs(d);
  };
  const int mid = f.cols / 2;
  for (int r = 0; r < f.rows; ++r) {
    if (ok(r, mid) && ok(r, mid + 1)) steps.push_back(diff(az(r, mid + 1), az(r, mid)));
    if (ok(r, 0) && ok(r, f.cols - 1)) seams.push_back(diff(az(r, 0), az(r, f.cols - 1)));
  }
  if (steps.empty() || seams.empty()) return false;
  const double step = geometry::median(steps);
  const double seam = geometry::median(seams);
  const double span = step * f.cols;
  return std::abs(span - 2 * std::numbers::pi) < 0.2 * 2 * std::numbers::pi && seam < 3.0 * step;
}


}  // namespace

std::string_view to_string(Reason reason) noexcept {
  switch (reason) {
    case Reason::accepted: return "accepted";
    case Reason::too_few_points: return "too_few_points";
    case Reason::extent_mismatch: return "extent_mismatch";
    case Reason::not_planar: return "not_planar";
    case Reason::degenerate: return "degenerate";
    case Reason::too_thick: return "too_thick";
    case Reason::size_mismatch: return "size_mismatch";
    case Reason::not_on_plate: return "not_on_plate";
    case Reason::not_open_behind: return "not_open_behind";
    case Reason::duplicate: return "duplicate";
  }
  return "unknown";
}

std::uint8_t range_to_u8(float range_m, double min_range_m, double max_range_m) noexcept {
  if (!(range_m > 0.0f) || !std::isfinite(range_m)) return 255;
  const double r = std::clamp(static_cast<double>(range_m), min_range_m, max_range_m);
  const double v = 254.0 * std::log(r / min_range_m) / std::log(max_range_m / min_range_m);
  return static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 254L));
}

std::string DetectorConfig::validate() const {
  // Derived from the one table of members (config_members.hpp), in its order.
  std::ostringstream os;
  for (const auto& m : kConfigMembers) {
    switch (m.kind) {
      case MemberKind::real:
        if (!in_range(m, *this, this->*m.real)) {
          os << m.name << ": " << m.rule << " (" << this->*m.real << ")";
          return os.str();
        }
        break;
      case MemberKind::integer:
        if (!in_range(m, *this, static_cast<double>(this->*m.integer))) {
          os << m.name << ": " << m.rule << " (" << static_cast<double>(this->*m.integer) << ")";
          return os.str();
        }
        break;
      case MemberKind::wrap:
        if (wrap != WrapMode::automatic && wrap != WrapMode::wrap && wrap != WrapMode::no_wrap) {
          os << "wrap: unknown mode (" << static_cast<double>(wrap) << ")";
          return os.str();
        }
        break;
      case MemberKind::sizes:
        if (sizes.empty()) {
          os << "sizes: at least one manhole size is needed";
          return os.str();
        }
        for (std::size_t i = 0; i < sizes.size(); ++i) {
          const auto& s = sizes[i];
          if (!(finite(s.width_m) && s.width_m > 0.0 && s.width_m <= 10.0 && finite(s.height_m) && s.height_m > 0.0 &&
                s.height_m <= 10.0)) {
            os << "sizes[" << i << "]: width_m and height_m must be in (0, 10] (" << s.width_m << " x " << s.height_m
               << ")";
            return os.str();
          }
        }
        break;
      case MemberKind::boolean:
      case MemberKind::seed: break;  // every value is valid
    }
  }
  return {};
}

namespace detail {

// A size-mismatched rim kept for the merge of openings split by something behind them.
struct Fragment {
  int candidate = 0;                 // index into the result's candidates
  geometry::Plane plane;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  // of its inliers
  int x0 = 0, x1 = 0, y0 = 0, y1 = 0;
  int contour_pixels = 0;
  std::size_t inliers_begin = 0, support_begin = 0, end = 0;  // ranges in fragment_points / _pixels
  bool used = false;
};

// ---- buffers reused across frames ----
struct DetectorScratch {
  std::vector<std::uint8_t> lut;      // range in mm → 8-bit
  double lut_scale = 1000.0;          // entries per metre
  cv::Mat image;                      // H x (W + pad), 8-bit
  cv::Mat edges;                      // Canny output, same size
  cv::Mat dx, dy;                     // Sobel derivatives (CV_16S), same size
  cv::Mat closing;                    // dilated edges, same size
  cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3));
  std::vector<std::vector<cv::Point>> contours;
  std::vector<cv::Vec4i> hierarchy;
  std::vector<std::uint8_t> usable;   // H x W: a return not masked
  std::vector<std::uint8_t> filled;   // H x W: an isolated missing return filled in the image
  std::vector<std::uint32_t> stamp;   // H x W: candidate generation that took the pixel as a rim point
  std::uint32_t generation = 0;
  geometry::Points3 rim;              // rim points of one contour (sensor frame)
  std::vector<std::uint32_t> rim_pixel;
  geometry::Points3 inliers;
  geometry::Points3 support;          // every return of the rim's 3x3 windows near the plane
  std::vector<std::uint32_t> support_pixel;
  std::vector<std::uint32_t> inlier_pixel;
  detail::EdgeScratch edge;           // the edge refinement's brackets
  geometry::Points3 ring;             // returns just outside the opening (the plate around it)
  std::vector<double> rim_distance;   // the rim points' distances from their median point (the extent check)
  std::vector<Fragment> fragments;
  std::vector<int> contour_accepted;  // per contour: the index of its accepted candidate, or -1
  geometry::Points3 fragment_points;  // each fragment's inliers, then its support set
  std::vector<std::uint32_t> fragment_pixels;
};

// One frame's steps 3-7 and the merge and duplicate steps (docs/detector.md, "The steps"), over the
// buffers of a DetectorScratch. Detector::detect_frame checks the frame, builds the 8-bit image and
// its contours (steps 1-2), then runs these in order: candidates() (per contour: pixel box, step 3
// rim_points, the extent check, step 4 rim_plane, then evaluate = steps 5-7), merge_fragments()
// (step 5c), keep_one_per_manhole().
class FrameRun {
 public:
  FrameRun(const DetectorConfig& config, DetectorScratch& scratch, const sensor::Frame& frame, const FrameView& view,
           bool wraps, int padded_cols, DetectionResult& out)
      : c_(config), s_(scratch), f_(frame), view_(view), wraps_(wraps), H_(frame.rows), W_(frame.cols), WE_(padded_cols),
        out_(out) {
    // Bounds of the rim diameter for the early extent check (see docs/detector.md).
    for (const auto& sz : c_.sizes) {
      const double dg = std::hypot(sz.width_m, sz.height_m);
      diag_min_ = std::min(diag_min_, std::max(0.0, dg - 2.0 * c_.size_tolerance_m));
      diag_max_ = std::max(diag_max_, dg + 2.0 * c_.size_tolerance_m);
    }
    s_.fragments.clear();
    s_.contour_accepted.assign(s_.contours.size(), -1);
    s_.fragment_points.clear();
    s_.fragment_pixels.clear();
  }

  /// Every contour of the edge map: both kinds are candidates, the outer border of an edge component
  /// (the plate side of a rim, whole even when a gap leaves the loop open or an edge seen through the
  /// opening joins it) and each hole of a component (the inside of a closed loop). One manhole may so
  /// give two accepted candidates; the duplicate steps keep one.
  void candidates() {
    for (std::size_t ci = 0; ci < s_.contours.size(); ++ci) candidate(ci);
  }

  /// Step 5c. Openings split by an object behind them (a pipe, a girder seen through the manhole): two
  /// rims of the wrong size whose planes agree and whose union could be a configured size are one
  /// candidate. Each rim's plate returns are on the plate; those on the object are not inliers, so the
  /// union is the opening's rim. It goes through steps 5-7 like any other.
  void merge_fragments() {
    for (std::size_t a = 0; a < s_.fragments.size(); ++a)
      for (std::size_t b = a + 1; b < s_.fragments.size(); ++b) merge_pair(a, b);
  }

  /// One manhole, one detection: the more confident of two parallel rims closer than duplicate_radius_m wins.
  void keep_one_per_manhole() {
    std::stable_sort(accepted_.begin(), accepted_.end(),
                     [](const Accepted& a, const Accepted& b) { return a.det.confidence > b.det.confidence; });
    const double cos30 = std::cos(30.0 * std::numbers::pi / 180.0);
    for (const auto& a : accepted_) {
      bool dup = false;
      for (const auto& kept : out_.detections) {
        if ((kept.position_m - a.det.position_m).norm() < c_.duplicate_radius_m &&
            std::abs(kept.normal.dot(a.det.normal)) > cos30) {
          auto& cand = out_.candidates[static_cast<std::size_t>(a.candidate)];
          cand.reason = Reason::duplicate;
          cand.detail = "same manhole as candidate " + std::to_string(kept.candidate_index);
          dup = true;
          break;
        }
      }
      if (!dup) out_.detections.push_back(a.det);
    }
  }

 private:
  struct Accepted {
    int candidate = 0;
    Detection det;
  };
  /// A candidate's pixel box (columns unwrapped).
  struct PixelBox {
    int x0 = 0, x1 = 0, y0 = 0, y1 = 0;
  };
  /// What step 5 found: the refined opening in the rim plane, for steps 5b-7.
  struct Opening {
    geometry::Plane plane;
    Eigen::Vector3d center = Eigen::Vector3d::Zero();  ///< On the plate surface, sensor frame [m].
    Eigen::Vector3d u = Eigen::Vector3d::UnitY(), v = Eigen::Vector3d::UnitZ();  ///< The box's in-plane axes.
    double len_a = 0.0, len_b = 0.0;                   ///< The sides along u and v [m].
    double long_m = 0.0, short_m = 0.0;                ///< [m]
    double size_deviation_m = 0.0;                     ///< From the matched catalogue size [m].
  };

  void finish(Candidate& cand, Reason reason, std::string detail) {
    cand.reason = reason;
    cand.detail = std::move(detail);
    out_.candidates.push_back(std::move(cand));
  }

  // A seeded RANSAC per contour: the same frame gives the same planes; `salt` keeps the rim's and the
  // plate-around fits' sequences apart.
  [[nodiscard]] geometry::RansacConfig ransac_config(std::uint64_t salt, std::size_t ci, double confidence) const {
    geometry::RansacConfig rc;
    rc.inlier_distance_m = c_.plane_distance_m;
    rc.seed = c_.seed + salt * (static_cast<std::uint64_t>(ci) + 1);
    rc.max_iterations = c_.ransac_max_iterations;
    rc.confidence = confidence;
    rc.min_inliers = 3;
    return rc;
  }

  void candidate(std::size_t ci) {
    const bool is_hole = s_.hierarchy[ci][3] >= 0;
    const auto& contour = s_.contours[ci];
    if (static_cast<int>(contour.size()) < c_.min_contour_pixels) return;
    PixelBox box{WE_, -1, H_, -1};
    for (const auto& p : contour) {
      box.x0 = std::min(box.x0, p.x);
      box.x1 = std::max(box.x1, p.x);
      box.y0 = std::min(box.y0, p.y);
      box.y1 = std::max(box.y1, p.y);
    }
    if (wraps_) {
      if (box.x0 >= W_) return;                       // a copy of a contour that lies wholly in columns 0 .. pad-1
      if (box.x0 == 0 || box.x1 >= WE_ - 1) return;  // cut by the padded image's ends: seen whole elsewhere
    }
    Candidate cand;
    cand.contour_pixels = static_cast<int>(contour.size());
    cand.hole = is_hole;
    cand.row_min = box.y0;
    cand.row_max = box.y1;
    cand.col_min = box.x0;
    cand.col_max = box.x1;
    if (c_.keep_contour_pixels) {
      cand.pixels.reserve(contour.size());
      for (const auto& p : contour) cand.pixels.push_back(view_.pixel(p.y, p.x));
    }
    if (static_cast<int>(contour.size()) > c_.max_contour_pixels) {
      finish(cand, Reason::extent_mismatch, "contour of " + std::to_string(contour.size()) + " pixels > max_contour_pixels");
      return;
    }
    if (const int twin = accepted_twin(ci, box); twin >= 0) {
      finish(cand, Reason::duplicate,
             "same rim as candidate " + std::to_string(twin) + " (" + (is_hole ? "its outer border" : "its hole") + ")");
      return;
    }
    if (!rim_points(cand, contour) || !rim_extent_fits(cand)) return;
    geometry::Plane plane;
    double inlier_fraction = 0.0;
    if (!rim_plane(cand, ci, plane, inlier_fraction)) return;
    evaluate(cand, ci, plane, box, inlier_fraction, true);
  }

  /// The hole of a loop whose outer border was accepted (or the outer border of an accepted hole) is
  /// the same rim a pixel away: a duplicate, known before any 3-D work. The twin's candidate index, or -1.
  [[nodiscard]] int accepted_twin(std::size_t ci, const PixelBox& box) const {
    int twin = -1;
    const int parent = s_.hierarchy[ci][3];
    if (parent >= 0) twin = s_.contour_accepted[static_cast<std::size_t>(parent)];
    for (int child = s_.hierarchy[ci][2]; twin < 0 && child >= 0; child = s_.hierarchy[static_cast<std::size_t>(child)][0])
      twin = s_.contour_accepted[static_cast<std::size_t>(child)];
    if (twin < 0) return -1;
    const auto& tw = out_.candidates[static_cast<std::size_t>(twin)];
    const bool same_box = std::abs(tw.col_min - box.x0) <= 3 && std::abs(tw.col_max - box.x1) <= 3 &&
                          std::abs(tw.row_min - box.y0) <= 3 && std::abs(tw.row_max - box.y1) <= 3;
    return same_box ? twin : -1;
  }

  /// Step 3: contour pixels → 3-D, the closest return in each 3x3 window (each pixel once), into
  /// s_.rim / s_.rim_pixel. False (the candidate finished) with fewer than min_rim_points.
  bool rim_points(Candidate& cand, const std::vector<cv::Point>& contour) {
    const std::uint32_t gen = next_generation(s_.stamp, s_.generation);
    s_.rim.clear();
    s_.rim_pixel.clear();
    for (const auto& p : contour) {
      std::uint32_t best = 0;
      float best_range = std::numeric_limits<float>::infinity();
      view_.for_each_in_window(p.y, p.x, false, [&](std::uint32_t i) {
        if (s_.usable[i] && f_.range_m[i] < best_range) {
          best_range = f_.range_m[i];
          best = i;
        }
      });
      if (!std::isfinite(best_range) || s_.stamp[best] == gen) continue;
      s_.stamp[best] = gen;
      s_.rim.push_back(f_.xyz[best].cast<double>());
      s_.rim_pixel.push_back(best);
    }
    cand.rim_points = static_cast<int>(s_.rim.size());
    if (cand.rim_points < c_.min_rim_points) {
      finish(cand, Reason::too_few_points,
             std::to_string(cand.rim_points) + " rim points < min_rim_points " + std::to_string(c_.min_rim_points));
      return false;
    }
    return true;
  }

  /// The early extent check: the rim's spread (below) lies within generous bounds of the configured
  /// sizes' diagonals (0.7 x the smallest, 2.5 x the largest); outside them it cannot match.
  bool rim_extent_fits(Candidate& cand) {
    // Robust to a few rim points that are not on the plate: where an edge seen through the opening
    // (a corner of the compartment behind) joins the rim, its windows' closest returns lie metres
    // behind it. Twice the 90th percentile of the distances from the rim's median point, not the
    // largest distance from its mean (measured: at 1 m and 10-30° elevation on the calibrated sensor
    // model, such a spur made the largest 4.5-5.4 m and lost the manhole).
    const std::size_t n = s_.rim.size();
    Eigen::Vector3d mid;
    for (int k = 0; k < 3; ++k) {
      s_.rim_distance.resize(n);
      for (std::size_t i = 0; i < n; ++i) s_.rim_distance[i] = s_.rim[i][k];
      mid[k] = geometry::median(s_.rim_distance);
    }
    s_.rim_distance.resize(n);
    for (std::size_t i = 0; i < n; ++i) s_.rim_distance[i] = (s_.rim[i] - mid).norm();
    const double extent = 2.0 * geometry::percentile(s_.rim_distance, 0.9);
    if (!(extent >= 0.7 * diag_min_ && extent <= 2.5 * diag_max_)) {  // NaN (no rim point) fails too
      finish(cand, Reason::extent_mismatch, fmt("rim extent %.3f m outside [%.3f, %.3f] m", extent, 0.7 * diag_min_, 2.5 * diag_max_));
      return false;
    }
    return true;
  }

  /// Step 4: the rim's plane (seeded RANSAC, outliers beyond d_thp), its inliers into s_.inliers /
  /// s_.inlier_pixel, then the TLS refit to the support set (below). False: the candidate finished.
  bool rim_plane(Candidate& cand, std::size_t ci, geometry::Plane& pl, double& inlier_fraction) {
    auto plane = geometry::fit_plane_ransac(s_.rim, ransac_config(0x9E3779B97F4A7C15ull, ci, 0.999));
    if (!plane) {
      finish(cand, plane.status == geometry::Status::collinear ? Reason::degenerate : Reason::not_planar, "plane: " + plane.message);
      return false;
    }
    pl = plane.value().fit.plane;
    s_.inliers.clear();
    s_.inlier_pixel.clear();
    for (std::size_t k : plane.value().inliers) {
      s_.inliers.push_back(s_.rim[k]);
      s_.inlier_pixel.push_back(s_.rim_pixel[k]);
    }
    cand.inliers = static_cast<int>(s_.inliers.size());
    cand.plane_rms_m = plane.value().fit.rms_m;
    cand.inlier_centroid_sensor_m = plane.value().fit.centroid;
    inlier_fraction = static_cast<double>(cand.inliers) / static_cast<double>(cand.rim_points);
    if (inlier_fraction < c_.min_inlier_fraction || cand.inliers < c_.min_rim_points) {
      finish(cand, Reason::not_planar, fmt("%.0f of %.0f rim points within d_thp (%.2f < min_inlier_fraction %.2f)", cand.inliers,
                                           cand.rim_points, inlier_fraction, c_.min_inlier_fraction));
      return false;
    }
    if (cand.plane_rms_m > c_.max_plane_rms_m) {
      finish(cand, Reason::not_planar, fmt("plane RMS %.4f m > max_plane_rms_m %.4f m", cand.plane_rms_m, c_.max_plane_rms_m));
      return false;
    }
    return !c_.refit_plane_to_windows || refit_to_support(cand, pl);
  }

  /// The closest return of each 3x3 window is biased towards the sensor (the minimum of up to nine
  /// noisy ranges: about -1.5 sigma). The plane is refitted (TLS) to every return of those windows
  /// within d_thp of the RANSAC plane (s_.support / s_.support_pixel), which carries no such bias and
  /// four to nine times the points. False: the plate is too rough (the candidate finished).
  bool refit_to_support(Candidate& cand, geometry::Plane& pl) {
    const std::uint32_t sup = next_generation(s_.stamp, s_.generation);
    s_.support.clear();
    s_.support_pixel.clear();
    for (std::uint32_t pi : s_.inlier_pixel) {
      const int py = static_cast<int>(pi / static_cast<std::uint32_t>(W_));
      const int px = static_cast<int>(pi % static_cast<std::uint32_t>(W_));
      view_.for_each_in_window(py, px, false, [&](std::uint32_t i) {
        if (!s_.usable[i] || s_.stamp[i] == sup) return;
        s_.stamp[i] = sup;
        const Eigen::Vector3d q = f_.xyz[i].cast<double>();
        if (std::abs(pl.signed_distance(q)) <= c_.plane_distance_m) {
          s_.support.push_back(q);
          s_.support_pixel.push_back(i);
        }
      });
    }
    auto refit = geometry::fit_plane(s_.support);
    if (refit && refit.value().plane.normal.dot(pl.normal) > 0.9) {
      pl = refit.value().plane;
      cand.support_rms_m = refit.value().rms_m;
      if (cand.support_rms_m > c_.max_support_rms_m) {
        finish(cand, Reason::not_planar, fmt("plate RMS %.4f m (every return of the rim's windows) > max_support_rms_m %.4f m",
                                             cand.support_rms_m, c_.max_support_rms_m));
        return false;
      }
    }
    return true;
  }

  /// Steps 5-7 for a rim whose plane `pl` is known, with its points in s_.inliers / s_.inlier_pixel and
  /// s_.support / s_.support_pixel. Records the candidate's outcome. `fragment`: a size mismatch is
  /// kept for the merge of split openings.
  void evaluate(Candidate& cand, std::size_t ci, const geometry::Plane& pl, const PixelBox& box, double inlier_fraction,
                bool fragment) {
    Opening o;
    if (!opening(cand, pl, box, fragment, o)) return;
    if (!seen_face_on(cand, o)) return;
    if (!on_plate_and_open_behind(cand, ci, o, box)) return;
    accept(cand, ci, o, inlier_fraction);
  }

  /// Step 5: the planar minimal box of the inliers in the rim plane, refined to the opening's edges
  /// (edges.cpp), and the size check against the catalogue. False: the candidate finished.
  bool opening(Candidate& cand, const geometry::Plane& pl, const PixelBox& pb, bool fragment, Opening& o) {
    auto box = geometry::planar_min_box_in_plane(s_.inliers, pl);
    if (!box) {
      finish(cand, Reason::degenerate, "box: " + box.message);
      return false;
    }
    const auto& b = box.value().box;
    cand.raw_size_m = Eigen::Vector2d(b.extents_m[1], b.extents_m[2]);
    if (b.extents_m[0] > c_.max_thickness_m) {
      finish(cand, Reason::too_thick, fmt("rim thickness %.3f m > max_thickness_m %.3f m", b.extents_m[0], c_.max_thickness_m));
      return false;
    }
    o.plane = pl;
    o.u = b.axis(1);
    o.v = b.axis(2);
    const Eigen::Vector3d& nrm = pl.normal;  // faces the sensor (viewpoint = origin)
    double a_lo = -0.5 * b.extents_m[1], a_hi = 0.5 * b.extents_m[1];
    double b_lo = -0.5 * b.extents_m[2], b_hi = 0.5 * b.extents_m[2];
    // Edge refinement (edges.cpp): the plate returns of the rim's 3x3 windows, not only the closest
    // one of each: seen from above or below, the closest return of a window is often a row away from
    // the opening.
    double center_a = 0.0, center_b = 0.0;
    std::array<int, 4> side_pairs{};
    if (c_.refine_edges) {
      const bool use_support = c_.refit_plane_to_windows && !s_.support_pixel.empty();
      const auto& plate_pixels = use_support ? s_.support_pixel : s_.inlier_pixel;
      const auto& plate_points = use_support ? s_.support : s_.inliers;
      const Edges e = refine_edges(view_, plate_points, plate_pixels, pl, b, c_.plane_distance_m, c_.plate_thickness_m, c_.sizes,
                                    c_.size_tolerance_m, s_.edge);
      a_lo = e.a_lo;
      a_hi = e.a_hi;
      b_lo = e.b_lo;
      b_hi = e.b_hi;
      center_a = e.center_a;  // the matched catalogue rectangle's centre, when it matched one
      center_b = e.center_b;
      cand.edge_pairs = e.pairs;
      side_pairs = e.side_pairs;
    }
    o.len_a = a_hi - a_lo;
    o.len_b = b_hi - b_lo;
    o.center = b.center + center_a * o.u + center_b * o.v;
    o.center -= pl.signed_distance(o.center) * nrm;  // on the plate surface, not mid-way through the rim's noise
    o.long_m = std::max(o.len_a, o.len_b);
    o.short_m = std::min(o.len_a, o.len_b);
    cand.size_m = Eigen::Vector2d(o.long_m, o.short_m);
    cand.center_sensor_m = o.center;
    cand.normal_sensor = nrm;

    double best_dev = std::numeric_limits<double>::infinity();
    double best_L = 0.0, best_S = 0.0;
    for (const auto& sz : c_.sizes) {
      const double L = std::max(sz.width_m, sz.height_m);
      const double S = std::min(sz.width_m, sz.height_m);
      const double dev = std::max(std::abs(o.long_m - L), std::abs(o.short_m - S));
      if (dev < best_dev) {
        best_dev = dev;
        best_L = L;
        best_S = S;
      }
    }
    o.size_deviation_m = best_dev;
    if (best_dev <= c_.size_tolerance_m) {
      cand.matched_size_m = Eigen::Vector2d(best_L, best_S);
      // Every side of an opening is an edge between plate and what is seen through it. A side without
      // two such brackets is where the rim points end, not an edge: an outer border that runs on along
      // the plate (measured: a deck frame at 2 m, 45°, 25° gave 1.22 x 0.57 m, 21 cm off, matched as
      // 0.6 x 1.2, beside the true 0.6 x 0.8).
      for (int k = 0; k < 4 && c_.refine_edges; ++k)
        if (side_pairs[static_cast<std::size_t>(k)] < 2) {
          finish(cand, Reason::size_mismatch,
                 fmt("opening %.3f x %.3f m: side %.0f has %.0f plate/through brackets (< 2), no edge of an opening", o.long_m,
                     o.short_m, k, side_pairs[static_cast<std::size_t>(k)]));
          return false;
        }
      return true;
    }
    if (fragment && !s_.inliers.empty()) keep_fragment(cand, pl, pb);  // a part of an opening split by something behind it?
    finish(cand, Reason::size_mismatch, fmt("opening %.3f x %.3f m (rim box %.3f x %.3f m) matches no configured size", o.long_m,
                                            o.short_m, cand.raw_size_m.x(), cand.raw_size_m.y()));
    return false;
  }

  /// A size-mismatched rim, kept (its inliers and support set copied) for step 5c.
  void keep_fragment(const Candidate& cand, const geometry::Plane& pl, const PixelBox& pb) {
    Fragment fr;
    fr.candidate = static_cast<int>(out_.candidates.size());
    fr.plane = pl;
    fr.x0 = pb.x0;
    fr.x1 = pb.x1;
    fr.y0 = pb.y0;
    fr.y1 = pb.y1;
    fr.contour_pixels = cand.contour_pixels;
    fr.inliers_begin = s_.fragment_points.size();
    s_.fragment_points.insert(s_.fragment_points.end(), s_.inliers.begin(), s_.inliers.end());
    s_.fragment_pixels.insert(s_.fragment_pixels.end(), s_.inlier_pixel.begin(), s_.inlier_pixel.end());
    fr.support_begin = s_.fragment_points.size();
    s_.fragment_points.insert(s_.fragment_points.end(), s_.support.begin(), s_.support.end());
    s_.fragment_pixels.insert(s_.fragment_pixels.end(), s_.support_pixel.begin(), s_.support_pixel.end());
    fr.end = s_.fragment_points.size();
    fr.centroid = Eigen::Vector3d::Zero();
    for (const auto& q : s_.inliers) fr.centroid += q;
    fr.centroid /= static_cast<double>(s_.inliers.size());
    s_.fragments.push_back(fr);
  }

  /// Step 5b (first part): not edge-on. False: the candidate finished.
  bool seen_face_on(Candidate& cand, const Opening& o) {
    const double incidence = std::acos(std::min(1.0, std::abs(o.plane.normal.dot(o.center.normalized())))) * 180.0 / std::numbers::pi;
    if (incidence > c_.max_incidence_deg) {
      finish(cand, Reason::not_on_plate,
             fmt("the rim plane is seen at %.1f deg incidence (> max_incidence_deg %.1f): edge-on", incidence, c_.max_incidence_deg));
      return false;
    }
    return true;
  }

  /// Steps 5b and 6, in one pass over the pixels around the contour (one ray-plane hit each).
  /// 5b: the plate 3-12 cm around the opening lies on the rim plane. A contour split by an object
  /// behind the opening mixes rim returns on the plate with returns on the object: its plane is
  /// tilted, and the plate around it is not on that plane.
  /// 6: through-opening check: the pixels whose rays cross the plane inside the estimated opening
  /// (shrunk by a margin) must see far behind it, or nothing. False: the candidate finished.
  bool on_plate_and_open_behind(Candidate& cand, std::size_t ci, const Opening& o, const PixelBox& pb) {
    const geometry::Plane& pl = o.plane;
    const bool ring_check = c_.max_plate_around_angle_deg > 0.0;
    const double ring_in = 0.03, ring_out = 0.12;
    const double ra = 0.5 * o.len_a, rb = 0.5 * o.len_b;  // the opening's half sides
    const double margin = 0.04;
    const double ha = ra - margin, hb = rb - margin;  // shrunk, for step 6
    const int through_cols = 2, through_rows = 1;
    const int pad_cols = ring_check ? std::max(3, (pb.x1 - pb.x0) / 3) : through_cols;
    const int pad_rows = ring_check ? std::max(3, (pb.y1 - pb.y0) / 3) : through_rows;
    const bool have_mask = !c_.occlusion_mask.empty();
    int behind = 0, closed = 0, missing = 0, inside = 0;
    s_.ring.clear();
    // The hit's offsets from the centre along u and v, with the opening's terms computed once.
    const FrameView::OpeningAxes axes = view_.opening_axes(pl, o.center, o.u, o.v);
    const int xa = wraps_ ? pb.x0 - pad_cols : std::max(0, pb.x0 - pad_cols);
    const int xb = wraps_ ? pb.x1 + pad_cols : std::min(W_ - 1, pb.x1 + pad_cols);
    for (int y = std::max(0, pb.y0 - pad_rows); y <= std::min(H_ - 1, pb.y1 + pad_rows); ++y) {
      const bool through_row = y >= pb.y0 - through_rows && y <= pb.y1 + through_rows;
      const std::uint32_t row_base = static_cast<std::uint32_t>(y) * static_cast<std::uint32_t>(W_);
      int col = view_.wrap_col(xa);
      for (int x = xa; x <= xb; ++x, col = col + 1 == W_ ? 0 : col + 1) {
        const std::uint32_t i = row_base + static_cast<std::uint32_t>(col);
        double pu = 0.0, pv = 0.0;
        if (!view_.plane_hit_uv(i, axes, pu, pv)) continue;
        const double eu = std::abs(pu), ev = std::abs(pv);
        if (through_row && x >= pb.x0 - through_cols && x <= pb.x1 + through_cols && eu <= ha && ev <= hb) {
          ++inside;
          if (have_mask && c_.occlusion_mask[i]) continue;
          if (!s_.usable[i]) {
            ++missing;
            continue;
          }
          const double dist = pl.signed_distance(f_.xyz[i].cast<double>());
          if (dist < -c_.min_depth_behind_m) ++behind;
          else if (dist <= c_.plane_distance_m) ++closed;  // on the plate, or a shallow pocket behind it
          // else: something in front of the plate (a strut of the cage): says nothing
          continue;
        }
        if (!ring_check || !s_.usable[i]) continue;
        const double outside = std::max(eu - ra, ev - rb);
        if (outside >= ring_in && outside <= ring_out) s_.ring.push_back(f_.xyz[i].cast<double>());
      }
    }
    // The plate around: its dominant plane from at most 96 of the ring's returns (evenly spaced).
    // Fewer than 12 returns around an opening of a configured size: no plate surrounds it (a plane
    // through a plate edge and an object behind, seen edge-on).
    if (ring_check && s_.ring.size() < 12) {
      cand.inside_pixels = inside;
      finish(cand, Reason::not_on_plate,
             fmt("%.0f returns 3-12 cm around the opening (< 12): no plate around it", static_cast<double>(s_.ring.size())));
      return false;
    }
    if (ring_check) {
      const std::size_t keep = std::min<std::size_t>(s_.ring.size(), 96);
      for (std::size_t k = 0; k < keep; ++k) s_.ring[k] = s_.ring[k * s_.ring.size() / keep];
      s_.ring.resize(keep);
      auto around = geometry::fit_plane_ransac(s_.ring, ransac_config(0xD1B54A32D192ED03ull, ci, 0.99));
      if (around) {
        const geometry::Plane& ap = around.value().fit.plane;
        const double angle = std::acos(std::min(1.0, std::abs(ap.normal.dot(pl.normal)))) * 180.0 / std::numbers::pi;
        const double offset = std::abs(ap.signed_distance(o.center));
        cand.plate_around_angle_deg = angle;
        if (angle > c_.max_plate_around_angle_deg || offset > 0.05) {
          finish(cand, Reason::not_on_plate,
                 fmt("the plate around the opening (%.0f returns) is %.1f deg from the rim plane and %.3f m from its centre (max %.1f deg, 0.05 m)",
                     static_cast<double>(s_.ring.size()), angle, offset, c_.max_plate_around_angle_deg));
          return false;
        }
      }
    }
    cand.inside_pixels = inside;
    const int counted = behind + closed;
    cand.open_fraction = counted > 0 ? static_cast<double>(behind) / counted : 0.0;
    if (c_.require_open_behind && (behind < c_.min_open_pixels || cand.open_fraction < c_.min_open_fraction)) {
      finish(cand, Reason::not_open_behind,
             fmt("%.0f of %.0f returns inside the rim are >= min_depth_behind_m behind it (%.0f missing)", behind, counted, missing));
      return false;
    }
    return true;
  }

  /// Step 7: the accepted opening's pose in the world, its sizes along the detection frame's axes, and
  /// its confidence; recorded as accepted.
  void accept(Candidate& cand, std::size_t ci, const Opening& o, double inlier_fraction) {
    const Eigen::Matrix3d R_ws = f_.pose.linear();
    Detection det;
    const Eigen::Vector3d n_w = R_ws * o.plane.normal;
    det.position_m = f_.pose * o.center;
    det.normal = n_w.normalized();
    const auto q0 = geometry::orientation_from_normal(det.normal);
    if (!q0) {
      finish(cand, Reason::degenerate, "orientation: " + q0.message);
      return;
    }
    const Eigen::Vector3d z0 = q0.value().toRotationMatrix().col(2);
    const Eigen::Vector3d uw = R_ws * o.u;
    const Eigen::Vector3d vw = R_ws * o.v;
    const double match_u = o.len_a >= o.len_b ? cand.matched_size_m.x() : cand.matched_size_m.y();
    const double match_v = o.len_a >= o.len_b ? cand.matched_size_m.y() : cand.matched_size_m.x();
    Eigen::Vector3d zw = uw;
    double height = o.len_a, width = o.len_b;
    det.matched_height_m = match_u;
    det.matched_width_m = match_v;
    if (std::abs(vw.dot(z0)) > std::abs(uw.dot(z0))) {
      zw = vw;
      height = o.len_b;
      width = o.len_a;
      det.matched_height_m = match_v;
      det.matched_width_m = match_u;
    }
    if (zw.dot(z0) < 0.0) zw = -zw;
    zw = (zw - zw.dot(det.normal) * det.normal).normalized();
    const Eigen::Vector3d yw = zw.cross(det.normal);
    Eigen::Matrix3d rot;
    rot.col(0) = det.normal;
    rot.col(1) = yw;
    rot.col(2) = zw;
    Eigen::Quaterniond q(rot);
    q.normalize();
    if (q.w() < 0.0) q.coeffs() *= -1.0;
    det.orientation = q;
    det.width_m = width;
    det.height_m = height;
    det.inliers = static_cast<std::size_t>(cand.inliers);
    det.plane_rms_m = cand.plane_rms_m;
    det.open_fraction = cand.open_fraction;
    det.range_m = o.center.norm();
    det.timestamp_ns = f_.timestamp_ns;
    const double size_score = 1.0 - 0.5 * o.size_deviation_m / c_.size_tolerance_m;
    det.confidence = std::clamp(inlier_fraction * std::max(cand.open_fraction, 0.0) * size_score, 0.0, 1.0);
    det.candidate_index = static_cast<int>(out_.candidates.size());
    cand.detail = fmt("opening %.3f x %.3f m at %.2f m, %.0f%% open", o.long_m, o.short_m, det.range_m, 100.0 * cand.open_fraction);
    cand.reason = Reason::accepted;
    if (ci < s_.contour_accepted.size()) s_.contour_accepted[ci] = static_cast<int>(out_.candidates.size());
    accepted_.push_back({static_cast<int>(out_.candidates.size()), det});
    out_.candidates.push_back(std::move(cand));
  }

  /// Step 5c for one pair of fragments.
  void merge_pair(std::size_t a, std::size_t b) {
    const Fragment& fa = s_.fragments[a];
    const Fragment& fb = s_.fragments[b];
    if (fa.used || fb.used) return;
    const double cos5 = std::cos(5.0 * std::numbers::pi / 180.0);
    if (std::abs(fa.plane.normal.dot(fb.plane.normal)) < cos5) return;
    if (std::abs(fa.plane.signed_distance(fb.centroid)) > 0.03 || std::abs(fb.plane.signed_distance(fa.centroid)) > 0.03) return;
    if ((fa.centroid - fb.centroid).norm() > 0.5 * diag_max_) return;
    // Neighbours in the image: the pixel boxes, grown by a quarter of their size and 3 pixels, meet.
    auto grown = [](int lo, int hi) { return std::array<int, 2>{lo - (hi - lo) / 4 - 3, hi + (hi - lo) / 4 + 3}; };
    const auto ax = grown(fa.x0, fa.x1), bx = grown(fb.x0, fb.x1), ay = grown(fa.y0, fa.y1), by = grown(fb.y0, fb.y1);
    if (ax[1] < bx[0] || bx[1] < ax[0] || ay[1] < by[0] || by[1] < ay[0]) return;
    // The union of the two fragments' inliers and support sets.
    auto unite = [&](auto& dst_points, auto& dst_pixels, std::size_t Fragment::*from, std::size_t Fragment::*to) {
      dst_points.clear();
      dst_pixels.clear();
      for (const Fragment* fr : {&fa, &fb}) {
        const auto lo = static_cast<std::ptrdiff_t>(fr->*from), hi = static_cast<std::ptrdiff_t>(fr->*to);
        dst_points.insert(dst_points.end(), s_.fragment_points.begin() + lo, s_.fragment_points.begin() + hi);
        dst_pixels.insert(dst_pixels.end(), s_.fragment_pixels.begin() + lo, s_.fragment_pixels.begin() + hi);
      }
    };
    unite(s_.inliers, s_.inlier_pixel, &Fragment::inliers_begin, &Fragment::support_begin);
    unite(s_.support, s_.support_pixel, &Fragment::support_begin, &Fragment::end);
    auto fit = geometry::fit_plane(s_.support.empty() ? s_.inliers : s_.support);
    if (!fit) return;
    geometry::Plane pl = fit.value().plane;
    if (pl.normal.dot(fa.plane.normal) < 0.0) pl = {-pl.normal, -pl.offset};
    auto rms = geometry::fit_plane(s_.inliers);
    Candidate cand;
    cand.contour_pixels = fa.contour_pixels + fb.contour_pixels;
    cand.rim_points = static_cast<int>(s_.inliers.size());
    cand.inliers = static_cast<int>(s_.inliers.size());
    cand.plane_rms_m = rms ? rms.value().rms_m : fit.value().rms_m;
    cand.support_rms_m = fit.value().rms_m;
    cand.row_min = std::min(fa.y0, fb.y0);
    cand.row_max = std::max(fa.y1, fb.y1);
    cand.col_min = std::min(fa.x0, fb.x0);
    cand.col_max = std::max(fa.x1, fb.x1);
    cand.merged_from = {fa.candidate, fb.candidate};
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (const auto& q : s_.inliers) centroid += q;
    cand.inlier_centroid_sensor_m = centroid / static_cast<double>(s_.inliers.size());
    const std::size_t before = accepted_.size();
    const int fa_candidate = fa.candidate, fb_candidate = fb.candidate;
    const PixelBox box{cand.col_min, cand.col_max, cand.row_min, cand.row_max};
    evaluate(cand, s_.contours.size() + a * s_.fragments.size() + b, pl, box, 1.0, false);
    if (accepted_.size() > before) {
      s_.fragments[a].used = s_.fragments[b].used = true;
      auto& merged = out_.candidates.back();
      merged.detail += " (merged from candidates " + std::to_string(fa_candidate) + " and " + std::to_string(fb_candidate) + ")";
    }
  }

  const DetectorConfig& c_;
  DetectorScratch& s_;
  const sensor::Frame& f_;
  const FrameView& view_;
  const bool wraps_;
  const int H_, W_, WE_;  ///< Rows, columns, columns with the seam's pad.
  DetectionResult& out_;
  double diag_min_ = std::numeric_limits<double>::infinity();
  double diag_max_ = 0.0;
  std::vector<Accepted> accepted_;
};

}  // namespace detail

struct Detector::Scratch : detail::DetectorScratch {};


namespace {

/// The frame's sizes, geometry and pose, and the mask's size (every pixel's values are checked while
/// the image is built, prepare.hpp): `ok` with an empty message when they are fine.
struct FrameCheck {
  Status status = Status::ok;
  std::string message;
};
FrameCheck check_frame(const sensor::Frame& f, const DetectorConfig& c) {
  if (f.rows <= 0 || f.cols <= 0) {
    std::ostringstream os;
    os << "frame: size " << f.rows << " x " << f.cols << " is empty";
    return {Status::invalid_frame, os.str()};
  }
  if (f.rows > 65536 || f.cols > 65536 || f.size() > (std::size_t{1} << 26))
    return {Status::invalid_frame, "frame: more than 2^26 pixels or 65536 rows/columns"};
  const std::size_t n = f.size();
  if (f.range_m.size() != n || f.xyz.size() != n || f.valid.size() != n) {
    std::ostringstream os;
    os << "frame: " << f.rows << " x " << f.cols << " needs " << n << " entries; range_m has " << f.range_m.size()
       << ", xyz " << f.xyz.size() << ", valid " << f.valid.size();
    return {Status::invalid_frame, os.str()};
  }
  if (f.geometry && (f.geometry->rows != f.rows || f.geometry->cols != f.cols || f.geometry->rays.size() != n)) {
    std::ostringstream os;
    os << "frame: geometry is " << f.geometry->rows << " x " << f.geometry->cols << " (" << f.geometry->rays.size()
       << " rays), the frame " << f.rows << " x " << f.cols;
    return {Status::invalid_frame, os.str()};
  }
  if (const auto problem = geometry::check_rigid_pose(f.pose); problem != geometry::PoseProblem::none)
    return {Status::invalid_frame, "frame: pose is not a finite rigid transform (" + std::string(geometry::to_string(problem)) + ")"};
  if (!c.occlusion_mask.empty() && c.occlusion_mask.size() != n) {
    std::ostringstream os;
    os << "occlusion_mask: " << c.occlusion_mask.size() << " entries, the frame has " << n << " pixels";
    return {Status::size_mismatch, os.str()};
  }
  return {};
}

/// Step 1's pass in horizontal stripes on OpenCV's thread pool: each stripe writes its own rows of the
/// image and of `usable`, so the result is the one pass's, bit for bit, for any number of stripes.
class PrepareStripes final : public cv::ParallelLoopBody {
 public:
  static constexpr int kMaxStripes = 8;
  /// At least this many pixels per stripe: below, the hand-off to a worker costs more than it saves
  /// (measured, docs/detector.md: the pass takes about 1 ns per pixel, a hand-off a few µs).
  static constexpr std::size_t kMinPixels = 16384;
  /// How many stripes for a frame of `rows` x `cols` with OpenCV's current thread count: 1 (the
  /// caller's thread only) with one thread or a small frame.
  [[nodiscard]] static int count(int rows, int cols) {
    const int threads = cv::getNumThreads();
    if (threads <= 1) return 1;
    const std::size_t n = static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols);
    const std::size_t by_size = n / kMinPixels;
    return static_cast<int>(std::max<std::size_t>(1, std::min<std::size_t>({static_cast<std::size_t>(threads), by_size,
                                                                            static_cast<std::size_t>(rows),
                                                                            static_cast<std::size_t>(kMaxStripes)})));
  }
  PrepareStripes(const sensor::Frame& f, const std::uint8_t* mask, const detail::DetectorScratch& s, int pad, std::uint8_t* image,
                 std::size_t step, std::uint8_t* usable, int stripes) noexcept
      : f_(f), mask_(mask), s_(s), pad_(pad), image_(image), step_(step), usable_(usable), stripes_(stripes) {}
  void operator()(const cv::Range& r) const override {
    for (int k = r.start; k < r.end; ++k)
      parts[static_cast<std::size_t>(k)] =
          detail::prepare_rows(f_, mask_, s_.lut.data(), s_.lut.size(), static_cast<float>(s_.lut_scale), pad_, image_, step_,
                               usable_, f_.rows * k / stripes_, f_.rows * (k + 1) / stripes_);
  }
  mutable std::array<detail::PreparedRows, kMaxStripes> parts{};

 private:
  const sensor::Frame& f_;
  const std::uint8_t* mask_;
  const detail::DetectorScratch& s_;
  int pad_;
  std::uint8_t* image_;
  std::size_t step_;
  std::uint8_t* usable_;
  int stripes_;
};

}  // namespace

Detector::Detector() = default;
Detector::~Detector() = default;
Detector::Detector(Detector&&) noexcept = default;
Detector& Detector::operator=(Detector&&) noexcept = default;

Result<Detector> Detector::create(DetectorConfig config) {
  if (auto why = config.validate(); !why.empty()) return Result<Detector>::failure(Status::invalid_config, why);
  Detector d;
  d.config_ = std::move(config);
  d.scratch_ = std::make_unique<Scratch>();
  auto& s = *d.scratch_;
  // 1 mm bins up to image_max_range_m (20 000 entries at the default: 20 kB, stays in cache).
  s.lut_scale = std::min(1000.0, 1.0e6 / d.config_.image_max_range_m);
  const auto n = static_cast<std::size_t>(std::ceil(d.config_.image_max_range_m * s.lut_scale)) + 2;
  s.lut.resize(n + 1);
  for (std::size_t i = 0; i < n; ++i) {
    const double r = std::max(static_cast<double>(i) / s.lut_scale, 1e-9);
    s.lut[i] = range_to_u8(static_cast<float>(r), d.config_.image_min_range_m, d.config_.image_max_range_m);
  }
  s.lut[n] = 255;  // no usable return (prepare_pixels looks it up like a range)
  // OpenCV initialises its dispatch tables on the first Canny call (measured: 30+ ms once); do it here,
  // not on the first frame.
  cv::Mat warm(8, 8, CV_8UC1, cv::Scalar(0)), warm_edges;
  warm(cv::Rect(2, 2, 4, 4)).setTo(200);
  cv::Canny(warm, warm_edges, 20.0, 60.0, 3, false);
  std::vector<std::vector<cv::Point>> warm_contours;
  cv::findContours(warm_edges, warm_contours, cv::RETR_CCOMP, cv::CHAIN_APPROX_NONE);
  return Result<Detector>::success(std::move(d));
}

Result<DetectionResult> detect(const sensor::Frame& frame, const DetectorConfig& config) {
  auto d = Detector::create(config);
  if (!d) return R::failure(d.status, d.message);
  return d.value().detect(frame);
}

Result<DetectionResult> Detector::detect(const sensor::Frame& frame) noexcept {
  // Per-frame code never throws: OpenCV reports its errors as cv::Exception, and the result's vectors
  // can run out of memory.
  try {
    return detect_frame(frame);
  } catch (const cv::Exception& e) {
    return R::failure(Status::internal_error, std::string("detector: OpenCV failed: ") + e.what());
  } catch (const std::bad_alloc&) {
    return R::failure(Status::internal_error, "detector: out of memory");
  } catch (const std::exception& e) {
    return R::failure(Status::internal_error, std::string("detector: ") + e.what());
  } catch (...) {
    return R::failure(Status::internal_error, "detector: unknown exception");
  }
}

Result<DetectionResult> Detector::detect_frame(const sensor::Frame& f) {
  const auto t_start = Clock::now();
  if (!scratch_) return R::failure(Status::invalid_config, "detector: not created (use Detector::create)");
  const DetectorConfig& c = config_;
  Scratch& s = *scratch_;

  // ---- frame check (cheap: sizes, pose; per-pixel values while building the image) ----
  if (auto problem = check_frame(f, c); problem.status != Status::ok) return R::failure(problem.status, problem.message);
  const std::size_t n = f.size();
  DetectionResult out;
  const int H = f.rows;
  const int W = f.cols;
  bool wraps = false;
  switch (c.wrap) {
    case WrapMode::wrap: wraps = true; break;
    case WrapMode::no_wrap: wraps = false; break;
    case WrapMode::automatic: wraps = f.geometry ? f.geometry->wraps_horizontally : points_wrap(f); break;
  }
  out.wrapped = wraps;
  // The seam: columns 0 .. pad-1 are repeated after column W-1, so that a rim across the seam is one
  // closed contour. A quarter turn covers a 0.8 m rim from 0.4 m away.
  const int pad = wraps ? std::max(1, W / 4) : 0;
  const int WE = W + pad;

  // ---- steps 1-2: mask, range → 8-bit (fixed log mapping via a table), seam padding ----
  s.usable.resize(n);  // every entry is written below
  if (s.stamp.size() != n) {
    s.stamp.assign(n, 0);
    s.generation = 0;
  }
  const bool have_mask = !c.occlusion_mask.empty();
  const std::uint8_t* mask = have_mask ? c.occlusion_mask.data() : nullptr;
  s.image.create(H, WE, CV_8UC1);
  // One pass over the pixels, in stripes on OpenCV's threads when it has more than one (PrepareStripes).
  const int stripes = PrepareStripes::count(H, W);
  PrepareStripes pass(f, mask, s, pad, s.image.data, s.image.step[0], s.usable.data(), stripes);
  if (stripes > 1) cv::parallel_for_(cv::Range(0, stripes), pass, stripes);
  else pass(cv::Range(0, 1));
  int valid_count = 0;
  for (int k = 0; k < stripes; ++k) {
    const auto& part = pass.parts[static_cast<std::size_t>(k)];
    if (!part.ok) return R::failure(Status::invalid_frame, detail::describe_problem(f));
    valid_count += part.usable;
  }
  out.valid_pixels = valid_count;
  if (valid_count == 0) {
    return R::failure(Status::invalid_frame, "frame: no valid return (every pixel is empty, NaN or masked)");
  }
  s.filled.resize(n);
  out.filled_pixels = c.fill_missing_returns <= 8 && valid_count < static_cast<int>(n)
                          ? detail::fill_isolated_holes(H, W, wraps, pad, c.fill_missing_returns, s.usable.data(), s.filled.data(),
                                                        s.image.data, s.image.step[0])
                          : 0;
  const std::uint8_t* filled = out.filled_pixels > 0 ? s.filled.data() : nullptr;
  out.timings.prepare_ms = ms_since(t_start);

  // ---- step 2: Canny, closed contours (holes of the edge map: one per closed loop) ----
  auto t = Clock::now();
  // The derivatives go into buffers kept across frames, and Canny takes them (the same result as
  // Canny on the image: 3x3 Sobel, replicated border); that way OpenCV's largest per-call temporaries
  // are not allocated and freed on every frame (see allocator.hpp for what that costs).
  // Both 3x3 derivatives in one pass (cv::spatialGradient: the same values as two cv::Sobel calls,
  // checked by a test; measured 0.04-0.06 ms against 0.11-0.12 ms for the two calls at 64 x 1280).
  cv::spatialGradient(s.image, s.dx, s.dy, 3, cv::BORDER_REPLICATE);
  cv::Canny(s.dx, s.dy, s.edges, c.canny_low, c.canny_high, false);
  // Non-maximum suppression leaves one-pixel gaps where a rim edge jogs by a column; a 3x3 closing
  // bridges them, so that the rim is one closed loop with a hole (docs/detector.md).
  if (c.close_edge_gaps) {
    cv::dilate(s.edges, s.closing, s.kernel);
    cv::erode(s.closing, s.edges, s.kernel);
  }
  out.timings.canny_ms = ms_since(t);
  t = Clock::now();
  s.contours.clear();
  s.hierarchy.clear();
  cv::findContours(s.edges, s.contours, s.hierarchy, cv::RETR_CCOMP, cv::CHAIN_APPROX_NONE);
  out.timings.contours_ms = ms_since(t);
  t = Clock::now();

  const detail::FrameView view{&f, s.usable.data(), mask, filled, H, W, wraps};
  detail::FrameRun run(c, s, f, view, wraps, WE, out);
  run.candidates();       // steps 3-7 per contour
  run.merge_fragments();  // step 5c
  run.keep_one_per_manhole();
  out.timings.candidates_ms = ms_since(t);
  out.timings.total_ms = ms_since(t_start);
  return R::success(std::move(out));
}

}  // namespace manhole::detection
