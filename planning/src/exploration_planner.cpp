// SPDX-License-Identifier: GPL-3.0-or-later
// FLANN (vertex neighbourhoods) and Boost.Graph (Dijkstra) stay in this file.
#include <manhole/geometry/guarded.hpp>
#include <manhole/planning/exploration_planner.hpp>
#include <manhole/geometry/random.hpp>
#include <manhole/geometry/rigid_pose.hpp>

#include "voxel_queries.hpp"

#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/dijkstra_shortest_paths.hpp>
#include <flann/algorithms/dist.h>
#include <flann/algorithms/kdtree_single_index.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <sstream>

namespace manhole::planning {

namespace {

std::string bad(const char* member, double value, const char* why) {
  std::ostringstream s;
  s << member << " = " << value << ": " << why;
  return s.str();
}

bool positive(double v) { return std::isfinite(v) && v > 0.0; }

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// Uniform in [0, 1): geometry::uniform_unit, the same numbers on every standard library (unlike
// std::uniform_real_distribution, whose mapping is implementation-defined).
double unit(std::mt19937_64& rng) { return geometry::uniform_unit(rng); }

// Exact nearest and radius queries over the vertices: a FLANN kd-tree over the first `built_` ones,
// rebuilt every `batch` additions, plus a linear scan of the few added since (FLANN 1.9's
// KDTreeSingleIndex rebuilds on every addPoints).
class VertexIndex {
 public:
  explicit VertexIndex(std::size_t capacity) { coords_.reserve(3 * capacity); }
  void add(const Eigen::Vector3d& p) {
    coords_.insert(coords_.end(), {p.x(), p.y(), p.z()});
    if (size() - built_ >= batch) rebuild();
  }
  [[nodiscard]] std::size_t size() const noexcept { return coords_.size() / 3; }
  [[nodiscard]] Eigen::Vector3d at(std::size_t i) const { return {coords_[3 * i], coords_[3 * i + 1], coords_[3 * i + 2]}; }

  // Nearest vertex and its squared distance.
  std::pair<std::size_t, double> nearest(const Eigen::Vector3d& q) {
    std::size_t best = 0;
    double best_d2 = std::numeric_limits<double>::infinity();
    if (tree_) {
      std::vector<std::vector<std::size_t>> idx;
      std::vector<std::vector<double>> d2;
      flann::Matrix<double> qm(const_cast<double*>(q.data()), 1, 3);
      tree_->knnSearch(qm, idx, d2, 1, flann::SearchParams(-1, 0.0f, false));
      if (!idx.empty() && !idx[0].empty()) {
        best = idx[0][0];
        best_d2 = d2[0][0];
      }
    }
    for (std::size_t i = built_; i < size(); ++i) {
      const double d = (at(i) - q).squaredNorm();
      if (d < best_d2 || (d == best_d2 && i < best)) {
        best = i;
        best_d2 = d;
      }
    }
    return {best, best_d2};
  }
  // Every vertex within r, ascending index.
  std::vector<std::size_t> within(const Eigen::Vector3d& q, double r) {
    std::vector<std::size_t> out;
    if (tree_) {
      std::vector<std::vector<std::size_t>> idx;
      std::vector<std::vector<double>> d2;
      flann::Matrix<double> qm(const_cast<double*>(q.data()), 1, 3);
      tree_->radiusSearch(qm, idx, d2, static_cast<float>(r * r), flann::SearchParams(-1, 0.0f, false));
      if (!idx.empty()) out = idx[0];
    }
    for (std::size_t i = built_; i < size(); ++i)
      if ((at(i) - q).squaredNorm() <= r * r) out.push_back(i);
    std::sort(out.begin(), out.end());
    return out;
  }

 private:
  static constexpr std::size_t batch = 32;
  void rebuild() {
    built_ = size();
    flann::Matrix<double> data(coords_.data(), built_, 3);
    tree_ = std::make_unique<flann::KDTreeSingleIndex<flann::L2_Simple<double>>>(
        data, flann::KDTreeSingleIndexParams(/*leaf_max_size=*/8, /*reorder=*/true));
    tree_->buildIndex();
  }
  std::vector<double> coords_;
  std::size_t built_ = 0;
  std::unique_ptr<flann::KDTreeSingleIndex<flann::L2_Simple<double>>> tree_;
};

}  // namespace

std::string PlannerConfig::validate() const {
  if (!local_box_half_m.allFinite() || (local_box_half_m.array() <= 0.0).any())
    return "local_box_half_m: every half extent must be finite and > 0";
  if (!std::isfinite(edge_min_m) || edge_min_m < 0.0) return bad("edge_min_m", edge_min_m, "must be finite and >= 0");
  if (!positive(edge_max_m) || edge_max_m <= edge_min_m) return bad("edge_max_m", edge_max_m, "must be > edge_min_m");
  if (!std::isfinite(rrg_radius_m) || rrg_radius_m < 0.0) return bad("rrg_radius_m", rrg_radius_m, "must be finite and >= 0");
  if (max_rrg_neighbours < 0) return bad("max_rrg_neighbours", max_rrg_neighbours, "must be >= 0");
  if (max_vertices < 2 || max_vertices > 100000) return bad("max_vertices", max_vertices, "must be in [2, 100000]");
  if (max_samples < 1 || max_samples > 10000000) return bad("max_samples", max_samples, "must be in [1, 1e7]");
  if (!positive(robot_radius_m)) return bad("robot_radius_m", robot_radius_m, "must be finite and > 0");
  if (!std::isfinite(safety_margin_m) || safety_margin_m < 0.0) return bad("safety_margin_m", safety_margin_m, "must be finite and >= 0");
  if (!positive(gain_range_m)) return bad("gain_range_m", gain_range_m, "must be finite and > 0");
  if (!positive(gain_azimuth_step_deg) || gain_azimuth_step_deg > 360.0)
    return bad("gain_azimuth_step_deg", gain_azimuth_step_deg, "must be in (0, 360]");
  if (!positive(gain_elevation_step_deg) || gain_elevation_step_deg > 180.0)
    return bad("gain_elevation_step_deg", gain_elevation_step_deg, "must be in (0, 180]");
  if (!std::isfinite(gain_elevation_half_fov_deg) || gain_elevation_half_fov_deg < 0.0 || gain_elevation_half_fov_deg > 90.0)
    return bad("gain_elevation_half_fov_deg", gain_elevation_half_fov_deg, "must be in [0, 90]");
  if (!std::isfinite(distance_decay_per_m) || distance_decay_per_m < 0.0)
    return bad("distance_decay_per_m", distance_decay_per_m, "must be finite and >= 0");
  if (!std::isfinite(frontier_unknown_fraction) || frontier_unknown_fraction <= 0.0 || frontier_unknown_fraction >= 1.0)
    return bad("frontier_unknown_fraction", frontier_unknown_fraction, "must be in (0, 1)");
  if (frontier_min_unknown < 0) return bad("frontier_min_unknown", frontier_min_unknown, "must be >= 0");
  if (!positive(max_path_length_m)) return bad("max_path_length_m", max_path_length_m, "must be finite and > 0");
  if (!std::isfinite(keep_out_margin_m) || keep_out_margin_m < 0.0)
    return bad("keep_out_margin_m", keep_out_margin_m, "must be finite and >= 0");
  return {};
}

struct ExplorationPlanner::Impl {
  PlannerConfig config;
  std::mt19937_64 rng;
  std::vector<Eigen::Vector3d> rays;  // unit gain-ray directions

  explicit Impl(const PlannerConfig& c) : config(c), rng(c.seed) {
    const double deg = std::numbers::pi / 180.0;
    const int n_az = std::max(1, static_cast<int>(std::floor(360.0 / c.gain_azimuth_step_deg + 1e-9)));
    const int n_el = std::max(1, static_cast<int>(std::floor(2.0 * c.gain_elevation_half_fov_deg / c.gain_elevation_step_deg + 1e-9)) + 1);
    for (int e = 0; e < n_el; ++e) {
      const double el = n_el == 1 ? 0.0 : (-c.gain_elevation_half_fov_deg + 2.0 * c.gain_elevation_half_fov_deg * e / (n_el - 1)) * deg;
      for (int a = 0; a < n_az; ++a) {
        const double az = (360.0 * a / n_az) * deg;
        rays.emplace_back(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      }
    }
  }
  [[nodiscard]] double check_radius() const noexcept { return config.robot_radius_m + config.safety_margin_m; }

  // Gain rays start at the centre of the vertex's voxel, so every vertex walks the same voxel offsets:
  // they are traced once (exact traversal, as OccupancyGrid::cast) and replayed per vertex as linear
  // index offsets into the snapshot. The volumetric gain is an estimate of what the sensor would see;
  // moving its origin by at most half a voxel diagonal changes it no more than the sensor's own pose
  // error would.
  std::vector<std::vector<Eigen::Vector3i>> templates;
  double template_res = -1.0;
  int template_extent = 0;  // largest |offset| per axis

  void build_templates(double res) {
    if (res == template_res) return;
    templates.clear();
    template_extent = 0;
    const Eigen::Vector3d o = Eigen::Vector3d::Constant(0.5 * res);
    for (const auto& d : rays) {
      std::vector<Eigen::Vector3i> cells;
      Eigen::Vector3i i = Eigen::Vector3i::Zero();
      int step[3];
      double t_max[3], t_delta[3];
      for (int a = 0; a < 3; ++a) {
        if (d[a] > 0.0) {
          step[a] = 1;
          t_max[a] = (res - o[a]) / d[a];
          t_delta[a] = res / d[a];
        } else if (d[a] < 0.0) {
          step[a] = -1;
          t_max[a] = (0.0 - o[a]) / d[a];
          t_delta[a] = -res / d[a];
        } else {
          step[a] = 0;
          t_max[a] = t_delta[a] = std::numeric_limits<double>::infinity();
        }
      }
      double t = 0.0;
      while (t <= config.gain_range_m) {
        cells.push_back(i);
        template_extent = std::max(template_extent, i.cwiseAbs().maxCoeff());
        int a = t_max[1] < t_max[0] ? 1 : 0;
        if (t_max[2] < t_max[a]) a = 2;
        t = t_max[a];
        t_max[a] += t_delta[a];
        i[a] += step[a];
      }
      templates.push_back(std::move(cells));
    }
    template_res = res;
  }

  GraphVertex gain(const OccupancyGrid& grid, const Eigen::Vector3d& p) {
    const double res = grid.resolution_m();
    build_templates(res);
    GraphVertex v;
    v.position_m = p;
    const Eigen::Vector3i base = voxel_index(p, res);
    const Eigen::Vector3i lo = base - Eigen::Vector3i::Constant(template_extent), hi = base + Eigen::Vector3i::Constant(template_extent);
    const bool inside = grid.linear(lo) >= 0 && grid.linear(hi) >= 0;
    int free = 0;
    if (inside) {
      // Every offset stays in the grid: no bounds tests.
      const VoxelState* s = grid.states().data() + grid.linear(base);
      const std::ptrdiff_t sy = grid.dims().x(), sz = static_cast<std::ptrdiff_t>(grid.dims().x()) * grid.dims().y();
      for (const auto& cells : templates)
        for (const auto& c : cells) {
          const VoxelState st = s[c.x() + sy * c.y() + sz * c.z()];
          if (st == VoxelState::occupied) break;
          if (st == VoxelState::free) ++free; else ++v.unknown;
        }
    } else {
      for (const auto& cells : templates)
        for (const auto& c : cells) {
          const std::ptrdiff_t i = grid.linear(base + c);
          if (i < 0) break;  // left the grid (and so the map's bounds or the local region)
          const VoxelState st = grid.states()[static_cast<std::size_t>(i)];
          if (st == VoxelState::occupied) break;
          if (st == VoxelState::free) ++free; else ++v.unknown;
        }
    }
    const int seen = v.unknown + free;
    v.unknown_fraction = seen > 0 ? static_cast<double>(v.unknown) / seen : 0.0;
    v.gain = v.unknown * res * res * res;
    v.frontier = v.unknown_fraction >= config.frontier_unknown_fraction && v.unknown >= config.frontier_min_unknown;
    return v;
  }

  // An edge a→b is refused when it crosses a keep-out opening's plane inside the rectangle grown by R,
  // or ends within R of the (grown) rectangle's slab. Starting inside is allowed: a robot that came near
  // an opening before it was detected can back away.
  bool keep_out_ok(const Eigen::Vector3d& a, const Eigen::Vector3d& b, std::span<const KeepOut> keep_out) const noexcept {
    return keep_out_clear(a, b, keep_out, check_radius() + config.keep_out_margin_m);
  }
};

bool keep_out_clear(const Eigen::Vector3d& a, const Eigen::Vector3d& b, std::span<const KeepOut> keep_out, double R) noexcept {
  if (!a.allFinite() || !b.allFinite() || !std::isfinite(R)) return false;
  for (const auto& k : keep_out) {
    // A normal of zero or non-finite length gives no plane: the keep-out is skipped (there is no side
    // to keep the robot on). Eigen's normalized() leaves a zero vector zero, so the length is checked.
    const double n_len = k.normal.norm();
    if (!(n_len > 1e-9) || !std::isfinite(n_len) || !k.center_m.allFinite() || !k.width_axis.allFinite() ||
        !std::isfinite(k.width_m) || !std::isfinite(k.height_m))
      continue;
    const Eigen::Vector3d n = k.normal / n_len;
    const Eigen::Vector3d w_in = k.width_axis - k.width_axis.dot(n) * n;
    const double w_len = w_in.norm();
    // A width axis of zero length or along the normal gives no orientation in the plane: the opening
    // is then kept out as the disc that holds the rectangle in any orientation (half its diagonal),
    // not as the whole plane.
    const bool oriented = w_len > 1e-9 && std::isfinite(w_len);
    const Eigen::Vector3d w = oriented ? Eigen::Vector3d(w_in / w_len) : Eigen::Vector3d::Zero();
    const Eigen::Vector3d h = n.cross(w);
    const double hu = 0.5 * k.width_m + R, hv = 0.5 * k.height_m + R;
    const double disc = 0.5 * std::hypot(k.width_m, k.height_m) + R;
    auto in_rect = [&](const Eigen::Vector3d& x) {
      const Eigen::Vector3d d = x - k.center_m;
      if (!oriented) return (d - d.dot(n) * n).norm() <= disc;
      return std::abs(d.dot(w)) <= hu && std::abs(d.dot(h)) <= hv;
    };
    const double sa = n.dot(a - k.center_m), sb = n.dot(b - k.center_m);
    if (std::abs(sb) <= R && in_rect(b)) return false;
    // A crossing is a strict change of side: a robot exactly on the plane (inside the grown slab, as
    // near before the opening was detected) may leave it, like any start inside the slab.
    if ((sa < 0.0 && sb > 0.0) || (sa > 0.0 && sb < 0.0)) {
      const Eigen::Vector3d x = a + (b - a) * (sa / (sa - sb));
      if (in_rect(x)) return false;
    }
  }
  return true;
}

ExplorationPlanner::ExplorationPlanner() : impl_(std::make_unique<Impl>(PlannerConfig{})) {}
ExplorationPlanner::ExplorationPlanner(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ExplorationPlanner::~ExplorationPlanner() = default;
ExplorationPlanner::ExplorationPlanner(ExplorationPlanner&&) noexcept = default;
ExplorationPlanner& ExplorationPlanner::operator=(ExplorationPlanner&&) noexcept = default;

Result<ExplorationPlanner> ExplorationPlanner::create(PlannerConfig config) {
  return geometry::guarded<ExplorationPlanner>(Status::internal_error, "planner: create", [&]() -> Result<ExplorationPlanner> {
  if (auto why = config.validate(); !why.empty())
    return Result<ExplorationPlanner>::failure(Status::invalid_config, "planner: " + why);
  return Result<ExplorationPlanner>::success(ExplorationPlanner(std::make_unique<Impl>(config)));
});
}

const PlannerConfig& ExplorationPlanner::config() const noexcept { return impl_->config; }
double ExplorationPlanner::check_radius_m() const noexcept { return impl_->check_radius(); }

GraphVertex ExplorationPlanner::gain_at(const VolumetricMap& map, const Eigen::Vector3d& p) const {
  const Eigen::Vector3d reach = Eigen::Vector3d::Constant(impl_->config.gain_range_m + 2.0 * map.resolution_m());
  return impl_->gain(map.snapshot(Eigen::AlignedBox3d(p - reach, p + reach)), p);
}
GraphVertex ExplorationPlanner::gain_at(const OccupancyGrid& grid, const Eigen::Vector3d& p) const {
  return impl_->gain(grid, p);
}

bool ExplorationPlanner::clear_of_keep_out(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                           std::span<const KeepOut> keep_out) const noexcept {
  return impl_->keep_out_ok(a, b, keep_out);
}

Result<PlanResult> ExplorationPlanner::plan(const VolumetricMap& map, const RobotState& state,
                                            std::span<const KeepOut> keep_out) {
  return geometry::guarded<PlanResult>(Status::internal_error, "planner: plan", [&]() -> Result<PlanResult> {
  using R = Result<PlanResult>;
  const auto t_start = std::chrono::steady_clock::now();
  Impl& m = *impl_;
  const PlannerConfig& c = m.config;
  if (!state.position_m.allFinite() || !std::isfinite(state.yaw_rad))
    return R::failure(Status::invalid_argument, "planner: the robot state is not finite");
  const Eigen::Vector3d start = state.position_m;
  PlanResult out;

  // 1. Dense snapshot of the local box (plus what the gain rays and spheres reach), clipped to the bounds.
  const Eigen::AlignedBox3d bounds = map.bounds();
  Eigen::AlignedBox3d sample_box(start - c.local_box_half_m, start + c.local_box_half_m);
  sample_box = sample_box.intersection(bounds);
  const double reach = c.gain_range_m + check_radius_m() + map.resolution_m();
  Eigen::AlignedBox3d region(sample_box.min() - Eigen::Vector3d::Constant(reach), sample_box.max() + Eigen::Vector3d::Constant(reach));
  auto t0 = std::chrono::steady_clock::now();
  OccupancyGrid grid = map.snapshot(region);
  // Every sphere this iteration checks has at most the segment check's covering radius at step = res.
  grid.prepare_clearance(std::sqrt(check_radius_m() * check_radius_m() + 0.25 * map.resolution_m() * map.resolution_m()));
  out.snapshot_ms = ms_since(t0);
  {
    std::size_t known = 0;
    for (const auto st : grid.states()) known += st != VoxelState::unknown;
    const double res3 = map.resolution_m() * map.resolution_m() * map.resolution_m();
    out.explored_volume_m3 = static_cast<double>(known) * res3;
  }

  // 2. The robot's vertex. If its checked sphere (radius + margin) is not free — the robot was pushed
  // near a wall, the map changed under it (a wall voxel that grazing rays had cleared is occupied
  // again), or drift moved the map — the largest of robot radius, 0.75, 0.5, 0.25 of it and 0 at which
  // it is free is reported, and its first edges may back away (never approach: SAF-001's start rule)
  // to vertices that pass the full check. Only a centre in a voxel that is not free (for an occupied
  // voxel with a surface: behind its surface's plane, MapConfig::surface_voxels) is start_not_free.
  const double rc = check_radius_m();
  const double root_radius = detail::free_radius_ladder(grid, start, rc, c.robot_radius_m);
  if (root_radius < 0.0) {
    std::ostringstream s;
    s << "planner: start not free: the robot's centre (" << start.x() << ", " << start.y() << ", " << start.z()
      << ") is in a voxel that is " << to_string(grid.state(start))
      << (grid.state(start) == VoxelState::occupied && grid.surface_at(voxel_index(start, map.resolution_m())) != nullptr
              ? " (within its surface's occupied part)"
              : "");
    return R::failure(Status::start_not_free, s.str());
  }

  // 3. Random geometric graph.
  t0 = std::chrono::steady_clock::now();
  using Graph = boost::adjacency_list<boost::vecS, boost::vecS, boost::undirectedS, boost::no_property,
                                      boost::property<boost::edge_weight_t, double>>;
  Graph g(1);
  VertexIndex index(static_cast<std::size_t>(c.max_vertices));
  index.add(start);
  // The root's edges, when its sphere is not free, follow SAF-001's start rule (path_seen_free's): they
  // may back away from what the robot is already too close to, never approach it.
  auto edge_ok = [&](std::size_t from, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return from == 0 && root_radius < rc ? grid.segment_free_leaving(a, b, rc) : grid.segment_free(a, b, rc);
  };
  const Eigen::Vector3d lo = sample_box.min(), span = sample_box.sizes();
  for (int s = 0; s < c.max_samples && static_cast<int>(index.size()) < c.max_vertices; ++s) {
    ++out.samples;
    // One statement per draw: a constructor's arguments are evaluated in an unspecified order, so three
    // draws in one call differ between compilers. z, y, x is the order GCC evaluated them in when they were
    // one call, kept so that a seed still samples the vertices it sampled before.
    Eigen::Vector3d p;
    p.z() = lo.z() + span.z() * unit(m.rng);
    p.y() = lo.y() + span.y() * unit(m.rng);
    p.x() = lo.x() + span.x() * unit(m.rng);
    if (!grid.sphere_free(p, rc)) {
      ++out.rejected_not_free;
      continue;
    }
    auto [near, d2] = index.nearest(p);
    const Eigen::Vector3d q = index.at(near);
    double d = std::sqrt(d2);
    if (d > c.edge_max_m) {
      p = q + (p - q) * (c.edge_max_m / d);
      d = c.edge_max_m;
      if (!grid.sphere_free(p, rc)) {
        ++out.rejected_not_free;
        continue;
      }
    }
    if (d < c.edge_min_m) continue;
    if (!m.keep_out_ok(q, p, keep_out)) {
      ++out.rejected_keep_out;
      continue;
    }
    if (!edge_ok(near, q, p)) {
      ++out.rejected_edge;
      continue;
    }
    const std::size_t v = boost::add_vertex(g);
    boost::add_edge(near, v, d, g);
    // RRG: more edges to neighbours (not the one just joined).
    auto neighbours = index.within(p, c.rrg_radius_m);
    std::stable_sort(neighbours.begin(), neighbours.end(), [&](std::size_t x, std::size_t y) {
      return (index.at(x) - p).squaredNorm() < (index.at(y) - p).squaredNorm();
    });
    int linked = 0;
    for (std::size_t u : neighbours) {
      if (u == near) continue;
      if (linked >= c.max_rrg_neighbours) break;
      ++linked;
      const Eigen::Vector3d w = index.at(u);
      const double du = (w - p).norm();
      if (du < c.edge_min_m || du > c.edge_max_m) continue;
      if (!m.keep_out_ok(w, p, keep_out)) {
        ++out.rejected_keep_out;
        continue;
      }
      if (edge_ok(u, w, p)) boost::add_edge(u, v, du, g);
    }
    index.add(p);
  }
  out.graph_ms = ms_since(t0);
  out.vertices = index.size();
  out.edges = boost::num_edges(g);

  // 4. Gains.
  t0 = std::chrono::steady_clock::now();
  out.graph.reserve(index.size());
  for (std::size_t i = 0; i < index.size(); ++i) out.graph.push_back(m.gain(grid, index.at(i)));
  out.gain_ms = ms_since(t0);
  for (const auto& v : out.graph) {
    out.max_unknown_fraction = std::max(out.max_unknown_fraction, v.unknown_fraction);
    if (v.frontier) ++out.frontier_vertices;
  }
  auto edges = boost::edges(g);
  for (auto it = edges.first; it != edges.second; ++it)
    out.graph_edges.emplace_back(boost::source(*it, g), boost::target(*it, g));

  // 5. Shortest paths and path gains.
  t0 = std::chrono::steady_clock::now();
  const std::size_t n = index.size();
  std::vector<std::size_t> pred(n);
  std::vector<double> dist(n, std::numeric_limits<double>::infinity());
  boost::dijkstra_shortest_paths(g, 0, boost::predecessor_map(pred.data()).distance_map(dist.data()));
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return dist[a] < dist[b]; });
  for (std::size_t i : order) {
    auto& v = out.graph[i];
    v.distance_m = dist[i];
    if (!std::isfinite(dist[i])) continue;
    const double own = v.gain * std::exp(-c.distance_decay_per_m * dist[i]);
    v.path_gain = (i == 0 ? 0.0 : out.graph[pred[i]].path_gain) + own;
  }
  out.search_ms = ms_since(t0);

  std::ostringstream why;
  if (n < 2) {
    // A graph of the robot alone says nothing about the rest of the volume: not "explored".
    why << "planner: no vertex: none of " << out.samples << " samples joined the robot's vertex (" << out.rejected_not_free
        << " not free, " << out.rejected_edge << " with a blocked edge, " << out.rejected_keep_out << " by a keep-out; robot sphere "
        << (root_radius < rc ? "free only at radius " + std::to_string(root_radius) + " m" : std::string("free")) << ")";
    return R::failure(Status::no_vertex, why.str());
  }
  if (out.frontier_vertices == 0) {
    out.explored = true;
    why << "exploration complete: no frontier among " << n << " vertices (max unknown fraction "
        << out.max_unknown_fraction << " < " << c.frontier_unknown_fraction << " or fewer than " << c.frontier_min_unknown
        << " unknown voxels); explored volume " << out.explored_volume_m3 << " m3";
    out.reason = why.str();
    out.time_ms = ms_since(t_start);
    return R::success(std::move(out));
  }
  std::size_t best = 0;
  for (std::size_t i = 1; i < n; ++i)
    if (std::isfinite(dist[i]) && out.graph[i].path_gain > out.graph[best].path_gain) best = i;
  if (best == 0 || !(out.graph[best].path_gain > 0.0)) {
    why << "planner: no path: " << out.frontier_vertices << " frontier vertices but no reachable vertex with positive gain";
    return R::failure(Status::no_path, why.str());
  }
  out.best_path_gain = out.graph[best].path_gain;

  // 6. The path to the best vertex, cut at max_path_length_m.
  std::vector<Eigen::Vector3d> pts;
  for (std::size_t v = best; v != 0; v = pred[v]) pts.push_back(index.at(v));
  pts.push_back(start);
  std::reverse(pts.begin(), pts.end());
  double yaw = state.yaw_rad, length = 0.0;
  out.path.push_back({start, yaw});
  for (std::size_t i = 1; i < pts.size(); ++i) {
    Eigen::Vector3d a = pts[i - 1], b = pts[i];
    double seg = (b - a).norm();
    bool cut = false;
    if (length + seg > c.max_path_length_m) {
      b = a + (b - a) * ((c.max_path_length_m - length) / seg);
      seg = c.max_path_length_m - length;
      cut = true;
    }
    yaw = geometry::heading_rad(b - a, yaw);
    out.path.push_back({b, yaw});
    length += seg;
    if (cut) break;
  }
  out.path_length_m = length;
  why << "best path gain " << out.best_path_gain << " to vertex " << best << " (" << out.frontier_vertices
      << " frontier vertices of " << n << ", max unknown fraction " << out.max_unknown_fraction << ")";
  out.reason = why.str();
  out.time_ms = ms_since(t_start);
  return R::success(std::move(out));
});
}

}  // namespace manhole::planning
