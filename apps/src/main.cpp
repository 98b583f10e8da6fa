// SPDX-License-Identifier: GPL-3.0-or-later
// The `manhole` command: one executable, one subcommand per capability.
#include "ablation.hpp"
#include "campaign_command.hpp"
#include "json_text.hpp"
#include "detect_command.hpp"
#include "explore_command.hpp"
#include "mission_command.hpp"
#include "fit_command.hpp"
#include "point_text.hpp"
#include "recording_command.hpp"
#include "simulate_command.hpp"

#include <manhole/detection/allocator.hpp>
#include <manhole/sim/generate.hpp>
#include <manhole/version.hpp>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <iostream>
#include <map>
#include <string_view>
#include <system_error>

namespace {

/// A whole token as a finite double (a leading '+' allowed): "0x", "3m", "1e400", "nan" are refused, not
/// read in part (std::stod read "0x" as 0) or thrown past main (std::stod's exceptions aborted).
/// The error is CLI11's, so it is reported like every other bad option: one line, exit 1.
double finite_number(const std::string& option, const std::string& token) {
  std::string_view t = token;
  if (t.size() > 1 && t.front() == '+' && t[1] != '-') t.remove_prefix(1);
  double v = 0.0;
  const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if (t.empty() || ec != std::errc{} || end != t.data() + t.size() || !std::isfinite(v)) {
    throw CLI::ValidationError(option, "'" + token + "' is not a finite number");
  }
  return v;
}

/// MIN MAX STEP of a grid option, each a finite number.
void number_triple(const std::string& option, const CLI::results_t& r, double& min, double& max, double& step) {
  if (r.size() != 3) throw CLI::ValidationError(option, "needs three numbers: MIN MAX STEP");
  min = finite_number(option, r[0]);
  max = finite_number(option, r[1]);
  step = finite_number(option, r[2]);
}

/// Seeds are std::uint64_t: decimal digits only, every value up to 2^64 - 1. CLI11 alone wrapped "-1" to
/// 2^64 - 1; this refuses it (and "abc", "1.5", 2^64) naming the option.
CLI::Validator seed_digits() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        std::string_view t = s;
        if (t.size() > 1 && t.front() == '+') t.remove_prefix(1);
        std::uint64_t v = 0;
        const bool digits = !t.empty() && t.find_first_not_of("0123456789") == std::string_view::npos;
        const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
        if (!digits || ec != std::errc{} || end != t.data() + t.size()) {
          return "'" + s + "' is not an integer in [0, 18446744073709551615]";
        }
        return {};
      },
      "UINT64");
}

int fit_main(const std::string& in_path, const std::string& json_path, const manhole::apps::FitOptions& options) {
  auto pts = manhole::apps::read_point_text_file(in_path);
  if (!pts.ok) {
    std::cerr << "manhole fit: " << pts.message << "\n";
    return 2;
  }
  auto outcome = manhole::apps::run_fit(pts.points, options);
  if (!outcome.ok) {
    std::cerr << "manhole fit: " << in_path << ": " << outcome.message << "\n";
    return 1;
  }
  std::ofstream f(json_path);
  if (!f) {
    std::cerr << "manhole fit: cannot write " << json_path << "\n";
    return 2;
  }
  f << manhole::apps::json_text(outcome.json);
  if (!f) {
    std::cerr << "manhole fit: error writing " << json_path << "\n";
    return 2;
  }
  return 0;
}

/// `manhole generate`: the YAML of sim::generate_tank_yaml() to a file, a one-line summary on stdout.
int generate_main(const manhole::sim::TankGeneratorConfig& config, const std::string& out_path) {
  const auto yaml = manhole::sim::generate_tank_yaml(config);
  if (!yaml) {
    std::cerr << "manhole " << yaml.message << "\n";  // the message starts with "generate: "
    return yaml.status == manhole::sim::Status::invalid_argument ? 1 : 2;
  }
  const auto tank = manhole::sim::generate_tank(config);  // the same tank, for the summary
  if (!tank) {
    std::cerr << "manhole " << tank.message << "\n";
    return 2;
  }
  std::ofstream f(out_path, std::ios::binary);
  f << yaml.value();
  f.close();
  if (!f) {
    std::cerr << "manhole generate: cannot write " << out_path << "\n";
    return 2;
  }
  const auto& s = tank.value();
  const auto reachable = manhole::sim::reachable_compartments(s, 0.19);
  std::cout << "generate: " << s.compartments.size() << " compartments, " << s.manholes.size() << " manholes, " << s.recesses.size()
            << " recesses, " << s.obstacles.size() << " obstacles; " << reachable.size() << " of " << s.compartments.size()
            << " compartments reachable by a 0.19 m robot -> " << out_path << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"manhole: detect, confirm and traverse ballast-tank manholes from 3-D LiDAR frames"};
  app.set_version_flag("--version", std::string("manhole ") + manhole::version_string());
  app.require_subcommand(1);

  std::string in_path, json_path;
  manhole::apps::FitOptions fit_options;
  auto* fit = app.add_subcommand("fit", "Fit a plane to points, drop outliers beyond d_thp, compute the minimal planar box");
  fit->add_option("--in", in_path, "Points: text file with one 'x y z' [m] per line ('#' comments)")->required();
  fit->add_option("--json", json_path, "Output JSON file")->required();
  fit->add_option("--plane-distance-m", fit_options.plane_distance_m, "d_thp: outlier distance from the plane [m]")
      ->capture_default_str();
  std::string method = "ransac";
  fit->add_option("--method", method, "First plane: 'ransac' (seeded, robust) or 'tls' (the paper's total least squares)")
      ->check(CLI::IsMember({"ransac", "tls"}))
      ->capture_default_str();
  fit->add_option("--seed", fit_options.seed, "RANSAC seed")->check(seed_digits())->capture_default_str();

  manhole::apps::SimulateOptions sim_options;
  auto* simulate = app.add_subcommand(
      "simulate", "Simulate one Ouster frame in a ballast-tank scenario and write it as an organized PCD");
  simulate->add_option("--scenario", sim_options.scenario,
                       "builtin:straight|right-angle|single-manhole|realistic|manhole-free, or a scenario YAML file")
      ->required();
  simulate->add_option("--pose", sim_options.pose,
                       "Sensor pose x,y,z,roll,pitch,yaw: metres and degrees, roll-pitch-yaw about the fixed world "
                       "x, y, z axes (default: the scenario's start, level, facing +x)");
  simulate->add_option("--sensor", sim_options.sensor_path,
                       "Ouster sensor metadata JSON (default: the built-in nominal OS0-64, 64 beams over +-45 deg)");
  simulate->add_option("--columns", sim_options.columns, "Columns per frame: 512, 1024 or 2048 (default: the sensor's)")
      ->check(CLI::IsMember({512, 1024, 2048}));
  simulate->add_option("--seed", sim_options.seed, "Seed of the range noise and dropouts")->check(seed_digits())->capture_default_str();
  simulate->add_option("--noise-sigma-m", sim_options.noise_sigma_m, "Range noise sigma [m]")->capture_default_str();
  simulate->add_option("--dropout", sim_options.dropout_probability, "Probability of a random dropout per pixel")
      ->capture_default_str();
  simulate->add_option("--mask", sim_options.mask_path, "Occlusion mask PNG, frame-sized, non-zero = occluded");
  simulate->add_option("--cage", sim_options.cage_struts,
                       "Ray-cast the robot's cage: N vertical struts around the sensor (0 = none)")
      ->capture_default_str();
  simulate->add_option("--cage-radius-m", sim_options.cage_radius_m, "Radius of the cage's strut circle [m]")
      ->capture_default_str();
  simulate->add_option("--cage-strut-radius-m", sim_options.cage_strut_radius_m, "Radius of one cage strut [m]")
      ->capture_default_str();
  simulate->add_option("--backend", sim_options.backend, "Ray casting: automatic (Embree if built, else CGAL), cgal, embree")
      ->check(CLI::IsMember({"automatic", "cgal", "embree"}))
      ->capture_default_str();
  simulate->add_option("--threads", sim_options.threads, "Ray-casting threads (0 = all cores)")->capture_default_str();
  simulate->add_option("--out", sim_options.out_path, "Organized PCD to write (sensor-frame points, pose in VIEWPOINT)")
      ->required();
  simulate->add_option("--range-png", sim_options.range_png_path, "Also write the 16-bit range image [mm] as PNG");
  simulate->add_option("--pcap-out", sim_options.pcap_out_path,
                       "Also write the frame(s) as an Ouster pcap recording (needs --sensor; read back with the same metadata)");
  simulate->add_option("--pcap-profile", sim_options.pcap_profile,
                       "Packet profile of --pcap-out: LEGACY, RNG19_RFL8_SIG16_NIR16, RNG19_RFL8_SIG16_NIR16_DUAL, "
                       "RNG15_RFL8_NIR8 (default: the metadata's; another one also writes PCAP.json)");
  simulate->add_option("--pcap-frames", sim_options.pcap_frames, "Frames in --pcap-out (seeds seed, seed+1, ...; 0.1 s apart)")
      ->capture_default_str();

  manhole::sim::TankGeneratorConfig gen_config;
  std::string gen_out;
  auto* generate = app.add_subcommand(
      "generate", "Write a seeded ship-like ballast tank (double-bottom grid and side-tank stacks, K compartments) as a scenario YAML");
  generate->add_option("--seed", gen_config.seed, "Seed: the same seed and K give the same file")->check(seed_digits())->capture_default_str();
  generate->add_option("--compartments", gen_config.compartments, "K, the number of compartments, 4..30")->capture_default_str();
  generate->add_option("--out", gen_out, "Scenario YAML to write (read by --scenario of simulate, explore, mission)")->required();

  manhole::apps::DetectOptions detect_options;
  auto* detect = app.add_subcommand(
      "detect", "Detect manholes in one organized PCD frame (Algorithm 1); detections and every candidate as JSON");
  // --cloud and --json are checked by run_detect, not CLI11: --print-config needs neither.
  detect->add_option("--cloud", detect_options.cloud_path,
                     "Organized PCD (HEIGHT > 1): sensor-frame points, the sensor pose in VIEWPOINT (required)");
  detect->add_option("--pcap", detect_options.pcap_path, "Or an Ouster pcap recording (with --sensor, its metadata)");
  detect->add_option("--frame", detect_options.pcap_frame, "The recording's frame to detect in (0-based)")->capture_default_str();
  detect->add_option("--sensor", detect_options.sensor_path,
                     "Ouster metadata JSON giving the pixels' rays (resampled to the cloud's width); default: the "
                     "cloud alone, range = |xyz|");
  detect->add_option("--config", detect_options.config_path, "Detector YAML (keys: docs/detector.md; default: built-in)");
  detect->add_option("--mask", detect_options.mask_path, "Occlusion mask PNG, frame-sized, non-zero = the robot");
  detect->add_option("--json", detect_options.json_path, "Output JSON: detections, candidates, latency (required)");
  detect->add_option("--overlay", detect_options.overlay_path, "Also write the overlay PNG (range image, contours by outcome)");
  detect->add_option("--repeat", detect_options.repeat, "Run the detector N times on the frame: latency min/median/p99/max")
      ->capture_default_str();
  detect->add_option("--threads", detect_options.threads,
                     "OpenCV threads inside Canny (cv::setNumThreads): 1 = one core, as flight software should set it "
                     "(docs/detector.md); default: OpenCV's own (every core)")
      ->check(CLI::Range(1, 256));
  detect->add_flag("--print-config", detect_options.print_config,
                   "Write the effective configuration (defaults + --config) as YAML to stdout and exit");

  manhole::apps::CampaignOptions cp;
  bool cp_quiet = false;
  std::vector<std::string> merge_inputs;
  std::string merge_out;
  auto* campaign = app.add_subcommand("campaign", "Monte-Carlo missions over scenarios x seeds (one report per run, summary.json); sharded and merged");
  campaign->add_option("--scenario", cp.scenarios, "builtin:NAME or a scenario YAML (repeat for several)");
  campaign->add_option("--seeds", cp.seeds, "Seeds: A-B, or a comma-separated list of seeds and ranges")->capture_default_str();
  campaign->add_option("--drift", cp.drift, "SLAM drift as a fraction of the distance flown")->capture_default_str();
  campaign->add_option("--sensor", cp.sensor_path, "Ouster metadata JSON (default: as manhole mission)");
  campaign->add_flag("--vary", cp.vary, "Each run flies a seeded variation of its scenario (manhole mission --vary)");
  campaign->add_option("--generated", cp.generated,
                       "K_MIN-K_MAX (or K): also one generated tank per seed (manhole generate --seed SEED, K drawn from the seed in "
                       "[K_MIN, K_MAX]); the report counts the compartments visited against those reachable");
  campaign->add_flag_callback("--no-stiffeners", [&cp] { cp.vary_stiffeners = false; },
                              "With --vary: draw no stiffener layouts (the base's obstacles only scaled)");
  campaign->add_option("--jobs", cp.jobs, "Missions at once (child processes)")->capture_default_str();
  campaign->add_option("--shard", cp.shard, "i/n: run k belongs to shard k mod n; auto: Slurm array or Kubernetes Indexed Job")->capture_default_str();
  campaign->add_option("--max-sim-time-s", cp.max_sim_time_s, "Simulated time limit per mission [s]")->capture_default_str();
  campaign->add_option("--flight-time-s", cp.flight_time_s, "As manhole mission --flight-time-s")->check(CLI::Range(0.0, 1e5))->capture_default_str();
  campaign->add_flag("--land-in-place", cp.land_in_place, "As manhole mission --land-in-place");
  campaign->add_option("--map-resolution-m", cp.map_resolution_m, "As manhole mission --map-resolution-m")->check(CLI::Range(0.05, 1.0));
  campaign->add_option("--out", cp.out_dir, "Output directory: runs/, timing/, summary.json, timing.json");
  campaign->add_flag("--quiet", cp_quiet, "No progress bar on stderr");
  campaign->require_subcommand(0, 1);  // `campaign merge` or the campaign itself
  auto* campaign_merge = campaign->add_subcommand("merge", "Merge shard outputs into one (the same summary as the unsharded campaign)");
  campaign_merge->add_option("inputs", merge_inputs, "Shard output directories")->required();
  campaign_merge->add_option("--out", merge_out, "Merged output directory")->required();

  manhole::apps::ConvertOptions cv_options;
  auto* convert = app.add_subcommand("convert", "Write frames of an Ouster pcap recording as organized PCD (range field, pose in VIEWPOINT)");
  convert->add_option("--pcap", cv_options.pcap_path, "Ouster pcap recording")->required();
  convert->add_option("--sensor", cv_options.sensor_path, "Its metadata JSON")->required();
  convert->add_option("--frame", cv_options.frame, "The frame to write (0-based)")->capture_default_str();
  convert->add_flag("--all", cv_options.all, "Every frame: OUT's stem + -NNNNNN (and the same for --range-png)");
  convert->add_option("--out", cv_options.out_path, "Organized PCD to write")->required();
  convert->add_option("--range-png", cv_options.range_png_path, "Also the 16-bit range image [mm] as PNG");

  manhole::apps::ReplayOptions rp;
  bool rp_quiet = false;
  auto* replay = app.add_subcommand("replay", "Replay an Ouster recording through the detector on one core: per-frame latency report");
  replay->add_option("--pcap", rp.pcap_path, "Ouster pcap recording")->required();
  replay->add_option("--sensor", rp.sensor_path, "Its metadata JSON")->required();
  replay->add_option("--rate", rp.rate_hz, "Release frames at this rate [Hz] (0 = as fast as possible)")->capture_default_str();
  replay->add_flag("--track", rp.track, "Also associate the detections over time (the tracker)");
  replay->add_option("--config", rp.config_path, "Detector YAML (default: built-in)");
  replay->add_option("--passes", rp.passes, "Times through the recording")->capture_default_str();
  replay->add_option("--cpu", rp.cpu, "Pin to this CPU (default: the first allowed)");
  replay->add_option("--report", rp.report_path, "Output JSON: latency min/p50/p95/p99/max, deadline misses, platform")->required();
  replay->add_flag("--quiet", rp_quiet, "No progress on stderr");

  manhole::apps::AblationSetup ab;
  manhole::apps::ViewingAngleOptions va;
  manhole::apps::OcclusionOptions oc;
  std::string study, ab_out = "ablation";
  bool quick = false, wide = false;
  auto* ablation = app.add_subcommand(
      "ablation", "The paper's ablation studies on simulated frames: detection rate over viewing angle, or over robot "
                  "pose and yaw with the cage occluding");
  ablation->add_option("--study", study, "viewing-angle or occlusion")->required()->check(CLI::IsMember({"viewing-angle", "occlusion"}));
  ablation->add_option("--scenario", ab.scenario, "builtin:NAME or a scenario YAML file")->capture_default_str();
  ablation->add_option("--manhole", ab.manhole_id, "Manhole id in the scenario (default: the first)");
  ablation->add_option("--sensor", ab.sensor_path,
                       "Ouster metadata JSON (default: $MANHOLE_SHARED_DIR/sensors/os0-64-rmf-owl.json, else the copy installed with the tool, else the nominal OS0-64)");
  ablation->add_option("--columns", ab.columns, "512, 1024 or 2048")->check(CLI::IsMember({512, 1024, 2048}))->capture_default_str();
  ablation->add_option("--config", ab.detector_config_path, "Detector YAML (default: built-in)");
  ablation->add_option("--frames", ab.frames, "Seeded noisy frames per cell or pose")->capture_default_str();
  ablation->add_option("--seed", ab.seed, "Base seed")->check(seed_digits())->capture_default_str();
  ablation->add_option("--noise-sigma-m", ab.noise_sigma_m, "Range noise sigma [m] (uniform sensor model)")->capture_default_str();
  ablation->add_option("--sensor-model", ab.sensor_model,
                       "uniform (one sigma, no dropouts) or calibrated (measured on real Ouster recordings: sigma(range, incidence), "
                       "grazing dropouts, mixed pixels; docs/simulator.md)")
      ->transform(CLI::CheckedTransformer(std::map<std::string, manhole::sim::SensorModel>{
          {"uniform", manhole::sim::SensorModel::uniform}, {"calibrated", manhole::sim::SensorModel::calibrated}}))
      ->default_str("uniform");
  ablation->add_option("--jobs", ab.jobs, "Worker threads (0 = every core); the results do not depend on it")->capture_default_str();
  ablation->add_option("--out", ab_out, "Output directory")->capture_default_str();
  ablation->add_flag("--quick", quick, "A coarse grid with few frames (well under a minute; for tests)");
  bool level = false;
  ablation->add_flag("--level", level, "viewing-angle: keep the sensor level (as on the robot) instead of aiming it at the manhole");
  ablation->add_flag("--wide", wide, "viewing-angle: azimuth and elevation over the full -90..90 deg");
  ablation->add_option("--azimuth", [&](const CLI::results_t& r) {
        number_triple("--azimuth", r, va.azimuth_min_deg, va.azimuth_max_deg, va.azimuth_step_deg);
        return true; }, "viewing-angle: MIN MAX STEP [deg] (default -70 0 10)")->expected(3);
  ablation->add_option("--elevation", [&](const CLI::results_t& r) {
        number_triple("--elevation", r, va.elevation_min_deg, va.elevation_max_deg, va.elevation_step_deg);
        return true; }, "viewing-angle: MIN MAX STEP [deg] (default 0 40 10)")->expected(3);
  ablation->add_option("--distance", [&](const CLI::results_t& r) {
        number_triple("--distance", r, va.distance_min_m, va.distance_max_m, va.distance_step_m);
        oc.distance_min_m = va.distance_min_m; oc.distance_max_m = va.distance_max_m; oc.distance_step_m = va.distance_step_m;
        return true; }, "MIN MAX STEP [m] (viewing-angle default 0.5 5 0.5; occlusion 0.5 3 0.5)")->expected(3);
  ablation->add_option("--yaw-step-deg", oc.yaw_step_deg, "occlusion: yaw step [deg]")->capture_default_str();
  ablation->add_option("--lateral-max-m", oc.lateral_max_m, "occlusion: largest sideways offset [m]")->capture_default_str();
  ablation->add_option("--lateral-step-m", oc.lateral_step_m, "occlusion: sideways step [m]")->capture_default_str();
  ablation->add_option("--cage", oc.cage_struts, "occlusion: cage struts around the sensor (0 = none)")->capture_default_str();
  ablation->add_option("--cage-radius-m", oc.cage_radius_m, "occlusion: radius of the strut circle [m]")->capture_default_str();
  ablation->add_option("--cage-strut-radius-m", oc.cage_strut_radius_m, "occlusion: strut radius [m]")->capture_default_str();
  ablation->add_option("--mask", oc.mask_path, "occlusion: a frame-sized mask PNG instead of (or with) the cage");

  manhole::apps::ExploreOptions ex;
  bool ex_quiet = false;
  auto* explore = app.add_subcommand(
      "explore", "Explore the start compartment in closed loop (simulated LiDAR -> map -> GBPlanner-style planner -> "
                 "vehicle) until the planner declares it explored");
  explore->add_option("--scenario", ex.scenario, "builtin:straight|right-angle|single-manhole|realistic|manhole-free, or a scenario YAML file")
      ->capture_default_str();
  explore->add_option("--seed", ex.seed, "Seed of the planner, the range noise and the drift")->check(seed_digits())->capture_default_str();
  explore->add_option("--sensor", ex.sensor_path,
                      "Ouster metadata JSON (default: $MANHOLE_SHARED_DIR/sensors/os0-64-rmf-owl.json, else the copy installed with the tool, else the nominal OS0-64)");
  explore->add_option("--drift", ex.drift, "SLAM drift as a fraction of the distance flown (0.01 = 1 %; default off)")
      ->capture_default_str();
  explore->add_option("--time-limit-s", ex.time_limit_s, "Simulated time limit [s]")->capture_default_str();
  explore->add_option("--report", ex.report_path, "Report JSON (result, times, path length, clearance, coverage, timings)")->required();
  explore->add_option("--trajectory", ex.trajectory_path, "True trajectory CSV: t,x,y,z,yaw,phase, one row per control step");
  explore->add_option("--map-out", ex.map_bt_path, "The map as OctoMap .bt (octovis)");
  explore->add_option("--map-points", ex.map_ply_path, "Occupied voxel centres as PLY");
  explore->add_option("--map-png", ex.map_png_path, "Top-down PNG of the map (occupied dark, free white, unknown grey; path red)");
  explore->add_flag("--vary", ex.vary,
                    "Explore a seeded variation of the scenario (as manhole mission --vary), drawn from --seed");
  explore->add_flag_callback("--no-stiffeners", [&ex] { ex.vary_stiffeners = false; },
                             "With --vary: draw no stiffener layouts (the base's obstacles only scaled)");
  explore->add_flag("--quiet", ex_quiet, "No progress line on stderr");

  manhole::apps::MissionOptions mo;
  bool mo_quiet = false;
  auto* mission = app.add_subcommand(
      "mission", "The whole mission in closed loop: explore each compartment, align, re-detect and traverse the manholes, land");
  mission->add_option("--scenario", mo.scenario, "builtin:straight|right-angle|... or a scenario YAML file")->capture_default_str();
  mission->add_option("--seed", mo.seed, "Seed of the planners, the range noise and the drift")->check(seed_digits())->capture_default_str();
  mission->add_option("--sensor", mo.sensor_path, "Ouster metadata JSON (default: the real calibration if present)");
  mission->add_option("--drift", mo.drift, "SLAM drift as a fraction of the distance flown")->capture_default_str();
  mission->add_option("--max-sim-time-s", mo.max_sim_time_s, "Simulated time limit [s]")->capture_default_str();
  mission->add_option("--manhole-sizes", mo.manhole_sizes,
                      "The detector's catalogue, WxH[,WxH...] in metres (default 0.6x0.8,0.5x0.7,0.6x1.2,0.6x1.3)");
  mission->add_flag("--vary", mo.vary,
                    "Fly a seeded variation of the scenario (tank scale, manhole positions and sizes, stiffener layouts, start; "
                    "docs/verification.md), drawn from --seed");
  mission->add_flag_callback("--no-stiffeners", [&mo] { mo.vary_stiffeners = false; },
                             "With --vary: draw no stiffener layouts (the base's obstacles only scaled)");
  mission->add_option("--flight-time-s", mo.flight_time_s,
                      "Flight-time budget [s]: turn home when the time left covers only the way home plus a margin (0: none)")
      ->check(CLI::Range(0.0, 1e5))->capture_default_str();
  mission->add_option("--map-resolution-m", mo.map_resolution_m, "Voxel edge of the map [m] (default 0.2; SAF-004 keeps openings closed at any size)")
      ->check(CLI::Range(0.05, 1.0));
  mission->add_flag("--land-in-place", mo.land_in_place, "Land where the exploration ends (the paper), instead of flying home to the start");
  mission->add_flag_callback("--no-depth-cameras", [&mo] { mo.depth_cameras = false; },
                             "LiDAR only: no upward and downward depth cameras (deck manholes are then refused: beyond not observed)");
  mission->add_option("--report", mo.report_path, "Report JSON")->required();
  mission->add_option("--trajectory", mo.trajectory_path, "Trajectory CSV: t,x,y,z,yaw,phase");
  mission->add_option("--map-png", mo.map_png_path, "Top-down picture (Fig. 7): truth walls and manholes, occupied voxels, the path by phase, manhole statuses");
  mission->add_option("--map-out", mo.map_bt_path, "The map as OctoMap .bt");
  mission->add_flag("--quiet", mo_quiet, "No progress line on stderr");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    // Bad input on the command line is one line naming the subcommand and the option, exit 1 (CLI11's own
    // report adds "Run with --help" on a second line and exits with its internal codes, 1xx).
    std::string where = "manhole";
    for (const auto* sub : app.get_subcommands([](const CLI::App* a) { return a->parsed(); })) where += " " + sub->get_name();
    std::cerr << where << ": " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "manhole: " << e.what() << "\n";
    return 1;
  }
  if (fit->parsed()) {
    fit_options.robust = method == "ransac";
    return fit_main(in_path, json_path, fit_options);
  }
  if (generate->parsed()) return generate_main(gen_config, gen_out);
  if (simulate->parsed()) {
    const auto outcome = manhole::apps::run_simulate(sim_options);
    if (!outcome.ok) {
      std::cerr << "manhole simulate: " << outcome.message << "\n";
      return outcome.exit_code;
    }
    std::cout << outcome.summary << "\n";
    return 0;
  }
  if (ablation->parsed()) {
    manhole::detection::keep_heap_for_realtime();
    va.aim_sensor = !level;
    if (wide) {
      va.azimuth_min_deg = -90; va.azimuth_max_deg = 90; va.elevation_min_deg = -90; va.elevation_max_deg = 90;
    }
    if (quick) {
      ab.frames = std::min(ab.frames, 4);
      va.azimuth_min_deg = -60; va.azimuth_max_deg = 0; va.azimuth_step_deg = 30;
      va.elevation_min_deg = 0; va.elevation_max_deg = 40; va.elevation_step_deg = 20;
      va.distance_min_m = 1.0; va.distance_max_m = 4.0; va.distance_step_m = 1.5;
      oc.distance_min_m = 1.0; oc.distance_max_m = 2.0; oc.distance_step_m = 1.0;
      oc.lateral_max_m = 0.5; oc.yaw_step_deg = 45.0;
    }
    const auto outcome = study == "viewing-angle" ? manhole::apps::run_viewing_angle_study(ab, va, ab_out)
                                                  : manhole::apps::run_occlusion_study(ab, oc, ab_out);
    if (!outcome.ok) {
      std::cerr << "manhole ablation: " << outcome.message << "\n";
      return outcome.exit_code;
    }
    std::cout << outcome.summary << "\n";
    for (const auto& f : outcome.files) std::cout << f << "\n";
    return 0;
  }
  if (mission->parsed()) {
    manhole::detection::keep_heap_for_realtime();
    mo.progress = !mo_quiet;
    const auto outcome = manhole::apps::run_mission_command(mo);
    if (outcome.exit_code != 0) {
      std::cerr << "manhole mission: " << outcome.message << "\n";
      return outcome.exit_code;
    }
    std::cout << outcome.summary << "\n";
    return 0;
  }
  if (explore->parsed()) {
    manhole::detection::keep_heap_for_realtime();
    ex.progress = !ex_quiet;
    const auto outcome = manhole::apps::run_explore(ex);
    if (outcome.exit_code != 0) {
      std::cerr << "manhole explore: " << outcome.message << "\n";
      return outcome.exit_code;
    }
    std::cout << outcome.summary << "\n";
    return 0;
  }
  if (campaign_merge->parsed()) {
    const auto outcome = manhole::apps::merge_campaigns(merge_inputs, merge_out);
    if (outcome.exit_code != 0) {
      std::cerr << "manhole campaign merge: " << outcome.message << "\n";
      return outcome.exit_code;
    }
    std::cout << outcome.summary << "\n";
    return 0;
  }
  if (campaign->parsed()) {
    cp.progress = !cp_quiet;
    const auto outcome = manhole::apps::run_campaign(cp);
    if (outcome.exit_code != 0) {
      std::cerr << "manhole campaign: " << outcome.message << "\n";
      return outcome.exit_code;
    }
    std::cout << outcome.summary << "\n";
    return 0;
  }
  if (convert->parsed()) {
    const auto outcome = manhole::apps::run_convert(cv_options);
    if (outcome.exit_code != 0) {
      std::cerr << "manhole convert: " << outcome.message << "\n";
      return outcome.exit_code;
    }
    std::cout << outcome.summary << "\n";
    return 0;
  }
  if (replay->parsed()) {
    manhole::detection::keep_heap_for_realtime();
    rp.progress = !rp_quiet;
    const auto outcome = manhole::apps::run_replay(rp);
    if (outcome.exit_code != 0) {
      std::cerr << "manhole replay: " << outcome.message << "\n";
      return outcome.exit_code;
    }
    std::cout << outcome.summary << "\n";
    return 0;
  }
  if (detect->parsed()) {
    manhole::detection::keep_heap_for_realtime();  // docs/detector.md: the same buffers every --repeat run
    const auto outcome = manhole::apps::run_detect(detect_options);
    if (!outcome.ok) {
      std::cerr << "manhole detect: " << outcome.message << "\n";
      return outcome.exit_code;
    }
    std::cout << outcome.output;
    return 0;
  }
  return 0;
}
