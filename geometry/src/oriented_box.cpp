// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/geometry/oriented_box.hpp>
#include <manhole/geometry/pose.hpp>

#include "internal.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/convex_hull_2.h>
#include <CGAL/min_quadrilateral_2.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>
#include <vector>

namespace manhole::geometry {

namespace {
using Epick = CGAL::Exact_predicates_inexact_constructions_kernel;

}  // namespace

bool OrientedBox::contains(const Eigen::Vector3d& p, double epsilon_m) const {
  const Eigen::Vector3d local = rotation.transpose() * (p - center);
  for (int i = 0; i < 3; ++i) {
    if (std::abs(local[i]) > 0.5 * extents_m[i] + epsilon_m) return false;
  }
  return true;
}

Result<PlanarBox> planar_min_box_in_plane(PointSpan points, const Plane& plane_in, const DegeneracyConfig& degeneracy) {
  using R = Result<PlanarBox>;
  if (auto e = degeneracy.validate(); !e.empty()) return R::failure(Status::invalid_argument, "degeneracy config: " + e);
  if (auto bad = internal::check_input<PlanarBox>(points, 3, "planar box")) return *bad;
  if (!plane_in.normal.allFinite() || !std::isfinite(plane_in.offset) || !(plane_in.normal.norm() > 0.0)) {
    return R::failure(Status::invalid_argument, "planar box: plane is not finite or has a zero normal");
  }
  Plane plane = plane_in;
  {
    const double n = plane.normal.norm();
    plane.normal /= n;
    plane.offset /= n;
  }
  auto frame = orientation_from_normal(plane.normal);
  if (!frame) return R::failure(frame.status, frame.message);
  const Eigen::Matrix3d basis = frame->toRotationMatrix();
  const Eigen::Vector3d n = basis.col(0), u = basis.col(1), v = basis.col(2);

  // Work relative to the first point so that 1e9 m coordinates keep their precision.
  const Eigen::Vector3d origin = points.front();
  std::vector<Epick::Point_2> projected;
  projected.reserve(points.size());
  double tmin = std::numeric_limits<double>::infinity(), tmax = -tmin;
  for (const auto& p : points) {
    const Eigen::Vector3d d = p - origin;
    projected.emplace_back(u.dot(d), v.dot(d));
    const double t = n.dot(d);
    tmin = std::min(tmin, t);
    tmax = std::max(tmax, t);
  }

  // Exact-predicate convex hull (Andrew's monotone chain inside CGAL), counter-clockwise.
  std::vector<Epick::Point_2> hull;
  hull.reserve(64);
  CGAL::convex_hull_2(projected.begin(), projected.end(), std::back_inserter(hull));
  if (hull.size() < 2) {
    return R::failure(Status::too_few_points, "planar box: the points project onto a single point of the plane");
  }
  if (hull.size() < 3) {
    return R::failure(Status::collinear, "planar box: the points project onto a line in the plane");
  }

  // Rotating calipers (the optimum has a side on a hull edge; every edge is visited). Double
  // constructions: the area comparisons are rounded (~1e-15 relative), so the result is the minimum up
  // to rounding. The exact-constructions kernel was measured 40x slower (112 us vs 2.9 us for a
  // 30-vertex hull) for no difference a LiDAR can see.
  std::vector<Epick::Point_2> rect;
  rect.reserve(4);
  CGAL::min_rectangle_2(hull.begin(), hull.end(), std::back_inserter(rect));
  if (rect.size() != 4) return R::failure(Status::collinear, "planar box: CGAL::min_rectangle_2 returned no rectangle");

  std::array<Eigen::Vector2d, 4> r;
  for (int i = 0; i < 4; ++i) r[static_cast<std::size_t>(i)] = {CGAL::to_double(rect[static_cast<std::size_t>(i)].x()), CGAL::to_double(rect[static_cast<std::size_t>(i)].y())};
  const Eigen::Vector2d e1 = r[1] - r[0];
  const Eigen::Vector2d e2 = r[2] - r[1];
  const double l1 = e1.norm(), l2 = e2.norm();
  const Eigen::Vector2d long_dir = (l1 >= l2 ? e1 : e2);
  const double long_len = std::max(l1, l2), short_len = std::min(l1, l2);
  const double diameter = long_len;
  const double tol = internal::collinear_tolerance_m(degeneracy, diameter, internal::max_abs_coordinate(points));
  if (short_len <= tol) {
    return R::failure(Status::collinear, "planar box: the points lie within a strip of width " + std::to_string(short_len) + " m in the plane");
  }
  const Eigen::Vector2d c2 = 0.5 * (r[0] + r[2]);
  Eigen::Vector3d axis1 = (u * long_dir.x() + v * long_dir.y()).normalized();

  PlanarBox out;
  out.box.rotation = internal::canonical_frame(n, axis1);
  out.box.center = origin + u * c2.x() + v * c2.y() + n * (0.5 * (tmin + tmax));
  out.box.extents_m = {tmax - tmin, long_len, short_len};
  out.hull_vertices = hull.size();

  // The plane the box lives in, with its residual for these points.
  out.fit.plane = plane;
  double sq = 0.0;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const auto& p : points) {
    const double d = plane.signed_distance(p);
    sq += d * d;
    sum += p - origin;
  }
  out.fit.centroid = origin + sum / static_cast<double>(points.size());
  out.fit.rms_m = std::sqrt(sq / static_cast<double>(points.size()));
  out.fit.point_count = points.size();
  return R::success(std::move(out));
}

Result<PlanarBox> planar_min_box(PointSpan points, const PlaneFitConfig& config) {
  auto fit = fit_plane(points, config);
  if (!fit) return Result<PlanarBox>::failure(fit.status, fit.message);
  auto box = planar_min_box_in_plane(points, fit->plane, config.degeneracy);
  if (box) box.value().fit = *fit;
  return box;
}

Result<OrientedBox> pca_box(PointSpan points, const PlaneFitConfig& config) {
  using R = Result<OrientedBox>;
  auto fit = fit_plane(points, config);
  if (!fit) return R::failure(fit.status, fit.message);
  const internal::Moments m = internal::moments(points);
  const Eigen::Vector3d n = fit->plane.normal;
  const Eigen::Matrix3d rot = internal::canonical_frame(n, m.eigenvectors.col(2));
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (const auto& p : points) {
    const Eigen::Vector3d l = rot.transpose() * (p - m.mean);
    lo = lo.cwiseMin(l);
    hi = hi.cwiseMax(l);
  }
  OrientedBox box;
  box.center = m.mean + rot * (0.5 * (lo + hi));
  box.extents_m = hi - lo;
  box.rotation = rot;
  // The principal eigenvector need not be the longer side of the box it spans: keep the convention
  // extents = [thickness, long, short].
  if (box.extents_m[2] > box.extents_m[1]) {
    box.rotation = internal::canonical_frame(n, rot.col(2));
    std::swap(box.extents_m[1], box.extents_m[2]);
  }
  return R::success(box);
}

}  // namespace manhole::geometry
