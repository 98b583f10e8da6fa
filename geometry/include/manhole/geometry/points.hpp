// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// Point containers shared by the geometry functions. Coordinates are metres in whatever frame the
/// caller uses; the functions are equivariant under rigid transforms of that frame.

#include <manhole/geometry/export.hpp>

#include <Eigen/Core>

#include <span>
#include <vector>

namespace manhole::geometry {

using Point3 = Eigen::Vector3d;                 ///< A 3-D point [m].
using Points3 = std::vector<Eigen::Vector3d>;   ///< An owning point set [m].
using PointSpan = std::span<const Eigen::Vector3d>;  ///< A non-owning view of a point set [m].

/// True when every coordinate of every point is finite (no NaN, no inf).
[[nodiscard]] MANHOLE_GEOMETRY_EXPORT bool all_finite(PointSpan points) noexcept;

}  // namespace manhole::geometry
