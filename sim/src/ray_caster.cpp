// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/sim/ray_caster.hpp>

#include "ray_caster_impl.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <utility>

namespace manhole::sim {

std::string_view to_string(Backend backend) noexcept {
  switch (backend) {
    case Backend::automatic: return "automatic";
    case Backend::cgal: return "cgal";
    case Backend::embree: return "embree";
  }
  return "unknown";
}

bool backend_available(Backend backend) noexcept {
#ifdef MANHOLE_SIM_HAVE_EMBREE
  (void)backend;
  return true;
#else
  return backend != Backend::embree;
#endif
}

Backend default_backend() noexcept {
  return backend_available(Backend::embree) ? Backend::embree : Backend::cgal;
}

#ifndef MANHOLE_SIM_HAVE_EMBREE
std::unique_ptr<RayCaster::Impl> make_embree_backend(const TriangleMesh&, std::string& error) {
  error = "this build has no Embree";
  return nullptr;
}
#endif

Result<RayCaster> RayCaster::create(TriangleMesh mesh, Backend backend) {
  if (auto why = mesh.validate(); !why.empty())
    return fail<RayCaster>(Status::invalid_argument, "ray caster: mesh: " + why);
  if (backend == Backend::automatic) backend = default_backend();
  if (!backend_available(backend))
    return fail<RayCaster>(Status::unsupported,
                                   "ray caster: backend '" + std::string(to_string(backend)) +
                                       "' is not in this build (Embree is found only on amd64 with libembree-dev)");
  std::unique_ptr<Impl> impl;
  if (backend == Backend::embree) {
    std::string error;
    impl = make_embree_backend(mesh, error);
    if (!impl) return fail<RayCaster>(Status::unsupported, "ray caster: embree: " + error);
  } else {
    impl = make_cgal_backend(mesh);
  }
  impl->backend = backend;
  impl->plane_normal.reserve(mesh.triangles.size());
  impl->plane_offset.reserve(mesh.triangles.size());
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d& a = mesh.vertices[t[0]];
    const Eigen::Vector3d n = (mesh.vertices[t[1]] - a).cross(mesh.vertices[t[2]] - a).normalized();
    impl->plane_normal.push_back(n);
    impl->plane_offset.push_back(n.dot(a));
  }
  impl->mesh = std::move(mesh);
  RayCaster caster;
  caster.impl_ = std::move(impl);
  return succeed(std::move(caster));
}

RayCaster::RayCaster() = default;
RayCaster::RayCaster(RayCaster&&) noexcept = default;
RayCaster& RayCaster::operator=(RayCaster&&) noexcept = default;
RayCaster::~RayCaster() = default;

namespace {

/// The same distance for every backend: the ray-plane intersection of the triangle found, in double.
/// At grazing incidence (or if a backend's estimate disagrees by more than 1 mm, which only a
/// near-degenerate case can cause) the backend's own value is kept.
RayHit refine(const RayCaster::Impl& impl, const std::optional<BackendHit>& hit, const Eigen::Vector3d& origin_m,
              const Eigen::Vector3d& direction, double max_distance_m) {
  RayHit out;
  if (!hit) return out;
  double distance = hit->distance_m;
  const Eigen::Vector3d& n = impl.plane_normal[hit->triangle];
  const double nd = n.dot(direction);
  if (std::abs(nd) > 1e-9) {
    const double t = (impl.plane_offset[hit->triangle] - n.dot(origin_m)) / nd;
    if (std::isfinite(t) && std::abs(t - distance) <= 1e-3) distance = t;
  }
  if (!(distance > 0.0) || distance > max_distance_m) return out;
  out.distance_m = distance;
  out.triangle = hit->triangle;
  out.surface = impl.mesh.surface_of_triangle[hit->triangle];
  return out;
}

}  // namespace

RayHit RayCaster::cast(const Eigen::Vector3d& origin_m, const Eigen::Vector3d& direction,
                       double max_distance_m) const {
  if (!impl_ || impl_->mesh.triangles.empty() || !(max_distance_m > 0.0)) return {};
  return refine(*impl_, impl_->first_hit(origin_m, direction, max_distance_m), origin_m, direction, max_distance_m);
}

void RayCaster::cast(std::span<const Eigen::Vector3d> origins_m, std::span<const Eigen::Vector3d> directions,
                     double max_distance_m, std::span<RayHit> hits) const {
  if (origins_m.size() != directions.size() || hits.size() != origins_m.size()) return;
  if (!impl_ || impl_->mesh.triangles.empty() || !(max_distance_m > 0.0)) {
    std::fill(hits.begin(), hits.end(), RayHit{});
    return;
  }
  constexpr std::size_t chunk = 64;
  std::optional<BackendHit> found[chunk];
  for (std::size_t first = 0; first < origins_m.size(); first += chunk) {
    const std::size_t n = std::min(chunk, origins_m.size() - first);
    impl_->first_hits(origins_m.data() + first, directions.data() + first, n, max_distance_m, found);
    for (std::size_t k = 0; k < n; ++k)
      hits[first + k] = refine(*impl_, found[k], origins_m[first + k], directions[first + k], max_distance_m);
  }
}

Backend RayCaster::backend() const noexcept { return impl_ ? impl_->backend : Backend::cgal; }

const TriangleMesh& RayCaster::mesh() const noexcept {
  static const TriangleMesh empty;
  return impl_ ? impl_->mesh : empty;
}

}  // namespace manhole::sim
