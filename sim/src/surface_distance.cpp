// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/sim/surface_distance.hpp>

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <cmath>
#include <limits>
#include <vector>

namespace manhole::sim {

namespace {
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Triangles = std::vector<K::Triangle_3>;
using Primitive = CGAL::AABB_triangle_primitive<K, Triangles::const_iterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;
}  // namespace

struct SurfaceDistance::Impl {
  Triangles triangles;
  std::vector<std::uint32_t> surface_of_triangle;
  Tree tree;
};

SurfaceDistance::SurfaceDistance() : impl_(std::make_unique<Impl>()) {}
SurfaceDistance::~SurfaceDistance() = default;
SurfaceDistance::SurfaceDistance(SurfaceDistance&&) noexcept = default;
SurfaceDistance& SurfaceDistance::operator=(SurfaceDistance&&) noexcept = default;

Result<SurfaceDistance> SurfaceDistance::create(const TriangleMesh& mesh) {
  if (auto why = mesh.validate(); !why.empty())
    return Result<SurfaceDistance>::failure(Status::invalid_argument, "surface distance: " + why);
  SurfaceDistance out;
  auto& m = *out.impl_;
  m.triangles.reserve(mesh.triangles.size());
  auto pt = [&](std::uint32_t i) {
    const auto& v = mesh.vertices[i];
    return K::Point_3(v.x(), v.y(), v.z());
  };
  for (const auto& t : mesh.triangles) m.triangles.emplace_back(pt(t[0]), pt(t[1]), pt(t[2]));
  m.surface_of_triangle = mesh.surface_of_triangle;
  // The tree holds iterators into `triangles`, which never changes size again (moves keep the buffer).
  m.tree.insert(m.triangles.cbegin(), m.triangles.cend());
  m.tree.build();
  if (!m.triangles.empty()) m.tree.accelerate_distance_queries();
  return Result<SurfaceDistance>::success(std::move(out));
}

SurfacePoint SurfaceDistance::query(const Eigen::Vector3d& p) const {
  SurfacePoint out;
  out.distance_m = std::numeric_limits<double>::infinity();
  if (impl_->triangles.empty() || !p.allFinite()) return out;
  const auto [closest, primitive] = impl_->tree.closest_point_and_primitive(K::Point_3(p.x(), p.y(), p.z()));
  out.point_m = {closest.x(), closest.y(), closest.z()};
  out.distance_m = (out.point_m - p).norm();
  const auto index = static_cast<std::size_t>(primitive - impl_->triangles.cbegin());
  out.surface = impl_->surface_of_triangle[index];
  return out;
}

}  // namespace manhole::sim
