// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/geometry/guarded.hpp>
#include <manhole/planning/route.hpp>

#include <array>
#include <cmath>
#include <deque>
#include <limits>
#include <sstream>
#include <vector>

namespace manhole::planning {

Result<FreeSpaceComponents> FreeSpaceComponents::build(const VolumetricMap& map, double radius_m, std::span<const KeepOut> keep_out) {
  return geometry::guarded<FreeSpaceComponents>(Status::internal_error, "route: free-space components", [&]() -> Result<FreeSpaceComponents> {
  using R = Result<FreeSpaceComponents>;
  if (!std::isfinite(radius_m) || radius_m < 0.0)
    return R::failure(Status::invalid_argument, "free-space components: the radius must be finite and >= 0");
  FreeSpaceComponents out;
  out.radius_m_ = radius_m;
  out.grid_ = map.snapshot(map.bounds());
  const double res = out.grid_.resolution_m();
  out.grid_.prepare_clearance(std::sqrt(radius_m * radius_m + 0.25 * res * res));
  const Eigen::Vector3i dims = out.grid_.dims();
  const auto n = static_cast<std::size_t>(dims.prod());
  out.labels_.assign(n, -2);  // -2: not yet looked at
  auto fits = [&](const Eigen::Vector3i& l) {
    const Eigen::Vector3i w = out.grid_.first() + l;
    const Eigen::Vector3d c = voxel_center(w, res);
    // SAF-004: a voxel in a keep-out opening's slab joins nothing, so that components meet only
    // through portals whatever the voxel size (at 0.1 m the voxels no longer close a 0.6 m manhole).
    return out.grid_.state_at(w) == VoxelState::free && out.grid_.sphere_free(c, radius_m) &&
           (keep_out.empty() || keep_out_clear(c, c, keep_out, radius_m));
  };
  auto lin = [&](const Eigen::Vector3i& l) {
    return static_cast<std::size_t>(l.x()) + static_cast<std::size_t>(dims.x()) *
                                                 (static_cast<std::size_t>(l.y()) + static_cast<std::size_t>(dims.y()) * static_cast<std::size_t>(l.z()));
  };
  const Eigen::Vector3i steps[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  std::deque<Eigen::Vector3i> queue;
  Eigen::Vector3i l;
  for (l.z() = 0; l.z() < dims.z(); ++l.z())
    for (l.y() = 0; l.y() < dims.y(); ++l.y())
      for (l.x() = 0; l.x() < dims.x(); ++l.x()) {
        if (out.labels_[lin(l)] != -2) continue;
        if (!fits(l)) {
          out.labels_[lin(l)] = -1;
          continue;
        }
        const int id = out.count_++;
        out.labels_[lin(l)] = id;
        queue.push_back(l);
        while (!queue.empty()) {
          const Eigen::Vector3i q = queue.front();
          queue.pop_front();
          for (const auto& st : steps) {
            const Eigen::Vector3i m = q + st;
            if ((m.array() < 0).any() || (m.array() >= dims.array()).any() || out.labels_[lin(m)] != -2) continue;
            if (!fits(m)) {
              out.labels_[lin(m)] = -1;
              continue;
            }
            out.labels_[lin(m)] = id;
            queue.push_back(m);
          }
        }
      }
  return R::success(std::move(out));
});
}

int FreeSpaceComponents::at(const Eigen::Vector3d& p) const noexcept {
  if (!p.allFinite() || labels_.empty()) return -1;
  const double res = grid_.resolution_m();
  const Eigen::Vector3i c = voxel_index(p, res);
  int best = -1;
  double best_d2 = std::numeric_limits<double>::infinity();
  Eigen::Vector3i d;
  for (d.z() = -1; d.z() <= 1; ++d.z())
    for (d.y() = -1; d.y() <= 1; ++d.y())
      for (d.x() = -1; d.x() <= 1; ++d.x()) {
        const std::ptrdiff_t k = grid_.linear(c + d);
        if (k < 0 || labels_[static_cast<std::size_t>(k)] < 0) continue;
        const double d2 = (voxel_center(c + d, res) - p).squaredNorm();
        if (d2 < best_d2) {
          best_d2 = d2;
          best = labels_[static_cast<std::size_t>(k)];
        }
      }
  return best;
}

namespace {

std::string where(const Eigen::Vector3d& p) {
  std::ostringstream s;
  s << "(" << p.x() << ", " << p.y() << ", " << p.z() << ")";
  return s.str();
}

void append(std::vector<Eigen::Vector3d>& path, const std::vector<Eigen::Vector3d>& leg) {
  for (const auto& p : leg)
    if (path.empty() || (path.back() - p).norm() > 1e-9) path.push_back(p);
}

}  // namespace

Result<Route> plan_route(PointToPointPlanner& planner, const VolumetricMap& map, const FreeSpaceComponents& comps,
                         const Eigen::Vector3d& start, const Eigen::Vector3d& goal, std::span<const Portal> portals,
                         std::span<const KeepOut> keep_out, std::span<const double> entry_lifts_m,
                         std::span<const double> entry_standoffs_m) {
  return geometry::guarded<Route>(Status::internal_error, "route: plan", [&]() -> Result<Route> {
  using R = Result<Route>;
  if (!start.allFinite() || !goal.allFinite()) return R::failure(Status::invalid_argument, "route: non-finite start or goal");
  Route out;
  const int c0 = comps.at(start), c1 = comps.at(goal);
  auto direct = [&]() -> R {
    auto p = planner.plan(map, start, goal, keep_out);
    if (p.status == Status::start_not_free) return R::failure(p.status, "route: " + p.message);
    if (!p) {
      out.reason = "direct: " + p.message;
      return R::success(std::move(out));
    }
    out.reachable = true;
    out.waypoints = std::move(p.value().waypoints);
    out.length_m = p.value().length_m;
    std::ostringstream s;
    s << "direct, " << out.length_m << " m";
    out.reason = s.str();
    return R::success(std::move(out));
  };
  if (c0 < 0 || c1 < 0 || c0 == c1) return direct();

  // Breadth first over components, an edge per portal whose two alignment points lie in different ones.
  struct Edge {
    int to;
    std::size_t portal;
    int enter_side;  // 0: enter at p0 and leave at p1
  };
  // Where a route meets a portal on one side: the alignment point, or (a wall portal whose point has no
  // room for the planner's sphere, or lies in no component) the first point with room straight above or
  // below it, on the axis nearer or farther, or above or below one of those. `end` is where the leg
  // ends, `axis` where the straight pass starts (or, leaving, ends), `comp` their component.
  struct Side {
    Eigen::Vector3d end, axis;
    int comp;
  };
  const auto& pc = planner.config();
  const double r = pc.robot_radius_m + pc.safety_margin_m;
  auto side_of = [&](const Portal& portal, const Eigen::Vector3d& at_l) -> Side {
    const int c = comps.at(at_l);
    if ((c >= 0 && map.sphere_free(at_l, r)) || std::abs(portal.opening.normal.normalized().z()) > 0.5) return {at_l, at_l, c};
    const Eigen::Vector3d axis = (at_l - portal.opening.center_m).normalized();
    std::vector<double> standoffs{portal.standoff_m};
    for (double l : entry_standoffs_m)
      if (std::isfinite(l) && l > 0.0) standoffs.push_back(l);
    for (double l : standoffs) {
      const Eigen::Vector3d a = portal.opening.center_m + l * axis;
      std::vector<Eigen::Vector3d> tries;
      if (l != portal.standoff_m) tries.push_back(a);
      for (double lift : entry_lifts_m)
        if (std::isfinite(lift)) tries.push_back(a + lift * Eigen::Vector3d::UnitZ());
      for (const auto& p : tries)
        if (const int cp = comps.at(p); cp >= 0 && (c < 0 || cp == c) && map.sphere_free(p, r)) return {p, a, cp};
    }
    return {at_l, at_l, c};
  };
  std::vector<std::array<Side, 2>> sides;  // per portal: its p0 and p1 sides
  std::vector<std::vector<Edge>> adj(static_cast<std::size_t>(comps.count()));
  for (std::size_t i = 0; i < portals.size(); ++i) {
    auto pts = alignment_points(portals[i].opening, portals[i].standoff_m);
    sides.push_back({Side{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), -1}, Side{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), -1}});
    if (!pts) continue;
    sides.back() = {side_of(portals[i], pts.value().p0), side_of(portals[i], pts.value().p1)};
    const int a = sides.back()[0].comp, b = sides.back()[1].comp;
    if (a < 0 || b < 0 || a == b) continue;
    adj[static_cast<std::size_t>(a)].push_back({b, i, 0});
    adj[static_cast<std::size_t>(b)].push_back({a, i, 1});
  }
  std::vector<int> prev(adj.size(), -1);
  std::vector<Edge> via(adj.size(), Edge{-1, 0, 0});
  std::deque<int> queue{c0};
  prev[static_cast<std::size_t>(c0)] = c0;
  while (!queue.empty() && prev[static_cast<std::size_t>(c1)] < 0) {
    const int c = queue.front();
    queue.pop_front();
    for (const auto& e : adj[static_cast<std::size_t>(c)])
      if (prev[static_cast<std::size_t>(e.to)] < 0) {
        prev[static_cast<std::size_t>(e.to)] = c;
        via[static_cast<std::size_t>(e.to)] = e;
        queue.push_back(e.to);
      }
  }
  if (prev[static_cast<std::size_t>(c1)] < 0) {
    std::ostringstream s;
    s << "no route: the goal " << where(goal) << " is in free-space component " << c1 << ", the start in " << c0 << ", and no "
      << "sequence of the " << portals.size() << " traversed manholes joins them";
    out.reason = s.str();
    out.joined = false;
    return R::success(std::move(out));
  }
  std::vector<Edge> seq;
  for (int c = c1; c != c0; c = prev[static_cast<std::size_t>(c)]) seq.insert(seq.begin(), via[static_cast<std::size_t>(c)]);

  Eigen::Vector3d at = start;
  std::ostringstream s;
  s << "via manhole portal";
  for (const auto& e : seq) {
    const Side& in = sides[e.portal][e.enter_side == 0 ? 0 : 1];
    const Side& out_side = sides[e.portal][e.enter_side == 0 ? 1 : 0];
    const Eigen::Vector3d& end = in.end;
    const Eigen::Vector3d& entry = in.axis;
    const Eigen::Vector3d& exit = out_side.axis;
    auto leg = planner.plan(map, at, end, keep_out);
    if (leg.status == Status::start_not_free && out.waypoints.empty()) return R::failure(leg.status, "route: " + leg.message);
    if (!leg) {
      out.waypoints.clear();
      out.reason = "route leg to portal " + std::to_string(e.portal) + ": " + leg.message;
      return R::success(std::move(out));
    }
    append(out.waypoints, leg.value().waypoints);
    append(out.waypoints, {entry, portals[e.portal].opening.center_m, exit});
    out.portals.push_back(e.portal);
    s << " " << e.portal;
    at = exit;
  }
  auto last = planner.plan(map, at, goal, keep_out);
  if (!last) {
    out.waypoints.clear();
    out.portals.clear();
    out.reason = "route: last leg: " + last.message;
    return R::success(std::move(out));
  }
  append(out.waypoints, last.value().waypoints);
  out.reachable = true;
  for (std::size_t i = 1; i < out.waypoints.size(); ++i) out.length_m += (out.waypoints[i] - out.waypoints[i - 1]).norm();
  s << ": " << out.length_m << " m";
  out.reason = s.str();
  return R::success(std::move(out));
});
}

}  // namespace manhole::planning
