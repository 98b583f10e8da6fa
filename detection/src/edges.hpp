// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Step 5's edge refinement: the opening's four sides from the rim's plate returns next to rays that
// pass through the opening, and its centre from the catalogue size it matches. Internal to the detector.
#include "frame_view.hpp"

#include <manhole/detection/detector.hpp>
#include <manhole/geometry/oriented_box.hpp>
#include <manhole/geometry/plane.hpp>

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace manhole::detection::detail {

/// One plate/through pixel pair: the edge of `side` lies between `inner` (where the ray through the
/// opening meets the plane) and `outer` (where the plate pixel's ray meets it), along the side's axis.
struct Bracket {
  double inner = 0.0;  ///< Box-frame coordinate along the side's axis (axis 1 for sides 0-1, 2 for 2-3) [m].
  double outer = 0.0;  ///< [m].
  double along = 0.0;  ///< Coordinate along the side (the other axis) [m].
  double slant = 0.0;  ///< The plate pixel's ray: outward travel past the side per unit depth into the plate.
  int side = 0;        ///< 0: a_lo, 1: a_hi, 2: b_lo, 3: b_hi.
  bool used = false;   ///< In the side's central part (or the side has too few there).
};

/// Buffers kept across candidates and frames.
struct EdgeScratch {
  std::vector<Bracket> brackets;
  std::vector<double> values;  ///< Interval ends of one side or one axis [m].
};

/// The opening's sides in the box frame: [a_lo, a_hi] along the box's axis 1, [b_lo, b_hi] along axis 2,
/// relative to the box centre [m]; and its centre (center_a, center_b) in the same frame.
struct Edges {
  double a_lo = 0.0, a_hi = 0.0, b_lo = 0.0, b_hi = 0.0;
  double center_a = 0.0, center_b = 0.0;
  bool catalogue_centre = false;  ///< The centre is the fit of the matched catalogue size (else mid-sides).
  int pairs = 0;                  ///< Plate/through brackets found.
  std::array<int, 4> side_pairs{};  ///< Of them, on each side (a_lo, a_hi, b_lo, b_hi).
};

/// Refines the rim box `box` (in plane `plane`, normal facing the sensor) to the opening's edges. Each
/// plate return (`plate_points`, at `plate_pixels`) with a 4-neighbour whose ray passes through the
/// opening (no usable return, or one more than `plane_distance_m` behind the plane and not a mixed
/// return, i.e. at least half as deep as its deepest 8-neighbour) brackets an edge:
/// both pixels' rays meet the plane on either side of it (the sensor model's exact rays when the frame
/// has them). A side is the median of its brackets' ends (the middle of the brackets' common interval
/// when they agree), over the central half of the side plus the brackets beyond it whose interval holds
/// that estimate (a rounded corner's stay out); a side without two brackets keeps the box's edge. When
/// the sides match one of `sizes` within `size_tolerance_m`, the centre is the same median over both
/// opposite sides' brackets, each shifted by half the catalogue length, so that it is constrained from
/// both sides (every bracket's both ends). The plate's thickness t (`plate_thickness_m`): where a
/// pixel's ray travels outward past a side (the side the rays look past, `Bracket::slant` > 0), a ray
/// that crosses the near surface less than t · slant inside the edge meets the opening's side face and
/// returns as plate, and one that passes it is at least that far inside: both ends of such a bracket are
/// moved out by t · slant. Never throws for lack of memory beyond the scratch's growth
/// (the caller catches bad_alloc).
[[nodiscard]] Edges refine_edges(const FrameView& view, std::span<const Eigen::Vector3d> plate_points,
                                 std::span<const std::uint32_t> plate_pixels, const geometry::Plane& plane,
                                 const geometry::OrientedBox& box, double plane_distance_m, double plate_thickness_m,
                                 std::span<const ManholeSize> sizes, double size_tolerance_m, EdgeScratch& scratch);

}  // namespace manhole::detection::detail
