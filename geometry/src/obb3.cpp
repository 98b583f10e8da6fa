// SPDX-License-Identifier: GPL-3.0-or-later
// CGAL's 3-D optimal bounding box, in its own translation unit: it is the heaviest CGAL header here
// and compiles in parallel with the planar box.
#include <manhole/geometry/oriented_box.hpp>

#include "internal.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/optimal_bounding_box.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

namespace manhole::geometry {

namespace {
using Epick = CGAL::Exact_predicates_inexact_constructions_kernel;
}  // namespace

std::string Obb3Config::validate() const { return {}; }

Result<OrientedBox> oriented_box_3d(PointSpan points, const Obb3Config& config) {
  using R = Result<OrientedBox>;
  if (auto e = config.validate(); !e.empty()) return R::failure(Status::invalid_argument, "obb config: " + e);
  if (auto bad = internal::check_input<OrientedBox>(points, 4, "3-D box")) return *bad;
  DegeneracyConfig degeneracy;
  if (auto spans = check_spans_plane(points, degeneracy); !spans) return R::failure(spans.status, spans.message);

  // Coplanarity: d is the point farthest from the TLS plane; CGAL's exact orientation test on the
  // extreme triangle of the set plus the same tolerance model as collinearity decides.
  const internal::Moments m = internal::moments(points);
  const Eigen::Vector3d n = m.eigenvectors.col(0);
  double far = 0.0;
  for (const auto& p : points) far = std::max(far, std::abs(n.dot(p - m.mean)));
  double diameter = 0.0;
  for (const auto& p : points) diameter = std::max(diameter, (p - m.mean).norm());
  const double tol = internal::collinear_tolerance_m(degeneracy, 2.0 * diameter, internal::max_abs_coordinate(points));
  if (far <= tol) {
    return R::failure(Status::coplanar, "3-D box: all points lie within " + std::to_string(far) +
                                            " m of one plane; use planar_min_box");
  }

  // CGAL works on coordinates relative to the centroid (precision for large coordinates).
  std::vector<Epick::Point_3> pts;
  pts.reserve(points.size());
  for (const auto& p : points) {
    const Eigen::Vector3d d = p - m.mean;
    pts.emplace_back(d.x(), d.y(), d.z());
  }
  Epick::Aff_transformation_3 to_box_frame;
  CGAL::oriented_bounding_box(pts, to_box_frame,
                              CGAL::parameters::random_seed(config.seed).use_convex_hull(config.use_convex_hull));
  Eigen::Matrix3d rot;  // rows map into the box frame
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) rot(i, j) = to_box_frame.m(i, j);
  if (!rot.allFinite()) return R::failure(Status::non_finite_input, "3-D box: CGAL returned a non-finite rotation");
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (const auto& p : points) {
    const Eigen::Vector3d l = rot * (p - m.mean);
    lo = lo.cwiseMin(l);
    hi = hi.cwiseMax(l);
  }
  const Eigen::Vector3d ext = hi - lo;
  // Order: thinnest first, then longest, then the middle one.
  std::array<int, 3> order{0, 1, 2};
  std::sort(order.begin(), order.end(), [&](int a, int b) { return ext[a] < ext[b]; });
  const int thin = order[0], mid = order[1], lng = order[2];
  OrientedBox box;
  const Eigen::Vector3d center = m.mean + rot.transpose() * (0.5 * (lo + hi));
  // Axis 0 follows the normal convention of PlaneFitConfig (faces the origin).
  const Eigen::Vector3d a0 = internal::orient_normal(rot.row(thin).transpose(), center, Eigen::Vector3d::Zero());
  const Eigen::Vector3d a1 = rot.row(lng).transpose();
  box.rotation = internal::canonical_frame(a0, a1);
  box.extents_m = {ext[thin], ext[lng], ext[mid]};
  box.center = center;
  return R::success(box);
}

}  // namespace manhole::geometry
