// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/geometry/clearance.hpp>

#include "internal.hpp"

#include <CGAL/AABB_segment_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

namespace manhole::geometry {

namespace {
using Epick = CGAL::Exact_predicates_inexact_constructions_kernel;
using Epeck = CGAL::Exact_predicates_exact_constructions_kernel;
using Segment = Epick::Segment_3;
using SegmentIterator = std::vector<Segment>::const_iterator;
using Primitive = CGAL::AABB_segment_primitive<Epick, SegmentIterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Epick, Primitive>>;

Epeck::Point_3 exact(const Eigen::Vector3d& p) { return {p.x(), p.y(), p.z()}; }

// Closest point of segment [a, b] to p, in double (only for reporting where on the path).
Eigen::Vector3d closest_on_segment(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& p) {
  const Eigen::Vector3d d = b - a;
  const double len2 = d.squaredNorm();
  if (len2 == 0.0) return a;
  const double t = std::clamp((p - a).dot(d) / len2, 0.0, 1.0);
  return a + t * d;
}

// Exact squared distance of p to the segment (or point) [a, b].
Epeck::FT exact_squared_distance(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& p) {
  if (a == b) return CGAL::squared_distance(exact(a), exact(p));
  return CGAL::squared_distance(Epeck::Segment_3(exact(a), exact(b)), exact(p));
}
}  // namespace

Result<Clearance> path_clearance(PointSpan path, PointSpan points) {
  using R = Result<Clearance>;
  if (path.empty()) return R::failure(Status::empty_input, "clearance: the path has no vertices");
  if (points.empty()) return R::failure(Status::empty_input, "clearance: the point set is empty (no evidence the corridor is clear)");
  if (!all_finite(path)) return R::failure(Status::non_finite_input, "clearance: a path vertex has a NaN or infinite coordinate");
  if (!all_finite(points)) return R::failure(Status::non_finite_input, "clearance: a point has a NaN or infinite coordinate");

  // Segments of non-zero length, with the index of the path segment each one is. A zero-length
  // segment's only point is an endpoint of a neighbour, unless the whole path is one point.
  std::vector<Segment> segments;
  std::vector<std::size_t> segment_of;
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    if (path[i] == path[i + 1]) continue;
    segments.emplace_back(Epick::Point_3(path[i].x(), path[i].y(), path[i].z()),
                          Epick::Point_3(path[i + 1].x(), path[i + 1].y(), path[i + 1].z()));
    segment_of.push_back(i);
  }

  std::size_t best_point = 0;
  double best_d2 = std::numeric_limits<double>::infinity();
  if (segments.empty()) {
    for (std::size_t j = 0; j < points.size(); ++j) {
      const double d2 = (points[j] - path.front()).squaredNorm();
      if (d2 < best_d2) { best_d2 = d2; best_point = j; }
    }
  } else {
    Tree tree(segments.begin(), segments.end());
    tree.accelerate_distance_queries();
    for (std::size_t j = 0; j < points.size(); ++j) {
      const Epick::Point_3 q(points[j].x(), points[j].y(), points[j].z());
      const double d2 = CGAL::to_double(tree.squared_distance(q));
      if (d2 < best_d2) { best_d2 = d2; best_point = j; }
    }
  }

  // The winning point's distance, exactly, against every segment (lowest index on ties).
  const Eigen::Vector3d& p = points[best_point];
  std::size_t best_segment = 0;
  Epeck::FT best_exact = exact_squared_distance(path.front(), path.front(), p);
  const std::size_t nseg = path.size() > 1 ? path.size() - 1 : 0;
  for (std::size_t i = 0; i < nseg; ++i) {
    const Epeck::FT d2 = exact_squared_distance(path[i], path[i + 1], p);
    if (i == 0 || d2 < best_exact) { best_exact = d2; best_segment = i; }
  }
  Clearance c;
  c.point_index = best_point;
  c.closest_point = p;
  c.segment_index = best_segment;
  c.distance_m = std::sqrt(CGAL::to_double(best_exact));
  c.path_point = nseg == 0 ? path.front() : closest_on_segment(path[best_segment], path[best_segment + 1], p);
  return R::success(c);
}

Result<SweepCheck> sphere_sweep_clear(PointSpan path, PointSpan points, double radius_m, double margin_m) {
  using R = Result<SweepCheck>;
  if (!(std::isfinite(radius_m) && radius_m >= 0.0)) {
    std::ostringstream s;
    s << "sphere sweep: radius_m must be finite and >= 0 (got " << radius_m << ")";
    return R::failure(Status::invalid_argument, s.str());
  }
  if (!(std::isfinite(margin_m) && margin_m >= 0.0)) {
    std::ostringstream s;
    s << "sphere sweep: margin_m must be finite and >= 0 (got " << margin_m << ")";
    return R::failure(Status::invalid_argument, s.str());
  }
  auto c = path_clearance(path, points);
  if (!c) return R::failure(c.status, c.message);
  SweepCheck out;
  out.clearance = *c;
  out.slack_m = c->distance_m - radius_m - margin_m;
  out.clear = out.slack_m >= 0.0;
  return R::success(out);
}

}  // namespace manhole::geometry
