// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The backend interface behind RayCaster: a backend only finds which triangle a ray meets first;
// the distance is recomputed in double from that triangle's plane here, the same for every backend.

#include <manhole/sim/ray_caster.hpp>

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

namespace manhole::sim {

/// A backend's answer: the triangle and its own estimate of the distance [m].
struct BackendHit {
  std::uint32_t triangle = 0;
  double distance_m = 0.0;
};

struct RayCaster::Impl {
  virtual ~Impl() = default;
  /// First triangle along the ray with distance in (0, max_distance_m], if any.
  [[nodiscard]] virtual std::optional<BackendHit> first_hit(const Eigen::Vector3d& origin_m,
                                                            const Eigen::Vector3d& direction,
                                                            double max_distance_m) const = 0;
  /// Many rays; the default loops over first_hit.
  virtual void first_hits(const Eigen::Vector3d* origins_m, const Eigen::Vector3d* directions, std::size_t n,
                          double max_distance_m, std::optional<BackendHit>* out) const {
    for (std::size_t i = 0; i < n; ++i) out[i] = first_hit(origins_m[i], directions[i], max_distance_m);
  }
  Backend backend = Backend::cgal;
  TriangleMesh mesh;
  std::vector<Eigen::Vector3d> plane_normal;  ///< Unit normal of each triangle.
  std::vector<double> plane_offset;           ///< n · x = offset on triangle i [m].
};

/// The CGAL AABB-tree backend (src/ray_caster_cgal.cpp, the only translation unit with CGAL headers).
[[nodiscard]] std::unique_ptr<RayCaster::Impl> make_cgal_backend(const TriangleMesh& mesh);
/// The Embree backend (src/ray_caster_embree.cpp; only in builds with MANHOLE_SIM_HAVE_EMBREE). Null
/// when the device or the scene cannot be made (the message in `error`).
[[nodiscard]] std::unique_ptr<RayCaster::Impl> make_embree_backend(const TriangleMesh& mesh, std::string& error);

}  // namespace manhole::sim
