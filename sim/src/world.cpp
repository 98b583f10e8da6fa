// SPDX-License-Identifier: GPL-3.0-or-later
// World triangulation. Every compartment wall surface is a rectangle (the box face moved half a plate
// inwards) with holes; the rectangle minus the holes' bounding rectangles is split along every hole
// edge into a grid of rectangles, and each hole's bounding rectangle minus the opening is filled with
// triangles: the (up to) four right triangles between a turned rectangle and its bounding rectangle,
// then a fan from each sharp corner over the polygonal arc of a rounded corner.
#include <manhole/sim/world.hpp>

#include "world_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace manhole::sim {
namespace {

using detail::Rect2;

/// An opening cut into one wall surface.
struct Hole {
  Eigen::Vector3d center_on_surface;
  detail::OpeningAxes axes;
  double width_m = 0.0;
  double height_m = 0.0;
  double radius_m = 0.0;
  Rect2 rect;  ///< Bounding rectangle in the wall's (u, v) axes.
};

/// Adds a triangle wound so that its normal points along `facing`.
void add_facing(TriangleMesh& mesh, const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                const Eigen::Vector3d& facing, std::uint32_t surface) {
  if ((b - a).cross(c - a).dot(facing) >= 0.0) mesh.add_triangle(a, b, c, surface);
  else mesh.add_triangle(a, c, b, surface);
}

/// Fills the hole's bounding rectangle minus the opening (see the file comment).
void fill_hole_frame(TriangleMesh& mesh, const Hole& h, int axis, double surface_coord, const Eigen::Vector3d& facing,
                     std::uint32_t surface) {
  const int u = detail::axis_u(axis);
  const int v = detail::axis_v(axis);
  const auto at = [&](double uu, double vv) {
    Eigen::Vector3d p;
    p[axis] = surface_coord;
    p[u] = uu;
    p[v] = vv;
    return p;
  };
  const double a = 0.5 * h.width_m;
  const double b = 0.5 * h.height_m;
  const double sx[4] = {1, -1, -1, 1};
  const double sy[4] = {1, 1, -1, -1};
  std::array<Eigen::Vector3d, 4> sharp;
  for (int k = 0; k < 4; ++k)
    sharp[static_cast<std::size_t>(k)] = h.center_on_surface + sx[k] * a * h.axes.width + sy[k] * b * h.axes.height;
  // Between the (turned) sharp rectangle and its bounding rectangle: for each edge, the bounding
  // corner on its outer side. An edge along u or v gives a zero-area triangle, which is skipped.
  for (std::size_t k = 0; k < 4; ++k) {
    const Eigen::Vector3d& p = sharp[k];
    const Eigen::Vector3d& q = sharp[(k + 1) % 4];
    const Eigen::Vector3d c1 = at(p[u], q[v]);
    const Eigen::Vector3d c2 = at(q[u], p[v]);
    const Eigen::Vector3d outward = (q - p).cross(h.axes.normal);  // CCW about the normal: outside is to the right
    const Eigen::Vector3d& corner = (c1 - p).dot(outward) > (c2 - p).dot(outward) ? c1 : c2;
    add_facing(mesh, p, q, corner, facing, surface);
  }
  if (h.radius_m <= 0.0) return;
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector3d c = h.center_on_surface + sx[k] * (a - h.radius_m) * h.axes.width +
                              sy[k] * (b - h.radius_m) * h.axes.height;
    for (int s = 0; s < corner_segments; ++s) {
      const auto arc = [&](int j) {
        const double phi = (k + static_cast<double>(j) / corner_segments) * 0.5 * std::numbers::pi;
        return Eigen::Vector3d(c + h.radius_m * (std::cos(phi) * h.axes.width + std::sin(phi) * h.axes.height));
      };
      add_facing(mesh, sharp[static_cast<std::size_t>(k)], arc(s), arc(s + 1), facing, surface);
    }
  }
}

/// The wall rectangle minus the holes' bounding rectangles, as a grid of rectangles.
void add_wall(TriangleMesh& mesh, const Rect2& face, const std::vector<Hole>& holes, int axis, double surface_coord,
              const Eigen::Vector3d& facing, std::uint32_t surface) {
  std::vector<double> us{face.lo.x(), face.hi.x()};
  std::vector<double> vs{face.lo.y(), face.hi.y()};
  for (const auto& h : holes) {
    us.push_back(h.rect.lo.x());
    us.push_back(h.rect.hi.x());
    vs.push_back(h.rect.lo.y());
    vs.push_back(h.rect.hi.y());
  }
  const auto unique_sorted = [](std::vector<double>& x) {
    std::sort(x.begin(), x.end());
    x.erase(std::unique(x.begin(), x.end(), [](double p, double q) { return std::abs(p - q) <= 1e-12; }), x.end());
  };
  unique_sorted(us);
  unique_sorted(vs);
  const int u = detail::axis_u(axis);
  const int v = detail::axis_v(axis);
  const auto at = [&](double uu, double vv) {
    Eigen::Vector3d p;
    p[axis] = surface_coord;
    p[u] = uu;
    p[v] = vv;
    return p;
  };
  for (std::size_t i = 0; i + 1 < us.size(); ++i) {
    for (std::size_t j = 0; j + 1 < vs.size(); ++j) {
      const Eigen::Vector2d mid(0.5 * (us[i] + us[i + 1]), 0.5 * (vs[j] + vs[j + 1]));
      const bool in_hole = std::any_of(holes.begin(), holes.end(), [&](const Hole& h) {
        return (mid.array() > h.rect.lo.array()).all() && (mid.array() < h.rect.hi.array()).all();
      });
      if (in_hole) continue;
      const Eigen::Vector3d p00 = at(us[i], vs[j]), p10 = at(us[i + 1], vs[j]);
      const Eigen::Vector3d p11 = at(us[i + 1], vs[j + 1]), p01 = at(us[i], vs[j + 1]);
      add_facing(mesh, p00, p10, p11, facing, surface);
      add_facing(mesh, p00, p11, p01, facing, surface);
    }
  }
  for (const auto& h : holes) fill_hole_frame(mesh, h, axis, surface_coord, facing, surface);
}

/// Side walls of an extruded outline from `outline` to `outline + offset`, facing towards the axis.
void add_sides(TriangleMesh& mesh, const std::vector<Eigen::Vector3d>& outline, const Eigen::Vector3d& center,
               const Eigen::Vector3d& offset, std::uint32_t surface) {
  for (std::size_t j = 0; j < outline.size(); ++j) {
    const Eigen::Vector3d& p = outline[j];
    const Eigen::Vector3d& q = outline[(j + 1) % outline.size()];
    const Eigen::Vector3d inward = center - 0.5 * (p + q);
    add_facing(mesh, p, q, q + offset, inward, surface);
    add_facing(mesh, p, q + offset, p + offset, inward, surface);
  }
}

void add_box(TriangleMesh& mesh, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, std::uint32_t surface) {
  const Eigen::Vector3d c = 0.5 * (lo + hi);
  for (int axis = 0; axis < 3; ++axis) {
    const int u = detail::axis_u(axis);
    const int v = detail::axis_v(axis);
    for (double side : {lo[axis], hi[axis]}) {
      const auto at = [&](double uu, double vv) {
        Eigen::Vector3d p;
        p[axis] = side;
        p[u] = uu;
        p[v] = vv;
        return p;
      };
      Eigen::Vector3d out = Eigen::Vector3d::Zero();
      out[axis] = side - c[axis];
      add_facing(mesh, at(lo[u], lo[v]), at(hi[u], lo[v]), at(hi[u], hi[v]), out, surface);
      add_facing(mesh, at(lo[u], lo[v]), at(hi[u], hi[v]), at(lo[u], hi[v]), out, surface);
    }
  }
}

}  // namespace

Eigen::Isometry3d OpeningTruth::pose() const {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.linear().col(0) = normal;
  p.linear().col(1) = width_axis;
  p.linear().col(2) = height_axis;
  p.translation() = center_m;
  return p;
}

Eigen::Vector3d OpeningTruth::rim_center_seen_from(const std::string& compartment) const {
  if (compartment == from_compartment) return center_m - 0.5 * plate_thickness_m * normal * (blind ? -1.0 : 1.0);
  if (!blind && compartment == to_compartment) return center_m + 0.5 * plate_thickness_m * normal;
  return center_m;
}

Result<World> World::make(Scenario scenario) {
  if (auto why = validate_scenario(scenario); !why.empty())
    return fail<World>(Status::invalid_scenario, scenario.source + ": " + why);
  World w;
  const double t = scenario.plate_thickness_m;
  const double half = 0.5 * t;
  const auto& comps = scenario.compartments;
  const auto find = [&](const std::string& id) {
    return static_cast<std::size_t>(
        std::find_if(comps.begin(), comps.end(), [&](const CompartmentSpec& c) { return c.id == id; }) - comps.begin());
  };

  // Ground truth first; the triangulation below uses it.
  for (const auto& m : scenario.manholes) {
    const auto face = *detail::shared_face(comps[find(m.between[0])], comps[find(m.between[1])]);
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();
    normal[face.axis] = face.sign;
    const auto axes = detail::opening_axes(normal, m.rotation_deg);
    OpeningTruth o;
    o.id = m.id;
    o.blind = false;
    o.from_compartment = m.between[0];
    o.to_compartment = m.between[1];
    o.center_m = m.center_m;
    o.center_m[face.axis] = face.coord;  // exactly on the plane (validation allowed 1e-6)
    o.normal = axes.normal;
    o.width_axis = axes.width;
    o.height_axis = axes.height;
    o.width_m = m.width_m;
    o.height_m = m.height_m;
    o.corner_radius_m = m.corner_radius_m;
    o.depth_m = t;
    o.plate_thickness_m = t;
    w.openings_.push_back(o);
  }
  for (const auto& r : scenario.recesses) {
    const int axis = detail::axis_of(r.normal);
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();
    normal[axis] = r.normal[axis] > 0 ? 1.0 : -1.0;
    const auto axes = detail::opening_axes(normal, r.rotation_deg);
    const auto& c = comps[find(r.compartment)];
    OpeningTruth o;
    o.id = r.id;
    o.blind = true;
    o.from_compartment = r.compartment;
    o.center_m = r.center_m;
    o.center_m[axis] = normal[axis] > 0 ? c.min_m[axis] : c.max_m[axis];
    o.normal = axes.normal;
    o.width_axis = axes.width;
    o.height_axis = axes.height;
    o.width_m = r.width_m;
    o.height_m = r.height_m;
    o.corner_radius_m = r.corner_radius_m;
    o.depth_m = r.depth_m;
    o.plate_thickness_m = t;
    w.openings_.push_back(o);
  }

  TriangleMesh& mesh = w.mesh_;
  for (std::size_t ci = 0; ci < comps.size(); ++ci) {
    const auto& c = comps[ci];
    const std::uint32_t surface = mesh.add_surface(SurfaceKind::wall, c.id);
    for (int axis = 0; axis < 3; ++axis) {
      for (int side = 0; side < 2; ++side) {
        const double box_coord = side == 0 ? c.min_m[axis] : c.max_m[axis];
        Eigen::Vector3d inward = Eigen::Vector3d::Zero();
        inward[axis] = side == 0 ? 1.0 : -1.0;
        const double surface_coord = box_coord + half * inward[axis];
        Rect2 face;
        face.lo = detail::to_uv(c.min_m, axis).array() + half;
        face.hi = detail::to_uv(c.max_m, axis).array() - half;
        std::vector<Hole> holes;
        for (const auto& o : w.openings_) {
          if (detail::axis_of(o.normal) != axis || std::abs(o.center_m[axis] - box_coord) > detail::plane_tolerance_m)
            continue;
          const bool mine = o.from_compartment == c.id || (!o.blind && o.to_compartment == c.id);
          if (!mine) continue;
          if (o.blind && (o.normal - inward).norm() > 1e-9) continue;
          Hole h;
          h.center_on_surface = o.center_m;
          h.center_on_surface[axis] = surface_coord;
          h.axes = {o.normal, o.width_axis, o.height_axis};
          h.width_m = o.width_m;
          h.height_m = o.height_m;
          h.radius_m = o.corner_radius_m;
          // The sharp rectangle's bounds: fill_hole_frame covers them exactly.
          h.rect = detail::outline_rect(
              detail::opening_outline(h.center_on_surface, h.axes, h.width_m, h.height_m, 0.0), axis);
          holes.push_back(h);
        }
        add_wall(mesh, face, holes, axis, surface_coord, inward, surface);
      }
    }
  }

  for (const auto& o : w.openings_) {
    const auto axes = detail::OpeningAxes{o.normal, o.width_axis, o.height_axis};
    if (!o.blind) {
      // The opening's side through the plate, from one wall surface to the other.
      const Eigen::Vector3d start = o.center_m - half * o.normal;
      const auto outline = detail::opening_outline(start, axes, o.width_m, o.height_m, o.corner_radius_m);
      add_sides(mesh, outline, start, t * o.normal, mesh.add_surface(SurfaceKind::manhole_rim, o.id));
    } else {
      // The pocket: sides from the wall surface back to depth_m behind it, and its closed back.
      const Eigen::Vector3d front = o.center_m + half * o.normal;
      const auto outline = detail::opening_outline(front, axes, o.width_m, o.height_m, o.corner_radius_m);
      add_sides(mesh, outline, front, -o.depth_m * o.normal, mesh.add_surface(SurfaceKind::recess_side, o.id));
      const std::uint32_t back = mesh.add_surface(SurfaceKind::recess_back, o.id);
      const Eigen::Vector3d back_center = front - o.depth_m * o.normal;
      for (std::size_t j = 0; j < outline.size(); ++j)
        add_facing(mesh, back_center, outline[j] - o.depth_m * o.normal,
                   outline[(j + 1) % outline.size()] - o.depth_m * o.normal, o.normal, back);
    }
  }

  for (const auto& o : scenario.obstacles) add_box(mesh, o.min_m, o.max_m, mesh.add_surface(SurfaceKind::obstacle, o.id));

  w.scenario_ = std::move(scenario);
  return succeed(std::move(w));
}

std::optional<std::size_t> World::compartment_at(const Eigen::Vector3d& p) const {
  for (std::size_t i = 0; i < scenario_.compartments.size(); ++i)
    if (free_box(i).contains(p)) return i;
  return std::nullopt;
}

std::string World::compartment_id_at(const Eigen::Vector3d& p) const {
  const auto i = compartment_at(p);
  return i ? scenario_.compartments[*i].id : std::string();
}

Eigen::AlignedBox3d World::free_box(std::size_t i) const noexcept {
  if (i >= scenario_.compartments.size()) return Eigen::AlignedBox3d();  // Eigen's default box is empty
  const auto& c = scenario_.compartments[i];
  const double half = 0.5 * scenario_.plate_thickness_m;
  return {c.min_m.array() + half, c.max_m.array() - half};
}

bool World::inside_obstacle(const Eigen::Vector3d& p) const {
  return std::any_of(scenario_.obstacles.begin(), scenario_.obstacles.end(), [&](const ObstacleSpec& o) {
    return (p.array() >= o.min_m.array()).all() && (p.array() <= o.max_m.array()).all();
  });
}

Eigen::Isometry3d World::start_pose() const {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.translation() = scenario_.start_m;
  return p;
}

}  // namespace manhole::sim
