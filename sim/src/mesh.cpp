// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/sim/mesh.hpp>

#include <Eigen/Geometry>

#include <cmath>
#include <sstream>

namespace manhole::sim {

const char* to_string(SurfaceKind kind) noexcept {
  switch (kind) {
    case SurfaceKind::wall: return "wall";
    case SurfaceKind::manhole_rim: return "manhole_rim";
    case SurfaceKind::recess_side: return "recess_side";
    case SurfaceKind::recess_back: return "recess_back";
    case SurfaceKind::obstacle: return "obstacle";
    case SurfaceKind::occluder: return "occluder";
  }
  return "unknown";
}

std::uint32_t TriangleMesh::add_surface(SurfaceKind kind, std::string owner) {
  surfaces.push_back(Surface{kind, std::move(owner)});
  return static_cast<std::uint32_t>(surfaces.size() - 1);
}

void TriangleMesh::add_triangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                                std::uint32_t surface) {
  // Zero-area triangles (a degenerate corner piece of an axis-aligned opening) are not worth an index entry.
  if ((b - a).cross(c - a).norm() <= 1e-14) return;
  const auto first = static_cast<std::uint32_t>(vertices.size());
  vertices.push_back(a);
  vertices.push_back(b);
  vertices.push_back(c);
  triangles.push_back({first, first + 1, first + 2});
  surface_of_triangle.push_back(surface);
}

void TriangleMesh::add_quad(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                            const Eigen::Vector3d& d, std::uint32_t surface) {
  add_triangle(a, b, c, surface);
  add_triangle(a, c, d, surface);
}

void TriangleMesh::append(const TriangleMesh& other) {
  const auto vertex_base = static_cast<std::uint32_t>(vertices.size());
  const auto surface_base = static_cast<std::uint32_t>(surfaces.size());
  vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
  surfaces.insert(surfaces.end(), other.surfaces.begin(), other.surfaces.end());
  for (const auto& t : other.triangles) triangles.push_back({t[0] + vertex_base, t[1] + vertex_base, t[2] + vertex_base});
  for (auto s : other.surface_of_triangle) surface_of_triangle.push_back(s + surface_base);
}

double TriangleMesh::area() const {
  double sum = 0.0;
  for (const auto& t : triangles)
    sum += 0.5 * (vertices[t[1]] - vertices[t[0]]).cross(vertices[t[2]] - vertices[t[0]]).norm();
  return sum;
}

double TriangleMesh::area(SurfaceKind kind) const {
  double sum = 0.0;
  for (std::size_t i = 0; i < triangles.size(); ++i) {
    if (surfaces[surface_of_triangle[i]].kind != kind) continue;
    const auto& t = triangles[i];
    sum += 0.5 * (vertices[t[1]] - vertices[t[0]]).cross(vertices[t[2]] - vertices[t[0]]).norm();
  }
  return sum;
}

std::string TriangleMesh::validate() const {
  std::ostringstream os;
  if (surface_of_triangle.size() != triangles.size()) {
    os << "surface_of_triangle has " << surface_of_triangle.size() << " entries for " << triangles.size()
       << " triangles";
    return os.str();
  }
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    if (!vertices[i].allFinite()) {
      os << "vertices[" << i << "] is not finite";
      return os.str();
    }
  }
  for (std::size_t i = 0; i < triangles.size(); ++i) {
    for (auto v : triangles[i]) {
      if (v >= vertices.size()) {
        os << "triangles[" << i << "] refers to vertex " << v << " of " << vertices.size();
        return os.str();
      }
    }
    if (surface_of_triangle[i] >= surfaces.size()) {
      os << "surface_of_triangle[" << i << "] = " << surface_of_triangle[i] << " but there are " << surfaces.size()
         << " surfaces";
      return os.str();
    }
    const auto& t = triangles[i];
    if (!((vertices[t[1]] - vertices[t[0]]).cross(vertices[t[2]] - vertices[t[0]]).norm() > 0.0)) {
      os << "triangles[" << i << "] has zero area";
      return os.str();
    }
  }
  return {};
}

}  // namespace manhole::sim
