// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// Ground truth for flights: the distance from a point to the nearest surface of a mesh (the world's
/// walls, rims and obstacles), through a CGAL AABB tree. The closed loop measures the robot's true
/// clearance with it.

#include <manhole/sim/export.hpp>
#include <manhole/sim/mesh.hpp>
#include <manhole/sim/status.hpp>

#include <Eigen/Core>

#include <cstdint>
#include <memory>

namespace manhole::sim {

/// The nearest surface point of a mesh.
struct MANHOLE_SIM_EXPORT SurfacePoint {
  double distance_m = 0.0;                              ///< [m]; ∞ for an empty mesh.
  Eigen::Vector3d point_m = Eigen::Vector3d::Zero();    ///< The closest point on the mesh [m].
  std::uint32_t surface = 0;                            ///< Its mesh surface index.
};

/// Immutable; query() may be called from several threads.
class MANHOLE_SIM_EXPORT SurfaceDistance {
 public:
  /// invalid_argument for a mesh that does not validate.
  [[nodiscard]] static Result<SurfaceDistance> create(const TriangleMesh& mesh);
  ~SurfaceDistance();
  SurfaceDistance(SurfaceDistance&&) noexcept;
  SurfaceDistance& operator=(SurfaceDistance&&) noexcept;

  /// Nearest point of the mesh to `p_m` (distance ∞ for an empty mesh or a non-finite p).
  [[nodiscard]] SurfacePoint query(const Eigen::Vector3d& p_m) const;

  struct Impl;

 private:
  SurfaceDistance();  // create() fills it
  std::unique_ptr<Impl> impl_;
};

}  // namespace manhole::sim
