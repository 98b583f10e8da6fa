// SPDX-License-Identifier: GPL-3.0-or-later
#include "mission_command.hpp"
#include "json_text.hpp"

#include "detect_command.hpp"   // summarize_latency
#include "explore_command.hpp"  // load_flight_setup
#include "mission_picture.hpp"

#include <manhole/closedloop/mission_run.hpp>
#include <manhole/sensor/ouster.hpp>
#include <manhole/sim/scenario.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <optional>
#include <sstream>

namespace manhole::apps {

namespace {
// "0.6x0.8,0.5x0.7" → sizes; an empty optional names the bad entry in `why`.
std::optional<std::vector<detection::ManholeSize>> parse_sizes(const std::string& text, std::string& why) {
  std::vector<detection::ManholeSize> out;
  std::stringstream all(text);
  std::string item;
  while (std::getline(all, item, ',')) {
    const auto x = item.find('x');
    double w = 0.0, h = 0.0;
    bool ok = x != std::string::npos;
    if (ok) {
      std::istringstream a(item.substr(0, x)), b(item.substr(x + 1));
      ok = (a >> w) && a.eof() && (b >> h) && b.eof() && std::isfinite(w) && std::isfinite(h) && w > 0.0 && h > 0.0 && w <= 5.0 && h <= 5.0;
    }
    if (!ok) {
      why = "--manhole-sizes: '" + item + "' is not WxH with 0 < W, H <= 5 m (e.g. 0.6x0.8)";
      return std::nullopt;
    }
    out.push_back({w, h});
  }
  if (out.empty()) {
    why = "--manhole-sizes: no size given";
    return std::nullopt;
  }
  return out;
}
}  // namespace

MissionOutcome run_mission_command(const MissionOptions& o) {
  MissionOutcome out;
  auto setup = load_flight_setup(o.report_path, o.drift, o.scenario, o.sensor_path,
                                 o.vary ? std::optional<std::uint64_t>(o.seed) : std::nullopt, o.vary_stiffeners);
  if (setup.exit_code != 0) {
    out.exit_code = setup.exit_code;
    out.message = setup.message;
    return out;
  }
  closedloop::MissionRunConfig cfg;
  if (!o.manhole_sizes.empty()) {
    std::string why;
    auto sizes = parse_sizes(o.manhole_sizes, why);
    if (!sizes) {
      out.message = why;
      return out;
    }
    cfg.mission.detector.sizes = std::move(*sizes);
  }
  cfg.seed = o.seed;
  cfg.drift_fraction = o.drift;
  cfg.time_limit_s = o.max_sim_time_s;
  cfg.mission.flight_time_s = o.flight_time_s;
  cfg.mission.return_home = !o.land_in_place;
  cfg.depth_cameras = o.depth_cameras;
  if (o.map_resolution_m > 0.0) cfg.mission.map.resolution_m = o.map_resolution_m;
  bool printed = false;
  closedloop::Progress progress;
  if (o.progress)
    progress = [&printed](double t, int visited, double) {
      std::fprintf(stderr, "\rmission: t = %6.1f s  compartments visited %d", t, visited);
      printed = true;
    };
  const auto& w = setup.world;
  auto run = closedloop::run_mission(w, setup.geometry, cfg, progress);
  if (printed) std::fprintf(stderr, "\n");
  if (!run) {
    out.message = run.message;
    return out;
  }
  const auto& r = run.value().report;
  nlohmann::json manholes = nlohmann::json::array(), transitions = nlohmann::json::array(), phases = nlohmann::json::object();
  for (const auto& m : r.manholes)
    manholes.push_back({{"truth", m.truth_id},
                        {"position", json_vector(m.manhole.opening.center_m)},
                        {"normal", json_vector(m.manhole.opening.normal)},
                        {"error_cm", m.error_cm}, {"angle_error_deg", m.angle_error_deg},
                        {"status", std::string(mission::to_string(m.manhole.status))}, {"clearance_m", m.manhole.clearance_m},
                        {"verify_detections", m.manhole.verify_detections}, {"from_glimpse", m.manhole.from_glimpse}, {"reason", m.manhole.reason}});
  for (const auto& t : r.transitions)
    transitions.push_back({{"t_s", t.t_s}, {"from", std::string(mission::to_string(t.from))}, {"to", std::string(mission::to_string(t.to))},
                           {"reason", t.reason}});
  for (const auto& [k, v] : r.phase_time_s) phases[k] = v;
  const auto step = summarize_latency(r.step_ms), simt = summarize_latency(r.simulate_ms);
  out.report = {{"scenario", o.scenario}, {"sensor", setup.sensor_name}, {"seed", o.seed}, {"vary", o.vary}, {"drift", o.drift}, {"result", r.result}, {"reason", r.reason},
                {"compartments_visited", r.compartments_visited}, {"manholes", manholes}, {"collisions", r.collisions},
                {"min_clearance_m", r.min_clearance_m}, {"path_length_m", r.path_length_m}, {"sim_time_s", r.sim_time_s},
                {"wall_time_s", r.wall_time_s}, {"phase_time_s", phases}, {"final_drift_m", json_vector(r.final_drift_m)},
                {"timings_ms", {{"mission_step", {{"median", step.median_ms}, {"p99", step.p99_ms}}},
                                {"simulate", {{"median", simt.median_ms}, {"p99", simt.p99_ms}}}}},
                {"transitions", transitions},
                {"home_reached", r.home_reached}, {"home_distance_m", r.home_distance_m},
                {"return_home", !o.land_in_place}, {"flight_time_s", o.flight_time_s}, {"depth_cameras", o.depth_cameras},
                {"invariant_violations", r.invariant_violations}, {"violations", r.violations}, {"refused_paths", r.refused_paths}};
  // Every association set of the tracker at the end, confirmed or not: a set below n_min is an opening
  // glimpsed and never confirmed (what the campaign's "never confirmed" count looks for).
  auto sets_json = [](const detection::Tracker& tracker) {
    nlohmann::json sets = nlohmann::json::array();
    for (const auto& t : tracker.sets())
      sets.push_back({{"id", t.id}, {"count", t.count}, {"confirmed", t.confirmed}, {"position", json_vector(t.position_m)},
                      {"normal", json_vector(t.normal)}, {"width_m", t.width_m}, {"height_m", t.height_m},
                      {"first_seen_s", 1e-9 * static_cast<double>(t.first_seen_ns)}, {"last_seen_s", 1e-9 * static_cast<double>(t.last_seen_ns)}});
    return sets;
  };
  out.report["tracker_sets"] = sets_json(run.value().mission.tracker());
  out.report["glimpse_sets"] = sets_json(run.value().mission.glimpses());  // every rim seen and not confirmed
  if (o.vary) out.report["variation"] = setup.variation;
  if (o.map_resolution_m > 0.0) out.report["map_resolution_m"] = o.map_resolution_m;  // given on the command line
  if (auto why = write_report_and_trajectory(o.report_path, out.report, o.trajectory_path, run.value().trajectory); !why.empty()) {
    out.exit_code = 2;
    out.message = why;
    return out;
  }
  const auto& map = run.value().mission.map();
  if (!o.map_bt_path.empty()) {
    if (auto b = map.write_bt(o.map_bt_path); !b) {
      out.exit_code = 2;
      out.message = b.message;
      return out;
    }
  }
  if (!o.map_png_path.empty()) {
    std::ostringstream title;
    title << o.scenario << "  seed " << o.seed << "  drift " << o.drift << "  -> " << r.result << ", " << r.compartments_visited.size()
          << " compartments, " << std::setprecision(3) << r.path_length_m << " m, " << r.collisions << " collisions";
    if (auto why = write_mission_picture(o.map_png_path, *w, run.value(), title.str()); !why.empty()) {
      out.exit_code = 2;
      out.message = why;
      return out;
    }
  }
  std::ostringstream s;
  s << "mission: " << r.result << " after " << r.sim_time_s << " s simulated (" << r.wall_time_s << " s wall), "
    << r.compartments_visited.size() << " compartments visited, " << r.path_length_m << " m flown, collisions " << r.collisions
    << ", min clearance " << r.min_clearance_m << " m, " << (r.home_reached ? "home reached" : "not home") << " ("
    << r.home_distance_m << " m from the start), invariant violations " << r.invariant_violations;
  out.summary = s.str();
  out.exit_code = 0;
  return out;
}

}  // namespace manhole::apps
