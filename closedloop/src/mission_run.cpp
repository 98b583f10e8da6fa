// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/closedloop/mission_run.hpp>

#include "loop_common.hpp"

#include <manhole/sim/occlusion.hpp>
#include <manhole/sim/simulator.hpp>
#include <manhole/sim/surface_distance.hpp>
#include <manhole/planning/seen_free.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <random>
#include <sstream>

namespace manhole::closedloop {

using detail::ms_since;

std::string MissionRunConfig::validate() const {
  ExploreConfig e;  // the shared members are checked by the exploration's own rules
  e.drift_fraction = drift_fraction;
  e.time_limit_s = time_limit_s;
  e.control_period_s = control_period_s;
  e.control_steps_per_frame = control_steps_per_frame;
  e.cage_struts = cage_struts;
  e.vehicle = vehicle;
  e.sensor = sensor;
  if (auto w = e.validate(); !w.empty()) return w;
  if (auto w = mission.validate(); !w.empty()) return "mission." + w;
  if (auto w = camera.validate(); !w.empty()) return "camera." + w;
  return {};
}

namespace {
}  // namespace

double true_path_clearance(const sim::SurfaceDistance& distance, std::span<const Eigen::Vector3d> path_m, double radius_m,
                           Eigen::Vector3d* where_m) {
  double worst = std::numeric_limits<double>::infinity();
  for (std::size_t j = 0; j + 1 < path_m.size(); ++j) {
    const Eigen::Vector3d a = path_m[j], b = path_m[j + 1];
    const double len = (b - a).norm();
    double u = 0.0;
    while (true) {  // sphere tracing: no surface is nearer than the distance just measured
      const Eigen::Vector3d p = len > 0.0 ? Eigen::Vector3d(a + (b - a) * (u / len)) : a;
      const double c = distance.query(p).distance_m - radius_m;
      if (c < worst) {
        worst = c;
        if (where_m != nullptr) *where_m = p;
      }
      if (c < 0.0) return worst;
      if (u >= len) break;
      u = std::min(len, u + std::max(c, 0.005));
    }
  }
  return worst;
}

Result<MissionOutput> run_mission(std::shared_ptr<const sim::World> world, std::shared_ptr<const sensor::SensorGeometry> geometry,
                                  const MissionRunConfig& config_in, const Progress& progress) {
  using R = Result<MissionOutput>;
  const auto wall0 = std::chrono::steady_clock::now();
  if (auto why = config_in.validate(); !why.empty()) return R::failure(Status::invalid_config, "mission run: " + why);
  if (!world || !geometry) return R::failure(Status::invalid_argument, "mission run: no world or no sensor geometry");
  MissionRunConfig cfg = config_in;
  cfg.sensor.seed = cfg.seed;
  cfg.mission.explorer.seed = cfg.seed;
  cfg.mission.aligner.seed = cfg.seed;
  cfg.mission.explorer.robot_radius_m = cfg.vehicle.robot_radius_m;
  Eigen::AlignedBox3d envelope;
  for (const auto& c : world->scenario().compartments) envelope.extend(Eigen::AlignedBox3d(c.min_m, c.max_m));
  cfg.mission.map.bounds_min_m = envelope.min() - Eigen::Vector3d::Constant(0.5);
  cfg.mission.map.bounds_max_m = envelope.max() + Eigen::Vector3d::Constant(0.5);

  sim::RobotOcclusion occlusion;
  if (cfg.cage_struts > 0) occlusion.frame_model = sim::cage_frame_model(cfg.cage_struts);
  auto simulator = sim::Simulator::create(world, occlusion);
  if (!simulator) return R::failure(Status::sim_error, "mission run: " + simulator.message);
  auto distance = sim::SurfaceDistance::create(world->mesh());
  if (!distance) return R::failure(Status::sim_error, "mission run: " + distance.message);
  auto mission = mission::Mission::create(cfg.mission);
  if (!mission) return R::failure(Status::invalid_config, "mission run: " + mission.message);
  std::shared_ptr<const sensor::SensorGeometry> camera;
  std::optional<sim::Simulator> camera_sim;  // without the cage: the cameras look past it
  if (cfg.depth_cameras) {
    auto g = sensor::make_geometry(cfg.camera);
    if (!g) return R::failure(Status::invalid_config, "mission run: camera: " + g.message);
    camera = std::move(g).value();
    auto cs = sim::Simulator::create(world);
    if (!cs) return R::failure(Status::sim_error, "mission run: " + cs.message);
    camera_sim.emplace(std::move(cs).value());
  }

  const Eigen::Vector3d start = world->start_pose().translation();
  const double r = cfg.vehicle.robot_radius_m;
  const double start_clear = distance.value().query(start).distance_m;
  if (start_clear < r) {
    std::ostringstream s;
    s << "mission run: the start is " << start_clear << " m from a surface: the robot sphere (r = " << r << " m) does not fit there";
    return R::failure(Status::invalid_argument, s.str());
  }
  MissionReport rep;
  std::vector<TrajectoryRow> trajectory;
  Vehicle vehicle(cfg.vehicle, VehicleState{start, Eigen::Vector3d::Zero(), 0.0});
  detail::Drift drift_model(cfg.seed, cfg.drift_fraction);
  const double dt = cfg.control_period_s;
  bool in_collision = false;
  rep.min_clearance_m = start_clear - r;
  std::uint64_t frame_index = 0;
  double next_progress = 0.0;
  const auto limit_steps = static_cast<long>(std::ceil(cfg.time_limit_s / dt));
  rep.result = "incomplete";
  rep.reason = "time limit reached before the mission landed";
  for (long k = 0; k <= limit_steps; ++k) {
    const double t = static_cast<double>(k) * dt;
    const VehicleState& s = vehicle.state();
    const Eigen::Vector3d drift = drift_model.offset();
    const Eigen::Vector3d estimate = s.position_m + drift;
    if (k % cfg.control_steps_per_frame == 0) {
      auto frame = detail::frame_at(simulator.value(), geometry, s, estimate, cfg.sensor, frame_index++, rep.simulate_ms);
      if (!frame) return R::failure(Status::sim_error, "mission run: " + frame.message);
      std::vector<sensor::Frame> cameras;
      if (camera) {
        for (int cam = 0; cam < 2; ++cam) {  // x forward turned up, then down; noise streams apart from the LiDAR's (their own seeds)
          const double pitch = (cam == 0 ? -0.5 : 0.5) * std::numbers::pi;
          sim::SensorConfig camera_noise = cfg.sensor;
          camera_noise.seed = cfg.sensor.seed ^ (0x9E3779B97F4A7C15ULL * static_cast<std::uint64_t>(cam + 1));
          auto f = detail::frame_at(*camera_sim, camera, s, estimate, camera_noise, frame_index - 1, rep.simulate_ms, pitch);
          if (!f) return R::failure(Status::sim_error, "mission run: camera: " + f.message);
          cameras.push_back(std::move(f).value());
        }
      }
      mission::StepInput in;
      in.time_ns = static_cast<std::int64_t>(std::llround(t * 1e9));
      in.position_m = estimate;
      in.yaw_rad = s.yaw_rad;
      in.path_done = vehicle.idle();
      in.frame = &frame.value();
      in.map_frames = cameras;
      auto t0 = std::chrono::steady_clock::now();
      auto cmd = mission.value().step(in);
      rep.step_ms.push_back(ms_since(t0));
      if (!cmd) {  // SAF-006: in simulation every frame is well formed, so any refusal is a failure
        rep.result = "failed";
        rep.reason = "mission step " + std::string(mission::to_string(cmd.status)) + ": " + cmd.message;
        rep.sim_time_s = t;
        break;
      }
      if (cmd.value().kind == mission::Command::Kind::follow && cmd.value().new_path) {
        // The monitor: the path as commanded, against the map the mission holds now (SAF-001).
        std::vector<Eigen::Vector3d> pts;
        for (const auto& w : cmd.value().path) pts.push_back(w.position_m);
        if (pts.empty() || (pts.front() - estimate).norm() > 1e-6) pts.insert(pts.begin(), estimate);
        std::vector<planning::Opening> crossing;
        if (const auto* tm = mission.value().target(); tm != nullptr && mission.value().phase() == mission::Phase::traverse)
          crossing.push_back(tm->opening);
        auto seen = planning::path_seen_free(mission.value().map(), pts, cfg.mission.explorer.robot_radius_m, crossing);
        if (!seen || !seen.value().free) {
          ++rep.invariant_violations;
          std::ostringstream v;
          v << t << " s, " << mission::to_string(mission.value().phase()) << ": SAF-001 commanded path not seen free: "
            << (seen ? seen.value().reason : seen.message);
          rep.violations.push_back(v.str());
        }
        // ... and against the truth (the map's own soundness): the commanded path, moved back by the drift
        // (the robot flies it in its estimate), must keep the robot sphere out of the structure. A map
        // that held free what is solid (eroded plate voxels) passed the check above and flew the robot
        // into a plate (generated tank 5): this names that at the command, before the collision.
        {
          std::vector<Eigen::Vector3d> truth_pts;
          for (const auto& p : pts) truth_pts.push_back(p - drift);
          Eigen::Vector3d where = Eigen::Vector3d::Zero();
          if (const double worst = true_path_clearance(distance.value(), truth_pts, r, &where); worst < 0.0) {
            ++rep.invariant_violations;
            std::ostringstream v;
            v.precision(3);
            v << t << " s, " << mission::to_string(mission.value().phase()) << ": SAF-001 commanded path meets the structure (true clearance "
              << worst << " m at (" << where.x() << ", " << where.y() << ", " << where.z() << ")): the map held free what is solid";
            rep.violations.push_back(v.str());
          }
        }
        vehicle.set_path(cmd.value().path);
      }
      if (cmd.value().kind != mission::Command::Kind::follow) vehicle.stop();
      if (rep.invariant_violations > 0) {
        rep.result = "failed";
        rep.reason = rep.violations.front();
        rep.sim_time_s = t;
        break;
      }
      if (mission.value().landed()) {
        rep.sim_time_s = t;
        break;
      }
    }
    const std::string phase(mission::to_string(mission.value().phase()));
    trajectory.push_back({t, s.position_m, s.yaw_rad, phase});
    rep.phase_time_s[phase] += dt;
    const double clearance = distance.value().query(s.position_m).distance_m - r;
    rep.min_clearance_m = std::min(rep.min_clearance_m, clearance);
    if (clearance < 0.0 && !in_collision) ++rep.collisions;
    in_collision = clearance < 0.0;
    const std::string here = world->compartment_id_at(s.position_m);
    if (!here.empty() && std::find(rep.compartments_visited.begin(), rep.compartments_visited.end(), here) == rep.compartments_visited.end())
      rep.compartments_visited.push_back(here);
    const Eigen::Vector3d before = s.position_m;
    vehicle.step(dt, drift);
    const double ds = (vehicle.state().position_m - before).norm();
    drift_model.advance(ds);
    rep.path_length_m += ds;
    rep.sim_time_s = t;
    if (progress && t >= next_progress) {
      progress(t, static_cast<int>(rep.compartments_visited.size()), 0.0);
      next_progress = t + 1.0;
    }
  }
  rep.final_drift_m = drift_model.offset();
  rep.refused_paths = mission.value().refused_paths();
  rep.home_distance_m = (vehicle.state().position_m - start).norm();
  rep.home_reached = cfg.mission.return_home && mission.value().landed() && !mission.value().failed() &&
                     rep.home_distance_m <= cfg.mission.home_tolerance_m;
  rep.transitions = mission.value().transitions();
  for (const auto& m : mission.value().manholes()) {
    MissionManholeReport mr;
    mr.manhole = m;
    double best = 0.5;
    for (const auto& o : world->openings()) {
      const double e = (o.center_m - m.opening.center_m).norm();
      if (e < best) {
        best = e;
        mr.truth_id = o.id;
        mr.error_cm = 100.0 * e;
        const double c = std::abs(o.normal.dot(m.opening.normal.normalized()));
        mr.angle_error_deg = std::acos(std::min(1.0, c)) * 180.0 / std::numbers::pi;
      }
    }
    rep.manholes.push_back(mr);
  }
  const std::size_t reachable = world->scenario().compartments.size();
  if (mission.value().failed()) {
    rep.result = "failed";
    rep.reason = rep.transitions.empty() ? std::string("the mission failed") : rep.transitions.back().reason;
  } else if (rep.result != "failed" && mission.value().landed()) {
    const bool all = rep.compartments_visited.size() == reachable;
    rep.result = all ? "complete" : "incomplete";
    rep.reason = (all ? "landed after visiting every compartment: " : "landed with compartments not visited: ") +
                 (rep.transitions.empty() ? std::string() : rep.transitions.back().reason);
  }
  rep.wall_time_s = ms_since(wall0) / 1000.0;
  return R::success(MissionOutput{std::move(rep), std::move(trajectory), std::move(mission).value()});
}

}  // namespace manhole::closedloop
