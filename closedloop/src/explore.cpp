// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/closedloop/explore.hpp>
#include <manhole/planning/seen_free.hpp>

#include "loop_common.hpp"

#include <manhole/mission/mission.hpp>
#include <manhole/sim/occlusion.hpp>
#include <manhole/sim/simulator.hpp>
#include <manhole/sim/surface_distance.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <sstream>

namespace manhole::closedloop {

using detail::ms_since;

std::string_view to_string(Status status) noexcept {
  switch (status) {
    case Status::ok: return "ok";
    case Status::invalid_config: return "invalid_config";
    case Status::invalid_argument: return "invalid_argument";
    case Status::sim_error: return "sim_error";
  }
  return "unknown";
}

std::string ExploreConfig::validate() const {
  auto bad = [](const char* m, double v, const char* why) {
    std::ostringstream s;
    s << m << " = " << v << ": " << why;
    return s.str();
  };
  if (!std::isfinite(drift_fraction) || drift_fraction < 0.0 || drift_fraction > 0.5)
    return bad("drift_fraction", drift_fraction, "must be in [0, 0.5]");
  if (!std::isfinite(time_limit_s) || time_limit_s <= 0.0) return bad("time_limit_s", time_limit_s, "must be finite and > 0");
  if (!std::isfinite(control_period_s) || control_period_s <= 0.0 || control_period_s > 0.1)
    return bad("control_period_s", control_period_s, "must be in (0, 0.1]");
  if (control_steps_per_frame < 1) return bad("control_steps_per_frame", control_steps_per_frame, "must be >= 1");
  if (!std::isfinite(start_free_radius_m) || start_free_radius_m < 0.0)
    return bad("start_free_radius_m", start_free_radius_m, "must be finite and >= 0");
  if (completion_rounds < 1) return bad("completion_rounds", completion_rounds, "must be >= 1");
  if (!std::isfinite(hover_after_failure_s) || hover_after_failure_s < 0.0)
    return bad("hover_after_failure_s", hover_after_failure_s, "must be finite and >= 0");
  if (max_consecutive_failures < 1) return bad("max_consecutive_failures", max_consecutive_failures, "must be >= 1");
  if (keep_out_min_detections < 1) return bad("keep_out_min_detections", keep_out_min_detections, "must be >= 1");
  if (cage_struts < 0 || cage_struts > 64) return bad("cage_struts", cage_struts, "must be in [0, 64]");
  if (auto w = map.validate(); !w.empty()) return "map." + w;
  if (auto w = planner.validate(); !w.empty()) return "planner." + w;
  if (auto w = vehicle.validate(); !w.empty()) return "vehicle." + w;
  if (auto w = sensor.validate(); !w.empty()) return "sensor." + w;
  if (auto w = detector.validate(); !w.empty()) return "detector." + w;
  return {};
}

Coverage wall_coverage(const planning::VolumetricMap& map, const sim::World& world, const std::string& id, double spacing) {
  Coverage out;
  const auto& mesh = world.mesh();
  const double res = map.resolution_m();
  double total = 0.0, covered = 0.0;
  std::array<double, 6> face_total{}, face_covered{};
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& s = mesh.surfaces[mesh.surface_of_triangle[t]];
    if (s.kind != sim::SurfaceKind::wall || s.owner != id) continue;
    const Eigen::Vector3d a = mesh.vertices[mesh.triangles[t][0]], b = mesh.vertices[mesh.triangles[t][1]],
                          c = mesh.vertices[mesh.triangles[t][2]];
    const Eigen::Vector3d cross = (b - a).cross(c - a);
    const double area = 0.5 * cross.norm();
    if (!(area > 0.0)) continue;
    const Eigen::Vector3d n = cross.normalized();
    int axis = 0;
    n.cwiseAbs().maxCoeff(&axis);
    const auto face = static_cast<std::size_t>(2 * axis + (n[axis] > 0.0 ? 0 : 1));
    const int k = std::max(1, static_cast<int>(std::ceil(std::max({(b - a).norm(), (c - a).norm(), (c - b).norm()}) / spacing)));
    // Centres of the k² sub-triangles of a regular subdivision: equal areas, so equal weights.
    std::vector<Eigen::Vector3d> pts;
    for (int i = 0; i < k; ++i)
      for (int j = 0; i + j < k; ++j) {
        pts.push_back(a + (b - a) * ((i + 1.0 / 3.0) / k) + (c - a) * ((j + 1.0 / 3.0) / k));
        if (i + j + 1 < k) pts.push_back(a + (b - a) * ((i + 2.0 / 3.0) / k) + (c - a) * ((j + 2.0 / 3.0) / k));
      }
    const double w = area / static_cast<double>(pts.size());
    for (const auto& p : pts) {
      bool hit = false;
      for (int side = -1; side <= 1 && !hit; ++side)
        hit = map.state(p + n * (0.5 * res * side)) == planning::VoxelState::occupied;
      ++out.samples;
      total += w;
      face_total[face] += w;
      if (hit) {
        ++out.covered;
        covered += w;
        face_covered[face] += w;
      }
    }
  }
  out.fraction = total > 0.0 ? covered / total : 0.0;
  for (std::size_t f = 0; f < 6; ++f) out.face_fraction[f] = face_total[f] > 0.0 ? face_covered[f] / face_total[f] : 0.0;
  return out;
}

namespace {



std::string fmt_t(double t) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(2);
  s << "t=" << t << " s: ";
  return s.str();
}

}  // namespace

Result<ExploreOutput> run_exploration(std::shared_ptr<const sim::World> world, std::shared_ptr<const sensor::SensorGeometry> geometry,
                                      const ExploreConfig& config_in, const Progress& progress) {
  using R = Result<ExploreOutput>;
  const auto wall0 = std::chrono::steady_clock::now();
  if (auto why = config_in.validate(); !why.empty()) return R::failure(Status::invalid_config, "explore: " + why);
  if (!world || !geometry) return R::failure(Status::invalid_argument, "explore: no world or no sensor geometry");
  ExploreConfig cfg = config_in;
  cfg.sensor.seed = cfg.seed;
  cfg.planner.seed = cfg.seed;
  cfg.planner.robot_radius_m = cfg.vehicle.robot_radius_m;
  // The map covers the tank's envelope.
  Eigen::AlignedBox3d envelope;
  for (const auto& c : world->scenario().compartments) envelope.extend(Eigen::AlignedBox3d(c.min_m, c.max_m));
  cfg.map.bounds_min_m = envelope.min() - Eigen::Vector3d::Constant(0.5);
  cfg.map.bounds_max_m = envelope.max() + Eigen::Vector3d::Constant(0.5);

  sim::RobotOcclusion occlusion;
  if (cfg.cage_struts > 0) occlusion.frame_model = sim::cage_frame_model(cfg.cage_struts);
  auto simulator = sim::Simulator::create(world, occlusion);
  if (!simulator) return R::failure(Status::sim_error, "explore: " + simulator.message);
  auto distance = sim::SurfaceDistance::create(world->mesh());
  if (!distance) return R::failure(Status::sim_error, "explore: " + distance.message);
  auto map = planning::VolumetricMap::create(cfg.map);
  if (!map) return R::failure(Status::invalid_config, "explore: " + map.message);
  auto planner = planning::ExplorationPlanner::create(cfg.planner);
  if (!planner) return R::failure(Status::invalid_config, "explore: " + planner.message);
  auto detector = detection::Detector::create(cfg.detector);
  if (!detector) return R::failure(Status::invalid_config, "explore: " + detector.message);
  detection::Tracker tracker;

  const Eigen::Vector3d start = world->start_pose().translation();
  const double r = cfg.vehicle.robot_radius_m;
  const double start_clear = distance.value().query(start).distance_m;
  if (start_clear < r) {
    std::ostringstream s;
    s << "explore: the start (" << start.transpose() << ") is " << start_clear << " m from a surface: the robot sphere (r = " << r
      << " m) does not fit there";
    return R::failure(Status::invalid_argument, s.str());
  }

  ExploreOutput out;
  ExploreReport& rep = out.report;
  rep.start_compartment = world->compartment_id_at(start);
  if (auto f = map.value().set_free_sphere(start, std::min(cfg.start_free_radius_m, start_clear)); !f)
    return R::failure(Status::invalid_argument, "explore: " + f.message);

  Vehicle vehicle(cfg.vehicle, VehicleState{start, Eigen::Vector3d::Zero(), 0.0});
  detail::Drift drift_model(cfg.seed, cfg.drift_fraction);

  // The mission's seen-free check (robot radius + the point planner's margin; planning::path_seen_free).
  std::string refused_why;
  const double seen_radius = r + mission::MissionConfig{}.aligner.safety_margin_m;
  auto seen_free = [&](const std::vector<planning::Waypoint>& path, const Eigen::Vector3d& from) {
    std::vector<Eigen::Vector3d> pts{from};
    for (const auto& w : path)
      if ((w.position_m - pts.back()).norm() > 1e-9) pts.push_back(w.position_m);
    if (pts.size() < 2) return true;
    auto c = planning::path_seen_free(map.value(), pts, seen_radius);
    refused_why = c ? c.value().reason : c.message;
    return c.ok() && c.value().free;
  };
  const double dt = cfg.control_period_s;
  double hover_until = 0.0;
  int rounds = 0, consecutive_failures = 0;
  bool in_collision = false;
  rep.min_clearance_m = start_clear - r;
  std::uint64_t frame_index = 0;
  double next_progress = 0.0;
  const auto limit_steps = static_cast<long>(std::ceil(cfg.time_limit_s / dt));
  rep.result = "time_limit";
  rep.reason = "time limit reached before the compartment was explored";

  for (long k = 0; k <= limit_steps; ++k) {
    const double t = static_cast<double>(k) * dt;
    const VehicleState& s = vehicle.state();
    const Eigen::Vector3d drift = drift_model.offset();
    const Eigen::Vector3d estimate = s.position_m + drift;

    if (k % cfg.control_steps_per_frame == 0) {
      auto frame = detail::frame_at(simulator.value(), geometry, s, estimate, cfg.sensor, frame_index++, rep.simulate_ms);
      if (!frame) return R::failure(Status::sim_error, "explore: " + frame.message);
      auto t0 = std::chrono::steady_clock::now();
      auto integrated = map.value().integrate(frame.value());
      rep.integrate_ms.push_back(ms_since(t0));
      if (!integrated) return R::failure(Status::sim_error, "explore: " + integrated.message);
      ++rep.frames;
      if (cfg.detect) {
        t0 = std::chrono::steady_clock::now();
        auto found = detector.value().detect(frame.value());
        rep.detect_ms.push_back(ms_since(t0));
        if (found)
          for (const auto& d : found.value().detections) (void)tracker.add(d);
      }
    }

    if (vehicle.idle() && t >= hover_until) {
      const auto keep_out = mission::keep_outs(tracker, static_cast<std::size_t>(cfg.keep_out_min_detections));
      auto t0 = std::chrono::steady_clock::now();
      auto plan = planner.value().plan(map.value(), {estimate, s.yaw_rad}, keep_out);
      rep.plan_ms.push_back(ms_since(t0));
      ++rep.planner_iterations;
      if (plan.ok()) {
        rep.plan_graph_ms.push_back(plan.value().graph_ms);
        rep.plan_gain_ms.push_back(plan.value().gain_ms);
        rep.plan_vertices.push_back(static_cast<double>(plan.value().vertices));
      }
      if (plan.ok() && plan.value().explored) {
        ++rounds;
        rep.decisions.push_back(fmt_t(t) + plan.value().reason + " (round " + std::to_string(rounds) + " of " +
                                std::to_string(cfg.completion_rounds) + ")");
        if (rounds >= cfg.completion_rounds) {
          rep.result = "explored";
          rep.reason = plan.value().reason;
          rep.sim_time_s = t;
          break;
        }
        hover_until = t + 2.0 * dt * cfg.control_steps_per_frame;  // two new frames before asking again
        consecutive_failures = 0;
      } else if (plan.ok() && !seen_free(plan.value().path, estimate)) {
        // SAF-001, as the mission: a path not seen free in the map is never commanded; plan again.
        ++rep.planner_failures;
        ++consecutive_failures;
        rounds = 0;
        rep.decisions.push_back(fmt_t(t) + "path refused: " + refused_why);
        hover_until = t + cfg.hover_after_failure_s;
      } else if (plan.ok()) {
        rounds = 0;
        consecutive_failures = 0;
        vehicle.set_path(plan.value().path);
        std::ostringstream d;
        d << fmt_t(t) << "explore: " << plan.value().reason << "; path " << plan.value().path_length_m << " m";
        rep.decisions.push_back(d.str());
      } else {
        ++rep.planner_failures;
        ++consecutive_failures;
        rounds = 0;
        rep.decisions.push_back(fmt_t(t) + std::string(planning::to_string(plan.status)) + ": " + plan.message);
        hover_until = t + cfg.hover_after_failure_s;
        if (consecutive_failures >= cfg.max_consecutive_failures) {
          rep.result = "failed";
          rep.reason = std::to_string(consecutive_failures) + " planner failures in a row; last: " + plan.message;
          rep.sim_time_s = t;
          break;
        }
      }
    }

    // The true trajectory, the clearance and the compartment at this step.
    out.trajectory.push_back({t, s.position_m, s.yaw_rad, "explore"});
    const double clearance = distance.value().query(s.position_m).distance_m - r;
    rep.min_clearance_m = std::min(rep.min_clearance_m, clearance);
    if (clearance < 0.0 && !in_collision) ++rep.collisions;
    in_collision = clearance < 0.0;
    const std::string here = world->compartment_id_at(s.position_m);
    if (!here.empty() && here != rep.start_compartment) rep.left_start_compartment = true;

    const Eigen::Vector3d before = s.position_m;
    vehicle.step(dt, drift);
    const double ds = (vehicle.state().position_m - before).norm();
    drift_model.advance(ds);
    rep.path_length_m += ds;
    rep.sim_time_s = t;
    if (progress && t >= next_progress) {
      progress(t, rep.planner_iterations, map.value().statistics().known_volume_m3);
      next_progress = t + 1.0;
    }
  }

  rep.final_drift_m = drift_model.offset();
  rep.explored_volume_m3 = map.value().statistics().known_volume_m3;
  if (auto id = world->compartment_at(start)) {
    const Eigen::AlignedBox3d box = world->free_box(*id);
    const auto grid = map.value().snapshot(box);
    std::size_t known = 0, total = 0;
    for (int z = 0; z < grid.dims().z(); ++z)
      for (int y = 0; y < grid.dims().y(); ++y)
        for (int x = 0; x < grid.dims().x(); ++x) {
          const Eigen::Vector3i i = grid.first() + Eigen::Vector3i(x, y, z);
          if (!box.contains(planning::voxel_center(i, grid.resolution_m()))) continue;
          ++total;
          known += grid.state_at(i) != planning::VoxelState::unknown;
        }
    rep.compartment_known_fraction = total > 0 ? static_cast<double>(known) / static_cast<double>(total) : 0.0;
  }
  rep.wall_coverage = wall_coverage(map.value(), *world, rep.start_compartment);
  for (const auto& m : tracker.sets()) {
    if (!m.confirmed) continue;
    ConfirmedManhole c;
    c.position_m = m.position_m;
    c.normal = m.normal;
    c.detections = m.count;
    double best = 0.5;
    for (const auto& o : world->openings()) {
      const double e = (o.rim_center_seen_from(rep.start_compartment) - m.position_m).norm();
      if (e < best) {
        best = e;
        c.truth_id = o.id;
        c.error_m = e;
      }
    }
    rep.manholes.push_back(c);
  }
  rep.wall_time_s = ms_since(wall0) / 1000.0;
  out.map = std::move(map).value();
  return R::success(std::move(out));
}

}  // namespace manhole::closedloop
