// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// The one table of DetectorConfig's members: DetectorConfig::validate(), the YAML reader, to_yaml and
/// the `config` block of `manhole detect --json` are all derived from it, in its order. The occlusion
/// mask is not a member of the table (it is a frame-sized image, not a setting; `--mask` gives it).

#include <manhole/detection/detector.hpp>
#include <manhole/detection/export.hpp>

#include <array>
#include <cstdint>
#include <limits>
#include <string_view>

namespace manhole::detection {

/// How a member is stored, read and written.
enum class MemberKind {
  real,     ///< double, finite; shortest round-trip text.
  integer,  ///< int; YAML reads an integer in [read_lo, read_hi].
  boolean,  ///< bool; true / false.
  seed,     ///< std::uint64_t, every value exactly (decimal digits or 0x hex).
  wrap,     ///< WrapMode: automatic, wrap or no_wrap.
  sizes,    ///< std::vector<ManholeSize>: a list of [width_m, height_m], at least one, sides in (0, 10] m.
};

/// One member of DetectorConfig. For real and integer members the valid values are those v with
/// lo < v (lo <= v when !lo_open), v < hi (v <= hi when !hi_open) and, where lo_real / lo_int names
/// another member, v > that member (v >= it when !lo_open); a real must also be finite. `rule` is the
/// text validate() reports: "name: rule (value)".
struct MANHOLE_DETECTION_EXPORT ConfigMember {
  std::string_view name{};                       ///< The YAML / JSON key, the C++ member's name.
  MemberKind kind = MemberKind::real;          ///< How the member is stored; selects which pointer below is set.
  std::string_view unit{};                       ///< "m", "deg", "px", "" (none).
  double DetectorConfig::*real = nullptr;       ///< kind real.
  int DetectorConfig::*integer = nullptr;       ///< kind integer.
  bool DetectorConfig::*boolean = nullptr;      ///< kind boolean.
  double lo = -std::numeric_limits<double>::infinity();  ///< Lower bound (see lo_open).
  bool lo_open = false;                         ///< The lower bound itself is invalid.
  double hi = std::numeric_limits<double>::infinity();   ///< Upper bound (see hi_open).
  bool hi_open = false;                         ///< The upper bound itself is invalid.
  double DetectorConfig::*lo_real = nullptr;    ///< Another real member this one must exceed (or equal).
  int DetectorConfig::*lo_int = nullptr;        ///< Another integer member this one must exceed (or equal).
  std::string_view rule{};                       ///< What validate() says when the value is out of range.
  std::int64_t read_lo = 0;                     ///< kind integer: lowest value the YAML reader accepts (inclusive).
  std::int64_t read_hi = std::int64_t{1} << 26; ///< kind integer: highest value the YAML reader accepts (inclusive).
};


/// Every member, in to_yaml's order.
inline constexpr std::array<ConfigMember, 30> kConfigMembers{{
    {.name = "image_min_range_m", .unit = "m", .real = &DetectorConfig::image_min_range_m, .lo = 0.0, .lo_open = true, .rule = "must be > 0"},
    {.name = "image_max_range_m", .unit = "m", .real = &DetectorConfig::image_max_range_m, .lo_open = true, .hi = 1000.0,
     .lo_real = &DetectorConfig::image_min_range_m, .rule = "must be > image_min_range_m and <= 1000"},
    {.name = "fill_missing_returns", .kind = MemberKind::integer, .integer = &DetectorConfig::fill_missing_returns, .lo = 1, .hi = 9,
     .rule = "must be in [1, 9] (9 = off)", .read_lo = 1, .read_hi = 9},
    {.name = "canny_low", .real = &DetectorConfig::canny_low, .lo = 0.0, .lo_open = true, .rule = "must be > 0"},
    {.name = "canny_high", .real = &DetectorConfig::canny_high, .hi = 4.0 * 255 * 2, .lo_real = &DetectorConfig::canny_low,
     .rule = "must be >= canny_low and <= 2040"},
    {.name = "close_edge_gaps", .kind = MemberKind::boolean, .boolean = &DetectorConfig::close_edge_gaps},
    {.name = "wrap", .kind = MemberKind::wrap},
    {.name = "min_contour_pixels", .kind = MemberKind::integer, .unit = "px", .integer = &DetectorConfig::min_contour_pixels, .lo = 3,
     .rule = "must be >= 3"},
    {.name = "max_contour_pixels", .kind = MemberKind::integer, .unit = "px", .integer = &DetectorConfig::max_contour_pixels,
     .lo_int = &DetectorConfig::min_contour_pixels, .rule = "must be >= min_contour_pixels"},
    {.name = "min_rim_points", .kind = MemberKind::integer, .integer = &DetectorConfig::min_rim_points, .lo = 3, .rule = "must be >= 3"},
    {.name = "plane_distance_m", .unit = "m", .real = &DetectorConfig::plane_distance_m, .lo = 0.0, .lo_open = true, .hi = 1.0,
     .rule = "must be in (0, 1]"},
    {.name = "min_inlier_fraction", .real = &DetectorConfig::min_inlier_fraction, .lo = 0.0, .lo_open = true, .hi = 1.0,
     .rule = "must be in (0, 1]"},
    {.name = "max_plane_rms_m", .unit = "m", .real = &DetectorConfig::max_plane_rms_m, .lo = 0.0, .lo_open = true, .rule = "must be > 0"},
    {.name = "max_support_rms_m", .unit = "m", .real = &DetectorConfig::max_support_rms_m, .lo = 0.0, .lo_open = true, .rule = "must be > 0"},
    {.name = "refit_plane_to_windows", .kind = MemberKind::boolean, .boolean = &DetectorConfig::refit_plane_to_windows},
    {.name = "ransac_max_iterations", .kind = MemberKind::integer, .integer = &DetectorConfig::ransac_max_iterations, .lo = 1,
     .hi = 100000, .rule = "must be in [1, 100000]", .read_lo = 1, .read_hi = 100000},
    {.name = "seed", .kind = MemberKind::seed},
    {.name = "sizes", .kind = MemberKind::sizes, .unit = "m"},
    {.name = "size_tolerance_m", .unit = "m", .real = &DetectorConfig::size_tolerance_m, .lo = 0.0, .lo_open = true, .hi = 1.0,
     .hi_open = true, .rule = "must be in (0, 1)"},
    {.name = "max_thickness_m", .unit = "m", .real = &DetectorConfig::max_thickness_m, .lo = 0.0, .lo_open = true, .rule = "must be > 0"},
    {.name = "refine_edges", .kind = MemberKind::boolean, .boolean = &DetectorConfig::refine_edges},
    {.name = "plate_thickness_m", .unit = "m", .real = &DetectorConfig::plate_thickness_m, .lo = 0.0, .hi = 0.05,
     .rule = "must be in [0, 0.05]"},
    {.name = "max_plate_around_angle_deg", .unit = "deg", .real = &DetectorConfig::max_plate_around_angle_deg, .lo = 0.0, .hi = 90.0,
     .hi_open = true, .rule = "must be in [0, 90)"},
    {.name = "max_incidence_deg", .unit = "deg", .real = &DetectorConfig::max_incidence_deg, .lo = 0.0, .lo_open = true, .hi = 90.0,
     .rule = "must be in (0, 90]"},
    {.name = "require_open_behind", .kind = MemberKind::boolean, .boolean = &DetectorConfig::require_open_behind},
    {.name = "min_depth_behind_m", .unit = "m", .real = &DetectorConfig::min_depth_behind_m, .lo = 0.0, .lo_open = true,
     .rule = "must be > 0"},
    {.name = "min_open_fraction", .real = &DetectorConfig::min_open_fraction, .lo = 0.0, .hi = 1.0, .rule = "must be in [0, 1]"},
    {.name = "min_open_pixels", .kind = MemberKind::integer, .unit = "px", .integer = &DetectorConfig::min_open_pixels, .lo = 0,
     .rule = "must be >= 0"},
    {.name = "duplicate_radius_m", .unit = "m", .real = &DetectorConfig::duplicate_radius_m, .lo = 0.0, .rule = "must be >= 0"},
    {.name = "keep_contour_pixels", .kind = MemberKind::boolean, .boolean = &DetectorConfig::keep_contour_pixels},
}};

/// Whether v is within m's range in c (lo/hi and the other member); a real must be finite too.
[[nodiscard]] inline bool in_range(const ConfigMember& m, const DetectorConfig& c, double v) noexcept {
  if (m.kind == MemberKind::real && !(v - v == 0.0)) return false;  // NaN or infinite
  double lo = m.lo;
  if (m.lo_real != nullptr) lo = c.*m.lo_real;
  if (m.lo_int != nullptr) lo = static_cast<double>(c.*m.lo_int);
  const bool above = m.lo_open ? v > lo : v >= lo;
  const bool below = m.hi_open ? v < m.hi : v <= m.hi;
  return above && below;
}

}  // namespace manhole::detection
