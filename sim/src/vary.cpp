// SPDX-License-Identifier: GPL-3.0-or-later
#include "intervals.hpp"
#include <manhole/sim/vary.hpp>

#include <manhole/geometry/random.hpp>

#include "world_geometry.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <string>
#include <utility>
#include <vector>

namespace manhole::sim {
namespace {

bool finite_nonneg(double v) { return std::isfinite(v) && v >= 0.0; }

/// The axis along which boxes a and b touch (their shared face's normal), or -1.
int touching_axis(const CompartmentSpec& a, const CompartmentSpec& b) {
  for (int k = 0; k < 3; ++k)
    if (std::abs(a.max_m[k] - b.min_m[k]) < 1e-9 || std::abs(b.max_m[k] - a.min_m[k]) < 1e-9) return k;
  return -1;
}

const CompartmentSpec* find(const Scenario& s, const std::string& id) {
  for (const auto& c : s.compartments)
    if (c.id == id) return &c;
  return nullptr;
}

/// An axis-aligned box [lo, hi] [m].
struct Box {
  Eigen::Vector3d lo = Eigen::Vector3d::Zero();
  Eigen::Vector3d hi = Eigen::Vector3d::Zero();
};

/// The part of space an opening needs free of stiffeners: its sharp-cornered (rotated) outline's bounding
/// rectangle grown by `clearance_m` in its plate and `reach_m` along the plate normal on both sides.
Box opening_keep_clear(const Eigen::Vector3d& center, const Eigen::Vector3d& normal, double width_m, double height_m,
                       double rotation_deg, double clearance_m, double reach_m) {
  const auto outline = detail::opening_outline(center, detail::opening_axes(normal, rotation_deg), width_m, height_m, 0.0);
  Box b{center, center};
  for (const auto& p : outline) {
    b.lo = b.lo.cwiseMin(p);
    b.hi = b.hi.cwiseMax(p);
  }
  const int axis = detail::axis_of(normal);
  for (int d = 0; d < 3; ++d) {
    const double grow = d == axis ? reach_m : clearance_m;
    b.lo[d] -= grow;
    b.hi[d] += grow;
  }
  return b;
}

/// True when the base obstacle `o` is a wall stiffener of compartment `c` (vary.hpp: inside c, flush with
/// one of its vertical walls' mid-planes, ≤ 0.15 m off the wall's surface, ≤ 0.15 m thick across).
bool is_wall_stiffener(const ObstacleSpec& o, const CompartmentSpec& c, double half_plate_m) {
  constexpr double eps = 1e-9, limit_m = 0.15;
  if (!((o.min_m.array() >= c.min_m.array() - eps).all() && (o.max_m.array() <= c.max_m.array() + eps).all())) return false;
  const Eigen::Vector3d extent = o.max_m - o.min_m;
  for (int a = 0; a < 2; ++a) {
    const bool flush = std::abs(o.min_m[a] - c.min_m[a]) < eps || std::abs(o.max_m[a] - c.max_m[a]) < eps;
    if (!flush || extent[a] > half_plate_m + limit_m + eps) continue;
    for (int d = 0; d < 3; ++d)
      if (d != a && extent[d] <= limit_m + eps) return true;
  }
  return false;
}

using detail::cut_interval;

/// Draws and places the stiffener rows of every compartment of `s` (vary.hpp gives the order and the
/// rules); appends the boxes to s.obstacles and the rows to `walls`.
void place_stiffeners(std::mt19937_64& rng, const VaryConfig& cfg, Scenario& s, std::vector<VaryWallStiffeners>& walls) {
  const double half = 0.5 * s.plate_thickness_m;
  // The keep-clear boxes: every manhole (both sides of its plate), every recess, the start.
  std::vector<Box> keep;
  for (const auto& m : s.manholes) {
    const CompartmentSpec* a = find(s, m.between[0]);
    const CompartmentSpec* b = find(s, m.between[1]);
    const int axis = a != nullptr && b != nullptr ? touching_axis(*a, *b) : -1;
    if (axis < 0) continue;  // validate_scenario refuses the tank
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();
    normal[axis] = 1.0;
    keep.push_back(opening_keep_clear(m.center_m, normal, m.width_m, m.height_m, m.rotation_deg, cfg.stiffener_opening_clearance_m,
                                      cfg.stiffener_opening_reach_m));
  }
  for (const auto& r : s.recesses)
    if (detail::axis_of(r.normal) >= 0)
      keep.push_back(opening_keep_clear(r.center_m, r.normal, r.width_m, r.height_m, r.rotation_deg, cfg.stiffener_opening_clearance_m,
                                        cfg.stiffener_opening_reach_m));
  keep.push_back({s.start_m - Eigen::Vector3d::Constant(cfg.stiffener_start_clearance_m),
                  s.start_m + Eigen::Vector3d::Constant(cfg.stiffener_start_clearance_m)});

  static constexpr std::array<const char*, 4> kWallNames{"-x", "+x", "-y", "+y"};
  const auto count_choices = static_cast<std::uint64_t>(cfg.stiffener_count_max - cfg.stiffener_count_min + 1);
  std::vector<ObstacleSpec> added;
  for (const auto& c : s.compartments) {
    for (int w = 0; w < 4; ++w) {
      VaryWallStiffeners row;
      row.compartment = c.id;
      row.wall = kWallNames[static_cast<std::size_t>(w)];
      // Five draws per wall, one per statement (vary.hpp).
      row.drawn = cfg.stiffener_count_min + static_cast<int>(geometry::uniform_index(rng, count_choices));
      row.spacing_m = geometry::uniform_real(rng, cfg.stiffener_spacing_min_m, cfg.stiffener_spacing_max_m);
      const double offset = geometry::uniform_unit(rng);
      row.depth_m = geometry::uniform_real(rng, cfg.stiffener_depth_min_m, cfg.stiffener_depth_max_m);
      row.thickness_m = geometry::uniform_real(rng, cfg.stiffener_thickness_min_m, cfg.stiffener_thickness_max_m);

      const int normal_axis = w / 2;                 // x for the -x and +x walls, y for -y and +y
      const bool high_side = w % 2 == 1;
      const int run_axis = normal_axis == 0 ? 2 : 0;  // a transverse bulkhead's stiffeners are vertical, a side's run along x
      const int row_axis = normal_axis == 0 ? 1 : 2;  // and the row is laid out across the wall
      const double lo = c.min_m[row_axis] + half + cfg.stiffener_edge_margin_m;
      const double hi = c.max_m[row_axis] - half - cfg.stiffener_edge_margin_m;
      const double room = hi - lo;
      row.placed = 0;
      if (room >= row.thickness_m)
        row.placed = std::min(row.drawn, 1 + static_cast<int>(std::floor((room - row.thickness_m) / row.spacing_m + 1e-12)));
      const double slack = row.placed > 0 ? room - row.thickness_m - (row.placed - 1) * row.spacing_m : 0.0;
      row.first_m = lo + offset * std::max(0.0, slack);
      for (int k = 0; k < row.placed; ++k) {
        Box b;
        b.lo[row_axis] = row.first_m + k * row.spacing_m;
        b.hi[row_axis] = b.lo[row_axis] + row.thickness_m;
        b.lo[normal_axis] = high_side ? c.max_m[normal_axis] - half - row.depth_m : c.min_m[normal_axis];
        b.hi[normal_axis] = high_side ? c.max_m[normal_axis] : c.min_m[normal_axis] + half + row.depth_m;
        // Interrupted where it enters a keep-clear box (an overlap of positive size across the run).
        std::vector<std::pair<double, double>> cuts;
        for (const auto& kc : keep) {
          bool across = true;
          for (int d = 0; d < 3; ++d)
            if (d != run_axis) across = across && kc.lo[d] < b.hi[d] && b.lo[d] < kc.hi[d];
          if (across) cuts.emplace_back(kc.lo[run_axis], kc.hi[run_axis]);
        }
        const auto pieces = cut_interval(c.min_m[run_axis], c.max_m[run_axis], std::move(cuts), cfg.stiffener_min_piece_m);
        for (std::size_t j = 0; j < pieces.size(); ++j) {
          ObstacleSpec o;
          o.id = c.id + "-stiffener" + row.wall + "-" + std::to_string(k + 1);
          if (pieces.size() > 1) o.id += static_cast<char>('a' + static_cast<int>(j % 26));
          o.min_m = b.lo;
          o.max_m = b.hi;
          o.min_m[run_axis] = pieces[j].first;
          o.max_m[run_axis] = pieces[j].second;
          added.push_back(std::move(o));
          ++row.pieces;
        }
      }
      walls.push_back(std::move(row));
    }
  }
  for (auto& o : added) s.obstacles.push_back(std::move(o));
}

}  // namespace

std::string VaryConfig::validate() const {
  if (!(std::isfinite(scale_min) && std::isfinite(scale_max) && scale_min > 0.0 && scale_min <= scale_max && scale_max <= 2.0))
    return "scale_min, scale_max: need 0 < scale_min <= scale_max <= 2";
  if (!finite_nonneg(manhole_shift_m)) return "manhole_shift_m: must be finite and >= 0";
  if (!finite_nonneg(start_shift_m) || !finite_nonneg(start_shift_z_m)) return "start_shift_m, start_shift_z_m: must be finite and >= 0";
  if (sizes.empty()) return "sizes: at least one";
  for (const auto& s : sizes)
    if (!(std::isfinite(s.width_m) && std::isfinite(s.height_m) && s.width_m > 0.0 && s.height_m > 0.0 && std::isfinite(s.corner_radius_m) &&
          s.corner_radius_m >= 0.0 && s.corner_radius_m <= 0.5 * std::min(s.width_m, s.height_m)))
      return "sizes: each needs width, height > 0 and 0 <= corner radius <= half the smaller side";
  if (max_attempts < 1 || max_attempts > 1000) return "max_attempts: must be in [1, 1000]";
  if (!draw_stiffeners) return {};
  if (!(stiffener_count_min >= 0 && stiffener_count_min <= stiffener_count_max && stiffener_count_max <= 20))
    return "stiffener_count_min, stiffener_count_max: need 0 <= min <= max <= 20";
  auto range = [](double lo, double hi, double top) { return std::isfinite(lo) && std::isfinite(hi) && lo > 0.0 && lo <= hi && hi <= top; };
  if (!range(stiffener_spacing_min_m, stiffener_spacing_max_m, 5.0))
    return "stiffener_spacing_min_m, stiffener_spacing_max_m: need 0 < min <= max <= 5";
  if (!range(stiffener_depth_min_m, stiffener_depth_max_m, 0.5)) return "stiffener_depth_min_m, stiffener_depth_max_m: need 0 < min <= max <= 0.5";
  if (!range(stiffener_thickness_min_m, stiffener_thickness_max_m, 0.5))
    return "stiffener_thickness_min_m, stiffener_thickness_max_m: need 0 < min <= max <= 0.5";
  if (!finite_nonneg(stiffener_edge_margin_m)) return "stiffener_edge_margin_m: must be finite and >= 0";
  if (!finite_nonneg(stiffener_opening_clearance_m)) return "stiffener_opening_clearance_m: must be finite and >= 0";
  if (!finite_nonneg(stiffener_opening_reach_m)) return "stiffener_opening_reach_m: must be finite and >= 0";
  if (!finite_nonneg(stiffener_start_clearance_m)) return "stiffener_start_clearance_m: must be finite and >= 0";
  if (!(std::isfinite(stiffener_min_piece_m) && stiffener_min_piece_m > 0.0)) return "stiffener_min_piece_m: must be finite and > 0";
  return {};
}

Result<Variation> vary_scenario(const Scenario& base, std::uint64_t seed, const VaryConfig& config) {
  if (auto e = config.validate(); !e.empty()) return fail<Variation>(Status::invalid_argument, "vary: " + e);
  if (auto e = validate_scenario(base); !e.empty()) return fail<Variation>(Status::invalid_scenario, "vary: the base scenario: " + e);
  try {
    // Which base obstacles are wall stiffeners, judged on the base tank (not on a scaled one).
    std::vector<bool> base_stiffener(base.obstacles.size(), false);
    for (std::size_t i = 0; i < base.obstacles.size(); ++i)
      for (const auto& c : base.compartments)
        if (is_wall_stiffener(base.obstacles[i], c, 0.5 * base.plate_thickness_m)) base_stiffener[i] = true;
    std::mt19937_64 rng(seed);
    std::string last_problem;
    for (int attempt = 0; attempt < config.max_attempts; ++attempt) {
      Variation v;
      v.seed = seed;
      v.attempt = attempt;
      v.stiffeners_drawn = config.draw_stiffeners;
      v.scale_x = geometry::uniform_real(rng, config.scale_min, config.scale_max);
      v.scale_y = geometry::uniform_real(rng, config.scale_min, config.scale_max);
      v.scale_z = geometry::uniform_real(rng, config.scale_min, config.scale_max);
      const Eigen::Vector3d k(v.scale_x, v.scale_y, v.scale_z);
      Scenario s = base;
      s.name = base.name + "~v" + std::to_string(seed);
      s.source = base.source + " --vary " + std::to_string(seed);
      for (auto& c : s.compartments) {
        c.min_m = c.min_m.cwiseProduct(k);
        c.max_m = c.max_m.cwiseProduct(k);
      }
      for (auto& o : s.obstacles) {
        o.min_m = o.min_m.cwiseProduct(k);
        o.max_m = o.max_m.cwiseProduct(k);
      }
      for (auto& r : s.recesses) r.center_m = r.center_m.cwiseProduct(k);
      for (auto& m : s.manholes) {
        const auto& size = config.sizes[static_cast<std::size_t>(geometry::uniform_index(rng, config.sizes.size()))];
        m.width_m = size.width_m;
        m.height_m = size.height_m;
        m.corner_radius_m = size.corner_radius_m;
        m.center_m = m.center_m.cwiseProduct(k);
        const double shift[2] = {geometry::uniform_real(rng, -config.manhole_shift_m, config.manhole_shift_m),
                                 geometry::uniform_real(rng, -config.manhole_shift_m, config.manhole_shift_m)};
        const CompartmentSpec* a = find(s, m.between[0]);
        const CompartmentSpec* b = find(s, m.between[1]);
        const int axis = a != nullptr && b != nullptr ? touching_axis(*a, *b) : -1;
        if (axis < 0) continue;  // validate_scenario says why
        // The shift along the plate's two in-face axes, the opening's larger half side kept 0.1 m (plus
        // half the plate) inside the shared face whatever its rotation.
        const double half = 0.5 * std::max(m.width_m, m.height_m) + 0.1 + 0.5 * s.plate_thickness_m;
        int j = 0;
        for (int d = 0; d < 3; ++d) {
          if (d == axis) continue;
          const double lo = std::max(a->min_m[d], b->min_m[d]) + half, hi = std::min(a->max_m[d], b->max_m[d]) - half;
          const double moved = m.center_m[d] + shift[j++];
          m.center_m[d] = lo <= hi ? std::clamp(moved, lo, hi) : 0.5 * (lo + hi);
        }
      }
      s.start_m = s.start_m.cwiseProduct(k);
      // One statement per draw: the order of a constructor's arguments is unspecified, so three draws in
      // one call would differ between compilers. z, y, x is the order GCC gave the three arguments when they
      // were one call, kept so that every seed still makes the tank it made before.
      Eigen::Vector3d start_shift;
      start_shift.z() = geometry::uniform_real(rng, -config.start_shift_z_m, config.start_shift_z_m);
      start_shift.y() = geometry::uniform_real(rng, -config.start_shift_m, config.start_shift_m);
      start_shift.x() = geometry::uniform_real(rng, -config.start_shift_m, config.start_shift_m);
      for (const auto& c : s.compartments) {
        if (!((s.start_m.array() > c.min_m.array()).all() && (s.start_m.array() < c.max_m.array()).all())) continue;
        const Eigen::Vector3d moved = s.start_m + start_shift;
        for (int d = 0; d < 3; ++d) {
          const double lo = c.min_m[d] + 0.5, hi = c.max_m[d] - 0.5;
          s.start_m[d] = lo <= hi ? std::clamp(moved[d], lo, hi) : 0.5 * (c.min_m[d] + c.max_m[d]);
        }
        break;
      }
      if (config.draw_stiffeners) {
        // The base's wall stiffeners give way to the drawn rows; girders, pipes and brackets stay.
        std::vector<ObstacleSpec> kept;
        for (std::size_t i = 0; i < s.obstacles.size(); ++i) {
          if (base_stiffener[i])
            ++v.base_stiffeners_removed;
          else
            kept.push_back(std::move(s.obstacles[i]));
        }
        s.obstacles = std::move(kept);
        place_stiffeners(rng, config, s, v.stiffener_walls);
      }
      if (auto e = validate_scenario(s); !e.empty()) {
        last_problem = e;
        continue;
      }
      v.scenario = std::move(s);
      return succeed(std::move(v));
    }
    return fail<Variation>(Status::invalid_scenario, "vary: no valid variation of " + base.name + " for seed " + std::to_string(seed) +
                                                    " in " + std::to_string(config.max_attempts) + " draws (last: " + last_problem + ")");
  } catch (const std::bad_alloc&) {
    return fail<Variation>(Status::internal_error, "vary: out of memory");
  }
}

}  // namespace manhole::sim
