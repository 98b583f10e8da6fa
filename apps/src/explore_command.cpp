// SPDX-License-Identifier: GPL-3.0-or-later
#include "explore_command.hpp"
#include "json_text.hpp"

#include "data_files.hpp"       // default_sensor_path
#include "detect_command.hpp"   // summarize_latency

#include <manhole/sensor/ouster.hpp>
#include <manhole/sim/scenario.hpp>
#include <manhole/sim/vary.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

namespace manhole::apps {

namespace {

nlohmann::json timing(const std::vector<double>& samples) {
  const auto s = summarize_latency(samples);
  return {{"count", samples.size()}, {"median", s.median_ms}, {"p99", s.p99_ms}, {"max", s.max_ms}};
}

}  // namespace

nlohmann::json explore_report_json(const closedloop::ExploreReport& r, const std::string& scenario, const std::string& sensor,
                                   std::uint64_t seed, double drift) {
  nlohmann::json manholes = nlohmann::json::array();
  for (const auto& m : r.manholes)
    manholes.push_back({{"position", json_vector(m.position_m)}, {"normal", json_vector(m.normal)}, {"detections", m.detections},
                        {"truth", m.truth_id}, {"error_m", m.error_m}});
  return {
      {"scenario", scenario},
      {"sensor", sensor},
      {"seed", seed},
      {"drift", drift},
      {"result", r.result},
      {"reason", r.reason},
      {"start_compartment", r.start_compartment},
      {"sim_time_s", r.sim_time_s},
      {"wall_time_s", r.wall_time_s},
      {"path_length_m", r.path_length_m},
      {"planner_iterations", r.planner_iterations},
      {"planner_failures", r.planner_failures},
      {"frames", r.frames},
      {"explored_volume_m3", r.explored_volume_m3},
      {"compartment_known_fraction", r.compartment_known_fraction},
      {"wall_coverage", {{"fraction", r.wall_coverage.fraction}, {"samples", r.wall_coverage.samples}, {"covered", r.wall_coverage.covered},
                         {"faces", {{"+x", r.wall_coverage.face_fraction[0]}, {"-x", r.wall_coverage.face_fraction[1]},
                                    {"+y", r.wall_coverage.face_fraction[2]}, {"-y", r.wall_coverage.face_fraction[3]},
                                    {"floor", r.wall_coverage.face_fraction[4]}, {"ceiling", r.wall_coverage.face_fraction[5]}}}}},
      {"min_clearance_m", r.min_clearance_m},
      {"collisions", r.collisions},
      {"left_start_compartment", r.left_start_compartment},
      {"final_drift_m", json_vector(r.final_drift_m)},
      {"timings_ms",
       {{"integrate", timing(r.integrate_ms)}, {"plan", timing(r.plan_ms)}, {"simulate", timing(r.simulate_ms)}, {"detect", timing(r.detect_ms)},
        {"plan_graph", timing(r.plan_graph_ms)}, {"plan_gain", timing(r.plan_gain_ms)}}},
      {"plan_vertices", timing(r.plan_vertices)},
      {"confirmed_manholes", manholes},
      {"decisions", r.decisions},
  };
}

FlightSetup load_flight_setup(const std::string& report_path, double drift, const std::string& scenario_spec,
                              const std::string& sensor_path_in, std::optional<std::uint64_t> vary_seed, bool vary_stiffeners) {
  FlightSetup out;
  if (report_path.empty()) {
    out.message = "--report is required";
    return out;
  }
  if (!std::isfinite(drift) || drift < 0.0 || drift > 0.5) {
    out.message = "--drift must be in [0, 0.5] (a fraction of the distance flown)";
    return out;
  }
  auto scenario = sim::load_scenario(scenario_spec);
  if (!scenario) {
    out.exit_code = scenario.status == sim::Status::io_error ? 2 : 1;
    out.message = "--scenario: " + scenario.message;
    return out;
  }
  if (vary_seed) {
    sim::VaryConfig vary_config;
    vary_config.draw_stiffeners = vary_stiffeners;
    auto v = sim::vary_scenario(scenario.value(), *vary_seed, vary_config);
    if (!v) {
      out.message = "--vary: " + v.message;
      return out;
    }
    nlohmann::json manholes = nlohmann::json::array();
    for (const auto& m : v.value().scenario.manholes)
      manholes.push_back({{"id", m.id},
                          {"center", json_vector(m.center_m)},
                          {"width_m", m.width_m},
                          {"height_m", m.height_m},
                          {"corner_radius_m", m.corner_radius_m}});
    // The drawn stiffener rows (per compartment and wall) and their boxes, so that a report shows the tank.
    nlohmann::json rows = nlohmann::json::array(), boxes = nlohmann::json::array();
    for (const auto& row : v.value().stiffener_walls)
      rows.push_back({{"compartment", row.compartment},
                      {"wall", row.wall},
                      {"drawn", row.drawn},
                      {"placed", row.placed},
                      {"pieces", row.pieces},
                      {"spacing_m", row.spacing_m},
                      {"first_m", row.first_m},
                      {"depth_m", row.depth_m},
                      {"thickness_m", row.thickness_m}});
    if (v.value().stiffeners_drawn)
      for (const auto& o : v.value().scenario.obstacles)
        if (o.id.find("-stiffener") != std::string::npos)
          boxes.push_back({{"id", o.id}, {"min", json_vector(o.min_m)}, {"max", json_vector(o.max_m)}});
    out.variation = {{"seed", v.value().seed},
                     {"scale", {v.value().scale_x, v.value().scale_y, v.value().scale_z}},
                     {"attempt", v.value().attempt},
                     {"manholes", manholes},
                     {"start", json_vector(v.value().scenario.start_m)},
                     {"stiffeners",
                      {{"drawn", v.value().stiffeners_drawn},
                       {"base_removed", v.value().base_stiffeners_removed},
                       {"count", boxes.size()},
                       {"walls", rows},
                       {"boxes", boxes}}}};
    scenario.value() = std::move(v.value().scenario);
  }
  auto world = sim::World::make(std::move(scenario).value());
  if (!world) {
    out.message = "--scenario: " + world.message;
    return out;
  }
  const std::string sensor_path = sensor_path_in.empty() ? default_sensor_path() : sensor_path_in;
  auto meta = sensor_path.empty() ? sensor::nominal_os0_64(1024) : sensor::load_ouster_metadata(sensor_path);
  if (!meta) {
    out.exit_code = meta.status == sensor::Status::io_error ? 2 : 1;
    out.message = "--sensor: " + meta.message;
    return out;
  }
  auto geometry = sensor::make_geometry(meta.value());
  if (!geometry) {
    out.message = "--sensor: " + geometry.message;
    return out;
  }
  out.exit_code = 0;
  out.world = std::make_shared<const sim::World>(std::move(world).value());
  out.geometry = geometry.value();
  out.sensor_name = sensor_path.empty() ? "builtin:nominal-os0-64" : sensor_path;
  return out;
}

std::string write_report_and_trajectory(const std::string& report_path, const nlohmann::json& report,
                                        const std::string& trajectory_path,
                                        const std::vector<closedloop::TrajectoryRow>& trajectory) {
  {
    std::ofstream f(report_path);
    if (!(f << json_text(report))) return "cannot write " + report_path;
  }
  if (trajectory_path.empty()) return {};
  std::ofstream f(trajectory_path);
  f << "t,x,y,z,yaw,phase\n" << std::setprecision(9);
  for (const auto& row : trajectory)
    f << row.t_s << ',' << row.position_m.x() << ',' << row.position_m.y() << ',' << row.position_m.z() << ',' << row.yaw_rad << ','
      << row.phase << '\n';
  if (!f.flush()) return "cannot write " + trajectory_path;
  return {};
}

ExploreOutcome run_explore(const ExploreOptions& o) {
  ExploreOutcome out;
  auto setup = load_flight_setup(o.report_path, o.drift, o.scenario, o.sensor_path,
                                 o.vary ? std::optional<std::uint64_t>(o.seed) : std::nullopt, o.vary_stiffeners);
  if (setup.exit_code != 0) {
    out.exit_code = setup.exit_code;
    out.message = setup.message;
    return out;
  }
  closedloop::ExploreConfig cfg;
  cfg.seed = o.seed;
  cfg.drift_fraction = o.drift;
  cfg.time_limit_s = o.time_limit_s;
  closedloop::Progress progress;
  bool printed = false;
  if (o.progress)
    progress = [&printed](double t, int it, double known) {
      std::fprintf(stderr, "\rexplore: t = %6.1f s  iterations %3d  known %6.2f m^3", t, it, known);
      printed = true;
    };
  const auto& world_ptr = setup.world;
  auto run = closedloop::run_exploration(world_ptr, setup.geometry, cfg, progress);
  if (printed) std::fprintf(stderr, "\n");
  if (!run) {
    out.message = run.message;
    return out;
  }
  const auto& r = run.value().report;
  out.report = explore_report_json(r, o.scenario, setup.sensor_name, o.seed, o.drift);
  if (o.vary) {
    out.report["vary"] = true;
    out.report["variation"] = setup.variation;
  }
  if (auto why = write_report_and_trajectory(o.report_path, out.report, o.trajectory_path, run.value().trajectory); !why.empty()) {
    out.exit_code = 2;
    out.message = why;
    return out;
  }
  const auto& map = run.value().map;
  auto wrote = [&](const planning::Result<bool>& w) {
    if (w) return true;
    out.exit_code = w.status == planning::Status::io_error ? 2 : 1;
    out.message = w.message;
    return false;
  };
  if (!o.map_bt_path.empty() && !wrote(map.write_bt(o.map_bt_path))) return out;
  if (!o.map_ply_path.empty() && !wrote(map.write_occupied_ply(o.map_ply_path))) return out;
  if (!o.map_png_path.empty()) {
    std::vector<Eigen::Vector3d> path, marks;
    for (std::size_t i = 0; i < run.value().trajectory.size(); i += 5) path.push_back(run.value().trajectory[i].position_m);
    for (const auto& m : r.manholes) marks.push_back(m.position_m);
    // The slab between the start compartment's floor and ceiling voxels (0.3 m off each): a column is
    // dark where a wall, obstacle or rim stands, not because every column has a floor.
    const auto b = map.bounds();
    double z0 = b.min().z(), z1 = b.max().z();
    for (const auto& c : world_ptr->scenario().compartments)
      if (c.id == r.start_compartment) {
        z0 = c.min_m.z() + 0.3;
        z1 = c.max_m.z() - 0.3;
      }
    if (!wrote(map.write_top_down_png(o.map_png_path, z0, z1, path, marks, 8))) return out;
  }
  std::ostringstream s;
  s << "explore: " << r.result << " after " << r.sim_time_s << " s simulated (" << r.wall_time_s << " s wall), "
    << r.planner_iterations << " iterations, " << r.path_length_m << " m flown, wall coverage " << r.wall_coverage.fraction
    << ", collisions " << r.collisions << ", min clearance " << r.min_clearance_m << " m";
  out.summary = s.str();
  out.exit_code = 0;
  return out;
}

}  // namespace manhole::apps
