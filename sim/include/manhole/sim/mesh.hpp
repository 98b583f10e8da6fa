// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// Triangle soups: the one representation every ray-casting backend works on (the world's walls,
/// openings, obstacles and the robot's own occluders are all triangulated).

#include <manhole/sim/export.hpp>

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace manhole::sim {

/// What a triangle belongs to, for tests and ground truth (which surface a ray hit).
enum class SurfaceKind : std::uint8_t {
  wall,          ///< Inner surface of a compartment wall, deck or floor.
  manhole_rim,   ///< The side of an opening through a plate (plate_thickness_m deep).
  recess_side,   ///< The side of a blind recess.
  recess_back,   ///< The closed back of a blind recess.
  obstacle,      ///< A solid box.
  occluder,      ///< A part of the robot (frame model), in the sensor frame.
};

/// Stable lower-case name, e.g. "recess_back".
[[nodiscard]] MANHOLE_SIM_EXPORT const char* to_string(SurfaceKind kind) noexcept;

/// One labelled surface: a group of triangles.
struct MANHOLE_SIM_EXPORT Surface {
  SurfaceKind kind = SurfaceKind::wall;
  std::string owner;   ///< Compartment id (wall), manhole / recess / obstacle id, or occluder name.
};

/// Triangles with one surface index each. Vertices in metres, in the frame of whoever built it.
struct MANHOLE_SIM_EXPORT TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;               ///< [m].
  std::vector<std::array<std::uint32_t, 3>> triangles;  ///< Vertex indices, counter-clockwise seen from
                                                        ///< the side the normal points to.
  std::vector<std::uint32_t> surface_of_triangle;      ///< Index into `surfaces`, one per triangle.
  std::vector<Surface> surfaces;                       ///< The labelled surfaces.

  /// Adds a surface and returns its index.
  std::uint32_t add_surface(SurfaceKind kind, std::string owner);
  /// Adds the triangle a, b, c (as vertices) to surface `surface`.
  void add_triangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                    std::uint32_t surface);
  /// Adds the quad a, b, c, d (in order around it) as two triangles.
  void add_quad(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                const Eigen::Vector3d& d, std::uint32_t surface);
  /// Appends another mesh (its surfaces too).
  void append(const TriangleMesh& other);
  /// Sum of the triangle areas [m²] (tests: the triangulation of a wall with a hole has the right area).
  [[nodiscard]] double area() const;
  /// Sum of the areas of the triangles of one kind [m²].
  [[nodiscard]] double area(SurfaceKind kind) const;
  /// Empty when every index is in range, every vertex finite, every triangle of positive area and
  /// surface_of_triangle has one entry per triangle; otherwise names the first problem.
  [[nodiscard]] std::string validate() const;
};

}  // namespace manhole::sim
