// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/sim/scenario.hpp>

#include "world_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <string>

namespace manhole::sim {
namespace {

using detail::plane_tolerance_m;
using detail::Rect2;

std::string fmt(const Eigen::Vector3d& v) {
  std::ostringstream os;
  os << "[" << v.x() << ", " << v.y() << ", " << v.z() << "]";
  return os.str();
}

std::string entry(const char* list, std::size_t i, const std::string& id) {
  std::string s = std::string(list) + "[" + std::to_string(i) + "]";
  if (!id.empty() && id != s) s += " (" + id + ")";
  return s;
}

/// Size checks common to manholes and recesses.
std::string check_opening_size(const std::string& path, double w, double h, double r, double rotation_deg) {
  std::ostringstream os;
  if (!(w > 0.0)) os << path << ".width_m must be > 0, not " << w;
  else if (!(h > 0.0)) os << path << ".height_m must be > 0, not " << h;
  else if (!(r >= 0.0) || r > 0.5 * std::min(w, h) + 1e-12)
    os << path << ".corner_radius_m must be in [0, min(width_m, height_m) / 2 = " << 0.5 * std::min(w, h) << "], not " << r;
  else if (!std::isfinite(rotation_deg)) os << path << ".rotation_deg must be finite";
  return os.str();
}

/// An opening on a plate, for the overlap test.
struct PlacedOpening {
  std::string path;
  int axis = 0;
  double coord = 0.0;
  Rect2 rect;
};

}  // namespace

std::string validate_scenario(const Scenario& s) {
  std::ostringstream os;
  if (s.version != 1) return "version " + std::to_string(s.version) + " is not supported (only 1)";
  const double t = s.plate_thickness_m;
  if (!(t > 0.0) || !(t <= 0.5)) {
    os << "plate_thickness_m must be in (0, 0.5] m, not " << t;
    return os.str();
  }
  if (s.compartments.empty()) return "compartments: at least one compartment is needed";

  std::map<std::string, std::size_t> index;
  for (std::size_t i = 0; i < s.compartments.size(); ++i) {
    const auto& c = s.compartments[i];
    const std::string path = entry("compartments", i, c.id);
    if (c.id.empty()) return path + ".id must not be empty";
    if (!index.emplace(c.id, i).second) return path + ".id '" + c.id + "' is used twice";
    if (!c.min_m.allFinite() || !c.max_m.allFinite()) return path + ": min and max must be finite";
    for (int k = 0; k < 3; ++k) {
      if (!(c.max_m[k] - c.min_m[k] > 2.0 * t)) {
        os << path << ": max - min along " << "xyz"[k] << " is " << c.max_m[k] - c.min_m[k]
           << " m; it must be positive and larger than two plate thicknesses (" << 2.0 * t << " m)";
        return os.str();
      }
    }
  }
  for (std::size_t i = 0; i < s.compartments.size(); ++i) {
    for (std::size_t j = i + 1; j < s.compartments.size(); ++j) {
      const auto& a = s.compartments[i];
      const auto& b = s.compartments[j];
      const Eigen::Vector3d lo = a.min_m.cwiseMax(b.min_m);
      const Eigen::Vector3d hi = a.max_m.cwiseMin(b.max_m);
      if ((hi - lo).minCoeff() > plane_tolerance_m) {
        os << "compartments " << entry("compartments", i, a.id) << " and " << entry("compartments", j, b.id)
           << " overlap (common box " << fmt(lo) << " .. " << fmt(hi) << ")";
        return os.str();
      }
    }
  }

  std::vector<PlacedOpening> placed;
  std::map<std::string, std::string> opening_ids;  // id -> path
  const auto claim_id = [&](const std::string& id, const std::string& path) -> std::string {
    if (id.empty()) return path + ".id must not be empty";
    if (auto [it, fresh] = opening_ids.emplace(id, path); !fresh)
      return path + ".id '" + id + "' is already used by " + it->second;
    return {};
  };

  for (std::size_t i = 0; i < s.manholes.size(); ++i) {
    const auto& m = s.manholes[i];
    const std::string path = entry("manholes", i, m.id);
    if (auto why = claim_id(m.id, path); !why.empty()) return why;
    for (int k = 0; k < 2; ++k)
      if (!index.count(m.between[static_cast<std::size_t>(k)]))
        return path + ".between[" + std::to_string(k) + "]: no compartment '" + m.between[static_cast<std::size_t>(k)] + "'";
    if (m.between[0] == m.between[1]) return path + ".between names '" + m.between[0] + "' twice";
    if (!m.center_m.allFinite()) return path + ".center must be finite";
    if (auto why = check_opening_size(path, m.width_m, m.height_m, m.corner_radius_m, m.rotation_deg); !why.empty())
      return why;
    const auto& a = s.compartments[index[m.between[0]]];
    const auto& b = s.compartments[index[m.between[1]]];
    const auto face = detail::shared_face(a, b);
    if (!face) return path + ": compartments '" + a.id + "' and '" + b.id + "' share no face";
    if (std::abs(m.center_m[face->axis] - face->coord) > plane_tolerance_m) {
      os << path << ".center " << fmt(m.center_m) << " is not on the plate between '" << a.id << "' and '" << b.id
         << "' (" << "xyz"[face->axis] << " = " << face->coord << ")";
      return os.str();
    }
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();
    normal[face->axis] = face->sign;
    const auto axes = detail::opening_axes(normal, m.rotation_deg);
    const auto rect = detail::outline_rect(
        detail::opening_outline(m.center_m, axes, m.width_m, m.height_m, 0.0), face->axis);  // sharp bounds
    Rect2 allowed = face->rect;
    allowed.lo.array() += 0.5 * t;
    allowed.hi.array() -= 0.5 * t;
    if (!allowed.contains(rect, 1e-9)) {
      os << path << ": the " << m.width_m << " x " << m.height_m << " m opening at " << fmt(m.center_m)
         << " is not inside the face shared by '" << a.id << "' and '" << b.id << "' (" << "xyz"[detail::axis_u(face->axis)]
         << " " << allowed.lo.x() << " .. " << allowed.hi.x() << ", " << "xyz"[detail::axis_v(face->axis)] << " "
         << allowed.lo.y() << " .. " << allowed.hi.y() << " m, half a plate from its edges)";
      return os.str();
    }
    placed.push_back({path, face->axis, face->coord, rect});
  }

  for (std::size_t i = 0; i < s.recesses.size(); ++i) {
    const auto& r = s.recesses[i];
    const std::string path = entry("recesses", i, r.id);
    if (auto why = claim_id(r.id, path); !why.empty()) return why;
    if (!index.count(r.compartment)) return path + ".compartment: no compartment '" + r.compartment + "'";
    if (!r.center_m.allFinite()) return path + ".center must be finite";
    const int axis = detail::axis_of(r.normal);
    if (axis < 0) return path + ".normal " + fmt(r.normal) + " must be one of ±x, ±y, ±z (a unit vector)";
    if (auto why = check_opening_size(path, r.width_m, r.height_m, r.corner_radius_m, r.rotation_deg); !why.empty())
      return why;
    if (!(r.depth_m > 0.0)) {
      os << path << ".depth_m must be > 0, not " << r.depth_m;
      return os.str();
    }
    const auto& c = s.compartments[index[r.compartment]];
    // The normal points into the compartment: +axis on its min face, −axis on its max face.
    const double face_coord = r.normal[axis] > 0 ? c.min_m[axis] : c.max_m[axis];
    if (std::abs(r.center_m[axis] - face_coord) > plane_tolerance_m) {
      os << path << ".center " << fmt(r.center_m) << " is not on the wall of '" << c.id << "' that normal "
         << fmt(r.normal) << " faces into (" << "xyz"[axis] << " = " << face_coord << ")";
      return os.str();
    }
    const auto axes = detail::opening_axes(r.normal, r.rotation_deg);
    const auto rect = detail::outline_rect(
        detail::opening_outline(r.center_m, axes, r.width_m, r.height_m, 0.0), axis);  // sharp bounds
    Rect2 allowed;
    allowed.lo = detail::to_uv(c.min_m, axis).array() + 0.5 * t;
    allowed.hi = detail::to_uv(c.max_m, axis).array() - 0.5 * t;
    if (!allowed.contains(rect, 1e-9)) {
      os << path << ": the " << r.width_m << " x " << r.height_m << " m recess at " << fmt(r.center_m)
         << " is not inside the wall of '" << c.id << "'";
      return os.str();
    }
    // The pocket, from the wall surface back to depth_m behind it, must stay out of every compartment.
    const double surface = face_coord + 0.5 * t * r.normal[axis];
    const double back = surface - r.depth_m * r.normal[axis];
    Eigen::Vector3d plo, phi;
    plo[axis] = std::min(surface, back);
    phi[axis] = std::max(surface, back);
    plo[detail::axis_u(axis)] = rect.lo.x();
    plo[detail::axis_v(axis)] = rect.lo.y();
    phi[detail::axis_u(axis)] = rect.hi.x();
    phi[detail::axis_v(axis)] = rect.hi.y();
    for (const auto& other : s.compartments) {
      const Eigen::Vector3d lo = plo.cwiseMax((other.min_m.array() + 0.5 * t).matrix());
      const Eigen::Vector3d hi = phi.cwiseMin((other.max_m.array() - 0.5 * t).matrix());
      if ((hi - lo).minCoeff() > plane_tolerance_m) {
        os << path << ": the pocket (depth_m " << r.depth_m << ") reaches into compartment '" << other.id << "'";
        return os.str();
      }
    }
    placed.push_back({path, axis, face_coord, rect});
  }

  for (std::size_t i = 0; i < placed.size(); ++i)
    for (std::size_t j = i + 1; j < placed.size(); ++j)
      if (placed[i].axis == placed[j].axis && std::abs(placed[i].coord - placed[j].coord) <= plane_tolerance_m &&
          placed[i].rect.overlaps(placed[j].rect, 1e-9))
        return placed[j].path + " overlaps " + placed[i].path + " on the same plate";

  for (std::size_t i = 0; i < s.obstacles.size(); ++i) {
    const auto& o = s.obstacles[i];
    const std::string path = entry("obstacles", i, o.id);
    if (!o.min_m.allFinite() || !o.max_m.allFinite()) return path + ": min and max must be finite";
    for (int k = 0; k < 3; ++k) {
      if (!(o.max_m[k] > o.min_m[k])) {
        os << path << ": max." << "xyz"[k] << " (" << o.max_m[k] << ") must be greater than min." << "xyz"[k] << " ("
           << o.min_m[k] << ")";
        return os.str();
      }
    }
  }

  if (!s.start_m.allFinite()) return "start must be finite";
  bool inside = false;
  for (const auto& c : s.compartments)
    inside = inside || ((s.start_m.array() > c.min_m.array() + 0.5 * t).all() &&
                        (s.start_m.array() < c.max_m.array() - 0.5 * t).all());
  if (!inside) return "start " + fmt(s.start_m) + " is not inside any compartment";
  for (std::size_t i = 0; i < s.obstacles.size(); ++i) {
    const auto& o = s.obstacles[i];
    if ((s.start_m.array() >= o.min_m.array()).all() && (s.start_m.array() <= o.max_m.array()).all())
      return "start " + fmt(s.start_m) + " is inside " + entry("obstacles", i, o.id);
  }
  return {};
}

}  // namespace manhole::sim
