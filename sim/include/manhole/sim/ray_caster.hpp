// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// First-hit ray casting against a triangle mesh through a spatial index: a CGAL AABB tree (portable,
/// always built) or Embree 3 (Debian's libembree-dev, amd64 only; used when the build found it).
/// Both backends return the same hits: the index finds the triangle, and the distance is then computed
/// in double precision from that triangle's plane by the same code, so they differ at most on a ray
/// that grazes an edge shared by two triangles (where either triangle is a correct answer).

#include <manhole/sim/export.hpp>
#include <manhole/sim/mesh.hpp>
#include <manhole/sim/status.hpp>

#include <Eigen/Core>

#include <cstdint>
#include <limits>
#include <memory>
#include <span>
#include <string_view>

namespace manhole::sim {

/// Which spatial index answers ray queries.
enum class Backend {
  automatic,  ///< Embree when this build has it, else CGAL.
  cgal,       ///< CGAL AABB_tree over the triangles (Epick kernel, first_intersection with Ray_3).
  embree,     ///< Embree 3 BVH (robust scene mode: watertight on shared edges).
};

/// Stable lower-case name: "automatic", "cgal", "embree".
[[nodiscard]] MANHOLE_SIM_EXPORT std::string_view to_string(Backend backend) noexcept;
/// True when this build can use `backend` (automatic and cgal always).
[[nodiscard]] MANHOLE_SIM_EXPORT bool backend_available(Backend backend) noexcept;
/// The backend `automatic` resolves to in this build.
[[nodiscard]] MANHOLE_SIM_EXPORT Backend default_backend() noexcept;

/// The first surface a ray meets.
struct MANHOLE_SIM_EXPORT RayHit {
  double distance_m = std::numeric_limits<double>::infinity();  ///< Along the unit direction [m]; ∞ = no hit.
  std::uint32_t triangle = std::numeric_limits<std::uint32_t>::max();  ///< Index in the mesh.
  std::uint32_t surface = std::numeric_limits<std::uint32_t>::max();   ///< Mesh surface index.

  [[nodiscard]] bool hit() const noexcept { return distance_m < std::numeric_limits<double>::infinity(); }
};

/// A built spatial index over a copy of a mesh. Thread-safe for concurrent cast() calls.
class MANHOLE_SIM_EXPORT RayCaster {
 public:
  /// Builds the index. invalid_argument for a mesh that does not validate (an empty mesh is fine and
  /// never hits); unsupported when `backend` is not in this build.
  [[nodiscard]] static Result<RayCaster> create(TriangleMesh mesh, Backend backend = Backend::automatic);

  RayCaster(RayCaster&&) noexcept;
  RayCaster& operator=(RayCaster&&) noexcept;
  ~RayCaster();

  /// First hit with distance in (0, max_distance_m] along origin + t · direction (direction unit).
  [[nodiscard]] RayHit cast(const Eigen::Vector3d& origin_m, const Eigen::Vector3d& direction,
                            double max_distance_m = std::numeric_limits<double>::infinity()) const;
  /// The same for many rays at once (Embree traces them as packets of 8, which is faster for the
  /// coherent rays of a frame); hits[i] is exactly what cast(origins[i], directions[i], max) gives.
  /// All three spans must have the same size (else nothing is written).
  void cast(std::span<const Eigen::Vector3d> origins_m, std::span<const Eigen::Vector3d> directions,
            double max_distance_m, std::span<RayHit> hits) const;
  /// The backend actually used (never automatic).
  [[nodiscard]] Backend backend() const noexcept;
  [[nodiscard]] const TriangleMesh& mesh() const noexcept;

  /// Implementation interface (one per backend, in src/).
  struct Impl;

 private:
  RayCaster();  // create() fills it
  std::unique_ptr<Impl> impl_;
};

}  // namespace manhole::sim
