// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/geometry/guarded.hpp>
#include <manhole/mission/mission.hpp>
#include <manhole/geometry/pose.hpp>
#include <manhole/geometry/rigid_pose.hpp>
#include <manhole/geometry/statistics.hpp>

#include <algorithm>
#include <cmath>
#include <deque>
#include <numbers>
#include <optional>
#include <sstream>

namespace manhole::mission {

std::string_view to_string(Status s) noexcept {
  switch (s) {
    case Status::ok: return "ok";
    case Status::invalid_config: return "invalid_config";
    case Status::invalid_input: return "invalid_input";
    case Status::internal_error: return "internal_error";
  }
  return "unknown";
}
std::string_view to_string(Phase p) noexcept {
  switch (p) {
    case Phase::explore: return "explore";
    case Phase::align: return "align";
    case Phase::verify: return "verify";
    case Phase::traverse: return "traverse";
    case Phase::land: return "land";
    case Phase::home: return "home";
  }
  return "unknown";
}
namespace {
// The in-plane distance between two openings' centres when they are one opening seen twice (tracker sets
// from partial rims, or from the two sides): normals within 30° of each other up to the flip, centres
// within 0.15 m of each other's plane and closer in it than half the larger side of either. Else < 0.
// A tracker set's opening: its mean pose, sizes and width axis.
planning::Opening opening_of(const detection::TrackedManhole& t) {
  return {t.position_m, t.normal, t.width_m, t.height_m, t.width_axis};
}

double same_opening(const planning::Opening& a, const planning::Opening& b) noexcept {
  const double na = a.normal.norm(), nb = b.normal.norm();
  if (!(na > 1e-9) || !(nb > 1e-9)) return -1.0;
  const Eigen::Vector3d n = a.normal / na;
  if (std::abs(n.dot(b.normal / nb)) < std::cos(30.0 * std::numbers::pi / 180.0)) return -1.0;
  const Eigen::Vector3d d = b.center_m - a.center_m;
  const double h = n.dot(d);
  if (!(std::abs(h) <= 0.15)) return -1.0;
  const double in_plane = (d - h * n).norm();
  const double half = 0.5 * std::max({a.width_m, a.height_m, b.width_m, b.height_m});
  return in_plane < half ? in_plane : -1.0;
}
}  // namespace

std::string_view to_string(ManholeStatus s) noexcept {
  switch (s) {
    case ManholeStatus::candidate: return "candidate";
    case ManholeStatus::traversed: return "traversed";
    case ManholeStatus::false_manhole: return "false_manhole";
    case ManholeStatus::blocked: return "blocked";
    case ManholeStatus::unreachable: return "unreachable";
    case ManholeStatus::unverified: return "unverified";
    case ManholeStatus::off_catalogue: return "off_catalogue";
    case ManholeStatus::duplicate: return "duplicate";
  }
  return "unknown";
}

std::string MissionConfig::validate() const {
  auto bad = [](const char* m, double v, const char* why) {
    std::ostringstream s;
    s << m << " = " << v << ": " << why;
    return s.str();
  };
  if (auto w = map.validate(); !w.empty()) return "map." + w;
  if (auto w = explorer.validate(); !w.empty()) return "explorer." + w;
  if (auto w = aligner.validate(); !w.empty()) return "aligner." + w;
  if (auto w = detector.validate(); !w.empty()) return "detector." + w;
  if (auto w = tracker.validate(); !w.empty()) return "tracker." + w;
  if (!std::isfinite(standoff_m) || standoff_m <= 0.0) return bad("standoff_m", standoff_m, "must be finite and > 0");
  if (!std::isfinite(verify_time_s) || verify_time_s <= 0.0 || verify_time_s > 60.0) return bad("verify_time_s", verify_time_s, "must be in (0, 60]");
  if (!std::isfinite(verify_sweep_m) || verify_sweep_m < 0.0 || verify_sweep_m > 0.25)
    return bad("verify_sweep_m", verify_sweep_m, "must be in [0, 0.25]");
  if (!std::isfinite(traverse_margin_m) || traverse_margin_m < 0.0) return bad("traverse_margin_m", traverse_margin_m, "must be finite and >= 0");
  if (auto w = view.validate(); !w.empty()) return "view." + w;
  if (max_route_attempts < 1) return bad("max_route_attempts", max_route_attempts, "must be >= 1");
  if (transient_retries < 0 || transient_retries > 100) return bad("transient_retries", transient_retries, "must be in [0, 100]");
  if (clearance_frames < 1) return bad("clearance_frames", clearance_frames, "must be >= 1");
  if (!std::isfinite(own_returns_radius_m) || own_returns_radius_m < 0.0 || own_returns_radius_m > 1.0)
    return bad("own_returns_radius_m", own_returns_radius_m, "must be in [0, 1]");
  // SAF-001: the returns left out of the raw-return check (the robot's own, within this radius of the
  // sensor) must not be able to lie in the crossed plate's slab, the one part of a pass the map check
  // leaves to the raw returns: frames are taken at least ℓ from the plate.
  if (own_returns_radius_m >= standoff_m - planning::plate_slab_half_m(map.resolution_m))
    return bad("own_returns_radius_m", own_returns_radius_m,
               "must be < standoff_m - the plate slab (res·√3/2 + 0.05 m): a return it leaves out could lie in the slab the map does not check");
  // SAF-001: the robot's own returns never enter the map (a surface voxel is never freed by a ray).
  if (map.min_range_m < own_returns_radius_m)
    return bad("map.min_range_m", map.min_range_m, "must be >= own_returns_radius_m: the robot's own returns would enter the map and stay");
  if (!std::isfinite(partly_open_fraction) || partly_open_fraction < 0.0 || partly_open_fraction >= detector.min_open_fraction)
    return bad("partly_open_fraction", partly_open_fraction, "must be in [0, detector.min_open_fraction)");
  if (completion_rounds < 1) return bad("completion_rounds", completion_rounds, "must be >= 1");
  for (double l : pass_standoffs_m)
    if (!std::isfinite(l) || l < 0.5 || l > 3.0) return bad("pass_standoffs_m[]", l, "must be in [0.5, 3]");
  // SAF-001, as for ℓ above: frames are taken from these too.
  for (double l : view.axis_standoffs_m)
    if (!(own_returns_radius_m < l - planning::plate_slab_half_m(map.resolution_m)))
      return bad("view.axis_standoffs_m[]", l,
                 "must be > own_returns_radius_m + the plate slab (res·√3/2 + 0.05 m): a return it leaves out could lie in the slab the map does not check");
  if (!std::isfinite(retry_after_s) || retry_after_s < 0.0 || retry_after_s > 60.0) return bad("retry_after_s", retry_after_s, "must be in [0, 60]");
  if (max_consecutive_failures < 1) return bad("max_consecutive_failures", max_consecutive_failures, "must be >= 1");
  if (glimpse_min_frames < 0) return bad("glimpse_min_frames", glimpse_min_frames, "must be >= 0");
  if (off_catalogue_side_views < 2 || off_catalogue_side_views > 20)
    return bad("off_catalogue_side_views", off_catalogue_side_views, "must be in [2, 20]");
  if (glimpse_views < 1 || glimpse_views > 20) return bad("glimpse_views", glimpse_views, "must be in [1, 20]");
  if (keep_out_min_detections < 1) return bad("keep_out_min_detections", keep_out_min_detections, "must be >= 1");
  if (!std::isfinite(start_free_radius_m) || start_free_radius_m < 0.0 || start_free_radius_m > 2.0)
    return bad("start_free_radius_m", start_free_radius_m, "must be in [0, 2]");
  if (!std::isfinite(observe_beyond_s) || observe_beyond_s < 0.0 || observe_beyond_s > 60.0)
    return bad("observe_beyond_s", observe_beyond_s, "must be in [0, 60]");
  if (!std::isfinite(home_tolerance_m) || home_tolerance_m <= 0.0 || home_tolerance_m > 2.0)
    return bad("home_tolerance_m", home_tolerance_m, "must be in (0, 2]");
  if (!std::isfinite(flight_time_s) || flight_time_s < 0.0 || flight_time_s > 1e5)
    return bad("flight_time_s", flight_time_s, "must be in [0, 1e5] (0: no budget)");
  if (!std::isfinite(home_margin_s) || home_margin_s < 0.0 || home_margin_s > 1e4) return bad("home_margin_s", home_margin_s, "must be in [0, 1e4]");
  if (!std::isfinite(route_speed_mps) || route_speed_mps <= 0.0 || route_speed_mps > 10.0)
    return bad("route_speed_mps", route_speed_mps, "must be in (0, 10]");
  return {};
}

std::vector<planning::KeepOut> keep_outs(const detection::Tracker& tracker, std::size_t min_detections) {
  std::vector<planning::KeepOut> out;
  for (const auto& set : tracker.sets()) {
    if (set.count < min_detections) continue;
    planning::KeepOut k;
    k.center_m = set.position_m;
    k.normal = set.normal;
    k.width_axis = set.normal.unitOrthogonal();
    k.width_m = k.height_m = std::max(set.width_m, set.height_m);
    out.push_back(k);
  }
  return out;
}

struct Mission::Impl {
  explicit Impl(detection::Detector d) : detector(std::move(d)) {}
  MissionConfig config;
  planning::VolumetricMap map;
  planning::ExplorationPlanner explorer;
  planning::PointToPointPlanner aligner;
  detection::Detector detector;
  detection::Tracker tracker;
  detection::Tracker glimpses;  // rims seen and not confirmed (MissionConfig::glimpse_min_frames)
  Phase phase = Phase::explore;
  bool started = false, landed = false;
  std::int64_t last_ns = 0;
  std::vector<Transition> transitions;
  std::vector<MissionManhole> manholes;
  std::deque<std::vector<Eigen::Vector3d>> recent_points;
  std::vector<planning::Waypoint> path;
  int rounds = 0, failures = 0;
  std::int64_t retry_until_ns = 0, verify_start_ns = 0;
  int target = -1;  // index into manholes
  std::vector<detection::Detection> fresh;  // re-detections of the target
  // Rims at the target's place refused only for their size during its re-detection: (long, short) [m].
  std::vector<Eigen::Vector2d> fresh_off_catalogue;
  std::vector<double> fresh_partly_open;  // open fractions of partly open rims at the target's place, one per frame
  // SAF-003's evidence, one entry per frame of the re-detection that measured the target's place (its
  // disk, planning::look_through): the share of the returns there that went on beyond its plane.
  std::vector<double> fresh_look;
  planning::ViewPose view;                  // where the target is re-detected from
  std::vector<planning::Portal> portals;    // traversed manholes
  std::vector<int> portal_manhole;          // index into manholes of each portal
  // Passing a traversed manhole on the way to `transit_target`: the pass is re-detected and checked like
  // a first traversal (the portal's pose is as old as its traversal, SLAM drift has grown since).
  bool passing = false;
  int transit_target = -1;
  bool fov_known = false;
  bool failed = false;
  std::size_t refused = 0;  // paths the seen-free check refused
  // SAF-006: the first internal error a sub-call reported during this step (out of memory, a library
  // failing): the step then fails with it and the mission lands, whatever the decision code made of
  // the failed call. mutable: const queries record too.
  mutable std::string internal;
  std::vector<planning::KeepOut> keep;
  int transient = 0;  // selections deferred in a row because the robot's start was not free (SAF-005)  // every tracker set of keep_out_min_detections: walls to every path but its target (SAF-004)
  template <class Res>
  void note(const Res& r, const char* what) const {
    if (!r && r.status == planning::Status::internal_error && internal.empty()) internal = std::string(what) + ": " + r.message;
  }
  // The space beyond the target's plate was not observed: 1 = flying to the approach point, 2 = hovering
  // there until observe_until_ns; then the traversal is checked once more (SAF-001).
  int observe = 0;
  std::int64_t observe_until_ns = 0;
  planning::Opening pending;  // the target's re-estimate while observing
  static constexpr int kHome = -2;  // transit_target while passing a traversed manhole on the way home
  Eigen::Vector3d home = Eigen::Vector3d::Zero();  // the first step's position
  std::int64_t start_ns = 0;
  bool homing = false;
  bool budget_spent = false;  // the flight time sent the robot home: no more candidates this flight
  int home_legs = 0;  // direct legs flown towards home (a leg that ends short is planned again, 3 at most)

  [[nodiscard]] std::string goal_name(int goal) const {
    return goal == kHome ? std::string("home") : "manhole " + std::to_string(manholes[static_cast<std::size_t>(goal)].tracker_id);
  }
  Command land_now(const StepInput& in, const std::string& why) {
    for (auto& x : manholes)
      if (x.status == ManholeStatus::candidate && x.reason.empty()) x.reason = "not tried: left for the next flight";
    path.clear();
    go(Phase::land, in.time_ns, why);
    landed = true;
    return {Command::Kind::land, {}, false};
  }
  // Upper bound on the time home (see MissionConfig::route_speed_mps).
  [[nodiscard]] double home_estimate_s(const Eigen::Vector3d& p) const {
    double length = 0.0, passes = 0.0;
    Eigen::Vector3d at = p;
    for (std::size_t k = portals.size(); k-- > 0;) {
      length += (portals[k].opening.center_m - at).norm();
      at = portals[k].opening.center_m;
      passes += 1.0;
    }
    length += (home - at).norm();
    return length / config.route_speed_mps + passes * (config.verify_time_s + 2.0 * config.standoff_m / config.route_speed_mps);
  }
  // The flight-time budget is spent: turn home now (once).
  [[nodiscard]] bool time_to_turn_home(const StepInput& in, std::string& why) const {
    if (!config.return_home || config.flight_time_s <= 0.0 || homing) return false;
    const double flown = t_s(in.time_ns - start_ns), est = home_estimate_s(in.position_m);
    if (flown + est + config.home_margin_s < config.flight_time_s) return false;
    std::ostringstream s;
    s << "flight time: " << flown << " s flown + " << est << " s estimated home + " << config.home_margin_s << " s margin >= "
      << config.flight_time_s << " s: turn home";
    why = s.str();
    return true;
  }
  // Homing because nothing was left, but a manhole was confirmed on the way (seen anew while passing a
  // traversed one): it is selected like any other; the way home is planned again after it.
  // ... and so is a glimpse seen on the way (promote_glimpses).
  [[nodiscard]] bool candidate_left() const {
    if (budget_spent) return false;
    if (std::any_of(manholes.begin(), manholes.end(), [](const MissionManhole& x) { return x.status == ManholeStatus::candidate; })) return true;
    return std::any_of(glimpses.sets().begin(), glimpses.sets().end(), [&](const detection::TrackedManhole& g) { return promotable(g); });
  }
  // A glimpse set of glimpse_min_frames frames on no known manhole's opening (MissionConfig::glimpse_min_frames).
  [[nodiscard]] bool promotable(const detection::TrackedManhole& g) const {
    if (config.glimpse_min_frames <= 0 || g.count < static_cast<std::size_t>(config.glimpse_min_frames)) return false;
    const planning::Opening o = opening_of(g);
    return std::none_of(manholes.begin(), manholes.end(), [&](const MissionManhole& y) {
      return (y.glimpse && y.tracker_id == g.id) || (y.opening.center_m - g.position_m).norm() <= config.tracker.lambda_th_m ||
             same_opening(y.opening, o) >= 0.0;
    });
  }
  void leave_for_next_flight() {
    budget_spent = true;
    for (auto& x : manholes)
      if (x.status == ManholeStatus::candidate) x.reason = "left for the next flight (flight time)";
  }
  // Home again: the route to the start through the traversed manholes (each aligned to, re-detected
  // and checked before it is passed: align_to_portal with kHome), then a direct, seen-free leg.
  Command go_home(const StepInput& in, const std::string& why) {
    homing = true;
    const double d = (in.position_m - home).norm();
    if (d <= config.home_tolerance_m) {
      std::ostringstream s;
      s << why << "; home reached (" << d << " m from the start): land";
      return land_now(in, s.str());
    }
    planning::FreeSpaceComponents comps;
    const auto& a = config.aligner;
    auto c = planning::FreeSpaceComponents::build(map, a.robot_radius_m + a.safety_margin_m, keep);
    note(c, "free-space components");
    if (c) comps = std::move(c).value();
    auto route = planning::plan_route(aligner, map, comps, in.position_m, home, portals, keep, config.view.axis_lifts_m,
                                      config.view.axis_standoffs_m);
    note(route, "route");
    if (!route || !route.value().reachable)
      return land_now(in, why + "; home not reachable (" + (route ? route.value().reason : route.message) + "): land in place");
    if (!route.value().portals.empty()) {
      const auto k = route.value().portals.front();
      std::string poses;
      if (auto through = align_to_portal(in, k, kHome, why, &poses); through) return *through;
      return land_now(in, why + "; home not reachable: cannot align in front of traversed manhole " +
                              std::to_string(manholes[static_cast<std::size_t>(portal_manhole[k])].tracker_id) + " (" + poses + "): land in place");
    }
    if (++home_legs > 3) return land_now(in, why + "; home not reached after 3 legs (" + std::to_string(d) + " m from the start): land in place");
    if (auto seen = seen_free(route.value().waypoints); !seen.free) {
      ++refused;
      return land_now(in, why + "; the way home is not seen free (" + seen.reason + "): land in place");
    }
    path = with_yaw(route.value().waypoints, in.yaw_rad, nullptr);
    go(Phase::home, in.time_ns, why + "; fly home: " + route.value().reason);
    return follow(true);
  }

  // SAF-001: the robot sphere plus the aligner's margin along `path` in voxels seen free, except the
  // plate of the opening it is meant to cross; near the start the robot may back away from what it is
  // already too close to (planning::path_seen_free).
  [[nodiscard]] double check_radius() const { return config.aligner.robot_radius_m + config.aligner.safety_margin_m; }
  [[nodiscard]] planning::SeenFreeCheck seen_free(const std::vector<Eigen::Vector3d>& pts, std::span<const planning::Opening> crossing = {},
                                                  double radius_m = -1.0) const {
    auto c = planning::path_seen_free(map, pts, radius_m < 0.0 ? check_radius() : radius_m, crossing);
    note(c, "seen-free check");
    if (c && c.value().free) {
      // SAF-004: no segment passes a known opening other than the one it is meant to cross.
      std::vector<planning::KeepOut> others;
      for (const auto& k : keep)
        if (std::none_of(crossing.begin(), crossing.end(), [&](const planning::Opening& o) { return (o.center_m - k.center_m).norm() < 0.3; }))
          others.push_back(k);
      for (std::size_t i = 0; i + 1 < pts.size(); ++i)
        if (!planning::keep_out_clear(pts[i], pts[i + 1], others, check_radius())) {
          planning::SeenFreeCheck no = std::move(c).value();
          no.free = false;
          std::ostringstream m;
          m << "blocked: passes a known opening that is not its target (segment " << i << ")";
          no.reason = m.str();
          return no;
        }
    }
    if (c) return std::move(c).value();
    planning::SeenFreeCheck no;
    no.reason = "blocked: " + c.message;
    return no;
  }
  [[nodiscard]] static std::vector<Eigen::Vector3d> positions(const std::vector<planning::Waypoint>& w) {
    std::vector<Eigen::Vector3d> out;
    for (const auto& x : w) out.push_back(x.position_m);
    return out;
  }

  Command decide(const StepInput& in);  // the phase's decision (after sensing)
  [[nodiscard]] double t_s(std::int64_t ns) const { return static_cast<double>(ns) * 1e-9; }
  void go(Phase to, std::int64_t ns, std::string reason) {
    transitions.push_back({t_s(ns), phase, to, std::move(reason)});
    phase = to;
  }
  Command follow(bool is_new) const { return {Command::Kind::follow, path, is_new}; }

  static std::vector<planning::Waypoint> with_yaw(const std::vector<Eigen::Vector3d>& pts, double yaw0, const Eigen::Vector3d* face) {
    std::vector<planning::Waypoint> out;
    double yaw = yaw0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      if (i > 0) yaw = geometry::heading_rad(pts[i] - pts[i - 1], yaw);
      out.push_back({pts[i], yaw});
    }
    if (face != nullptr && !out.empty()) {
      out.back().yaw_rad = geometry::heading_rad(*face - out.back().position_m, out.back().yaw_rad);
    }
    return out;
  }

  // Another manhole on the same opening as x (same_opening) whose status `counts`, and the reason naming
  // it; null when none (SAF-003: two tracker sets on one opening are one manhole).
  template <class Counts>
  [[nodiscard]] const MissionManhole* on_same_opening(const MissionManhole& x, Counts counts, std::string* why) const {
    for (const auto& y : manholes) {
      if (&y == &x || !counts(y.status)) continue;
      if (const double d = same_opening(y.opening, x.opening); d >= 0.0) {
        std::ostringstream r;
        r.precision(3);
        r << "the same opening as manhole " << y.tracker_id << " (" << to_string(y.status) << "): centres " << d << " m apart in its plane";
        *why = r.str();
        return &y;
      }
    }
    return nullptr;
  }

  // Align in front of portal k (a traversed manhole) on the robot's side, to pass it on the way to
  // candidate `goal`. Empty when no view pose of it is reachable directly.
  std::optional<Command> align_to_portal(const StepInput& in, std::size_t k, int goal, const std::string& why, std::string* why_not = nullptr) {
    const int mi = portal_manhole[k];
    auto& pm = manholes[static_cast<std::size_t>(mi)];
    const Eigen::Vector3d n = pm.opening.normal.normalized();
    const int side = n.dot(in.position_m - pm.opening.center_m) < 0.0 ? 0 : 1;
    auto v = planning::view_poses(pm.opening, side, config.view);
    note(v, "view poses");
    if (!v) {
      if (why_not != nullptr) *why_not = "view poses: " + v.message;
      return std::nullopt;
    }
    int attempts = 0;
    // Why each pose was not used, counted by cause, for the message of a caller that finds none.
    int not_free = 0, refused_before = 0, no_sight = 0, no_path = 0, not_seen_free = 0;
    // The first pose of each cause, named, so that a report says where (a campaign's only evidence).
    std::string first_not_free, first_no_sight, first_no_path, first_not_seen_free;
    auto at = [](const Eigen::Vector3d& p) {
      std::ostringstream s;
      s.precision(3);
      s << "(" << p.x() << ", " << p.y() << ", " << p.z() << ")";
      return s.str();
    };
    auto tell = [&]() {
      if (why_not == nullptr) return;
      auto first = [](const std::string& f) { return f.empty() ? std::string() : " (first " + f + ")"; };
      std::ostringstream w;
      w << v.value().size() << " view poses: " << not_free << " not free" << first(first_not_free) << ", " << refused_before
        << " refused before, " << no_sight << " out of line of sight" << first(first_no_sight) << ", " << no_path << " without a path"
        << (first_no_path.empty() ? "" : " (" + first_no_path + ")") << ", " << not_seen_free << " with a path not seen free"
        << first(first_not_seen_free);
      *why_not = w.str();
    };
    for (const auto& pose : v.value()) {
      if (!map.sphere_free(pose.position_m, config.aligner.robot_radius_m + config.aligner.safety_margin_m)) {
        if (not_free++ == 0) first_not_free = at(pose.position_m) + ", its centre's voxel " + std::string(planning::to_string(map.state(pose.position_m)));
        continue;
      }
      // A pose from which passing it again saw nothing is not used again (SAF-003), and a pose is used only
      // in line of sight (SAF-002): a deck manhole seen from its side, not from under its axis.
      if (std::any_of(pm.views_refused.begin(), pm.views_refused.end(),
                      [&](const Eigen::Vector3d& r) { return (r - pose.position_m).norm() < 0.1; })) {
        ++refused_before;
        continue;
      }
      auto los = planning::line_of_sight(map, pose.position_m, pm.opening);
      note(los, "line of sight");
      if (!los || !los.value().clear) {
        if (no_sight++ == 0) first_no_sight = at(pose.position_m) + ": " + (los ? los.value().reason : los.message);
        continue;
      }
      if (attempts++ >= config.max_route_attempts) break;
      auto p = aligner.plan(map, in.position_m, pose.position_m, keep);
      note(p, "point planner");
      if (!p) {
        if (no_path++ == 0) first_no_path = p.message;
        continue;
      }
      if (auto seen = seen_free(p.value().waypoints); !seen.free) {
        ++refused;
        if (not_seen_free++ == 0) first_not_seen_free = at(pose.position_m) + ": " + seen.reason;
        continue;
      }
      target = mi;
      view = pose;
      passing = true;
      transit_target = goal;
      path = with_yaw(p.value().waypoints, in.yaw_rad, &pm.opening.center_m);
      std::ostringstream s;
      s << why << "; " << (goal == kHome ? std::string("home") : goal_name(goal) + " is the closest candidate,") << " beyond traversed manhole "
        << pm.tracker_id << ": align in front of it to pass it again (" << p.value().length_m << " m)";
      go(Phase::align, in.time_ns, s.str());
      return follow(true);
    }
    tell();
    return std::nullopt;
  }

  // SAF-003: no candidate is left: every glimpse set of glimpse_min_frames frames on no known manhole's
  // opening becomes one (MissionConfig::glimpse_min_frames). `why` names them.
  bool promote_glimpses(std::string& why) {
    if (budget_spent) return false;
    std::ostringstream s;
    s.precision(3);
    int n = 0;
    for (const auto& g : glimpses.sets()) {
      if (!promotable(g)) continue;
      MissionManhole x;
      x.tracker_id = g.id;
      x.opening = opening_of(g);
      x.from_glimpse = x.glimpse = true;
      s << (n++ == 0 ? "; glimpses made candidates: " : ", ") << g.id << " (" << g.count << " frames at (" << g.position_m.x() << ", "
        << g.position_m.y() << ", " << g.position_m.z() << "))";
      manholes.push_back(std::move(x));
    }
    why = s.str();
    return n > 0;
  }

  // Exploration complete (or given up): the closest candidate, or land. Each candidate is viewed from
  // the poses planning::view_poses gives (the robot's side first), reached directly or through the
  // traversed manholes (planning::plan_route over the free space's components).
  Command select_next(const StepInput& in, const std::string& why_in) {
    std::string why = why_in;
    if (homing && !candidate_left()) return go_home(in, why);
    if (homing) {
      homing = false;
      home_legs = 0;
    }
    if (std::string turn; time_to_turn_home(in, turn)) {
      leave_for_next_flight();
      return go_home(in, why + "; " + turn);
    }
    std::vector<int> order;
    for (int i = 0; i < static_cast<int>(manholes.size()); ++i)
      if (manholes[static_cast<std::size_t>(i)].status == ManholeStatus::candidate) order.push_back(i);
    if (std::string promoted; order.empty() && promote_glimpses(promoted)) {
      why += promoted;
      for (int i = 0; i < static_cast<int>(manholes.size()); ++i)
        if (manholes[static_cast<std::size_t>(i)].status == ManholeStatus::candidate) order.push_back(i);
    }
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
      return (manholes[static_cast<std::size_t>(a)].opening.center_m - in.position_m).squaredNorm() <
             (manholes[static_cast<std::size_t>(b)].opening.center_m - in.position_m).squaredNorm();
    });
    // A candidate the robot is on its way to stays first (no ping-pong between compartments).
    if (auto it = std::find(order.begin(), order.end(), transit_target); it != order.end()) std::rotate(order.begin(), it, it + 1);
    transit_target = -1;
    planning::FreeSpaceComponents comps;
    if (!order.empty()) {
      const auto& a = config.aligner;
      auto c = planning::FreeSpaceComponents::build(map, a.robot_radius_m + a.safety_margin_m, keep);
      note(c, "free-space components");
      if (c) comps = std::move(c).value();
    }
    const int here = comps.at(in.position_m);
    for (int i : order) {
      auto& m = manholes[static_cast<std::size_t>(i)];
      if (m.from_glimpse && static_cast<int>(m.views_refused.size()) >= config.glimpse_views) {
        m.status = ManholeStatus::unverified;
        m.reason = "unverified: a glimpse looked at from " + std::to_string(m.views_refused.size()) + " view pose(s) and not confirmed" +
                   (m.reason.empty() ? std::string() : "; last view: " + m.reason);
        continue;
      }
      std::vector<planning::ViewPose> poses;
      std::string why_not;
      const Eigen::Vector3d n = m.opening.normal.normalized();
      const int robot_side = n.dot(in.position_m - m.opening.center_m) < 0.0 ? 0 : 1;
      auto pts = planning::alignment_points(m.opening, config.standoff_m);
      int first = robot_side;
      if (pts && here >= 0) {  // the side whose alignment point shares the robot's free space, if one does
        const bool in0 = comps.at(pts.value().p0) == here, in1 = comps.at(pts.value().p1) == here;
        if (in0 != in1) first = in0 ? 0 : 1;
      }
      for (int side : {first, 1 - first}) {
        auto v = planning::view_poses(m.opening, side, config.view);
        note(v, "view poses");
        if (!v) {
          why_not = v.message;
          break;
        }
        // The alignment point first; then ranges in the configured order of preference, at one range the
        // nearest to the robot first; a wall manhole's other poses (above and below its alignment point,
        // nearer and farther on the axis) last, in view_poses' order.
        const std::size_t others = config.view.view_ranges_m.size() + 1;
        auto rank = [&](const planning::ViewPose& p) {
          const auto& r = config.view.view_ranges_m;
          if (p.on_axis && std::abs(p.range_m - config.standoff_m) < 1e-9) return std::size_t{0};
          if (p.on_axis) return others;
          for (std::size_t k = 0; k < r.size(); ++k)
            if (std::abs(r[k] - p.range_m) < 1e-9) return k + 1;
          return others;
        };
        std::stable_sort(v.value().begin(), v.value().end(), [&](const planning::ViewPose& a, const planning::ViewPose& b) {
          if (rank(a) != rank(b)) return rank(a) < rank(b);
          if (rank(a) == others) return false;
          return (a.position_m - in.position_m).squaredNorm() < (b.position_m - in.position_m).squaredNorm();
        });
        // SAF-002: poses in the free space of their own side's alignment point (the opening's own
        // compartment) before poses that would look at it through another compartment.
        std::stable_partition(v.value().begin(), v.value().end(), [&](const planning::ViewPose& p) {
          return comps.at(p.position_m) >= 0 && comps.at(p.position_m) == comps.at(p.approach_m);
        });
        poses.insert(poses.end(), v.value().begin(), v.value().end());
      }
      int attempts = 0;
      // Free-space components no portal sequence joins to the robot's: every pose in one of them has the
      // same answer, so it costs no further route attempt (a wall manhole's 20 poses on the side away
      // from the routes spent all of them, and its other side was never tried).
      std::vector<int> unjoined;
      for (const auto& pose : poses) {
        if (!map.sphere_free(pose.position_m, config.aligner.robot_radius_m + config.aligner.safety_margin_m)) continue;
        const int pose_comp = comps.at(pose.position_m);
        if (pose_comp >= 0 && std::find(unjoined.begin(), unjoined.end(), pose_comp) != unjoined.end()) continue;
        if (std::any_of(m.views_refused.begin(), m.views_refused.end(),
                        [&](const Eigen::Vector3d& r) { return (r - pose.position_m).norm() < 0.1; }))
          continue;
        // SAF-002: only where the map has no occupied voxel between the sensor and the opening.
        auto los = planning::line_of_sight(map, pose.position_m, m.opening);
        note(los, "line of sight");
        if (!los || !los.value().clear) {
          if (why_not.find("no line of sight") == std::string::npos)
            why_not += (why_not.empty() ? "" : "; ") + (los ? los.value().reason : los.message);
          continue;
        }
        if (attempts++ >= config.max_route_attempts) break;
        auto route = planning::plan_route(aligner, map, comps, in.position_m, pose.position_m, portals, keep, config.view.axis_lifts_m,
                                          config.view.axis_standoffs_m);
        note(route, "route");
        if (!route) {
          // SAF-005: the robot's own position is not free in the map (pushed near a wall, or the map
          // changed under it): transient, not the candidate's fault. Explore on (which moves the robot
          // to vertices that pass the full check) and select again; only after transient_retries in a
          // row is it a status.
          if (route.status == planning::Status::start_not_free && transient < config.transient_retries) {
            ++transient;
            rounds = 0;
            failures = 0;
            path.clear();
            target = -1;
            retry_until_ns = in.time_ns + static_cast<std::int64_t>(config.retry_after_s * 1e9);
            go(Phase::explore, in.time_ns, why + "; selection deferred (" + std::to_string(transient) + " of " +
                                               std::to_string(config.transient_retries) + "): " + route.message + ": explore, then select again");
            return {};
          }
          why_not += (why_not.empty() ? "" : "; ") + route.message;
          break;  // the start is not free: no pose will do
        }
        transient = 0;
        if (!route.value().reachable) {
          why_not += (why_not.empty() ? "" : "; ") + route.value().reason;
          if (!route.value().joined && pose_comp >= 0) unjoined.push_back(pose_comp);
          continue;
        }
        if (!route.value().portals.empty()) {
          // Through a traversed manhole first: align in front of it, re-detect, check, pass, then on.
          const auto k = route.value().portals.front();
          std::string portal_poses;
          if (auto through = align_to_portal(in, k, i, why, &portal_poses); through) return *through;
          why_not += (why_not.empty() ? "" : "; ") + std::string("cannot align in front of traversed manhole ") +
                     std::to_string(manholes[static_cast<std::size_t>(portal_manhole[k])].tracker_id) + " on the route (" + portal_poses + ")";
          continue;
        }
        if (auto seen = seen_free(route.value().waypoints); !seen.free) {
          ++refused;
          why_not += (why_not.empty() ? "" : "; ") + std::string("route refused: ") + seen.reason;
          continue;
        }
        target = i;
        view = pose;
        m.view_on_axis = pose.on_axis;
        path = with_yaw(route.value().waypoints, in.yaw_rad, &m.opening.center_m);
        std::ostringstream s;
        s << why << "; " << (m.glimpse ? "glimpse " : "manhole ") << m.tracker_id << " is the closest candidate: view it from "
          << (pose.on_axis ? "its alignment point p" + std::to_string(pose.side)
                           : "the side of p" + std::to_string(pose.side) + " (the axis is outside the sensor's beams)")
          << " at " << pose.range_m << " m, elevation " << pose.elevation_deg << " deg; route " << route.value().reason;
        go(Phase::align, in.time_ns, s.str());
        return follow(true);
      }
      if (!m.views_refused.empty()) {  // looked for, never seen: not false, not tried again (SAF-003)
        m.status = ManholeStatus::unverified;
        m.reason = "unverified: re-detection failed from " + std::to_string(m.views_refused.size()) +
                   " view pose(s) that did not show it false (out of sight, fewer than n_min re-detections, or no plate at its place), and no "
                   "other view pose is left" +
                   (why_not.empty() ? std::string() : " (" + why_not + ")") + (m.reason.empty() ? std::string() : "; last view: " + m.reason);
        continue;
      }
      m.status = ManholeStatus::unreachable;
      m.reason = "unreachable: " + (why_not.empty() ? std::string("no view pose is free in the map") : why_not);
    }
    if (config.return_home) return go_home(in, why + "; no untraversed confirmed manhole left");
    return land_now(in, why + "; no untraversed confirmed manhole left: land");
  }

  Command explore(const StepInput& in) {
    if (std::string turn; time_to_turn_home(in, turn)) {
      leave_for_next_flight();
      return go_home(in, turn + " (exploring)");
    }
    if (!in.path_done && !path.empty()) return follow(false);
    if (in.time_ns < retry_until_ns) return {};
    auto plan = explorer.plan(map, {in.position_m, in.yaw_rad}, keep);
    note(plan, "exploration planner");
    if (plan && plan.value().explored) {
      failures = 0;
      if (++rounds >= config.completion_rounds) {
        rounds = 0;
        return select_next(in, plan.value().reason);
      }
      retry_until_ns = in.time_ns + static_cast<std::int64_t>(0.2e9);  // new frames before asking again
      return {};
    }
    rounds = 0;
    std::string refused_why;
    if (plan) {
      std::vector<Eigen::Vector3d> pts = positions(plan.value().path);
      if (pts.empty() || (pts.front() - in.position_m).norm() > 1e-9) pts.insert(pts.begin(), in.position_m);
      const auto seen = seen_free(pts);
      if (seen.free) {
        failures = 0;
        path = plan.value().path;
        return follow(true);
      }
      ++refused;  // SAF-001: a planner's path that is not seen free is never commanded; plan again
      refused_why = "exploration path refused: " + seen.reason;
    }
    retry_until_ns = in.time_ns + static_cast<std::int64_t>(config.retry_after_s * 1e9);
    if (++failures >= config.max_consecutive_failures) {
      failures = 0;
      return select_next(in, "exploration given up after " + std::to_string(config.max_consecutive_failures) +
                                 " planner failures in a row (last: " + (plan ? refused_why : plan.message) + ")");
    }
    return {};
  }

  // The opening re-estimated from the fresh detections alone: the first sighting's SLAM drift is gone.
  // The width axis is the mean of their frames' y axes (each flipped towards the first's) in the plane.
  [[nodiscard]] planning::Opening fresh_estimate() const {
    Eigen::Vector3d c = Eigen::Vector3d::Zero(), n = Eigen::Vector3d::Zero(), y = Eigen::Vector3d::Zero();
    double w = 0.0, h = 0.0;
    const Eigen::Vector3d y0 = fresh.front().orientation.normalized().toRotationMatrix().col(1);
    for (const auto& d : fresh) {
      c += d.position_m;
      n += d.normal.dot(fresh.front().normal) < 0.0 ? -d.normal : d.normal;
      const Eigen::Vector3d yd = d.orientation.normalized().toRotationMatrix().col(1);
      if (yd.allFinite()) y += yd.dot(y0) < 0.0 ? Eigen::Vector3d(-yd) : yd;
      w += d.width_m;
      h += d.height_m;
    }
    const double k = static_cast<double>(fresh.size());
    const Eigen::Vector3d nn = n.normalized();
    const Eigen::Vector3d in_plane = y - y.dot(nn) * nn;
    return {c / k, nn, w / k, h / k, in_plane.allFinite() && in_plane.norm() > 1e-9 ? Eigen::Vector3d(in_plane.normalized()) : Eigen::Vector3d::Zero()};
  }

  // The traversal from here through `o`, checked against the raw returns of the latest frames. From the
  // side (a deck manhole) the path first goes onto the axis: the alignment point on the robot's side.
  // `approach_m` and `beyond_m`: the standoffs of the point where the path joins the axis (from a view
  // pose off it) and of its far end.
  [[nodiscard]] planning::Result<planning::TraversalCheck> traversal_check(const StepInput& in, const planning::Opening& o, double approach_m,
                                                                           double beyond_m) const {
    std::vector<Eigen::Vector3d> points;
    for (const auto& f : recent_points) points.insert(points.end(), f.begin(), f.end());
    std::optional<Eigen::Vector3d> approach;
    if (!view.on_axis) {
      const Eigen::Vector3d nn = o.normal.normalized();
      const double sgn = nn.dot(in.position_m - o.center_m) < 0.0 ? -1.0 : 1.0;
      approach = o.center_m + sgn * approach_m * nn;
    }
    auto r = planning::check_traversal(in.position_m, o, beyond_m, points, config.explorer.robot_radius_m, config.traverse_margin_m,
                                       approach);
    note(r, "traversal check");
    return r;
  }

  // The traversal through `o` from here: against the raw returns (exact, the rim included) and then seen
  // free in the map before and beyond the plate (SAF-001).
  struct PassCheck {
    bool clear = false;
    bool beyond_unknown = false;  // refused only because the space beyond the plate is not observed
    std::string reason;
    planning::TraversalCheck check;
  };
  // ℓ first, then the other standoffs (MissionConfig::pass_standoffs_m) of the far end and, off the
  // axis, of the approach; the first pass that is clear, else ℓ's answer.
  [[nodiscard]] PassCheck check_pass(const StepInput& in, const planning::Opening& o) const {
    std::vector<double> beyond{config.standoff_m}, approach{config.standoff_m};
    for (double l : config.pass_standoffs_m) {
      beyond.push_back(l);
      if (!view.on_axis) approach.push_back(l);
    }
    PassCheck first;
    bool have_first = false;
    for (double a : approach)
      for (double b : beyond) {
        PassCheck c = check_pass_at(in, o, a, b);
        if (c.clear) {
          if (have_first) {
            std::ostringstream s;
            s.precision(3);
            s << c.reason << " (from ";
            if (view.on_axis) s << "the alignment point";
            else s << "the axis at " << a << " m";
            s << " to " << b << " m beyond; at " << config.standoff_m << " m: " << first.reason << ")";
            c.reason = s.str();
          }
          return c;
        }
        if (!have_first) {
          first = std::move(c);
          have_first = true;
        }
      }
    return first;
  }
  [[nodiscard]] PassCheck check_pass_at(const StepInput& in, const planning::Opening& o, double approach_m, double beyond_m) const {
    PassCheck out;
    auto check = traversal_check(in, o, approach_m, beyond_m);
    if (!check) {
      out.reason = "blocked: " + check.message;
      return out;
    }
    out.check = check.value();
    if (!out.check.clear) {
      out.reason = out.check.reason;
      return out;
    }
    // The straight pass is checked with the traversal's own margin (it is also swept exactly against the
    // raw returns): at a floor-level manhole the aligner's 0.05 m on top of the voxels' 0.2 m refused
    // passes with 0.23 m of true clearance.
    const planning::Opening crossing[1] = {o};
    const auto seen = seen_free(out.check.path, crossing, config.explorer.robot_radius_m + config.traverse_margin_m);
    if (!seen.free) {
      out.beyond_unknown = seen.beyond && seen.blocking == planning::VoxelState::unknown;
      out.reason = seen.reason + " (raw returns " + out.check.reason + ")";
      return out;
    }
    out.clear = true;
    out.reason = out.check.reason + "; map " + seen.reason;
    return out;
  }

  // Re-detection in front of a traversed manhole on the way to `transit_target`. A failure leaves the
  // portal `traversed` and makes the goal `unreachable` by this way (the next selection may find another).
  Command verify_pass(const StepInput& in, MissionManhole& m) {
    const int g = transit_target;
    std::ostringstream s;
    passing = false;
    auto refuse = [&]() {
      transit_target = -1;
      if (g == kHome) return land_now(in, s.str() + ": land in place");
      auto& goal = manholes[static_cast<std::size_t>(g)];
      goal.status = ManholeStatus::unreachable;
      goal.reason = s.str();
      return select_next(in, s.str());
    };
    if (fresh.size() < config.tracker.n_min) {
      s << "passing manhole " << m.tracker_id << ": " << fresh.size() << " detections in " << config.verify_time_s << " s < n_min "
        << config.tracker.n_min;
      // Not seen from this pose: the next view pose of the same portal, if one is left (SAF-003).
      m.views_refused.push_back(view.position_m);
      for (std::size_t k = 0; k < portals.size(); ++k)
        if (portal_manhole[k] == target)
          if (auto again = align_to_portal(in, k, g, s.str() + " from here: another view pose"); again) return *again;
      s << "; " << goal_name(g) << " is unreachable this way";
      return refuse();
    }
    const planning::Opening o = fresh_estimate();
    const auto check = check_pass(in, o);
    if (!check.clear) {
      s << "passing manhole " << m.tracker_id << " " << check.reason << "; " << goal_name(g) << " is unreachable this way";
      return refuse();
    }
    m.opening = o;
    for (std::size_t k = 0; k < portals.size(); ++k)
      if (portal_manhole[k] == target) portals[k].opening = o;
    passing = true;  // the traverse phase ends in a selection, not an exploration
    path = with_yaw(check.check.path, in.yaw_rad, nullptr);
    s << "passing manhole " << m.tracker_id << " again on the way to " << goal_name(g) << ": re-detected " << fresh.size()
      << " times in " << config.verify_time_s << " s; traversal " << check.reason;
    go(Phase::traverse, in.time_ns, s.str());
    return follow(true);
  }

  // The re-detection's sweep from the view pose p: up, down and back to p, facing as aligned; none (a
  // hover) unless the robot sphere with its margin stays in free voxels over the whole sweep.
  [[nodiscard]] std::vector<planning::Waypoint> verify_sweep(const Eigen::Vector3d& p, double yaw_rad) const {
    if (config.verify_sweep_m <= 0.0) return {};
    const Eigen::Vector3d up = config.verify_sweep_m * Eigen::Vector3d::UnitZ();
    std::vector<planning::Waypoint> sweep{{p, yaw_rad}, {p + up, yaw_rad}, {p - up, yaw_rad}, {p, yaw_rad}};
    if (!seen_free(positions(sweep)).free) return {};
    return sweep;
  }

  Command verify(const StepInput& in) {
    if (observe == 1) {  // flying to the alignment point to observe the space beyond
      if (!in.path_done) return follow(false);
      observe = 2;
      observe_until_ns = in.time_ns + static_cast<std::int64_t>(config.observe_beyond_s * 1e9);
      view.on_axis = true;  // the traversal now starts here, on the axis
      path.clear();
      return {};
    }
    if (observe == 2) {
      if (in.time_ns < observe_until_ns) return {};
      observe = 0;
      return finish_verify(in, true);
    }
    const auto t_v_ns = static_cast<std::int64_t>(config.verify_time_s * 1e9);
    if (in.time_ns < verify_start_ns + t_v_ns) return path.empty() || in.path_done ? Command{} : follow(false);
    auto& m = manholes[static_cast<std::size_t>(target)];
    std::ostringstream s;
    if (passing) return verify_pass(in, m);
    m.verify_detections = fresh.size();
    m.verify_off_catalogue = fresh_off_catalogue.size();
    m.verify_partly_open = fresh_partly_open.size();
    const auto n_min = config.tracker.n_min;
    std::size_t looked_through = 0, closed = 0;
    for (double f : fresh_look) {
      looked_through += f >= config.detector.min_open_fraction;
      closed += f < config.partly_open_fraction;
    }
    m.verify_looked_through = looked_through;
    m.verify_closed = closed;
    if (fresh.size() < n_min && (!fresh.empty() || fresh_off_catalogue.size() >= n_min || fresh_partly_open.size() >= n_min ||
                                 looked_through >= n_min))
      ++m.views_in_part;
    if (fresh.size() < n_min && fresh_off_catalogue.size() >= n_min) {
      // SAF-003: a rim at its place in n_min frames, refused only for its size: a real opening of a size the
      // catalogue does not hold (a 0.4 x 0.6 m lightening hole confirmed at a slant as 0.5 x 0.7 m). It is
      // not traversed (only catalogue sizes are), and not false.
      std::vector<double> l, w;
      for (const auto& z : fresh_off_catalogue) {
        l.push_back(z.x());
        w.push_back(z.y());
      }
      std::nth_element(l.begin(), l.begin() + static_cast<std::ptrdiff_t>(l.size() / 2), l.end());
      std::nth_element(w.begin(), w.begin() + static_cast<std::ptrdiff_t>(w.size() / 2), w.end());
      s.precision(3);
      s << "manhole " << m.tracker_id << ": " << fresh.size() << " detections in " << config.verify_time_s << " s < n_min "
        << config.tracker.n_min << ", but a rim at its place in " << fresh_off_catalogue.size()
        << " frames, refused for its size (median " << l[l.size() / 2] << " x " << w[w.size() / 2]
        << " m: no catalogue size within " << config.detector.size_tolerance_m << " m)";
      // From the side (a deck manhole at 30°) the far side is measured poorly: the first such view only
      // sends the robot to the next pose; a frontal view decides, or a second side view that measures
      // the same size (off_catalogue_side_views).
      const Eigen::Vector2d size(l[l.size() / 2], w[w.size() / 2]);
      if (!view.on_axis) {
        const Eigen::Vector2d before = m.off_catalogue_size_m;
        const bool first = m.side_views_off_catalogue == 0;
        const bool agree = !first && (size - before).cwiseAbs().maxCoeff() <= config.detector.size_tolerance_m;
        if (!agree) {
          if (m.side_views_off_catalogue >= config.off_catalogue_side_views - 1) {
            s << " from a side view; " << m.side_views_off_catalogue + 1 << " side views measured it off the catalogue, no two alike: unverified";
            m.status = ManholeStatus::unverified;
            m.reason = s.str();
            return select_next(in, m.reason);
          }
          ++m.side_views_off_catalogue;
          m.off_catalogue_size_m = size;
          m.views_refused.push_back(view.position_m);
          if (first)
            s << " from a side view: another view pose before it is called off the catalogue";
          else
            s << " from a side view, but the last side view measured " << before.x() << " x " << before.y() << " m: another view pose";
          m.reason = s.str();
          target = -1;
          return select_next(in, m.reason);
        }
      }
      if (view.on_axis)
        s << " from its alignment point";
      else
        s << " from a second side view that measured the same (" << m.off_catalogue_size_m.x() << " x " << m.off_catalogue_size_m.y() << " m)";
      s << ": an opening outside the catalogue, not traversed";
      m.status = ManholeStatus::off_catalogue;
      m.reason = s.str();
      return select_next(in, m.reason);
    }
    if (fresh.size() < n_min && fresh_partly_open.size() >= n_min) {
      // SAF-003: the rim is there, of a catalogue size, and the inside looks through in part: something is
      // near beyond the opening (generated tank 133: a deck manhole 0.48 m from the side wall, which goes on
      // above it; from the side the rays through it meet the wall 0.1-0.3 m past the plate). Not a plate,
      // so not false; another view pose, and `unverified` when none is left.
      std::vector<double> f = fresh_partly_open;
      std::nth_element(f.begin(), f.begin() + static_cast<std::ptrdiff_t>(f.size() / 2), f.end());
      s.precision(3);
      s << "manhole " << m.tracker_id << ": " << fresh.size() << " detections in " << config.verify_time_s << " s < n_min "
        << config.tracker.n_min << ", but a rim of a catalogue size at its place in " << fresh_partly_open.size()
        << " frames, its inside open in part (median " << 100.0 * f[f.size() / 2] << " % of the returns look through < "
        << 100.0 * config.detector.min_open_fraction << " %: something near beyond it): not false; another view pose";
      m.views_refused.push_back(view.position_m);
      m.reason = s.str();
      target = -1;
      return select_next(in, m.reason);
    }
    if (fresh.size() < config.tracker.n_min) {
      // SAF-003: false only when it was looked at: in the beams and in line of sight from where the robot is.
      const bool in_view = planning::opening_in_view(m.opening, in.position_m, config.view);
      auto los = planning::line_of_sight(map, in.position_m, m.opening);
      note(los, "line of sight");
      // ... and from the opening's own compartment: the free space of the alignment point on this side
      // (components meet only through portals, SAF-004). A pose in the next cell sees the opening only
      // past the rim of whatever joins the two.
      const auto& a = config.aligner;
      auto comps = planning::FreeSpaceComponents::build(map, a.robot_radius_m + a.safety_margin_m, keep);
      note(comps, "free-space components");
      const bool own = comps && comps.value().at(in.position_m) >= 0 && comps.value().at(in.position_m) == comps.value().at(view.approach_m);
      const bool seen = in_view && los && los.value().clear && own;
      // Some re-detections but fewer than n_min: it is there, only poorly seen from here; another pose.
      const bool partly = !fresh.empty();
      s << "manhole " << m.tracker_id << ": " << fresh.size() << " detections in " << config.verify_time_s << " s < n_min "
        << config.tracker.n_min;
      // A frontal view from the alignment point is the viewing-angle study's reliable case (>= 97 % of
      // frames at 1-2 m); a side view of a deck manhole is oblique and, in a cluttered tank, can miss a
      // real opening (the through-opening check at a slant: generated tank 1, K = 30, m6). So from the
      // side it takes two views that saw nothing (SAF-003).
      const bool looked_before = m.side_views_blank > 0;
      // ... and never after a view that saw it in part (generated tank 70: 3 re-detections from the third
      // side view, none from the fourth, and it was called false).
      const bool saw_in_part = m.views_in_part > 0;
      // ... and never while another manhole lies on the same opening (two tracker sets on one opening,
      // generated tank 62): that one decides it.
      std::string same;
      if (on_same_opening(m, [](ManholeStatus st) {
            return st != ManholeStatus::false_manhole && st != ManholeStatus::duplicate && st != ManholeStatus::unreachable;
          }, &same) != nullptr) {
        s << ", but " << same << "; that one decides it";
        m.status = ManholeStatus::duplicate;
        m.reason = s.str();
        return select_next(in, m.reason);
      }
      // ... and only where the returns met a plate at its place: rays that went on through it are an
      // opening the detector did not confirm (generated tank 5 with drift: a 0.4 x 0.6 m hole whose rim
      // was refused frontally for its extent), not the absence of one.
      const bool through = looked_through >= n_min;
      const bool plate = closed >= n_min;
      // ... and never a glimpse: nothing claimed it was a manhole (it is `unverified` after glimpse_views).
      if (seen && !partly && !saw_in_part && !through && plate && (view.on_axis || looked_before) && !m.from_glimpse) {
        m.status = ManholeStatus::false_manhole;
        s << " from a pose with the opening in view and " << los.value().reason
          << (view.on_axis ? " (frontal, from its alignment point)" : " (the second side view to see nothing)") << ": a false manhole";
        m.reason = s.str();
        return select_next(in, m.reason);
      }
      m.views_refused.push_back(view.position_m);
      std::vector<double> f = fresh_look;
      const double median_open = f.empty() ? 0.0 : geometry::median(f);
      s.precision(3);
      if (seen && !partly && through) {
        s << " from a pose that sees it, but the returns look through its place in " << looked_through << " of " << fresh_look.size()
          << " frames (median " << 100.0 * median_open << " % beyond its plane): an opening the detector did not confirm, not false; another view pose";
      } else if (seen && !partly && !plate) {
        s << " from a pose that sees it, but the returns met a plate at its place in only " << closed << " of " << fresh_look.size()
          << " frames (median " << 100.0 * median_open << " % beyond its plane): not shown closed, not false; another view pose";
      } else if (seen && !partly && saw_in_part) {
        ++m.side_views_blank;
        s << " from a pose that sees it, but an earlier view re-detected it in part: not false; another view pose";
      } else if (seen && !partly) {
        ++m.side_views_blank;
        s << " from a side view that sees it: one more side view before it is called false";
      } else if (seen)
        s << ", but re-detected " << fresh.size() << " times from a pose that sees it: not false; another view pose";
      else
        s << ", but it was not looked at ("
          << (!in_view                       ? std::string("the opening is not inside the beams from here")
              : !(los && los.value().clear) ? (los ? los.value().reason : los.message)
                                            : std::string("viewed from outside its own compartment"))
          << "): not false; another view pose";
      m.reason = s.str();
      target = -1;
      return select_next(in, m.reason);
    }
    pending = fresh_estimate();
    return finish_verify(in, false);
  }

  // The re-detection succeeded (`pending` holds the re-estimate): traverse when the pass is clear; when
  // only the space beyond is unobserved and the robot viewed from the side, first observe it from the
  // alignment point on its side (SAF-001).
  Command finish_verify(const StepInput& in, bool observed) {
    auto& m = manholes[static_cast<std::size_t>(target)];
    std::ostringstream s;
    m.opening = pending;
    const auto check = check_pass(in, pending);
    if (!check.clear) {
      if (check.beyond_unknown && !observed && !view.on_axis && config.observe_beyond_s > 0.0) {
        const std::vector<Eigen::Vector3d> pts{in.position_m, view.approach_m};
        if (const auto seen = seen_free(pts); seen.free) {
          observe = 1;
          path = with_yaw(pts, in.yaw_rad, &pending.center_m);
          s << "manhole " << m.tracker_id << " re-detected " << fresh.size() << " times, but " << check.reason
            << ": observe it from the alignment point p" << view.side << " for " << config.observe_beyond_s << " s";
          m.reason = s.str();
          return follow(true);
        }
      }
      m.status = ManholeStatus::blocked;
      m.clearance_m = check.check.sweep.clearance.distance_m;
      s << "manhole " << m.tracker_id << " " << check.reason;
      if (observed) s << " (after observing from its alignment point for " << config.observe_beyond_s << " s)";
      m.reason = s.str();
      return select_next(in, m.reason);
    }
    m.clearance_m = check.check.sweep.clearance.distance_m;
    path = with_yaw(check.check.path, in.yaw_rad, nullptr);
    s << "manhole " << m.tracker_id << " confirmed by " << fresh.size() << " detections in " << config.verify_time_s
      << " s; traversal " << check.reason;
    m.reason = s.str();
    go(Phase::traverse, in.time_ns, m.reason);
    return follow(true);
  }
};

Mission::Mission(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Mission::~Mission() = default;
Mission::Mission(Mission&&) noexcept = default;
Mission& Mission::operator=(Mission&&) noexcept = default;

Result<Mission> Mission::create(MissionConfig config) {
  return geometry::guarded<Mission>(Status::internal_error, "mission: create", [&]() -> Result<Mission> {
  using R = Result<Mission>;
  config.aligner.robot_radius_m = config.explorer.robot_radius_m;
  config.view.standoff_m = config.standoff_m;
  if (auto why = config.validate(); !why.empty()) return R::failure(Status::invalid_config, "mission: " + why);
  auto map = planning::VolumetricMap::create(config.map);
  auto explorer = planning::ExplorationPlanner::create(config.explorer);
  auto aligner = planning::PointToPointPlanner::create(config.aligner);
  auto detector = detection::Detector::create(config.detector);
  auto tracker = detection::Tracker::create(config.tracker);
  auto glimpses = detection::Tracker::create(config.tracker);
  if (!map || !explorer || !aligner || !detector || !tracker || !glimpses)
    return R::failure(Status::invalid_config, "mission: " + map.message + explorer.message + aligner.message + detector.message + tracker.message);
  auto impl = std::make_unique<Impl>(std::move(detector).value());
  impl->config = config;
  impl->map = std::move(map).value();
  impl->explorer = std::move(explorer).value();
  impl->aligner = std::move(aligner).value();
  impl->tracker = std::move(tracker).value();
  impl->glimpses = std::move(glimpses).value();
  return R::success(Mission(std::move(impl)));
});
}

Result<Command> Mission::step(const StepInput& in) {
  auto out = step_guarded(in);
  if (!out && out.status == Status::internal_error && !impl_->failed) {
    // SAF-006: the map or the tracker may hold part of this step: land, and say why.
    Impl& m = *impl_;
    m.failed = true;
    m.landed = true;
    m.path.clear();
    m.go(Phase::land, in.time_ns, "internal error, landing: " + out.message);
  }
  return out;
}

Result<Command> Mission::step_guarded(const StepInput& in) {
  return geometry::guarded<Command>(Status::internal_error, "mission: step", [&]() -> Result<Command> {
  using R = Result<Command>;
  Impl& m = *impl_;
  if (!in.position_m.allFinite() || !std::isfinite(in.yaw_rad)) return R::failure(Status::invalid_input, "mission: non-finite pose");
  if (m.started && in.time_ns < m.last_ns) return R::failure(Status::invalid_input, "mission: time went backwards");
  if (m.landed) return R::success({Command::Kind::land, {}, false});

  // Sense: the frame (or the given detections and points) into the map and the tracker.
  std::vector<detection::Detection> detections;
  std::vector<Eigen::Vector3d> points;
  if (in.frame != nullptr) {
    auto found = m.detector.detect(*in.frame);
    if (!found)
      return R::failure(found.status == detection::Status::internal_error ? Status::internal_error : Status::invalid_input,
                        "mission: " + found.message);
    auto integrated = m.map.integrate(*in.frame);
    if (!integrated)
      return R::failure(integrated.status == planning::Status::internal_error ? Status::internal_error : Status::invalid_input,
                        "mission: " + integrated.message);
    detections = std::move(found.value().detections);
    // SAF-003: a rim the detector refused only for its size, at the place of the manhole being re-detected,
    // is an opening of a size outside the catalogue, not the absence of one.
    if (m.phase == Phase::verify && m.target >= 0 && !m.passing) {
      const auto& o = m.manholes[static_cast<std::size_t>(m.target)].opening;
      bool seen_here = false, partly_here = false;
      for (const auto& c : found.value().candidates) {
        if ((in.frame->pose * c.center_sensor_m - o.center_m).norm() > m.config.detector.duplicate_radius_m) continue;
        if (!seen_here && c.reason == detection::Reason::size_mismatch) {
          m.fresh_off_catalogue.push_back(c.size_m);
          seen_here = true;  // once per frame
        }
        // ... and a rim of a catalogue size (the size check comes first) whose inside looks through in
        // part: an opening with something near beyond, not a plate.
        if (!partly_here && c.reason == detection::Reason::not_open_behind && c.open_fraction >= m.config.partly_open_fraction) {
          m.fresh_partly_open.push_back(c.open_fraction);
          partly_here = true;
        }
      }
    }
    // SAF-003: every rim seen and not confirmed is a glimpse (MissionConfig::glimpse_min_frames).
    if (m.config.glimpse_min_frames > 0 && m.phase != Phase::traverse) {
      const auto& dc = m.config.detector;
      const Eigen::Matrix3d R_ws = in.frame->pose.linear();
      for (const auto& c : found.value().candidates) {
        // (Accepted ones are among the detections, added below.)
        bool rim = c.reason == detection::Reason::not_open_behind && c.open_fraction >= m.config.partly_open_fraction;
        if (c.reason == detection::Reason::size_mismatch)
          for (const auto& z : dc.sizes) {
            const double L = std::max(z.width_m, z.height_m), S = std::min(z.width_m, z.height_m);
            rim = rim || std::max(std::abs(c.size_m.x() - L), std::abs(c.size_m.y() - S)) <= 2.0 * dc.size_tolerance_m;
          }
        if (!rim || c.normal_sensor.squaredNorm() < 0.5 || !c.center_sensor_m.allFinite() || !c.normal_sensor.allFinite()) continue;
        detection::Detection g;
        g.position_m = in.frame->pose * c.center_sensor_m;
        g.normal = (R_ws * c.normal_sensor).normalized();
        g.width_m = c.size_m.y();
        g.height_m = c.size_m.x();
        g.timestamp_ns = in.frame->timestamp_ns;
        if (auto q = geometry::orientation_from_normal(g.normal); q) g.orientation = q.value();
        auto added = m.glimpses.add(g);
        if (!added && added.status == detection::Status::internal_error)
          return R::failure(Status::internal_error, "mission: glimpses: " + added.message);
      }
    }
    // The robot's own returns (its cage) are not obstacles to the traversal: they move with it.
    const double min_range = m.config.own_returns_radius_m;
    for (std::size_t i = 0; i < in.frame->size(); ++i)
      if (in.frame->valid[i] != 0 && in.frame->range_m[i] >= min_range)
        points.push_back(in.frame->pose * in.frame->xyz[i].cast<double>());
  } else {
    detections.assign(in.detections.begin(), in.detections.end());
    points.assign(in.points_m.begin(), in.points_m.end());
    if (!points.empty()) {
      auto integrated = m.map.integrate_points(in.points_origin_m, points);
      if (!integrated)
        return R::failure(integrated.status == planning::Status::internal_error ? Status::internal_error : Status::invalid_input,
                          "mission: " + integrated.message);
    }
  }
  for (const auto& f : in.map_frames) {
    auto integrated = m.map.integrate(f);
    if (!integrated)
      return R::failure(integrated.status == planning::Status::internal_error ? Status::internal_error : Status::invalid_input,
                        "mission: map frame: " + integrated.message);
  }
  if (m.config.fov_from_frames && !m.fov_known && in.frame != nullptr && in.frame->geometry) {
    double lo = 90.0, hi = -90.0;
    for (const auto& ray : in.frame->geometry->rays) {
      const double e = std::asin(std::clamp(ray.direction.z() / ray.direction.norm(), -1.0, 1.0)) * 180.0 / std::numbers::pi;
      lo = std::min(lo, e);
      hi = std::max(hi, e);
    }
    planning::ViewConfig v = m.config.view;
    v.min_elevation_deg = lo;
    v.max_elevation_deg = hi;
    if (v.validate().empty()) m.config.view = v;  // a sensor that cannot see both up and down keeps the configured limits
    m.fov_known = true;
  }
  if (!m.started) {
    auto freed = m.map.set_free_sphere(in.position_m, m.config.start_free_radius_m);
    if (!freed && freed.status == planning::Status::internal_error)
      return R::failure(Status::internal_error, "mission: take-off sphere: " + freed.message);
    m.started = true;
    m.home = in.position_m;
    m.start_ns = in.time_ns;
  }
  m.last_ns = in.time_ns;
  // SAF-003: what the returns met at the place of the manhole being re-detected, whatever the detector
  // made of its rim.
  if (m.phase == Phase::verify && m.target >= 0 && !m.passing && !points.empty()) {
    const Eigen::Vector3d origin = in.frame != nullptr ? Eigen::Vector3d(in.frame->pose.translation()) : in.points_origin_m;
    const auto& d = m.config.detector;
    auto look = planning::look_through(points, origin, m.manholes[static_cast<std::size_t>(m.target)].opening, 0.04, d.min_depth_behind_m,
                                       d.plane_distance_m);
    if (!look && look.status == planning::Status::internal_error) return R::failure(Status::internal_error, "mission: " + look.message);
    if (look && look.value().behind + look.value().on_plate >= static_cast<std::size_t>(std::max(d.min_open_pixels, 1)))
      m.fresh_look.push_back(look.value().open_fraction());
  }
  if (!points.empty()) {
    m.recent_points.push_back(std::move(points));
    while (static_cast<int>(m.recent_points.size()) > m.config.clearance_frames) m.recent_points.pop_front();
  }
  for (const auto& d : detections) {
    if (m.config.glimpse_min_frames > 0 && m.phase != Phase::traverse)
      if (auto g = m.glimpses.add(d); !g && g.status == detection::Status::internal_error)
        return R::failure(Status::internal_error, "mission: glimpses: " + g.message);
    auto added = m.tracker.add(d);
    if (!added && added.status == detection::Status::internal_error)
      return R::failure(Status::internal_error, "mission: tracker: " + added.message);
    if (added && m.phase == Phase::verify && m.target >= 0) {
      const auto& t = m.manholes[static_cast<std::size_t>(m.target)];
      // A glimpse has no tracker set yet: a detection at its place (the tracker's gates) is one of it,
      // unless it joined the set of another manhole of the mission (a known opening beside it: generated
      // tank 99, a glimpse 0.57 m from a traversed deck manhole took that one's re-detections).
      const bool at_glimpse = t.glimpse && (d.position_m - t.opening.center_m).norm() <= m.config.tracker.lambda_th_m &&
                              std::abs(d.normal.dot(t.opening.normal.normalized())) > std::cos(m.config.tracker.theta_th_deg * std::numbers::pi / 180.0) &&
                              std::none_of(m.manholes.begin(), m.manholes.end(), [&](const MissionManhole& x) {
                                return !x.glimpse && x.tracker_id == added.value().id;
                              });
      if (at_glimpse || (!t.glimpse && added.value().id == t.tracker_id)) m.fresh.push_back(d);
    }
  }
  for (const auto& set : m.tracker.sets()) {
    if (!set.confirmed) continue;
    const bool known = std::any_of(m.manholes.begin(), m.manholes.end(), [&](const MissionManhole& x) { return !x.glimpse && x.tracker_id == set.id; });
    if (known) continue;
    // A glimpse candidate at its place takes the confirmed set's id (its re-detection confirmed it).
    auto g = std::find_if(m.manholes.begin(), m.manholes.end(), [&](const MissionManhole& x) {
      return x.glimpse && x.status == ManholeStatus::candidate && (x.opening.center_m - set.position_m).norm() <= m.config.tracker.lambda_th_m;
    });
    if (g != m.manholes.end()) {
      g->tracker_id = set.id;
      g->glimpse = false;
      continue;
    }
    m.manholes.push_back({set.id, opening_of(set), ManholeStatus::candidate, 0, 0.0, {}, true, {}, 0});
  }
  m.keep = keep_outs(m.tracker, static_cast<std::size_t>(m.config.keep_out_min_detections));
  // Candidates follow the tracker's means until they are re-detected.
  for (auto& x : m.manholes)
    if (x.status == ManholeStatus::candidate && (m.phase != Phase::verify || &x != &m.manholes[static_cast<std::size_t>(m.target)]))
      if (const auto* set = x.glimpse ? m.glimpses.find(x.tracker_id) : m.tracker.find(x.tracker_id))
        x.opening = opening_of(*set);

  // SAF-003: a candidate on the opening of a manhole already decided (traversed, off the catalogue,
  // blocked) is that opening seen again, not one more to verify.
  const auto resolved = [](ManholeStatus st) {
    return st == ManholeStatus::traversed || st == ManholeStatus::off_catalogue || st == ManholeStatus::blocked;
  };
  for (auto& x : m.manholes) {
    if (x.status != ManholeStatus::candidate || (m.target >= 0 && &x == &m.manholes[static_cast<std::size_t>(m.target)])) continue;
    if (std::string same; m.on_same_opening(x, resolved, &same) != nullptr) {
      x.status = ManholeStatus::duplicate;
      x.reason = same;
    }
  }

  // Decide.
  m.internal.clear();
  auto decided = m.decide(in);
  if (!m.internal.empty()) return R::failure(Status::internal_error, "mission: " + m.internal);
  return R::success(std::move(decided));
});
}

Command Mission::Impl::decide(const StepInput& in) {
  Impl& m = *this;
  switch (m.phase) {
    case Phase::explore: return m.explore(in);
    case Phase::align:
      if (!in.path_done) return m.follow(false);
      m.verify_start_ns = in.time_ns;
      m.fresh.clear();
      m.fresh_off_catalogue.clear();
      m.fresh_partly_open.clear();
      m.fresh_look.clear();
      m.path = m.verify_sweep(in.position_m, in.yaw_rad);
      m.go(Phase::verify, in.time_ns, "aligned in front of manhole " + std::to_string(m.manholes[static_cast<std::size_t>(m.target)].tracker_id) +
                                          ": re-detect for " + std::to_string(m.config.verify_time_s) + " s");
      return m.path.empty() ? Command{} : m.follow(true);
    case Phase::verify: return m.verify(in);
    case Phase::traverse: {
      if (!in.path_done) return m.follow(false);
      if (m.passing) {  // a traversed manhole passed again: the compartment beyond is explored, go on
        m.passing = false;
        m.path.clear();
        const auto id = m.manholes[static_cast<std::size_t>(m.target)].tracker_id;
        m.target = -1;
        return m.select_next(in, "manhole " + std::to_string(id) + " passed again");
      }
      m.manholes[static_cast<std::size_t>(m.target)].status = ManholeStatus::traversed;
      m.portals.push_back({m.manholes[static_cast<std::size_t>(m.target)].opening, m.config.standoff_m});
      m.portal_manhole.push_back(m.target);
      // SAF-005: `unreachable` was the answer of the portals known then (no sequence of the traversed
      // manholes joined the robot to a view pose); a new portal may join them, so each is tried again
      // (generated tank 19: m17 unreachable with 15 manholes traversed, 21 by the end).
      int again = 0;
      for (auto& x : m.manholes)
        if (x.status == ManholeStatus::unreachable) {
          ++again;
          x.status = ManholeStatus::candidate;
          x.reason = "tried again once manhole " + std::to_string(m.manholes[static_cast<std::size_t>(m.target)].tracker_id) +
                     " was traversed (before: " + x.reason + ")";
        }
      m.path.clear();
      m.rounds = 0;
      m.failures = 0;
      m.go(Phase::explore, in.time_ns, "manhole " + std::to_string(m.manholes[static_cast<std::size_t>(m.target)].tracker_id) +
                                           " traversed: explore the next compartment" +
                                           (again > 0 ? "; " + std::to_string(again) + " unreachable manhole(s) to be tried again" : std::string()));
      m.target = -1;
      return Command{};
    }
    case Phase::home:
      if (!in.path_done) return m.follow(false);
      if (m.candidate_left()) return m.select_next(in, "home leg flown, a manhole confirmed on the way");
      return m.go_home(in, "home leg flown");
    case Phase::land: return {Command::Kind::land, {}, false};
  }
  return Command{};
}

Phase Mission::phase() const noexcept { return impl_->phase; }
bool Mission::landed() const noexcept { return impl_->landed; }
bool Mission::failed() const noexcept { return impl_->failed; }
const MissionManhole* Mission::target() const noexcept {
  if (impl_->target < 0 || impl_->phase == Phase::explore || impl_->phase == Phase::land) return nullptr;
  return &impl_->manholes[static_cast<std::size_t>(impl_->target)];
}
std::size_t Mission::refused_paths() const noexcept { return impl_->refused; }
const std::vector<Transition>& Mission::transitions() const noexcept { return impl_->transitions; }
const std::vector<MissionManhole>& Mission::manholes() const noexcept { return impl_->manholes; }
const planning::VolumetricMap& Mission::map() const noexcept { return impl_->map; }
const detection::Tracker& Mission::tracker() const noexcept { return impl_->tracker; }
const detection::Tracker& Mission::glimpses() const noexcept { return impl_->glimpses; }
const MissionConfig& Mission::config() const noexcept { return impl_->config; }
const std::vector<planning::Portal>& Mission::portals() const noexcept { return impl_->portals; }

}  // namespace manhole::mission
