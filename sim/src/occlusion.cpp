// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/sim/occlusion.hpp>

#include <manhole/geometry/rigid_pose.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

namespace manhole::sim {

std::string FrameModel::validate() const {
  std::ostringstream os;
  if (cylinder_sides < 3) {
    os << "cylinder_sides must be >= 3, not " << cylinder_sides;
    return os.str();
  }
  for (std::size_t i = 0; i < cylinders.size(); ++i) {
    const auto& c = cylinders[i];
    if (!c.a_m.allFinite() || !c.b_m.allFinite() || !std::isfinite(c.radius_m) || !(c.radius_m > 0.0) ||
        !((c.b_m - c.a_m).norm() > 0.0)) {
      os << "cylinders[" << i << "] (" << c.name << "): ends must be finite and distinct and radius_m > 0";
      return os.str();
    }
  }
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    const auto& b = boxes[i];
    if (geometry::check_rigid_pose(b.pose) != geometry::PoseProblem::none || !b.size_m.allFinite() ||
        !(b.size_m.minCoeff() > 0.0)) {
      os << "boxes[" << i << "] (" << b.name << "): the pose must be rigid and finite and size_m positive";
      return os.str();
    }
  }
  return {};
}

TriangleMesh FrameModel::triangulate() const {
  TriangleMesh mesh;
  for (const auto& c : cylinders) {
    const std::uint32_t s = mesh.add_surface(SurfaceKind::occluder, c.name);
    const Eigen::Vector3d axis = (c.b_m - c.a_m).normalized();
    const Eigen::Vector3d e1 = axis.unitOrthogonal();
    const Eigen::Vector3d e2 = axis.cross(e1);
    const auto rim = [&](const Eigen::Vector3d& centre, int k) {
      const double phi = 2.0 * std::numbers::pi * k / cylinder_sides;
      return Eigen::Vector3d(centre + c.radius_m * (std::cos(phi) * e1 + std::sin(phi) * e2));
    };
    for (int k = 0; k < cylinder_sides; ++k) {
      mesh.add_quad(rim(c.a_m, k), rim(c.a_m, k + 1), rim(c.b_m, k + 1), rim(c.b_m, k), s);
      mesh.add_triangle(c.a_m, rim(c.a_m, k + 1), rim(c.a_m, k), s);
      mesh.add_triangle(c.b_m, rim(c.b_m, k), rim(c.b_m, k + 1), s);
    }
  }
  for (const auto& b : boxes) {
    const std::uint32_t s = mesh.add_surface(SurfaceKind::occluder, b.name);
    const Eigen::Vector3d h = 0.5 * b.size_m;
    const auto corner = [&](int i) {
      return Eigen::Vector3d(b.pose * Eigen::Vector3d((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(),
                                                      (i & 4) ? h.z() : -h.z()));
    };
    // The six faces by their corner indices (bit 0 = +x, bit 1 = +y, bit 2 = +z).
    const int faces[6][4] = {{0, 2, 6, 4}, {1, 5, 7, 3}, {0, 4, 5, 1}, {2, 3, 7, 6}, {0, 1, 3, 2}, {4, 6, 7, 5}};
    for (const auto& f : faces) mesh.add_quad(corner(f[0]), corner(f[1]), corner(f[2]), corner(f[3]), s);
  }
  return mesh;
}

FrameModel cage_frame_model(int struts, double cage_radius_m, double radius_m, double half_height_m,
                            double first_azimuth_deg) {
  FrameModel model;
  for (int i = 0; i < struts; ++i) {
    const double az = (first_azimuth_deg + 360.0 * i / std::max(struts, 1)) * std::numbers::pi / 180.0;
    OccluderCylinder c;
    c.name = "cage strut " + std::to_string(i + 1);
    const Eigen::Vector3d xy(cage_radius_m * std::cos(az), cage_radius_m * std::sin(az), 0.0);
    c.a_m = xy - half_height_m * Eigen::Vector3d::UnitZ();
    c.b_m = xy + half_height_m * Eigen::Vector3d::UnitZ();
    c.radius_m = radius_m;
    model.cylinders.push_back(c);
  }
  return model;
}

}  // namespace manhole::sim
