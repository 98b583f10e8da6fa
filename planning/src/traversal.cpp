// SPDX-License-Identifier: GPL-3.0-or-later
// OMPL stays in this file.
#include <manhole/geometry/guarded.hpp>
#include <manhole/planning/traversal.hpp>
#include <manhole/geometry/random.hpp>
#include <manhole/geometry/rigid_pose.hpp>

#include "voxel_queries.hpp"

#include <ompl/base/MotionValidator.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/StateSampler.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>

#include <algorithm>
#include <chrono>
#include <limits>
#include <numbers>
#include <cmath>
#include <random>
#include <sstream>

namespace manhole::planning {

namespace ob = ompl::base;
namespace og = ompl::geometric;

Result<AlignmentPoints> alignment_points(const Opening& o, double standoff_m) {
  return geometry::guarded<AlignmentPoints>(Status::internal_error, "alignment points", [&]() -> Result<AlignmentPoints> {
  using R = Result<AlignmentPoints>;
  const double n = o.normal.norm();
  if (!o.center_m.allFinite() || !o.normal.allFinite() || !(n > 1e-9))
    return R::failure(Status::invalid_argument, "alignment: the opening needs a finite centre and a non-zero normal");
  if (!std::isfinite(standoff_m) || standoff_m <= 0.0)
    return R::failure(Status::invalid_argument, "alignment: the standoff distance l must be finite and > 0");
  const Eigen::Vector3d u = o.normal / n;
  return R::success({o.center_m - standoff_m * u, o.center_m + standoff_m * u});
});
}

std::string_view to_string(PointAlgorithm a) noexcept {
  switch (a) {
    case PointAlgorithm::rrt_connect: return "rrt_connect";
    case PointAlgorithm::rrt_star: return "rrt_star";
  }
  return "unknown";
}

std::string PointPlannerConfig::validate() const {
  auto bad = [](const char* m, double v, const char* why) {
    std::ostringstream s;
    s << m << " = " << v << ": " << why;
    return s.str();
  };
  auto pos = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!pos(robot_radius_m)) return bad("robot_radius_m", robot_radius_m, "must be finite and > 0");
  if (!std::isfinite(safety_margin_m) || safety_margin_m < 0.0) return bad("safety_margin_m", safety_margin_m, "must be finite and >= 0");
  if (max_iterations < 1 || max_iterations > 1'000'000)
    return bad("max_iterations", static_cast<double>(max_iterations), "must be in [1, 1000000]");
  if (!pos(safety_timeout_s) || safety_timeout_s > 600.0) return bad("safety_timeout_s", safety_timeout_s, "must be in (0, 600]");
  if (!std::isfinite(keep_out_margin_m) || keep_out_margin_m < 0.0 || keep_out_margin_m > 1.0)
    return bad("keep_out_margin_m", keep_out_margin_m, "must be in [0, 1]");
  if (!pos(range_m)) return bad("range_m", range_m, "must be finite and > 0");
  if (!std::isfinite(region_margin_m) || region_margin_m < 0.0) return bad("region_margin_m", region_margin_m, "must be finite and >= 0");
  if (shortcut_rounds < 0 || shortcut_rounds > 100) return bad("shortcut_rounds", shortcut_rounds, "must be in [0, 100]");
  if (algorithm != PointAlgorithm::rrt_connect && algorithm != PointAlgorithm::rrt_star)
    return bad("algorithm", static_cast<double>(algorithm), "is not a PointAlgorithm");
  return {};
}

std::string ViewConfig::validate() const {
  auto bad = [](const char* m, double v, const char* why) {
    std::ostringstream s;
    s << m << " = " << v << ": " << why;
    return s.str();
  };
  if (!std::isfinite(standoff_m) || standoff_m <= 0.0) return bad("standoff_m", standoff_m, "must be finite and > 0");
  if (!std::isfinite(min_elevation_deg) || min_elevation_deg < -90.0 || min_elevation_deg >= 0.0)
    return bad("min_elevation_deg", min_elevation_deg, "must be in [-90, 0)");
  if (!std::isfinite(max_elevation_deg) || max_elevation_deg <= 0.0 || max_elevation_deg > 90.0)
    return bad("max_elevation_deg", max_elevation_deg, "must be in (0, 90]");
  if (!std::isfinite(fov_margin_deg) || fov_margin_deg < 0.0 || max_elevation_deg - fov_margin_deg <= 0.0 ||
      min_elevation_deg + fov_margin_deg >= 0.0)
    return bad("fov_margin_deg", fov_margin_deg, "must be >= 0 and leave both elevation limits on their side of 0");
  if (view_ranges_m.empty()) return "view_ranges_m: needs at least one range";
  for (double r : view_ranges_m)
    if (!std::isfinite(r) || r <= 0.0 || r > 20.0) return bad("view_ranges_m[]", r, "must be in (0, 20]");
  if (azimuths < 1 || azimuths > 360) return bad("azimuths", azimuths, "must be in [1, 360]");
  for (double l : axis_lifts_m)
    if (!std::isfinite(l) || l == 0.0 || std::abs(l) > 1.0) return bad("axis_lifts_m[]", l, "must be in [-1, 1] and not 0");
  for (double l : axis_standoffs_m)
    if (!std::isfinite(l) || l <= 0.0 || l > 20.0) return bad("axis_standoffs_m[]", l, "must be in (0, 20]");
  return {};
}

namespace {

// An orthonormal basis of the opening's plane: b1 horizontal when the plate is not horizontal.
std::pair<Eigen::Vector3d, Eigen::Vector3d> plane_basis(const Eigen::Vector3d& u) {
  const Eigen::Vector3d b1 = std::abs(u.z()) < 0.999 ? Eigen::Vector3d(u.cross(Eigen::Vector3d::UnitZ()).normalized())
                                                     : Eigen::Vector3d::UnitX();
  return {b1, u.cross(b1).normalized()};
}

double elevation_deg(const Eigen::Vector3d& d) { return std::atan2(d.z(), std::hypot(d.x(), d.y())) * 180.0 / std::numbers::pi; }

}  // namespace

bool opening_in_view(const Opening& o, const Eigen::Vector3d& p, const ViewConfig& c) {
  const double n = o.normal.norm();
  if (!(n > 1e-9) || !o.center_m.allFinite() || !p.allFinite() || !std::isfinite(o.width_m) || !std::isfinite(o.height_m))
    return false;
  const Eigen::Vector3d u = o.normal / n;
  const double lo = c.min_elevation_deg + c.fov_margin_deg, hi = c.max_elevation_deg - c.fov_margin_deg;
  auto in_beams = [&](const Eigen::Vector3d& q) {
    const double e = elevation_deg(q - p);
    return e >= lo && e <= hi;
  };
  // The rectangle, where its width axis lies in the plane (within 30° of it).
  const Eigen::Vector3d w = o.width_axis.allFinite() ? Eigen::Vector3d(o.width_axis - o.width_axis.dot(u) * u) : Eigen::Vector3d::Zero();
  const double wn = w.norm(), wa = o.width_axis.allFinite() ? o.width_axis.norm() : 0.0;
  if (wa > 0.0 && wn > 0.5 * wa) {
    const Eigen::Vector3d b1 = w / wn, b2 = u.cross(b1);
    const double hw = 0.5 * o.width_m, hh = 0.5 * o.height_m;
    const Eigen::Vector3d corner[4] = {o.center_m - hw * b1 - hh * b2, o.center_m + hw * b1 - hh * b2, o.center_m + hw * b1 + hh * b2,
                                       o.center_m - hw * b1 + hh * b2};
    for (int e = 0; e < 4; ++e)
      for (int k = 0; k < 4; ++k)
        if (!in_beams(corner[e] + 0.25 * k * (corner[(e + 1) % 4] - corner[e]))) return false;
    return true;
  }
  const auto [b1, b2] = plane_basis(u);
  const double radius = 0.5 * std::max(o.width_m, o.height_m);
  for (int k = 0; k < 16; ++k) {
    const double phi = 2.0 * std::numbers::pi * k / 16.0;
    if (!in_beams(o.center_m + radius * (std::cos(phi) * b1 + std::sin(phi) * b2))) return false;
  }
  return true;
}

Result<std::vector<ViewPose>> view_poses(const Opening& o, int side, const ViewConfig& c) {
  return geometry::guarded<std::vector<ViewPose>>(Status::internal_error, "view poses", [&]() -> Result<std::vector<ViewPose>> {
  using R = Result<std::vector<ViewPose>>;
  if (auto why = c.validate(); !why.empty()) return R::failure(Status::invalid_config, "view poses: " + why);
  if (side != 0 && side != 1) return R::failure(Status::invalid_argument, "view poses: side must be 0 or 1");
  auto pts = alignment_points(o, c.standoff_m);
  if (!pts) return R::failure(pts.status, "view poses: " + pts.message);
  if (!(o.width_m > 0.0) || !(o.height_m > 0.0) || !std::isfinite(o.width_m) || !std::isfinite(o.height_m))
    return R::failure(Status::invalid_argument, "view poses: the opening's sizes must be finite and > 0");
  const Eigen::Vector3d u = o.normal.normalized();
  const double s = side == 0 ? -1.0 : 1.0;
  const Eigen::Vector3d approach = side == 0 ? pts.value().p0 : pts.value().p1;
  auto facing = [&](const Eigen::Vector3d& p) { return geometry::heading_rad(o.center_m - p); };
  std::vector<ViewPose> out;
  if (opening_in_view(o, approach, c)) {
    out.push_back({approach, facing(approach), approach, side, true, elevation_deg(o.center_m - approach), c.standoff_m});
    if (std::abs(u.z()) > 0.5) return R::success(std::move(out));
    // A wall manhole: straight above and below its alignment point, then on its axis nearer or farther,
    // each with the points above and below.
    auto lifts = [&](const Eigen::Vector3d& a) {
      for (double lift : c.axis_lifts_m) {
        const Eigen::Vector3d p = a + lift * Eigen::Vector3d::UnitZ();
        if (opening_in_view(o, p, c)) out.push_back({p, facing(p), a, side, false, elevation_deg(o.center_m - p), (o.center_m - p).norm()});
      }
    };
    lifts(approach);
    for (double l : c.axis_standoffs_m) {
      if (std::abs(l - c.standoff_m) < 1e-9) continue;
      const Eigen::Vector3d a = o.center_m + s * l * u;
      if (!opening_in_view(o, a, c)) continue;
      out.push_back({a, facing(a), a, side, true, elevation_deg(o.center_m - a), l});
      lifts(a);
    }
    return R::success(std::move(out));
  }
  const auto [b1, b2] = plane_basis(u);
  for (double range : c.view_ranges_m)
    for (int k = 0; k < c.azimuths; ++k) {
      const double az = 2.0 * std::numbers::pi * k / c.azimuths;
      const Eigen::Vector3d dir = std::cos(az) * b1 + std::sin(az) * b2;
      for (int deg = 85; deg >= 5; deg -= 5) {  // the steepest line of sight that keeps the rim in view
        const double th = deg * std::numbers::pi / 180.0;
        const Eigen::Vector3d p = o.center_m + s * u * (range * std::sin(th)) + dir * (range * std::cos(th));
        if (!opening_in_view(o, p, c)) continue;
        out.push_back({p, facing(p), approach, side, false, elevation_deg(o.center_m - p), range});
        break;
      }
    }
  return R::success(std::move(out));
});
}

namespace {

Eigen::Vector3d to_eigen(const ob::State* s) {
  const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
  return {v->values[0], v->values[1], v->values[2]};
}

// Uniform samples from a seeded generator with the 53-bit mapping (OMPL's own samplers draw from a
// process-wide seed sequence, which does not repeat per planner).
class SeededSampler final : public ob::StateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, std::uint64_t seed) : ob::StateSampler(space), gen_(seed) {}
  void sampleUniform(ob::State* state) override {
    const auto& b = space_->as<ob::RealVectorStateSpace>()->getBounds();
    auto* v = state->as<ob::RealVectorStateSpace::StateType>();
    for (int a = 0; a < 3; ++a) v->values[a] = b.low[a] + (b.high[a] - b.low[a]) * unit();
  }
  void sampleUniformNear(ob::State* state, const ob::State* near, double distance) override {
    const auto& b = space_->as<ob::RealVectorStateSpace>()->getBounds();
    auto* v = state->as<ob::RealVectorStateSpace::StateType>();
    const auto* c = near->as<ob::RealVectorStateSpace::StateType>();
    for (int a = 0; a < 3; ++a)
      v->values[a] = std::clamp(c->values[a] + distance * (2.0 * unit() - 1.0), b.low[a], b.high[a]);
  }
  void sampleGaussian(ob::State* state, const ob::State* mean, double sigma) override {
    sampleUniformNear(state, mean, 2.0 * sigma);
  }

 private:
  double unit() { return geometry::uniform_unit(gen_); }  // the same numbers on every standard library
  std::mt19937_64 gen_;
};

// Motions are the map's swept-sphere check (the union of spheres covers the capsule exactly as the
// exploration planner's edges).
class GridMotionValidator final : public ob::MotionValidator {
 public:
  GridMotionValidator(const ob::SpaceInformationPtr& si, const OccupancyGrid& grid, double radius, Eigen::Vector3d start,
                      bool start_free, std::span<const KeepOut> keep_out = {}, double keep_radius = 0.0)
      : ob::MotionValidator(si), grid_(grid), radius_(radius), start_(std::move(start)), start_free_(start_free), keep_out_(keep_out),
        keep_radius_(keep_radius) {}
  // A motion from (or to) a start whose sphere is not free follows SAF-001's start rule (it may back
  // away, never approach: path_seen_free's verdict); every other motion is the plain sweep.
  [[nodiscard]] bool swept_free(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
    if (!start_free_) {
      if ((a - start_).squaredNorm() < 1e-18) return grid_.segment_free_leaving(a, b, radius_);
      if ((b - start_).squaredNorm() < 1e-18) return grid_.segment_free_leaving(b, a, radius_);
    }
    return grid_.segment_free(a, b, radius_);
  }
  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    const Eigen::Vector3d a = to_eigen(s1), b = to_eigen(s2);
    const bool ok = swept_free(a, b) && keep_out_clear(a, b, keep_out_, keep_radius_);
    (ok ? valid_ : invalid_)++;
    return ok;
  }
  bool checkMotion(const ob::State* s1, const ob::State* s2, std::pair<ob::State*, double>& last) const override {
    if (checkMotion(s1, s2)) return true;
    // The last valid point at 1/16 steps (RRTConnect's extension uses it); towards the start, the plain
    // sweep (stricter than the start rule).
    const Eigen::Vector3d a = to_eigen(s1), b = to_eigen(s2);
    double t_ok = 0.0;
    for (int k = 1; k <= 16; ++k) {
      const double t = k / 16.0;
      if (!swept_free(a, a + (b - a) * t) || !keep_out_clear(a, a + (b - a) * t, keep_out_, keep_radius_)) break;
      t_ok = t;
    }
    if (last.first != nullptr) si_->getStateSpace()->interpolate(s1, s2, t_ok, last.first);
    last.second = t_ok;
    return false;
  }

 private:
  const OccupancyGrid& grid_;
  double radius_;
  Eigen::Vector3d start_;
  bool start_free_;
  std::span<const KeepOut> keep_out_;
  double keep_radius_;
};

// RRT* draws its goal bias from its own ompl::RNG, seeded from OMPL's process-wide seed sequence (so
// it differed between planners and runs): seeded here from the plan's seed.
class SeededRRTstar final : public og::RRTstar {
 public:
  SeededRRTstar(const ob::SpaceInformationPtr& si, std::uint64_t seed) : og::RRTstar(si) {
    rng_.setLocalSeed(static_cast<std::uint_fast32_t>(seed * 0x9E3779B97F4A7C15ULL + 1));
  }
};

double polyline_length(const std::vector<Eigen::Vector3d>& p) {
  double l = 0.0;
  for (std::size_t i = 1; i < p.size(); ++i) l += (p[i] - p[i - 1]).norm();
  return l;
}

}  // namespace

struct PointToPointPlanner::Impl {
  PointPlannerConfig config;
  std::mt19937_64 seeds;
  explicit Impl(const PointPlannerConfig& c) : config(c), seeds(c.seed) {}
};

PointToPointPlanner::PointToPointPlanner() : impl_(std::make_unique<Impl>(PointPlannerConfig{})) {}
PointToPointPlanner::PointToPointPlanner(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
PointToPointPlanner::~PointToPointPlanner() = default;
PointToPointPlanner::PointToPointPlanner(PointToPointPlanner&&) noexcept = default;
PointToPointPlanner& PointToPointPlanner::operator=(PointToPointPlanner&&) noexcept = default;
const PointPlannerConfig& PointToPointPlanner::config() const noexcept { return impl_->config; }

Result<PointToPointPlanner> PointToPointPlanner::create(PointPlannerConfig config) {
  return geometry::guarded<PointToPointPlanner>(Status::internal_error, "point planner: create", [&]() -> Result<PointToPointPlanner> {
  if (auto why = config.validate(); !why.empty())
    return Result<PointToPointPlanner>::failure(Status::invalid_config, "point planner: " + why);
  return Result<PointToPointPlanner>::success(PointToPointPlanner(std::make_unique<Impl>(config)));
});
}

Result<PointPath> PointToPointPlanner::plan(const VolumetricMap& map, const Eigen::Vector3d& start, const Eigen::Vector3d& goal,
                                            std::span<const KeepOut> keep_out) {
  return geometry::guarded<PointPath>(Status::internal_error, "point planner: plan", [&]() -> Result<PointPath> {
  using R = Result<PointPath>;
  const PointPlannerConfig& c = impl_->config;
  if (!start.allFinite() || !goal.allFinite()) return R::failure(Status::invalid_argument, "point planner: non-finite start or goal");
  const double r = c.robot_radius_m + c.safety_margin_m;
  Eigen::AlignedBox3d region(start.cwiseMin(goal), start.cwiseMax(goal));
  region.min() -= Eigen::Vector3d::Constant(c.region_margin_m);
  region.max() += Eigen::Vector3d::Constant(c.region_margin_m);
  region = region.intersection(map.bounds());
  OccupancyGrid grid = map.snapshot(region);
  grid.prepare_clearance(std::sqrt(r * r + 0.25 * map.resolution_m() * map.resolution_m()));
  auto where = [](const Eigen::Vector3d& p) {
    std::ostringstream s;
    s << "(" << p.x() << ", " << p.y() << ", " << p.z() << ")";
    return s.str();
  };
  // A robot pushed near a wall may leave it: its centre must be in free space (the radius ladder, as
  // the exploration planner's), and motions from it follow SAF-001's start rule when its sphere is not
  // free (GridMotionValidator::swept_free).
  const double r_start = detail::free_radius_ladder(grid, start, r, c.robot_radius_m);
  const bool start_free = r_start >= r;
  auto swept_from = [&grid, &start, start_free, r](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return !start_free && (a - start).squaredNorm() < 1e-18 ? grid.segment_free_leaving(a, b, r) : grid.segment_free(a, b, r);
  };
  if (r_start < 0.0)
    return R::failure(Status::start_not_free, "point planner: the robot's centre at the start " + where(start) + " is in a voxel that is not free");
  if (!grid.sphere_free(goal, r)) {
    // Which voxel: the closest one the sphere meets that is not free (or whose occupied part it meets).
    const double res = grid.resolution_m();
    const Eigen::Vector3i lo = voxel_index(goal - Eigen::Vector3d::Constant(r), res), hi = voxel_index(goal + Eigen::Vector3d::Constant(r), res);
    double best = std::numeric_limits<double>::infinity();
    Eigen::Vector3i at = lo;
    VoxelState st_at = VoxelState::unknown;
    bool whole = true;
    Eigen::Vector3i i;
    for (i.z() = lo.z(); i.z() <= hi.z(); ++i.z())
      for (i.y() = lo.y(); i.y() <= hi.y(); ++i.y())
        for (i.x() = lo.x(); i.x() <= hi.x(); ++i.x()) {
          const double d2 = detail::distance2_to_voxel(goal, i, res);
          const VoxelState st = grid.state_at(i);
          if (d2 > r * r || d2 >= best * best || st == VoxelState::free) continue;
          const VoxelSurface* sf = st == VoxelState::occupied ? grid.surface_at(i) : nullptr;
          if (sf != nullptr && !detail::meets_occupied_part(sf, goal, r)) continue;
          best = std::sqrt(d2);
          at = i;
          st_at = st;
          whole = sf == nullptr;
        }
    std::ostringstream m;
    m.precision(3);
    m << "point planner: the goal " << where(goal) << " is not free (its sphere of " << r << " m meets ";
    if (std::isfinite(best))
      m << (st_at == VoxelState::unknown ? "the unknown" : whole ? "the occupied (whole cube)" : "the occupied part of the") << " voxel at "
        << where(voxel_center(at, res)) << ", " << best << " m from it)";
    else
      m << "occupied or unknown voxels)";
    return R::failure(Status::no_path, m.str());
  }
  const double r_keep = r + c.keep_out_margin_m;
  // SAF-004: no motion passes a keep-out opening; a state "in" one (within r_keep of its plane, inside
  // the grown outline) is invalid, except the start (a robot may back out).
  auto keep_ok = [&keep_out, r_keep](const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return keep_out_clear(a, b, keep_out, r_keep); };
  if (!keep_ok(goal, goal))
    return R::failure(Status::no_path, "point planner: the goal " + where(goal) + " is inside a keep-out opening");
  PointPath out;
  if (swept_from(start, goal) && keep_ok(start, goal)) {  // the straight line is the shortest path
    out.waypoints = {start, goal};
    out.raw_waypoints = 2;
    out.length_m = (goal - start).norm();
    return R::success(std::move(out));
  }

  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
  auto space = std::make_shared<ob::RealVectorStateSpace>(3);
  ob::RealVectorBounds bounds(3);
  for (int a = 0; a < 3; ++a) {
    bounds.setLow(static_cast<unsigned>(a), region.min()[a]);
    bounds.setHigh(static_cast<unsigned>(a), region.max()[a]);
  }
  space->setBounds(bounds);
  const std::uint64_t seed = impl_->seeds();
  space->setStateSamplerAllocator([seed](const ob::StateSpace* s) { return std::make_shared<SeededSampler>(s, seed); });
  og::SimpleSetup ss(space);
  const auto si = ss.getSpaceInformation();
  ss.setStateValidityChecker([&grid, r, r_start, &start, &keep_ok](const ob::State* s) {
    const Eigen::Vector3d p = to_eigen(s);
    const bool at_start = (p - start).squaredNorm() < 1e-18;
    return grid.sphere_free(p, at_start ? r_start : r) && (at_start || keep_ok(p, p));
  });
  si->setMotionValidator(std::make_shared<GridMotionValidator>(si, grid, r, start, start_free, keep_out, r_keep));
  ob::ScopedState<> s0(space), s1(space);
  for (int a = 0; a < 3; ++a) {
    s0[static_cast<unsigned>(a)] = start[a];
    s1[static_cast<unsigned>(a)] = goal[a];
  }
  ss.setStartAndGoalStates(s0, s1);
  if (c.algorithm == PointAlgorithm::rrt_star) {
    auto rrt = std::make_shared<SeededRRTstar>(si, seed);
    rrt->setRange(c.range_m);
    ss.setPlanner(rrt);
  } else {
    auto rrt = std::make_shared<og::RRTConnect>(si);
    rrt->setRange(c.range_m);
    ss.setPlanner(rrt);
  }
  ss.setup();
  const auto t0 = std::chrono::steady_clock::now();
  // The budget counts the planner's termination checks: OMPL's RRTConnect and RRT* make one per
  // iteration (and RRTConnect some while it samples its first goal state), the same number for the same
  // seed and map on any machine (ob::IterationTerminationCondition counts the same way). RRTConnect
  // returns at its first exact solution, RRT* runs the whole budget. The wall clock only backs this up
  // far away: a plan it ends is refused below, never returned, so a path never depends on the load.
  std::uint64_t checks = 0;
  bool safety_net_fired = false;
  const auto deadline = t0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                 std::chrono::duration<double>(c.safety_timeout_s));
  const ob::PlannerTerminationCondition budget([&checks, &safety_net_fired, &deadline, max = c.max_iterations] {
    if (++checks > max) return true;
    if (std::chrono::steady_clock::now() >= deadline) safety_net_fired = true;
    return safety_net_fired;
  });
  const ob::PlannerStatus solved = ss.solve(budget);
  out.plan_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  out.iterations = std::min<std::uint64_t>(checks, c.max_iterations);
  if (safety_net_fired) {
    std::ostringstream s;
    s << "point planner: the safety-net timeout fired (safety_timeout_s = " << c.safety_timeout_s << " s, after "
      << out.iterations << " of max_iterations = " << c.max_iterations << "): no path is given from " << where(start)
      << " to " << where(goal) << ", as one cut short by the clock would depend on the machine's load";
    return R::failure(Status::no_path, s.str());
  }
  if (solved != ob::PlannerStatus::EXACT_SOLUTION) {
    std::ostringstream s;
    s << "point planner: no path from " << where(start) << " to " << where(goal) << " within the iteration budget (max_iterations = "
      << c.max_iterations << ", " << solved.asString() << ")";
    return R::failure(Status::no_path, s.str());
  }
  og::PathGeometric& path = ss.getSolutionPath();
  out.raw_waypoints = path.getStateCount();
  // OMPL's collapseCloseVertices is deterministic; its other simplifiers draw from OMPL's process-wide
  // seed sequence, so the shortcutting that follows is ours and deterministic: from each kept vertex,
  // jump to the farthest later vertex the robot sphere can reach in a straight line.
  og::PathSimplifier simplifier(si);
  simplifier.collapseCloseVertices(path);
  std::vector<Eigen::Vector3d> pts;
  for (unsigned i = 0; i < static_cast<unsigned>(path.getStateCount()); ++i) pts.push_back(to_eigen(path.getState(i)));
  for (int round = 0; round < c.shortcut_rounds; ++round) {
    std::vector<Eigen::Vector3d> kept = {pts.front()};
    std::size_t i = 0;
    while (i + 1 < pts.size()) {
      std::size_t j = pts.size() - 1;
      while (j > i + 1 && !(swept_from(pts[i], pts[j]) && keep_ok(pts[i], pts[j]))) --j;
      kept.push_back(pts[j]);
      i = j;
    }
    if (kept.size() == pts.size()) break;
    pts = std::move(kept);
  }
  pts.front() = start;
  pts.back() = goal;
  out.waypoints = std::move(pts);
  out.length_m = polyline_length(out.waypoints);
  return R::success(std::move(out));
});
}

Result<AlignmentPlan> plan_alignment(PointToPointPlanner& planner, const VolumetricMap& map, const Eigen::Vector3d& start,
                                     const Opening& opening, double standoff_m) {
  return geometry::guarded<AlignmentPlan>(Status::internal_error, "alignment: plan", [&]() -> Result<AlignmentPlan> {
  using R = Result<AlignmentPlan>;
  auto pts = alignment_points(opening, standoff_m);
  if (!pts) return R::failure(pts.status, pts.message);
  if (!start.allFinite()) return R::failure(Status::invalid_argument, "alignment: non-finite start");
  AlignmentPlan out;
  out.points = pts.value();
  const Eigen::Vector3d goals[2] = {pts.value().p0, pts.value().p1};
  const int first = (goals[0] - start).squaredNorm() <= (goals[1] - start).squaredNorm() ? 0 : 1;
  std::string why;
  for (int k : {first, 1 - first}) {
    auto p = planner.plan(map, start, goals[k]);
    if (p.status == Status::start_not_free) return R::failure(p.status, p.message);
    if (p) {
      out.reachable = true;
      out.target = k;
      out.path = std::move(p).value();
      out.reason = "align at p" + std::to_string(k) + (k == first ? " (the nearer)" : " (the nearer was not reachable: " + why + ")");
      return R::success(std::move(out));
    }
    why += (why.empty() ? "" : "; ") + std::string("p") + std::to_string(k) + ": " + p.message;
  }
  out.reason = "unreachable: " + why;
  return R::success(std::move(out));
});
}

Result<TraversalCheck> check_traversal(const Eigen::Vector3d& start, const Opening& opening, double standoff_m,
                                       std::span<const Eigen::Vector3d> points, double robot_radius_m, double margin_m,
                                       const std::optional<Eigen::Vector3d>& approach) {
  return geometry::guarded<TraversalCheck>(Status::internal_error, "traversal check", [&]() -> Result<TraversalCheck> {
  using R = Result<TraversalCheck>;
  auto pts = alignment_points(opening, standoff_m);
  if (!pts) return R::failure(pts.status, "traversal: " + pts.message);
  if (!start.allFinite() || (approach && !approach->allFinite()))
    return R::failure(Status::invalid_argument, "traversal: non-finite start or approach point");
  const Eigen::Vector3d n = opening.normal.normalized();
  const Eigen::Vector3d& from = approach ? *approach : start;
  const double side = n.dot(from - opening.center_m);
  if (std::abs(side) < 1e-6) return R::failure(Status::invalid_argument, "traversal: the start lies on the opening's plane");
  TraversalCheck out;
  const Eigen::Vector3d beyond = side < 0.0 ? pts.value().p1 : pts.value().p0;
  out.path = {start};
  if (approach && (*approach - start).norm() > 1e-6) out.path.push_back(*approach);
  out.path.push_back(opening.center_m);
  out.path.push_back(beyond);
  auto sweep = geometry::sphere_sweep_clear(out.path, points, robot_radius_m, margin_m);
  if (!sweep) return R::failure(Status::invalid_argument, "traversal: " + sweep.message);
  out.sweep = sweep.value();
  out.clear = sweep.value().clear;
  std::ostringstream s;
  const auto& cl = sweep.value().clearance;
  s << (out.clear ? "clear" : "blocked") << ": clearance " << cl.distance_m << " m " << (out.clear ? ">=" : "<") << " "
    << robot_radius_m << " + " << margin_m << " m, closest point (" << cl.closest_point.x() << ", " << cl.closest_point.y()
    << ", " << cl.closest_point.z() << ")";
  out.reason = s.str();
  return R::success(std::move(out));
});
}

}  // namespace manhole::planning
