// SPDX-License-Identifier: GPL-3.0-or-later
// The `manhole` command: one executable, one subcommand per capability.
#include "detect_command.hpp"
#include "fit_command.hpp"
#include "point_text.hpp"
#include "simulate_command.hpp"

#include <CLI/CLI.hpp>

#include <fstream>
#include <iostream>

namespace {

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
  f << outcome.json.dump(2) << "\n";
  if (!f) {
    std::cerr << "manhole fit: error writing " << json_path << "\n";
    return 2;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"manhole: detect, confirm and traverse ballast-tank manholes from 3-D LiDAR frames"};
  app.set_version_flag("--version", std::string("manhole ") + MANHOLE_VERSION);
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
  fit->add_option("--seed", fit_options.seed, "RANSAC seed")->capture_default_str();

  manhole::apps::SimulateOptions sim_options;
  auto* simulate = app.add_subcommand(
      "simulate", "Simulate one Ouster frame in a ballast-tank scenario and write it as an organized PCD");
  simulate->add_option("--scenario", sim_options.scenario,
                       "builtin:straight|right-angle|single-manhole|realistic, or a scenario YAML file")
      ->required();
  simulate->add_option("--pose", sim_options.pose,
                       "Sensor pose x,y,z,roll,pitch,yaw: metres and degrees, roll-pitch-yaw about the fixed world "
                       "x, y, z axes (default: the scenario's start, level, facing +x)");
  simulate->add_option("--sensor", sim_options.sensor_path,
                       "Ouster sensor metadata JSON (default: the built-in nominal OS0-64, 64 beams over +-45 deg)");
  simulate->add_option("--columns", sim_options.columns, "Columns per frame: 512, 1024 or 2048 (default: the sensor's)")
      ->check(CLI::IsMember({512, 1024, 2048}));
  simulate->add_option("--seed", sim_options.seed, "Seed of the range noise and dropouts")->capture_default_str();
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

  manhole::apps::DetectOptions detect_options;
  auto* detect = app.add_subcommand(
      "detect", "Detect manholes in one organized PCD frame (Algorithm 1); detections and every candidate as JSON");
  // --cloud and --json are checked by run_detect, not CLI11: --print-config needs neither.
  detect->add_option("--cloud", detect_options.cloud_path,
                     "Organized PCD (HEIGHT > 1): sensor-frame points, the sensor pose in VIEWPOINT (required)");
  detect->add_option("--sensor", detect_options.sensor_path,
                     "Ouster metadata JSON giving the pixels' rays (resampled to the cloud's width); default: the "
                     "cloud alone, range = |xyz|");
  detect->add_option("--config", detect_options.config_path, "Detector YAML (keys: docs/detector.md; default: built-in)");
  detect->add_option("--mask", detect_options.mask_path, "Occlusion mask PNG, frame-sized, non-zero = the robot");
  detect->add_option("--json", detect_options.json_path, "Output JSON: detections, candidates, latency (required)");
  detect->add_option("--overlay", detect_options.overlay_path, "Also write the overlay PNG (range image, contours by outcome)");
  detect->add_option("--repeat", detect_options.repeat, "Run the detector N times on the frame: latency min/median/p99/max")
      ->capture_default_str();
  detect->add_flag("--print-config", detect_options.print_config,
                   "Write the effective configuration (defaults + --config) as YAML to stdout and exit");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  if (fit->parsed()) {
    fit_options.robust = method == "ransac";
    return fit_main(in_path, json_path, fit_options);
  }
  if (simulate->parsed()) {
    const auto outcome = manhole::apps::run_simulate(sim_options);
    if (!outcome.ok) {
      std::cerr << "manhole simulate: " << outcome.message << "\n";
      return outcome.exit_code;
    }
    std::cout << outcome.summary << "\n";
    return 0;
  }
  if (detect->parsed()) {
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
