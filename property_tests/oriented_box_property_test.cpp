// SPDX-License-Identifier: GPL-3.0-or-later
// Properties of the oriented boxes: planar_min_box (TLS plane + exact rotating calipers),
// planar_min_box_in_plane, pca_box and CGAL's 3-D oriented_box_3d.
#include "generators.hpp"

#include <manhole/geometry/oriented_box.hpp>
#include <manhole/geometry/plane.hpp>
#include <manhole/geometry/pose.hpp>

#include <gtest/gtest.h>

#include <rapidcheck/gtest.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

namespace manhole::property_tests {
namespace {

using geometry::OrientedBox;
using geometry::PlaneFitConfig;

// Direction and relative tolerances; see plane_property_test.cpp for the error budget. The box adds
// the exact min_rectangle_2 (no error) and the conversion of its vertices to double (½ ulp each).
constexpr double kDirTol = 1e-10;
constexpr double kRelTol = 1e-10;

// Containment epsilon of OrientedBox::contains, relative to R = set size D + max |coordinate| (the
// magnitude of every intermediate: the points, the first point used as local origin, the centre).
// Error budget of planar_min_box + contains(): about 16 floating-point operations on numbers of
// magnitude ≤ R (projection onto u, v, n relative to the first point; the exact rectangle's vertices
// rounded to double; centre = origin + u·c_u + v·c_v + n·c_n; then p − centre and Rᵀ·(p − centre)),
// each off by ≤ ε·R with ε = 2.2e-16. On top, the long axis is the difference of two rounded
// vertices (coordinates ≤ D), so its angle is off by ≤ 2ε·D / long side, moving a point at ≤ D from
// the centre by ≤ 2ε·D²/long side; the long side is ≥ diameter/√2 ≥ D/√6 (D, a bounding-box
// diagonal, is ≤ √3 × the diameter), so that is ≤ 5ε·D. Total ≲ 21ε·R ≈ 5e-15·R. The suite passes
// with 1e-15·R (measured); 1e-11·R is ~2000× the bound, and still only ~4 nm for a rim 350 m from
// the origin, six orders below LiDAR noise. The same epsilon covers pca_box and oriented_box_3d
// (same final computation; CGAL's rotation is orthonormal to ~1e-15, measured).
constexpr double kContainRelEps = 1e-11;

double contain_eps(PointSpan points) { return kContainRelEps * (set_size_m(points) + max_abs_coordinate_m(points)); }

void log_box(const char* what, const OrientedBox& b) {
  RC_LOG() << what << ": center=" << b.center.transpose() << " extents=" << b.extents_m.transpose() << "\n  R=\n"
           << b.rotation << "\n";
}

/// The convention of oriented_box.hpp: det +1 orthonormal axes, extents ≥ 0 with [1] ≥ [2], and axis 1
/// within ±90° of the y-axis of orientation_from_normal(axis 0) (the +z axis breaks an exact tie).
void assert_box_convention(const OrientedBox& b) {
  RC_ASSERT(b.center.allFinite());
  RC_ASSERT(rotation_error(b.rotation) <= 1e-12);
  RC_ASSERT((b.axis(0).cross(b.axis(1)) - b.axis(2)).norm() <= 1e-12);
  RC_ASSERT(b.extents_m.minCoeff() >= 0.0);
  RC_ASSERT(b.extents_m[1] >= b.extents_m[2]);
  const auto q = geometry::orientation_from_normal(b.axis(0));
  RC_ASSERT(q.ok());
  const Eigen::Matrix3d ref = q->toRotationMatrix();
  const double dy = b.axis(1).dot(ref.col(1));
  RC_ASSERT(dy >= -1e-12);
  if (std::abs(dy) <= 1e-12) RC_ASSERT(b.axis(1).dot(ref.col(2)) >= -1e-12);
}

/// Every point inside the box grown by eps, and the box tight: each of its six faces is touched.
void assert_contains_and_tight(const OrientedBox& b, PointSpan points, double eps) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!b.contains(points[i], eps)) {
      RC_LOG() << "point " << i << " = " << points[i].transpose() << " local "
               << (b.rotation.transpose() * (points[i] - b.center)).transpose() << " eps " << eps << "\n";
      RC_FAIL("a point lies outside the box grown by eps");
    }
    const Eigen::Vector3d l = b.rotation.transpose() * (points[i] - b.center);
    lo = lo.cwiseMin(l);
    hi = hi.cwiseMax(l);
  }
  RC_LOG() << "local extent lo=" << lo.transpose() << " hi=" << hi.transpose() << "\n";
  RC_ASSERT(((hi - 0.5 * b.extents_m).cwiseAbs().maxCoeff()) <= eps);
  RC_ASSERT(((lo + 0.5 * b.extents_m).cwiseAbs().maxCoeff()) <= eps);
}

// ---- Brute-force minimum rectangle ----------------------------------------------------------------

/// In-plane coordinates of the points along the box's axes 1 and 2, relative to its centre [m].
std::vector<Eigen::Vector2d> in_plane(const OrientedBox& b, PointSpan points) {
  std::vector<Eigen::Vector2d> uv;
  uv.reserve(points.size());
  for (const auto& p : points) uv.emplace_back(b.axis(1).dot(p - b.center), b.axis(2).dot(p - b.center));
  return uv;
}

/// Convex hull, counter-clockwise, collinear points dropped (Andrew's monotone chain, plain doubles).
std::vector<Eigen::Vector2d> convex_hull(std::vector<Eigen::Vector2d> pts) {
  std::sort(pts.begin(), pts.end(), [](const auto& a, const auto& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  const auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  std::vector<Eigen::Vector2d> h(2 * pts.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], pts[i]) <= 0.0) --k;
    h[k++] = pts[i];
  }
  for (std::size_t i = pts.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], pts[i - 1]) <= 0.0) --k;
    h[k++] = pts[i - 1];
  }
  h.resize(k > 1 ? k - 1 : k);
  return h;
}

/// Area of the bounding rectangle of `pts` with one side along direction `theta` [m²].
double rectangle_area(const std::vector<Eigen::Vector2d>& pts, double theta) {
  const Eigen::Vector2d d1(std::cos(theta), std::sin(theta)), d2(-std::sin(theta), std::cos(theta));
  double lo1 = std::numeric_limits<double>::infinity(), hi1 = -lo1, lo2 = lo1, hi2 = -lo1;
  for (const auto& q : pts) {
    lo1 = std::min(lo1, d1.dot(q));
    hi1 = std::max(hi1, d1.dot(q));
    lo2 = std::min(lo2, d2.dot(q));
    hi2 = std::max(hi2, d2.dot(q));
  }
  return (hi1 - lo1) * (hi2 - lo2);
}

/// The bounding rectangles flush with each hull edge (the minimum-area one is among them,
/// Freeman & Shapira 1975): their areas and orientations (edge angle modulo 90°).
struct EdgeRectangles {
  double min_area_m2 = std::numeric_limits<double>::infinity();
  bool unique = true;  ///< No rectangle of another orientation comes within the tie tolerance.
};
EdgeRectangles edge_rectangles(const std::vector<Eigen::Vector2d>& uv, double size_m) {
  const std::vector<Eigen::Vector2d> hull = convex_hull(uv);
  std::vector<std::pair<double, double>> rects;  // (area, angle mod π/2)
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Eigen::Vector2d e = hull[(i + 1) % hull.size()] - hull[i];
    const double theta = std::fmod(std::atan2(e.y(), e.x()) + 2.0 * std::numbers::pi, std::numbers::pi / 2.0);
    rects.emplace_back(rectangle_area(hull, theta), theta);
  }
  EdgeRectangles out;
  std::size_t best = 0;
  for (std::size_t i = 0; i < rects.size(); ++i) {
    if (rects[i].first < out.min_area_m2) {
      out.min_area_m2 = rects[i].first;
      best = i;
    }
  }
  // A tie is another orientation (not the same rectangle seen from a parallel or perpendicular edge)
  // whose area is within 1e-8 of the set size squared: rounding could then pick either.
  for (const auto& [area, theta] : rects) {
    double dtheta = std::abs(theta - rects[best].second);
    dtheta = std::min(dtheta, std::numbers::pi / 2.0 - dtheta);
    if (dtheta > 1e-6 && area - out.min_area_m2 <= 1e-8 * size_m * size_m) out.unique = false;
  }
  return out;
}

/// Compares two boxes of the same set: centre, extents, axis 0 with its sign, axes 1 and 2 up to sign
/// (their sign is referred to orientation_from_normal, which is not rotation-equivariant) or with it.
///
/// The minimum-area rectangle is not always unique, and then only its area is a function of the set:
///  - a rectangle (nearly) a square: the long side is a tie, so axes 1 and 2 are not compared;
///  - two hull edges whose flush rectangles have the same area. This is not rare: when a rectangle
///    flush with edge AB touches only A, B and a third vertex C, its area is |AB| × height = 2 × area
///    of ABC, and the rectangle flush with BC can be the same triangle's, so acute-triangle hulls
///    tie three ways and small hulls (3..5 points) often tie two ways. Rounding (a rotated frame,
///    another first point as local origin) then picks one of the tied boxes, with different extents,
///    centre and axes. `unique` comes from a brute force over the hull edges of the expected box; when
///    it is false, only what all tied boxes share is compared: the normal, the thickness, the face
///    area and the centre's position along the normal.
void assert_same_box(const OrientedBox& got, const OrientedBox& expected, bool unique, double pos_tol, double size_m,
                     bool signed_axes) {
  log_box("got", got);
  log_box("expected", expected);
  RC_LOG() << "minimum rectangle unique: " << unique << "\n";
  RC_ASSERT((got.axis(0) - expected.axis(0)).norm() <= kDirTol);
  RC_ASSERT(std::abs(got.extents_m[0] - expected.extents_m[0]) <= kRelTol * size_m);
  RC_ASSERT(std::abs(got.face_area_m2() - expected.face_area_m2()) <= kRelTol * size_m * size_m);
  RC_ASSERT(std::abs(expected.axis(0).dot(got.center - expected.center)) <= pos_tol);
  if (!unique) return;
  RC_ASSERT((got.center - expected.center).norm() <= pos_tol);
  RC_ASSERT((got.extents_m - expected.extents_m).cwiseAbs().maxCoeff() <= kRelTol * size_m);
  if (expected.extents_m[1] - expected.extents_m[2] > 1e-6 * size_m) {
    if (signed_axes) {
      RC_ASSERT((got.axis(1) - expected.axis(1)).norm() <= kDirTol);
      RC_ASSERT((got.axis(2) - expected.axis(2)).norm() <= kDirTol);
    } else {
      RC_ASSERT(same_axis_up_to_sign(got.axis(1), expected.axis(1), kDirTol));
      RC_ASSERT(same_axis_up_to_sign(got.axis(2), expected.axis(2), kDirTol));
    }
  }
}

/// Whether the minimum rectangle of `points` in the plane of `box` is unique (see assert_same_box).
bool min_rectangle_unique(const OrientedBox& box, PointSpan points) {
  return edge_rectangles(in_plane(box, points), set_size_m(points)).unique;
}

/// The box mapped by a rigid transform (axis 0 is the normal: it maps with its sign).
OrientedBox transformed_box(const Eigen::Isometry3d& t, const OrientedBox& b) {
  OrientedBox out = b;
  out.center = t * b.center;
  out.rotation = t.linear() * b.rotation;
  return out;
}

double position_tol(PointSpan a, PointSpan b) {
  return kRelTol * (set_size_m(a) + std::max(max_abs_coordinate_m(a), max_abs_coordinate_m(b)));
}

// ---- 1. Equivariance ----------------------------------------------------------------------------

RC_GTEST_PROP(PlanarMinBoxProperty, equivariant_under_rigid_transforms, ()) {
  const Scene scene = make_scene(*gen_scene());
  const Eigen::Isometry3d t = to_isometry(*gen_pose());
  const Points3 moved = transformed(t, scene.points);
  PlaneFitConfig config;
  config.viewpoint = scene.viewpoint;
  const auto box = geometry::planar_min_box(scene.points, config);
  RC_ASSERT(box.ok());
  config.viewpoint = t * scene.viewpoint;
  const auto box_moved = geometry::planar_min_box(moved, config);
  RC_ASSERT(box_moved.ok());

  const double size = set_size_m(scene.points);
  const double tol = position_tol(scene.points, moved);
  const bool unique = min_rectangle_unique(box->box, scene.points);
  RC_CLASSIFY(!unique, "tied minimum rectangles (only area, thickness, normal compared)");
  assert_same_box(box_moved->box, transformed_box(t, box->box), unique, tol, size, /*signed_axes=*/false);
  const Eigen::Vector3d n_moved = t.linear() * box->fit.plane.normal;
  RC_ASSERT((box_moved->fit.plane.normal - n_moved).norm() <= kDirTol);
  RC_ASSERT(std::abs(box_moved->fit.plane.offset - (box->fit.plane.offset - n_moved.dot(t.translation()))) <= tol);
  RC_ASSERT(std::abs(box_moved->fit.rms_m - box->fit.rms_m) <= kRelTol * size);
}

// ---- 2. Permutation and duplication -------------------------------------------------------------

// Reordering, or duplicating every point, leaves the TLS plane and the hull unchanged, so the whole
// box (with the signs of its axes, which depend only on the normal) is unchanged.
RC_GTEST_PROP(PlanarMinBoxProperty, invariant_under_permutation_and_duplicating_every_point, ()) {
  const Scene scene = make_scene(*gen_scene());
  const auto shuffle_seed = *rc::gen::arbitrary<std::uint32_t>();
  PlaneFitConfig config;
  config.viewpoint = scene.viewpoint;
  const auto box = geometry::planar_min_box(scene.points, config);
  RC_ASSERT(box.ok());

  Points3 other = scene.points;
  other.insert(other.end(), scene.points.begin(), scene.points.end());
  std::mt19937 rng(shuffle_seed);
  std::shuffle(other.begin(), other.end(), rng);
  const auto box_other = geometry::planar_min_box(other, config);
  RC_ASSERT(box_other.ok());
  const bool unique = min_rectangle_unique(box->box, scene.points);
  assert_same_box(box_other->box, box->box, unique, position_tol(scene.points, scene.points), set_size_m(scene.points),
                  /*signed_axes=*/true);

  Points3 permuted = scene.points;
  std::shuffle(permuted.begin(), permuted.end(), rng);
  const auto box_permuted = geometry::planar_min_box(permuted, config);
  RC_ASSERT(box_permuted.ok());
  assert_same_box(box_permuted->box, box->box, unique, position_tol(scene.points, scene.points),
                  set_size_m(scene.points), /*signed_axes=*/true);
}

// In a fixed plane the box depends only on the projected hull and the extreme normal offsets, so
// duplicating an arbitrary subset (and reordering) changes nothing. (planar_min_box would refit TLS,
// which a subset duplication re-weights; that is why the plane is fixed here.)
RC_GTEST_PROP(PlanarMinBoxProperty, in_plane_box_invariant_under_duplicating_any_subset, ()) {
  const Scene scene = make_scene(*gen_scene());
  const auto seed = *rc::gen::arbitrary<std::uint32_t>();
  const auto fit = geometry::fit_plane(scene.points);
  RC_ASSERT(fit.ok());
  const auto box = geometry::planar_min_box_in_plane(scene.points, fit->plane);
  RC_ASSERT(box.ok());

  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> copies(0, 3);
  Points3 other = scene.points;
  for (const auto& p : scene.points) {
    for (int c = copies(rng); c > 0; --c) other.push_back(p);
  }
  std::shuffle(other.begin(), other.end(), rng);
  RC_LOG() << other.size() - scene.points.size() << " duplicates added\n";
  const auto box_other = geometry::planar_min_box_in_plane(other, fit->plane);
  RC_ASSERT(box_other.ok());
  const bool unique = min_rectangle_unique(box->box, scene.points);
  assert_same_box(box_other->box, box->box, unique, position_tol(scene.points, scene.points), set_size_m(scene.points),
                  /*signed_axes=*/true);
  RC_ASSERT(box_other->hull_vertices == box->hull_vertices);
}

// ---- 3. Containment -----------------------------------------------------------------------------

// planar_min_box and pca_box contain every input point within kContainRelEps·R and are tight.
// REQ: GEO-004
RC_GTEST_PROP(PlanarMinBoxProperty, contains_every_point_and_is_tight, ()) {
  const Scene scene = make_scene(*gen_scene());
  PlaneFitConfig config;
  config.viewpoint = scene.viewpoint;
  const double eps = contain_eps(scene.points);
  const auto box = geometry::planar_min_box(scene.points, config);
  RC_ASSERT(box.ok());
  log_box("planar", box->box);
  assert_contains_and_tight(box->box, scene.points, eps);
  RC_ASSERT(box->hull_vertices >= 3);
  RC_ASSERT(box->hull_vertices <= scene.points.size());
  const auto pca = geometry::pca_box(scene.points, config);
  RC_ASSERT(pca.ok());
  log_box("pca", *pca);
  assert_contains_and_tight(*pca, scene.points, eps);
}

// The same in a plane the caller chooses (tilted up to ~35° from the TLS plane, anywhere along its
// normal): the box still contains every point, its axis 0 is that plane's normal, and its thickness is
// the extent of the points along it.
RC_GTEST_PROP(PlanarMinBoxProperty, in_plane_box_contains_every_point_for_any_plane, ()) {
  const Scene scene = make_scene(*gen_scene());
  const int tx = *signed_in(700), ty = *signed_in(700), offset_mm = *signed_in(100000);
  const auto fit = geometry::fit_plane(scene.points);
  RC_ASSERT(fit.ok());
  const Eigen::Vector3d n0 = fit->plane.normal;
  const Eigen::Vector3d e1 = n0.unitOrthogonal(), e2 = n0.cross(e1);
  geometry::Plane plane;
  plane.normal = (n0 + 1e-3 * (tx * e1 + ty * e2)).normalized();
  plane.offset = 1e-3 * offset_mm;
  const auto box = geometry::planar_min_box_in_plane(scene.points, plane);
  RC_ASSERT(box.ok());
  log_box("in plane", box->box);
  assert_box_convention(box->box);
  RC_ASSERT((box->box.axis(0) - plane.normal).norm() <= kDirTol);
  assert_contains_and_tight(box->box, scene.points, contain_eps(scene.points));
}

// ---- 4. Minimality of the face area -------------------------------------------------------------

// The minimum-area rectangle is no larger than the PCA-aligned one, nor than the bounding rectangle at
// any in-plane rotation (100 random angles, rectangles computed here by projecting on the box plane),
// nor than any rectangle flush with a hull edge (which makes it the minimum).
// REQ: GEO-004
RC_GTEST_PROP(PlanarMinBoxProperty, face_area_is_minimal, ()) {
  const Scene scene = make_scene(*gen_scene());
  const auto seed = *rc::gen::arbitrary<std::uint32_t>();
  PlaneFitConfig config;
  config.viewpoint = scene.viewpoint;
  const auto box = geometry::planar_min_box(scene.points, config);
  RC_ASSERT(box.ok());
  const auto pca = geometry::pca_box(scene.points, config);
  RC_ASSERT(pca.ok());
  const double area = box->box.face_area_m2();
  const double size = set_size_m(scene.points);
  const double area_tol = kRelTol * size * size;
  RC_LOG() << "min area " << area << " pca area " << pca->face_area_m2() << "\n";
  RC_ASSERT(area <= pca->face_area_m2() + area_tol);
  // Same plane for both boxes (the TLS plane, normal sign included).
  RC_ASSERT((pca->axis(0) - box->box.axis(0)).norm() <= kDirTol);

  // In-plane coordinates in the box's own axes 1, 2, relative to its centre.
  const std::vector<Eigen::Vector2d> uv = in_plane(box->box, scene.points);
  const auto rect_area = [&](double theta) { return rectangle_area(uv, theta); };
  // θ = 0 is the box itself: its face area is the area of the tight rectangle in its own axes.
  RC_ASSERT(std::abs(rect_area(0.0) - area) <= area_tol);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> angle(0.0, std::numbers::pi / 2.0);  // rectangles repeat every 90°
  for (int k = 0; k < 100; ++k) {
    const double theta = angle(rng);
    const double other = rect_area(theta);
    if (!(area <= other + area_tol)) {
      RC_LOG() << "theta " << theta << " rad: rectangle area " << other << " < min box area " << area << "\n";
      RC_FAIL("a rotated bounding rectangle is smaller than the minimal box face");
    }
  }
  // And it is the minimum: no rectangle flush with a hull edge (the candidates of Freeman & Shapira,
  // brute-forced here in doubles) is smaller.
  const EdgeRectangles edges = edge_rectangles(uv, size);
  RC_LOG() << "brute-force minimum over hull edges " << edges.min_area_m2 << "\n";
  RC_ASSERT(area <= edges.min_area_m2 + area_tol);
}

// ---- 5. Rotations and the axis convention -------------------------------------------------------

RC_GTEST_PROP(PlanarMinBoxProperty, rotation_is_proper_and_follows_the_axis_convention, ()) {
  const Scene scene = make_scene(*gen_scene());
  PlaneFitConfig config;
  config.viewpoint = scene.viewpoint;
  const auto box = geometry::planar_min_box(scene.points, config);
  RC_ASSERT(box.ok());
  log_box("planar", box->box);
  assert_box_convention(box->box);
  RC_ASSERT((box->box.axis(0) - box->fit.plane.normal).norm() <= kDirTol);
  RC_ASSERT(box->box.axis(0).dot(scene.viewpoint - box->box.center) > 0.0);
}

RC_GTEST_PROP(PcaBoxProperty, rotation_is_proper_and_axis0_is_the_tls_normal, ()) {
  const Scene scene = make_scene(*gen_scene());
  PlaneFitConfig config;
  config.viewpoint = scene.viewpoint;
  const auto pca = geometry::pca_box(scene.points, config);
  RC_ASSERT(pca.ok());
  log_box("pca", *pca);
  const auto fit = geometry::fit_plane(scene.points, config);
  RC_ASSERT(fit.ok());
  RC_ASSERT(rotation_error(pca->rotation) <= 1e-12);
  RC_ASSERT((pca->axis(0).cross(pca->axis(1)) - pca->axis(2)).norm() <= 1e-12);
  RC_ASSERT((pca->axis(0) - fit->plane.normal).norm() <= kDirTol);
  RC_ASSERT(pca->extents_m.minCoeff() >= 0.0);
}

// OrientedBox documents extents_m = [thickness, long, short] with extents_m[1] ≥ extents_m[2] and the
// axis-1 sign rule for every box it describes; pca_box returns one, so it must follow them too (its
// axis 1 is then the longer of the two in-plane eigenvector directions, not necessarily the principal).
RC_GTEST_PROP(PcaBoxProperty, follows_the_oriented_box_convention, ()) {
  const Scene scene = make_scene(*gen_scene());
  PlaneFitConfig config;
  config.viewpoint = scene.viewpoint;
  const auto pca = geometry::pca_box(scene.points, config);
  RC_ASSERT(pca.ok());
  log_box("pca", *pca);
  assert_box_convention(*pca);
}

// ---- 8. The general 3-D box (CGAL oriented_bounding_box) ---------------------------------------

/// A random solid point cloud: 4..20 points in a box of 0.2..2 m per side, posed anywhere.
/// Points 0..3 are jittered corners of a regular-ish tetrahedron inscribed in that box, so the set is
/// never (nearly) coplanar. This is the one property with smaller inputs than the rims, and the
/// slowest of the suite: CGAL's optimiser has a fixed cost per call (population and generation
/// counts do not depend on the input) of ~10 ms for 4..50 points with use_convex_hull (measured; 13 ms
/// at 300 points, 48 ms at 300 without the hull), ~8x that under AddressSanitizer. Small sets keep
/// the brute-force tetrahedra below cheap; 1000 cases take ~11 s (RelWithDebInfo) and ~2 min (ASan).
struct CloudSpec {
  int count = 4;
  int sx_mm = 200, sy_mm = 200, sz_mm = 200;
  std::uint32_t seed = 0;
  PoseSpec pose;
};

void showValue(const CloudSpec& s, std::ostream& os) {
  os << "CloudSpec{count=" << s.count << ", size_mm=(" << s.sx_mm << ", " << s.sy_mm << ", " << s.sz_mm
     << "), seed=" << s.seed << ", pose=";
  showValue(s.pose, os);
  os << "}";
}

rc::Gen<CloudSpec> gen_cloud() {
  return rc::gen::build<CloudSpec>(
      rc::gen::set(&CloudSpec::count, rc::gen::inRange(4, 21)), rc::gen::set(&CloudSpec::sx_mm, rc::gen::inRange(200, 2001)),
      rc::gen::set(&CloudSpec::sy_mm, rc::gen::inRange(200, 2001)),
      rc::gen::set(&CloudSpec::sz_mm, rc::gen::inRange(200, 2001)),
      rc::gen::set(&CloudSpec::seed, rc::gen::arbitrary<std::uint32_t>()), rc::gen::set(&CloudSpec::pose, gen_pose()));
}

Points3 make_cloud(const CloudSpec& spec) {
  std::mt19937_64 rng(spec.seed);
  std::uniform_real_distribution<double> sym(-0.5, 0.5);
  const Eigen::Vector3d half = 0.5e-3 * Eigen::Vector3d(spec.sx_mm, spec.sy_mm, spec.sz_mm);
  const std::array<Eigen::Vector3d, 4> corners{Eigen::Vector3d(1, 1, 1), Eigen::Vector3d(1, -1, -1),
                                               Eigen::Vector3d(-1, 1, -1), Eigen::Vector3d(-1, -1, 1)};
  Points3 local;
  for (int i = 0; i < spec.count; ++i) {
    Eigen::Vector3d p;
    if (i < 4) {
      p = corners[static_cast<std::size_t>(i)].cwiseProduct(half) * (0.8 + 0.2 * sym(rng));
    } else {
      p = Eigen::Vector3d(sym(rng), sym(rng), sym(rng)).cwiseProduct(2.0 * half);
    }
    local.push_back(p);
  }
  return transformed(to_isometry(spec.pose), local);
}

double tetra_volume(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c, const Eigen::Vector3d& d) {
  return std::abs((b - a).dot((c - a).cross(d - a))) / 6.0;
}

// oriented_box_3d: proper rotation, the axis convention (thinnest first, then longest; axis 0 faces the
// origin), tight containment of every point, and volume ≥ that of every tetrahedron of input points
// (the box contains their hull). 1000 cases, affordable thanks to the small clouds above.
RC_GTEST_PROP(OrientedBox3dProperty, proper_tight_and_contains_every_tetrahedron, ()) {
  const CloudSpec spec = *gen_cloud();
  const auto obb_seed = *rc::gen::inRange<std::uint32_t>(1, 1000);
  const Points3 points = make_cloud(spec);
  geometry::Obb3Config config;
  config.seed = obb_seed;
  const auto box = geometry::oriented_box_3d(points, config);
  RC_ASSERT(box.ok());
  log_box("obb", *box);
  RC_ASSERT(rotation_error(box->rotation) <= 1e-12);
  RC_ASSERT((box->axis(0).cross(box->axis(1)) - box->axis(2)).norm() <= 1e-12);
  RC_ASSERT(box->extents_m[0] >= 0.0);
  RC_ASSERT(box->extents_m[0] <= box->extents_m[2]);
  RC_ASSERT(box->extents_m[2] <= box->extents_m[1]);
  RC_ASSERT(box->axis(0).dot(-box->center) >= -1e-12 * std::max(1.0, box->center.norm()));
  const auto q = geometry::orientation_from_normal(box->axis(0));
  RC_ASSERT(q.ok());
  RC_ASSERT(box->axis(1).dot(q->toRotationMatrix().col(1)) >= -1e-12);
  assert_contains_and_tight(*box, points, contain_eps(points));

  double largest = 0.0;
  for (std::size_t a = 0; a < points.size(); ++a)
    for (std::size_t b = a + 1; b < points.size(); ++b)
      for (std::size_t c = b + 1; c < points.size(); ++c)
        for (std::size_t d = c + 1; d < points.size(); ++d)
          largest = std::max(largest, tetra_volume(points[a], points[b], points[c], points[d]));
  RC_LOG() << "volume " << box->volume_m3() << " largest tetrahedron " << largest << "\n";
  RC_ASSERT(box->volume_m3() >= largest * (1.0 - 1e-9));
  // Determinism: the same seed gives the same box. Checked on one case in 8 only, because a second
  // CGAL call doubles the cost of the slowest property of the suite.
  if (obb_seed % 8 == 0) {
    const auto again = geometry::oriented_box_3d(points, config);
    RC_ASSERT(again.ok());
    RC_ASSERT(again->center == box->center);
    RC_ASSERT(again->rotation == box->rotation);
    RC_ASSERT(again->extents_m == box->extents_m);
  }
}

}  // namespace
}  // namespace manhole::property_tests
