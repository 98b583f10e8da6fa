// SPDX-License-Identifier: GPL-3.0-or-later
// The CGAL backend: an AABB tree over the triangles, queried with first_intersection(Ray_3).
// The only translation unit of sim/ with CGAL headers (it takes long to compile).
#include "ray_caster_impl.hpp"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <cmath>
#include <vector>

namespace manhole::sim {
namespace {

// Epick: the traversal's ray/box and ray/triangle tests are exact predicates, so a ray through an edge
// shared by two triangles of one wall never leaks through; the intersection point is a double construction.
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Triangles = std::vector<K::Triangle_3>;
using Primitive = CGAL::AABB_triangle_primitive<K, Triangles::const_iterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;

class CgalBackend final : public RayCaster::Impl {
 public:
  explicit CgalBackend(const TriangleMesh& input) {
    triangles_.reserve(input.triangles.size());
    for (const auto& t : input.triangles) {
      const auto p = [&](std::uint32_t i) {
        const Eigen::Vector3d& v = input.vertices[i];
        return K::Point_3(v.x(), v.y(), v.z());
      };
      triangles_.emplace_back(p(t[0]), p(t[1]), p(t[2]));
    }
    if (!triangles_.empty()) {
      tree_.insert(triangles_.cbegin(), triangles_.cend());
      tree_.build();  // explicitly, so that concurrent queries never trigger the lazy build
    }
  }

  std::optional<BackendHit> first_hit(const Eigen::Vector3d& origin_m, const Eigen::Vector3d& direction,
                                      double max_distance_m) const override {
    if (triangles_.empty()) return std::nullopt;
    const K::Point_3 source(origin_m.x(), origin_m.y(), origin_m.z());
    const K::Ray_3 ray(source, K::Vector_3(direction.x(), direction.y(), direction.z()));
    const auto hit = tree_.first_intersection(ray);
    if (!hit) return std::nullopt;
    double distance = 0.0;
    if (const K::Point_3* p = boost::get<K::Point_3>(&hit->first)) {
      distance = std::sqrt(CGAL::to_double(CGAL::squared_distance(source, *p)));
    } else if (const K::Segment_3* s = boost::get<K::Segment_3>(&hit->first)) {
      // A ray in the triangle's plane: the nearer end of the overlap.
      distance = std::sqrt(std::min(CGAL::to_double(CGAL::squared_distance(source, s->source())),
                                    CGAL::to_double(CGAL::squared_distance(source, s->target()))));
    } else {
      return std::nullopt;
    }
    if (distance > max_distance_m) return std::nullopt;
    return BackendHit{static_cast<std::uint32_t>(hit->second - triangles_.cbegin()), distance};
  }

 private:
  Triangles triangles_;
  Tree tree_;
};

}  // namespace

std::unique_ptr<RayCaster::Impl> make_cgal_backend(const TriangleMesh& mesh) {
  return std::make_unique<CgalBackend>(mesh);
}

}  // namespace manhole::sim
