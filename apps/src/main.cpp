// SPDX-License-Identifier: GPL-3.0-or-later
// The `manhole` command: one executable, one subcommand per capability.
#include "fit_command.hpp"
#include "point_text.hpp"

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

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  if (fit->parsed()) {
    fit_options.robust = method == "ransac";
    return fit_main(in_path, json_path, fit_options);
  }
  return 0;
}
