// SPDX-License-Identifier: GPL-3.0-or-later
#include "edges.hpp"

#include <manhole/geometry/statistics.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace manhole::detection::detail {

namespace {

/// Brackets this far from a side's middle, as a share of its half length, are in its central part.
constexpr double kCentralShare = 0.5;
/// The catalogue length must be within this many typical bracket lengths of the measured one. Measured:
/// 1.5 and 2 alike (no phantom of the objects-behind study, the deck's centre unchanged); without the
/// check, two phantoms of a rim through the plate and a pipe or girder behind, matched as 0.5 x 0.7.
constexpr double kLengthSlack = 1.5;
/// A return behind the plane less than this share of the depth of its deepest 8-neighbour is a mixed
/// pixel: a footprint across the opening's edge returns between the plate and the surface behind it,
/// at most half-way when the pixel's own ray hits the plate (docs/simulator.md, the calibrated model).
constexpr double kMixedShare = 0.5;

/// Whether pixel i's return, behind `plane`, is a mixed return between the plate and what is seen
/// through the opening: neither plate nor through (it says only that the edge is near).
bool mixed_return(const FrameView& view, const geometry::Plane& plane, std::uint32_t i) {
  const auto W = static_cast<std::uint32_t>(view.cols);
  const int y = static_cast<int>(i / W), x = static_cast<int>(i % W);
  double deepest = 0.0;  // [m] behind the plane
  view.for_each_in_window(y, x, true, [&](std::uint32_t n) {
    if (view.usable[n] != 0) deepest = std::max(deepest, -plane.signed_distance(view.point(n)));
  });
  return -plane.signed_distance(view.point(i)) < kMixedShare * deepest;
}

}  // namespace

Edges refine_edges(const FrameView& view, std::span<const Eigen::Vector3d> plate_points,
                   std::span<const std::uint32_t> plate_pixels, const geometry::Plane& plane,
                   const geometry::OrientedBox& box, double plane_distance_m, double plate_thickness_m,
                   std::span<const ManholeSize> sizes,
                   double size_tolerance_m, EdgeScratch& s) {
  const Eigen::Vector3d u = box.axis(1);
  const Eigen::Vector3d v = box.axis(2);
  const Eigen::Vector3d& nrm = plane.normal;
  const double ha = 0.5 * box.extents_m[1], hb = 0.5 * box.extents_m[2];
  Edges out;
  out.a_lo = -ha;
  out.a_hi = ha;
  out.b_lo = -hb;
  out.b_hi = hb;

  // Each plate return next to a return through the opening (or no return) brackets the true edge. Both
  // ends are where the pixels' rays meet the plane (exact rays from the sensor model): the plate
  // return's own range noise does not move its end along the plate.
  s.brackets.clear();
  static constexpr std::array<std::array<int, 2>, 4> nb{{{-1, 0}, {1, 0}, {0, -1}, {0, 1}}};
  const auto W = static_cast<std::uint32_t>(view.cols);
  for (std::size_t k = 0; k < plate_pixels.size(); ++k) {
    const std::uint32_t pi = plate_pixels[k];
    const int py = static_cast<int>(pi / W);
    const int px = static_cast<int>(pi % W);
    Eigen::Vector3d pp;
    if (!view.plane_hit(pi, plane, pp)) pp = plate_points[k] - plane.signed_distance(plate_points[k]) * nrm;
    for (const auto& o : nb) {
      const int qy = py + o[0];
      if (qy < 0 || qy >= view.rows) continue;
      const int qx_raw = px + o[1];
      if (!view.wraps && (qx_raw < 0 || qx_raw >= view.cols)) continue;
      const std::uint32_t qi = view.pixel(qy, qx_raw);
      if (view.masked(qi) || view.hole(qi)) continue;
      const bool through = !view.usable[qi] || plane.signed_distance(view.point(qi)) < -plane_distance_m;
      if (!through) continue;
      // A mixed return (a plate pixel whose footprint reaches past the edge) is no through ray. Counted as
      // one, its three brackets tipped the side's median from mid-gap to the plate row: +3-4.5 cm a side at
      // 30° elevation and 2.5-3 m, where the calibrated model lost 10 and 5 of 20 frames to the size gate.
      if (view.usable[qi] && mixed_return(view, plane, qi)) continue;
      Eigen::Vector3d qq;
      if (!view.plane_hit(qi, plane, qq)) continue;
      if ((qq - pp).norm() > 0.3) continue;  // grazing ray: no bracket
      const Eigen::Vector3d ep = pp - box.center, eq = qq - box.center;
      const double pu = ep.dot(u), pv = ep.dot(v), qu = eq.dot(u), qv = eq.dot(v);
      const double mu = 0.5 * (pu + qu), mv = 0.5 * (pv + qv);
      const bool along_a = ha - std::abs(mu) < hb - std::abs(mv);  // closest to a side of axis 1
      Bracket br;
      br.side = along_a ? (mu < 0 ? 0 : 1) : (mv < 0 ? 2 : 3);
      br.inner = along_a ? qu : qv;
      br.outer = along_a ? pu : pv;
      br.along = along_a ? mv : mu;
      {  // how far the plate pixel's ray travels outward past this side per unit depth into the plate
        const Eigen::Vector3d d = pp.normalized();  // from the sensor origin (the beam origins are cm off it)
        const double out_dir = (br.side % 2 == 1 ? 1.0 : -1.0) * d.dot(along_a ? u : v);
        br.slant = out_dir / std::max(1e-6, std::abs(d.dot(nrm)));
      }
      if (br.slant > 0.0 && plate_thickness_m > 0.0) {
        // The side the rays look past: the opening's side face hides t · slant of it (see edges.hpp).
        // Measured on the accuracy study (docs/detector.md): deck position 1.03 → 0.59 cm, oblique
        // 0.60 → 0.35 cm; the plate in the study is 10-12 mm.
        const double shift = (br.side % 2 == 1 ? 1.0 : -1.0) * plate_thickness_m * br.slant;
        br.inner += shift;
        br.outer += shift;
      }
      s.brackets.push_back(br);
    }
  }
  out.pairs = static_cast<int>(s.brackets.size());

  // Each side: the median of its brackets' ends. Where the brackets agree (every inner end inside every
  // outer end) that is the middle of their common interval; a bracket that disagrees moves it by one
  // rank, not by its length. Only the central half of the side: a rounded corner's brackets lie inside
  // the straight edge. A side with fewer than two central brackets uses all of its own.
  std::array<int, 4> count{};
  for (const auto& br : s.brackets) ++count[static_cast<std::size_t>(br.side)];
  out.side_pairs = count;
  std::array<int, 4> central{};
  for (auto& br : s.brackets) {
    const double half = br.side < 2 ? hb : ha;
    br.used = std::abs(br.along) <= kCentralShare * half;
    central[static_cast<std::size_t>(br.side)] += br.used ? 1 : 0;
  }
  for (auto& br : s.brackets)
    if (central[static_cast<std::size_t>(br.side)] < 2) br.used = true;
  double* const edge[4] = {&out.a_lo, &out.a_hi, &out.b_lo, &out.b_hi};
  auto side_median = [&](int k) {
    s.values.clear();
    for (const auto& br : s.brackets) {
      if (br.side != k || !br.used) continue;
      s.values.push_back(br.inner);
      s.values.push_back(br.outer);
    }
    return geometry::median(s.values);
  };
  for (int k = 0; k < 4; ++k) {
    if (count[static_cast<std::size_t>(k)] < 2) continue;
    *edge[k] = side_median(k);
    if (central[static_cast<std::size_t>(k)] < 2) continue;
    // Second pass: the brackets beyond the central part whose interval holds that estimate: near a
    // square corner they narrow the common interval (a beam row crossing the edge at an angle gives
    // brackets one column wide); a rounded corner's lie inside the straight edge and stay out.
    const double sgn = (k % 2 == 1) ? 1.0 : -1.0;  // outward along the side's axis
    const double e = sgn * *edge[k];
    bool added = false;
    for (auto& br : s.brackets) {
      if (br.side != k || br.used) continue;
      if (sgn * br.inner <= e && sgn * br.outer >= e) {
        br.used = true;
        added = true;
      }
    }
    if (added) *edge[k] = side_median(k);
  }
  out.center_a = 0.5 * (out.a_lo + out.a_hi);
  out.center_b = 0.5 * (out.b_lo + out.b_hi);

  // The catalogue size the sides match (any orientation, as step 5's size check): its rectangle is fitted
  // to both opposite sides' brackets at once, so the centre is constrained from both sides even where
  // each edge falls in a gap between beams.
  const double len_a = out.a_hi - out.a_lo, len_b = out.b_hi - out.b_lo;
  const double long_m = std::max(len_a, len_b), short_m = std::min(len_a, len_b);
  double best_dev = std::numeric_limits<double>::infinity(), best_l = 0.0, best_s = 0.0;
  for (const auto& sz : sizes) {
    const double L = std::max(sz.width_m, sz.height_m), S = std::min(sz.width_m, sz.height_m);
    const double dev = std::max(std::abs(long_m - L), std::abs(short_m - S));
    if (dev < best_dev) {
      best_dev = dev;
      best_l = L;
      best_s = S;
    }
  }
  if (!(best_dev <= size_tolerance_m)) return out;
  const double cat_a = len_a >= len_b ? best_l : best_s, cat_b = len_a >= len_b ? best_s : best_l;
  bool fitted = true;
  for (int axis = 0; axis < 2; ++axis) {
    const int lo = 2 * axis, hi = 2 * axis + 1;
    if (count[static_cast<std::size_t>(lo)] < 2 || count[static_cast<std::size_t>(hi)] < 2) {
      fitted = false;
      continue;
    }
    // The catalogue length must be one the brackets allow: within kLengthSlack of their typical length (a
    // median) of the measured one. Otherwise (a rim through the plate and an object behind the opening, whose
    // sides happen to match a size within size_tolerance_m) the centre stays mid-way between the sides.
    s.values.clear();
    for (const auto& br : s.brackets)
      if (br.used && (br.side == lo || br.side == hi)) s.values.push_back(std::abs(br.outer - br.inner));
    const double cat = axis == 0 ? cat_a : cat_b, len = axis == 0 ? len_a : len_b;
    if (!(std::abs(cat - len) <= kLengthSlack * geometry::median(s.values))) {
      fitted = false;
      continue;
    }
    const double half = 0.5 * cat;
    // Every bracket's both ends count (the far sides' already moved out for the plate's thickness).
    s.values.clear();
    for (const auto& br : s.brackets) {
      if (!br.used || (br.side != lo && br.side != hi)) continue;
      const double shift = br.side == lo ? half : -half;  // centre = edge + half (lo side), edge - half (hi)
      s.values.push_back(br.inner + shift);
      s.values.push_back(br.outer + shift);
    }
    (axis == 0 ? out.center_a : out.center_b) = geometry::median(s.values);
  }
  out.catalogue_centre = fitted;
  return out;
}

}  // namespace manhole::detection::detail
