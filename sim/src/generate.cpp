// SPDX-License-Identifier: GPL-3.0-or-later
// Seeded ship-sized ballast tanks (generate.hpp). Every coordinate is rounded to whole millimetres, so
// that the YAML is short and a face two compartments share is one and the same double in both.
#include "intervals.hpp"
#include <manhole/sim/generate.hpp>

#include <manhole/geometry/random.hpp>

#include "world_geometry.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <deque>
#include <new>
#include <numeric>
#include <random>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace manhole::sim {
namespace {

using Vec = Eigen::Vector3d;

/// The robot the generator judges "narrow" and "passable" against (RMF-Owl, the mission's margin).
constexpr double kRobotRadiusM = 0.19;
constexpr double kRobotMarginM = 0.03;

double mm(double v) { return std::round(v * 1000.0) / 1000.0; }

/// An axis-aligned box [lo, hi] [m].
struct Box {
  Vec lo = Vec::Zero();
  Vec hi = Vec::Zero();
};

/// Positive-volume overlap.
bool overlaps(const Box& a, const Box& b) {
  return (a.lo.array() < b.hi.array() - 1e-9).all() && (b.lo.array() < a.hi.array() - 1e-9).all();
}

using detail::cut_interval;

/// The world-axis extents of an unrotated opening on a plate normal to `axis`: width horizontal on a
/// vertical plate (along y on an x plate, along x on a y plate), height vertical; along x and y on a
/// horizontal plate (scenario.hpp).
Vec opening_extent(int axis, double width_m, double height_m) {
  Vec e = Vec::Zero();
  if (axis == 2) {
    e.x() = width_m;
    e.y() = height_m;
  } else {
    e[1 - axis] = width_m;
    e.z() = height_m;
  }
  return e;
}

/// The part of space no obstacle may enter: an opening's rectangle grown by `clearance_m` in its plate and
/// by `reach_m` along the normal on both sides.
Box keep_clear(const Vec& center, int axis, const Vec& extent, double clearance_m, double reach_m) {
  Vec half = 0.5 * extent;
  half.array() += clearance_m;
  half[axis] = reach_m;
  return {center - half, center + half};
}

/// One catalogue opening, upright (width ≤ height).
struct Size {
  double width_m = 0.6;
  double height_m = 0.8;
};
constexpr Size kStandard{0.6, 0.8}, kLarge{0.6, 1.2}, kSmallHole{0.4, 0.6}, kNarrow{0.32, 0.5};

/// A compartment as the generator knows it: where it sits in the layout (for the header comment).
struct Cell {
  CompartmentSpec spec;
  bool side = false;  ///< In a side-tank stack (else a double-bottom cell).
};

/// One opening while it is drawn.
struct Opening {
  std::size_t a = 0, b = 0;  ///< Compartment indices, a = between[0] (nearer the start).
  bool tree = false;
  ManholeSpec spec;
  int axis = 0;
  int sign = 1;              ///< b on the + side of a along axis.
  Vec extent = Vec::Zero();
  Box keep;
  bool wants_beyond = false;
  double beyond_distance_m = 0.0;
  double beyond_thickness_m = 0.0;
  int beyond_run = 0;        ///< Which in-plane axis the beyond obstacle runs along (0: u, 1: v).
};

class Generator {
 public:
  explicit Generator(const TankGeneratorConfig& c) : cfg_(c), rng_(c.seed) {}

  Scenario run();
  std::string summary() const { return summary_; }

 private:
  double unit() { return geometry::uniform_unit(rng_); }
  double real(double lo, double hi) { return geometry::uniform_real(rng_, lo, hi); }
  std::size_t index(std::size_t n) { return static_cast<std::size_t>(geometry::uniform_index(rng_, n)); }

  void layout();
  void openings();
  void place_opening(Opening& o);
  void beyond_obstacles();
  void recesses();
  void stiffeners();
  void pipes_and_brackets();
  /// True when `b` enters no keep-clear box (except `except`, an index into keep_).
  bool clear_of_keep(const Box& b, std::size_t except = static_cast<std::size_t>(-1)) const;
  /// `b` cut along `run_axis` around every keep-clear box it crosses; pieces ≥ 0.3 m, named id, ida, idb, ...
  void add_cut(const Box& b, int run_axis, const std::string& id);
  std::string make_summary() const;

  TankGeneratorConfig cfg_;
  std::mt19937_64 rng_;
  double half_ = 0.0;
  int nx_ = 0, ny_ = 0, k_db_ = 0, stacks_ = 0, levels_ = 0;
  double db_height_m_ = 0.0;
  std::vector<Cell> cells_;
  std::vector<Opening> open_;
  std::vector<Box> keep_;  ///< Per manhole (same index as open_), then recesses, then the start.
  Scenario s_;
  std::string summary_;
};

Scenario Generator::run() {
  half_ = 0.5 * cfg_.plate_thickness_m;
  s_.version = 1;
  s_.name = "generated-k" + std::to_string(cfg_.compartments) + "-seed" + std::to_string(cfg_.seed);
  s_.source = "generate --seed " + std::to_string(cfg_.seed) + " --compartments " + std::to_string(cfg_.compartments);
  s_.plate_thickness_m = cfg_.plate_thickness_m;
  layout();
  for (const auto& c : cells_) s_.compartments.push_back(c.spec);
  // The start: the middle of c1, the double-bottom cell at the origin.
  const auto& c1 = s_.compartments.front();
  for (int d = 0; d < 3; ++d) s_.start_m[d] = mm(0.5 * (c1.min_m[d] + c1.max_m[d]));
  openings();
  beyond_obstacles();
  recesses();
  keep_.push_back({s_.start_m - Vec::Constant(cfg_.start_clearance_m), s_.start_m + Vec::Constant(cfg_.start_clearance_m)});
  stiffeners();
  pipes_and_brackets();
  summary_ = make_summary();
  return s_;
}

void Generator::layout() {
  const int k = cfg_.compartments;
  // One draw per statement, in this order (the tank of a seed must not depend on argument order).
  const double share = real(cfg_.side_share_min, cfg_.side_share_max);
  int k_side = std::max(1, static_cast<int>(std::lround(share * k)));
  k_side = std::min(k_side, k - 2);
  k_db_ = k - k_side;
  const std::size_t row_choice = index(2);
  ny_ = k_db_ >= 8 ? 2 + static_cast<int>(row_choice) : 2;
  nx_ = (k_db_ + ny_ - 1) / ny_;
  // The columns whose outboard cell exists carry the stacks.
  int outboard = 0;
  for (int i = 0; i < nx_; ++i) outboard += i * ny_ + (ny_ - 1) < k_db_ ? 1 : 0;
  levels_ = 1 + static_cast<int>(index(static_cast<std::size_t>(cfg_.side_levels_max)));
  while ((k_side + levels_ - 1) / levels_ > outboard) ++levels_;
  levels_ = std::min(levels_, k_side);
  stacks_ = (k_side + levels_ - 1) / levels_;

  std::vector<double> xs{0.0}, ys{0.0}, zs{0.0};
  for (int i = 0; i < nx_; ++i) {
    const double len = real(cfg_.cell_length_min_m, cfg_.cell_length_max_m);
    xs.push_back(mm(xs.back() + len));
  }
  for (int j = 0; j < ny_; ++j) {
    const double wid = real(cfg_.cell_width_min_m, cfg_.cell_width_max_m);
    ys.push_back(mm(ys.back() + wid));
  }
  db_height_m_ = mm(real(cfg_.double_bottom_height_min_m, cfg_.double_bottom_height_max_m));
  zs.push_back(db_height_m_);
  for (int l = 0; l < levels_; ++l) {
    const double h = real(cfg_.side_level_height_min_m, cfg_.side_level_height_max_m);
    zs.push_back(mm(zs.back() + h));
  }
  for (int n = 0; n < k_db_; ++n) {
    const int i = n / ny_, j = n % ny_;
    Cell c;
    c.spec.id = "c" + std::to_string(cells_.size() + 1);
    c.spec.min_m = Vec(xs[static_cast<std::size_t>(i)], ys[static_cast<std::size_t>(j)], 0.0);
    c.spec.max_m = Vec(xs[static_cast<std::size_t>(i) + 1], ys[static_cast<std::size_t>(j) + 1], db_height_m_);
    cells_.push_back(std::move(c));
  }
  int left = k_side;
  for (int st = 0; st < stacks_; ++st) {
    const auto i = static_cast<std::size_t>(st);
    const auto j = static_cast<std::size_t>(ny_ - 1);
    for (int l = 0; l < levels_ && left > 0; ++l, --left) {
      Cell c;
      c.side = true;
      c.spec.id = "c" + std::to_string(cells_.size() + 1);
      c.spec.min_m = Vec(xs[i], ys[j], zs[static_cast<std::size_t>(l) + 1]);
      c.spec.max_m = Vec(xs[i + 1], ys[j + 1], zs[static_cast<std::size_t>(l) + 2]);
      cells_.push_back(std::move(c));
    }
  }
}

void Generator::openings() {
  const std::size_t n = cells_.size();
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = a + 1; b < n; ++b)
      if (detail::shared_face(cells_[a].spec, cells_[b].spec)) pairs.emplace_back(a, b);
  // A random spanning tree (Kruskal over a Fisher-Yates shuffle), then loops.
  std::vector<std::size_t> order(pairs.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  for (std::size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[index(i)]);
  std::vector<std::size_t> parent(n);
  std::iota(parent.begin(), parent.end(), std::size_t{0});
  const auto root = [&parent](std::size_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  std::vector<bool> tree(pairs.size(), false), chosen(pairs.size(), false);
  for (std::size_t e : order) {
    const std::size_t ra = root(pairs[e].first), rb = root(pairs[e].second);
    if (ra == rb) continue;
    parent[ra] = rb;
    tree[e] = chosen[e] = true;
  }
  for (std::size_t e = 0; e < pairs.size(); ++e) {
    const bool loop = unit() < cfg_.loop_probability;  // a draw for every pair, tree or not
    if (!tree[e] && loop) chosen[e] = true;
  }
  // Depth from c1 over the chosen pairs orders each `between` from the start outwards.
  std::vector<int> depth(n, -1);
  depth[0] = 0;
  std::deque<std::size_t> queue{0};
  while (!queue.empty()) {
    const std::size_t c = queue.front();
    queue.pop_front();
    for (std::size_t e = 0; e < pairs.size(); ++e) {
      if (!chosen[e]) continue;
      const std::size_t other = pairs[e].first == c ? pairs[e].second : pairs[e].second == c ? pairs[e].first : n;
      if (other == n || depth[other] >= 0) continue;
      depth[other] = depth[c] + 1;
      queue.push_back(other);
    }
  }
  for (std::size_t e = 0; e < pairs.size(); ++e) {
    if (!chosen[e]) continue;
    Opening o;
    o.a = pairs[e].first;
    o.b = pairs[e].second;
    if (depth[o.b] < depth[o.a]) std::swap(o.a, o.b);
    o.tree = tree[e];
    o.spec.id = "m" + std::to_string(open_.size() + 1);
    o.spec.between = {cells_[o.a].spec.id, cells_[o.b].spec.id};
    place_opening(o);
    keep_.push_back(o.keep);
    open_.push_back(std::move(o));
  }
}

void Generator::place_opening(Opening& o) {
  // Eleven draws per opening, whatever is used.
  const double kind = unit();
  const bool lying = unit() < 0.5;
  const bool rounded = unit() < cfg_.rounded_probability;
  const double radius_fraction = unit();
  const double pos_u = unit();
  const double pos_v = unit();
  const double level = unit();
  const double f = o.tree ? cfg_.tree_impassable_factor : 1.0;
  o.wants_beyond = unit() < f * cfg_.beyond_probability;
  o.beyond_distance_m = mm(real(cfg_.beyond_distance_min_m, cfg_.beyond_distance_max_m));
  o.beyond_thickness_m = mm(real(0.12, 0.25));
  o.beyond_run = static_cast<int>(index(2));

  const auto face = *detail::shared_face(cells_[o.a].spec, cells_[o.b].spec);
  o.axis = face.axis;
  o.sign = face.sign;
  Size size = kStandard;
  const double narrow = f * cfg_.narrow_probability, small = f * cfg_.small_hole_probability;
  if (kind < narrow)
    size = kNarrow;
  else if (kind < narrow + small)
    size = kSmallHole;
  else if (kind < narrow + small + cfg_.large_probability)
    size = kLarge;
  const int u = detail::axis_u(face.axis), v = detail::axis_v(face.axis);
  const double edge = half_ + cfg_.opening_margin_m;
  const auto fits = [&](const Vec& ext) {
    return ext[u] <= face.rect.hi.x() - face.rect.lo.x() - 2.0 * edge + 1e-9 && ext[v] <= face.rect.hi.y() - face.rect.lo.y() - 2.0 * edge + 1e-9;
  };
  double w = lying ? size.height_m : size.width_m, h = lying ? size.width_m : size.height_m;
  if (!fits(opening_extent(face.axis, w, h))) std::swap(w, h);
  if (!fits(opening_extent(face.axis, w, h))) {
    w = kStandard.width_m;  // fits every face the config's ranges allow (validate())
    h = kStandard.height_m;
  }
  o.spec.width_m = w;
  o.spec.height_m = h;
  o.spec.corner_radius_m = rounded ? mm(0.05 + radius_fraction * (0.5 * std::min(w, h) - 0.05)) : 0.0;
  o.extent = opening_extent(face.axis, w, h);
  Vec c = Vec::Zero();
  c[face.axis] = face.coord;
  const double lo_u = face.rect.lo.x() + edge + 0.5 * o.extent[u], hi_u = face.rect.hi.x() - edge - 0.5 * o.extent[u];
  const double lo_v = face.rect.lo.y() + edge + 0.5 * o.extent[v], hi_v = face.rect.hi.y() - edge - 0.5 * o.extent[v];
  c[u] = mm(lo_u + pos_u * (hi_u - lo_u));
  c[v] = mm(lo_v + pos_v * (hi_v - lo_v));
  if (face.axis != 2) {
    // On a wall the vertical in-plane axis decides floor level / top of the wall / anywhere.
    const int vertical = u == 2 ? u : v;
    const double lo = vertical == u ? lo_u : lo_v, hi = vertical == u ? hi_u : hi_v;
    if (level < cfg_.floor_level_probability)
      c[vertical] = mm(lo);
    else if (level < cfg_.floor_level_probability + cfg_.top_level_probability)
      c[vertical] = mm(hi);
  }
  o.spec.center_m = c;
  o.keep = keep_clear(c, face.axis, o.extent, cfg_.keep_clear_m, cfg_.keep_clear_reach_m);
}

bool Generator::clear_of_keep(const Box& b, std::size_t except) const {
  for (std::size_t i = 0; i < keep_.size(); ++i)
    if (i != except && overlaps(b, keep_[i])) return false;
  return true;
}

void Generator::beyond_obstacles() {
  // After every opening is drawn, so that a beyond-obstacle keeps out of every other opening's corridor.
  for (std::size_t i = 0; i < open_.size(); ++i) {
    Opening& o = open_[i];
    if (!o.wants_beyond || !manhole_wide_enough(o.spec, kRobotRadiusM, kRobotMarginM)) {
      o.wants_beyond = false;
      continue;
    }
    const auto& far = cells_[o.b].spec;
    const int u = detail::axis_u(o.axis), v = detail::axis_v(o.axis);
    const int run = o.beyond_run == 0 ? u : v, across = run == u ? v : u;
    Box b;
    const double surface = o.spec.center_m[o.axis] + o.sign * half_;
    const double near = surface + o.sign * o.beyond_distance_m, other = near + o.sign * o.beyond_thickness_m;
    b.lo[o.axis] = mm(std::min(near, other));
    b.hi[o.axis] = mm(std::max(near, other));
    // A pipe stub across the opening's whole extent along `run` (0.1 m past it), centred on the axis.
    b.lo[run] = mm(std::max(far.min_m[run], o.spec.center_m[run] - 0.5 * o.extent[run] - 0.1));
    b.hi[run] = mm(std::min(far.max_m[run], o.spec.center_m[run] + 0.5 * o.extent[run] + 0.1));
    b.lo[across] = mm(o.spec.center_m[across] - 0.5 * o.beyond_thickness_m);
    b.hi[across] = mm(o.spec.center_m[across] + 0.5 * o.beyond_thickness_m);
    const Box start_box{s_.start_m - Vec::Constant(cfg_.start_clearance_m), s_.start_m + Vec::Constant(cfg_.start_clearance_m)};
    if (!clear_of_keep(b, i) || overlaps(b, start_box)) {
      o.wants_beyond = false;
      continue;
    }
    s_.obstacles.push_back({o.spec.id + "-beyond", b.lo, b.hi});
  }
  for (auto& o : open_) s_.manholes.push_back(o.spec);
}

void Generator::recesses() {
  const std::size_t n = cells_.size();
  for (std::size_t ci = 0; ci < n; ++ci) {
    const auto& c = cells_[ci].spec;
    // Ten draws per compartment, whatever is used.
    const bool wanted = unit() < cfg_.recess_probability;
    const double wall_pick = unit();
    const double kind = unit();
    const bool lying = unit() < 0.5;
    const bool rounded = unit() < cfg_.rounded_probability;
    const double radius_fraction = unit();
    const double pos_u = unit();
    const double pos_v = unit();
    const double depth = mm(real(0.1, 0.3));
    (void)unit();  // reserved, keeps ten draws per compartment
    if (!wanted) continue;
    // Outer walls: faces (−x, +x, −y, +y, −z, +z) no other compartment touches.
    std::vector<int> outer;
    for (int f = 0; f < 6; ++f) {
      const int axis = f / 2;
      const bool high = f % 2 == 1;
      bool touched = false;
      for (std::size_t k = 0; k < n && !touched; ++k) {
        if (k == ci) continue;
        const auto face = detail::shared_face(c, cells_[k].spec);
        touched = face && face->axis == axis && (face->sign > 0) == high;
      }
      if (!touched) outer.push_back(f);
    }
    if (outer.empty()) continue;
    const int f = outer[std::min(outer.size() - 1, static_cast<std::size_t>(wall_pick * static_cast<double>(outer.size())))];
    const int axis = f / 2;
    const bool high = f % 2 == 1;
    const Size size = kind < 0.5 ? kStandard : kind < 0.75 ? kLarge : kSmallHole;
    double w = lying ? size.height_m : size.width_m, h = lying ? size.width_m : size.height_m;
    const int u = detail::axis_u(axis), v = detail::axis_v(axis);
    const double edge = half_ + cfg_.opening_margin_m;
    const auto fits = [&](const Vec& ext) {
      return ext[u] <= c.max_m[u] - c.min_m[u] - 2.0 * edge + 1e-9 && ext[v] <= c.max_m[v] - c.min_m[v] - 2.0 * edge + 1e-9;
    };
    if (!fits(opening_extent(axis, w, h))) std::swap(w, h);
    if (!fits(opening_extent(axis, w, h))) continue;
    const Vec ext = opening_extent(axis, w, h);
    RecessSpec r;
    r.id = "r" + std::to_string(s_.recesses.size() + 1);
    r.compartment = c.id;
    r.normal = Vec::Zero();
    r.normal[axis] = high ? -1.0 : 1.0;
    r.width_m = w;
    r.height_m = h;
    r.depth_m = depth;
    r.corner_radius_m = rounded ? mm(0.05 + radius_fraction * (0.5 * std::min(w, h) - 0.05)) : 0.0;
    r.center_m[axis] = high ? c.max_m[axis] : c.min_m[axis];
    const double lo_u = c.min_m[u] + edge + 0.5 * ext[u], hi_u = c.max_m[u] - edge - 0.5 * ext[u];
    const double lo_v = c.min_m[v] + edge + 0.5 * ext[v], hi_v = c.max_m[v] - edge - 0.5 * ext[v];
    r.center_m[u] = mm(lo_u + pos_u * (hi_u - lo_u));
    r.center_m[v] = mm(lo_v + pos_v * (hi_v - lo_v));
    const Box keep = keep_clear(r.center_m, axis, ext, cfg_.keep_clear_m, cfg_.keep_clear_reach_m);
    bool free = true;
    for (const auto& o : s_.obstacles) free = free && !overlaps(keep, {o.min_m, o.max_m});
    if (!free) continue;  // a beyond-obstacle is there
    keep_.push_back(keep);
    s_.recesses.push_back(std::move(r));
  }
}

void Generator::add_cut(const Box& b, int run_axis, const std::string& id) {
  std::vector<std::pair<double, double>> cuts;
  for (const auto& k : keep_) {
    bool across = true;
    for (int d = 0; d < 3; ++d)
      if (d != run_axis) across = across && k.lo[d] < b.hi[d] - 1e-9 && b.lo[d] < k.hi[d] - 1e-9;
    if (across) cuts.emplace_back(k.lo[run_axis], k.hi[run_axis]);
  }
  const auto pieces = cut_interval(b.lo[run_axis], b.hi[run_axis], std::move(cuts), 0.3);
  for (std::size_t j = 0; j < pieces.size(); ++j) {
    ObstacleSpec o;
    o.id = id;
    if (pieces.size() > 1) o.id += static_cast<char>('a' + static_cast<int>(j % 26));
    o.min_m = b.lo;
    o.max_m = b.hi;
    o.min_m[run_axis] = mm(pieces[j].first);
    o.max_m[run_axis] = mm(pieces[j].second);
    if (o.max_m[run_axis] > o.min_m[run_axis]) s_.obstacles.push_back(std::move(o));
  }
}

void Generator::stiffeners() {
  static constexpr std::array<const char*, 4> kWall{"-x", "+x", "-y", "+y"};
  for (const auto& cell : cells_) {
    const auto& c = cell.spec;
    for (int w = 0; w < 4; ++w) {
      // Four draws per wall.
      const int count = static_cast<int>(index(static_cast<std::size_t>(cfg_.stiffeners_per_wall_max) + 1));
      const double depth = mm(real(0.08, 0.15));
      const double thickness = mm(real(0.02, 0.06));
      const double offset = real(0.2, 0.8);
      const int normal_axis = w / 2;
      const bool high = w % 2 == 1;
      // Vertical bars on a transverse wall (normal x), horizontal ones along x on a longitudinal wall.
      const int run_axis = normal_axis == 0 ? 2 : 0;
      const int row_axis = normal_axis == 0 ? 1 : 2;
      const double lo = c.min_m[row_axis] + half_ + 0.3, hi = c.max_m[row_axis] - half_ - 0.3 - thickness;
      if (count == 0 || hi <= lo) continue;
      const double step = (hi - lo) / count;
      for (int k = 0; k < count; ++k) {
        Box b;
        b.lo[row_axis] = mm(lo + (k + offset) * step);
        b.hi[row_axis] = mm(b.lo[row_axis] + thickness);
        b.lo[run_axis] = c.min_m[run_axis];
        b.hi[run_axis] = c.max_m[run_axis];
        if (high) {
          b.lo[normal_axis] = mm(c.max_m[normal_axis] - half_ - depth);
          b.hi[normal_axis] = c.max_m[normal_axis];
        } else {
          b.lo[normal_axis] = c.min_m[normal_axis];
          b.hi[normal_axis] = mm(c.min_m[normal_axis] + half_ + depth);
        }
        add_cut(b, run_axis, c.id + "-stiffener" + kWall[static_cast<std::size_t>(w)] + "-" + std::to_string(k + 1));
      }
    }
  }
}

void Generator::pipes_and_brackets() {
  for (const auto& cell : cells_) {
    const auto& c = cell.spec;
    // Pipe: five draws.
    const bool pipe = unit() < cfg_.pipe_probability;
    const int run = static_cast<int>(index(2));  // along x or y
    const double size = mm(real(0.12, 0.3));
    const double lift = mm(real(0.0, 0.15));
    const double where = unit();
    if (pipe) {
      const int across = 1 - run;
      Box b;
      b.lo[run] = c.min_m[run];
      b.hi[run] = c.max_m[run];
      const double lo = c.min_m[across] + half_ + 0.3, hi = c.max_m[across] - half_ - 0.3 - size;
      b.lo[across] = mm(lo + where * (hi - lo));
      b.hi[across] = mm(b.lo[across] + size);
      b.lo.z() = mm(c.min_m.z() + half_ + lift);
      b.hi.z() = mm(b.lo.z() + size);
      add_cut(b, run, c.id + "-pipe");
    }
    // Bracket under the deck at a vertical wall: four draws.
    const bool bracket = unit() < cfg_.bracket_probability;
    const int wall = static_cast<int>(index(4));
    const double reach = mm(real(0.25, 0.45));
    const double along = unit();
    if (bracket) {
      const int normal_axis = wall / 2;
      const bool high = wall % 2 == 1;
      const int along_axis = 1 - normal_axis;
      Box b;
      if (high) {
        b.lo[normal_axis] = mm(c.max_m[normal_axis] - half_ - reach);
        b.hi[normal_axis] = c.max_m[normal_axis];
      } else {
        b.lo[normal_axis] = c.min_m[normal_axis];
        b.hi[normal_axis] = mm(c.min_m[normal_axis] + half_ + reach);
      }
      const double lo = c.min_m[along_axis] + half_ + 0.3, hi = c.max_m[along_axis] - half_ - 0.3 - 0.015;
      b.lo[along_axis] = mm(lo + along * (hi - lo));
      b.hi[along_axis] = mm(b.lo[along_axis] + 0.015);
      b.lo.z() = mm(c.max_m.z() - half_ - reach);
      b.hi.z() = c.max_m.z();
      if (clear_of_keep(b)) s_.obstacles.push_back({c.id + "-bracket", b.lo, b.hi});
    }
  }
}

std::string Generator::make_summary() const {
  std::ostringstream os;
  int deck = 0, narrow = 0, loops = 0, beyond = 0;
  std::string narrow_ids, beyond_ids;
  for (const auto& o : open_) {
    deck += o.axis == 2 ? 1 : 0;
    loops += o.tree ? 0 : 1;
    if (!manhole_wide_enough(o.spec, kRobotRadiusM, kRobotMarginM)) {
      ++narrow;
      narrow_ids += " " + o.spec.id + " (" + std::to_string(static_cast<int>(std::lround(o.spec.width_m * 1000))) + "x" +
                    std::to_string(static_cast<int>(std::lround(o.spec.height_m * 1000))) + " mm)";
    }
    if (o.wants_beyond) {
      ++beyond;
      beyond_ids += " " + o.spec.id;
    }
  }
  os << "Generated ballast tank (sim/src/generate.cpp, docs/scenario-format.md \"Generated tanks\"):\n"
     << "  manhole generate --seed " << cfg_.seed << " --compartments " << cfg_.compartments << "\n"
     << "Double bottom: " << nx_ << " x " << ny_ << " cells (c1-c" << k_db_ << ", column-major from x = 0), " << db_height_m_
     << " m high; side stacks on the outboard row: " << stacks_ << " of up to " << levels_ << " levels (c" << k_db_ + 1 << "-c"
     << cells_.size() << ").\n"
     << "Manholes: " << open_.size() << " (" << open_.size() - static_cast<std::size_t>(loops) << " spanning tree, " << loops
     << " loops; " << deck << " in decks); narrow for a 0.19 m robot with 0.03 m margin: " << narrow << (narrow ? ":" : "") << narrow_ids
     << "; obstacle just beyond: " << beyond << (beyond ? ":" : "") << beyond_ids << ".\n"
     << "Recesses (blind, must not be detected): " << s_.recesses.size() << "; obstacles: " << s_.obstacles.size() << ".\n";
  const auto reach = reachable_compartments(s_, kRobotRadiusM, kRobotMarginM);
  os << "Reachable by a 0.19 m robot (manholes with half width >= 0.22 m and a free corridor): " << reach.size() << " of "
     << s_.compartments.size() << ":";
  for (const auto& id : reach) os << " " << id;
  std::string unreachable;
  for (const auto& c : s_.compartments)
    if (std::find(reach.begin(), reach.end(), c.id) == reach.end()) unreachable += " " + c.id;
  os << ".\nNot reachable:" << (unreachable.empty() ? " none" : unreachable) << ".";
  return os.str();
}

/// A number in the shortest text that reads back to the same double (std::to_chars); YAML's .nan/.inf.
std::string number_text(double v) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  std::array<char, 32> buf{};
  const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  return std::string(buf.data(), r.ptr);
}

void emit_vec(YAML::Emitter& e, const char* key, const Vec& v) {
  e << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginSeq << number_text(v.x()) << number_text(v.y()) << number_text(v.z())
    << YAML::EndSeq;
}

void emit_number(YAML::Emitter& e, const char* key, double v) { e << YAML::Key << key << YAML::Value << number_text(v); }

/// Distance between the intervals [a0, a1] and [b0, b1] (0 when they meet).
double interval_gap(double a0, double a1, double b0, double b1) { return std::max({0.0, b0 - a1, a0 - b1}); }

}  // namespace

std::string TankGeneratorConfig::validate() const {
  auto range = [](double lo, double hi, double min, double max) { return std::isfinite(lo) && std::isfinite(hi) && lo >= min && lo <= hi && hi <= max; };
  auto prob = [](double p) { return std::isfinite(p) && p >= 0.0 && p <= 1.0; };
  if (compartments < 4 || compartments > 30)
    return "compartments: " + std::to_string(compartments) + " is outside 4..30";
  if (!(std::isfinite(plate_thickness_m) && plate_thickness_m >= 0.005 && plate_thickness_m <= 0.03))
    return "plate_thickness_m: must be in [0.005, 0.03] m";
  if (!range(cell_length_min_m, cell_length_max_m, 2.0, 6.0)) return "cell_length_min_m, cell_length_max_m: need 2 <= min <= max <= 6 m";
  if (!range(cell_width_min_m, cell_width_max_m, 2.0, 6.0)) return "cell_width_min_m, cell_width_max_m: need 2 <= min <= max <= 6 m";
  if (!range(double_bottom_height_min_m, double_bottom_height_max_m, 1.4, 4.0))
    return "double_bottom_height_min_m, double_bottom_height_max_m: need 1.4 <= min <= max <= 4 m";
  if (!range(side_level_height_min_m, side_level_height_max_m, 1.4, 4.0))
    return "side_level_height_min_m, side_level_height_max_m: need 1.4 <= min <= max <= 4 m";
  if (!range(side_share_min, side_share_max, 0.0, 0.6)) return "side_share_min, side_share_max: need 0 <= min <= max <= 0.6";
  if (side_levels_max < 1 || side_levels_max > 4) return "side_levels_max: must be in 1..4";
  if (!prob(loop_probability)) return "loop_probability: must be in [0, 1]";
  if (!prob(narrow_probability) || !prob(small_hole_probability) || !prob(large_probability) ||
      narrow_probability + small_hole_probability + large_probability > 1.0)
    return "narrow_probability, small_hole_probability, large_probability: each in [0, 1], their sum <= 1";
  if (!prob(tree_impassable_factor)) return "tree_impassable_factor: must be in [0, 1]";
  if (!prob(rounded_probability)) return "rounded_probability: must be in [0, 1]";
  if (!prob(floor_level_probability) || !prob(top_level_probability) || floor_level_probability + top_level_probability > 1.0)
    return "floor_level_probability, top_level_probability: each in [0, 1], their sum <= 1";
  if (!prob(beyond_probability)) return "beyond_probability: must be in [0, 1]";
  if (!(std::isfinite(beyond_distance_min_m) && std::isfinite(beyond_distance_max_m) && beyond_distance_min_m > 0.0 &&
        beyond_distance_min_m <= beyond_distance_max_m && beyond_distance_max_m <= 0.9))
    return "beyond_distance_min_m, beyond_distance_max_m: need 0 < min <= max <= 0.9 m";
  if (!prob(recess_probability)) return "recess_probability: must be in [0, 1]";
  if (!prob(pipe_probability)) return "pipe_probability: must be in [0, 1]";
  if (!prob(bracket_probability)) return "bracket_probability: must be in [0, 1]";
  if (stiffeners_per_wall_max < 0 || stiffeners_per_wall_max > 6) return "stiffeners_per_wall_max: must be in 0..6";
  // 0.25 m: a 0.6 x 0.8 m opening still fits the lowest double bottom (1.4 m) lying down.
  if (!(std::isfinite(opening_margin_m) && opening_margin_m >= 0.05 && opening_margin_m <= 0.25))
    return "opening_margin_m: must be in [0.05, 0.25] m";
  if (!(std::isfinite(keep_clear_m) && keep_clear_m >= 0.0 && keep_clear_m <= 1.0)) return "keep_clear_m: must be in [0, 1] m";
  if (!(std::isfinite(keep_clear_reach_m) && keep_clear_reach_m >= 0.0 && keep_clear_reach_m <= 2.0))
    return "keep_clear_reach_m: must be in [0, 2] m";
  if (!(std::isfinite(start_clearance_m) && start_clearance_m >= 0.0 && start_clearance_m <= 0.65))
    return "start_clearance_m: must be in [0, 0.65] m (half the lowest double bottom, less the plate)";
  return {};
}

Result<Scenario> generate_tank(const TankGeneratorConfig& config) {
  if (auto e = config.validate(); !e.empty()) return fail<Scenario>(Status::invalid_argument, "generate: " + e);
  try {
    Generator g(config);
    Scenario s = g.run();
    if (auto e = validate_scenario(s); !e.empty())
      return fail<Scenario>(Status::invalid_scenario, "generate: seed " + std::to_string(config.seed) + ", " +
                                                          std::to_string(config.compartments) + " compartments: the tank does not validate (a generator fault): " + e);
    return succeed(std::move(s));
  } catch (const std::bad_alloc&) {
    return fail<Scenario>(Status::internal_error, "generate: out of memory");
  }
}

Result<std::string> generate_tank_yaml(const TankGeneratorConfig& config) {
  if (auto e = config.validate(); !e.empty()) return fail<std::string>(Status::invalid_argument, "generate: " + e);
  try {
    Generator g(config);
    Scenario s = g.run();
    if (auto e = validate_scenario(s); !e.empty())
      return fail<std::string>(Status::invalid_scenario, "generate: seed " + std::to_string(config.seed) + ", " +
                                                             std::to_string(config.compartments) + " compartments: the tank does not validate (a generator fault): " + e);
    return succeed(scenario_to_yaml(s, "SPDX-License-Identifier: GPL-3.0-or-later\n" + g.summary()));
  } catch (const std::bad_alloc&) {
    return fail<std::string>(Status::internal_error, "generate: out of memory");
  }
}

std::string scenario_to_yaml(const Scenario& s, std::string_view header_comment) {
  YAML::Emitter e;
  if (!header_comment.empty()) e << YAML::Comment(std::string(header_comment));
  e << YAML::BeginMap;
  e << YAML::Key << "version" << YAML::Value << s.version;
  if (!s.name.empty()) e << YAML::Key << "name" << YAML::Value << s.name;
  emit_number(e, "plate_thickness_m", s.plate_thickness_m);
  e << YAML::Key << "compartments" << YAML::Value << YAML::BeginSeq;
  for (const auto& c : s.compartments) {
    e << YAML::Flow << YAML::BeginMap << YAML::Key << "id" << YAML::Value << c.id;
    emit_vec(e, "min", c.min_m);
    emit_vec(e, "max", c.max_m);
    e << YAML::EndMap;
  }
  e << YAML::EndSeq;
  if (!s.manholes.empty()) {
    e << YAML::Key << "manholes" << YAML::Value << YAML::BeginSeq;
    for (const auto& m : s.manholes) {
      e << YAML::Flow << YAML::BeginMap;
      if (!m.id.empty()) e << YAML::Key << "id" << YAML::Value << m.id;
      e << YAML::Key << "between" << YAML::Value << YAML::Flow << YAML::BeginSeq << m.between[0] << m.between[1] << YAML::EndSeq;
      emit_vec(e, "center", m.center_m);
      emit_number(e, "width_m", m.width_m);
      emit_number(e, "height_m", m.height_m);
      if (m.corner_radius_m != 0.0) emit_number(e, "corner_radius_m", m.corner_radius_m);
      if (m.rotation_deg != 0.0) emit_number(e, "rotation_deg", m.rotation_deg);
      e << YAML::EndMap;
    }
    e << YAML::EndSeq;
  }
  if (!s.obstacles.empty()) {
    e << YAML::Key << "obstacles" << YAML::Value << YAML::BeginSeq;
    for (const auto& o : s.obstacles) {
      e << YAML::Flow << YAML::BeginMap;
      if (!o.id.empty()) e << YAML::Key << "id" << YAML::Value << o.id;
      emit_vec(e, "min", o.min_m);
      emit_vec(e, "max", o.max_m);
      e << YAML::EndMap;
    }
    e << YAML::EndSeq;
  }
  if (!s.recesses.empty()) {
    e << YAML::Key << "recesses" << YAML::Value << YAML::BeginSeq;
    for (const auto& r : s.recesses) {
      e << YAML::Flow << YAML::BeginMap;
      if (!r.id.empty()) e << YAML::Key << "id" << YAML::Value << r.id;
      e << YAML::Key << "compartment" << YAML::Value << r.compartment;
      emit_vec(e, "center", r.center_m);
      emit_vec(e, "normal", r.normal);
      emit_number(e, "width_m", r.width_m);
      emit_number(e, "height_m", r.height_m);
      emit_number(e, "depth_m", r.depth_m);
      if (r.corner_radius_m != 0.0) emit_number(e, "corner_radius_m", r.corner_radius_m);
      if (r.rotation_deg != 0.0) emit_number(e, "rotation_deg", r.rotation_deg);
      e << YAML::EndMap;
    }
    e << YAML::EndSeq;
  }
  emit_vec(e, "start", s.start_m);
  e << YAML::EndMap;
  std::string out = e.c_str();
  out += "\n";
  return out;
}

bool manhole_wide_enough(const ManholeSpec& m, double robot_radius_m, double margin_m) {
  return 0.5 * std::min(m.width_m, m.height_m) >= robot_radius_m + margin_m;
}

std::string manhole_corridor_obstacle(const Scenario& s, std::size_t manhole_index, double robot_radius_m, double margin_m, double corridor_m) {
  if (manhole_index >= s.manholes.size()) return {};
  const auto& m = s.manholes[manhole_index];
  const CompartmentSpec *a = nullptr, *b = nullptr;
  for (const auto& c : s.compartments) {
    if (c.id == m.between[0]) a = &c;
    if (c.id == m.between[1]) b = &c;
  }
  if (a == nullptr || b == nullptr) return {};
  const auto face = detail::shared_face(*a, *b);
  if (!face) return {};
  const double reach = robot_radius_m + margin_m;
  for (std::size_t i = 0; i < s.obstacles.size(); ++i) {
    const auto& o = s.obstacles[i];
    // The corridor's axis is parallel to a world axis: the distance from it to a box splits into the
    // in-plane distance of the centre to the box's rectangle and the gap along the normal.
    double d2 = 0.0;
    for (int k = 0; k < 3; ++k) {
      const double c = m.center_m[k];
      const double gap = k == face->axis ? interval_gap(c - corridor_m, c + corridor_m, o.min_m[k], o.max_m[k])
                                         : interval_gap(c, c, o.min_m[k], o.max_m[k]);
      d2 += gap * gap;
    }
    if (d2 < reach * reach) return o.id.empty() ? "obstacles[" + std::to_string(i) + "]" : o.id;
  }
  return {};
}

std::vector<std::string> reachable_compartments(const Scenario& s, double robot_radius_m, double margin_m, double corridor_m) {
  const std::size_t n = s.compartments.size();
  const double half = 0.5 * s.plate_thickness_m;
  std::size_t start = n;
  for (std::size_t i = 0; i < n && start == n; ++i) {
    const auto& c = s.compartments[i];
    if ((s.start_m.array() > c.min_m.array() + half).all() && (s.start_m.array() < c.max_m.array() - half).all()) start = i;
  }
  if (start == n) return {};
  const auto index_of = [&s, n](const std::string& id) {
    for (std::size_t i = 0; i < n; ++i)
      if (s.compartments[i].id == id) return i;
    return n;
  };
  std::vector<std::pair<std::size_t, std::size_t>> passages;
  for (std::size_t k = 0; k < s.manholes.size(); ++k) {
    const auto& m = s.manholes[k];
    const std::size_t a = index_of(m.between[0]), b = index_of(m.between[1]);
    if (a == n || b == n || !detail::shared_face(s.compartments[a], s.compartments[b])) continue;
    if (!manhole_wide_enough(m, robot_radius_m, margin_m)) continue;
    if (!manhole_corridor_obstacle(s, k, robot_radius_m, margin_m, corridor_m).empty()) continue;
    passages.emplace_back(a, b);
  }
  std::vector<bool> seen(n, false);
  seen[start] = true;
  std::deque<std::size_t> queue{start};
  while (!queue.empty()) {
    const std::size_t c = queue.front();
    queue.pop_front();
    for (const auto& [a, b] : passages) {
      const std::size_t other = a == c ? b : b == c ? a : n;
      if (other == n || seen[other]) continue;
      seen[other] = true;
      queue.push_back(other);
    }
  }
  std::vector<std::string> out;
  for (std::size_t i = 0; i < n; ++i)
    if (seen[i]) out.push_back(s.compartments[i].id);
  return out;
}

int generated_compartment_count(std::uint64_t seed, int k_min, int k_max) {
  if (k_max <= k_min) return k_min;
  std::mt19937_64 rng(seed ^ 0x9e3779b97f4a7c15ull);
  return k_min + static_cast<int>(geometry::uniform_index(rng, static_cast<std::uint64_t>(k_max - k_min) + 1));
}

}  // namespace manhole::sim
