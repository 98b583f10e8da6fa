// SPDX-License-Identifier: GPL-3.0-or-later
#include "simulate_command.hpp"

#include <manhole/io/occlusion_mask.hpp>
#include <manhole/io/ouster_pcap.hpp>
#include <manhole/io/pcd.hpp>
#include <manhole/io/range_png.hpp>
#include <manhole/sensor/file.hpp>
#include <manhole/sensor/ouster.hpp>
#include <manhole/sim/occlusion.hpp>
#include <manhole/sim/scenario.hpp>
#include <manhole/sim/simulator.hpp>
#include <manhole/sim/world.hpp>

#include <nlohmann/json.hpp>

#include <charconv>
#include <fstream>
#include <cmath>
#include <memory>
#include <numbers>
#include <sstream>
#include <vector>

namespace manhole::apps {
namespace {

SimulateOutcome failure(int exit_code, std::string message) {
  SimulateOutcome out;
  out.exit_code = exit_code;
  out.message = std::move(message);
  return out;
}

}  // namespace

geometry::Result<Eigen::Isometry3d> parse_pose_xyz_rpy_deg(const std::string& text) {
  using R = geometry::Result<Eigen::Isometry3d>;
  std::vector<double> v;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = text.find(',', start);
    std::string item = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    const auto first = item.find_first_not_of(" \t");
    const auto last = item.find_last_not_of(" \t");
    item = first == std::string::npos ? std::string() : item.substr(first, last - first + 1);
    double x = 0.0;
    const auto [end, ec] = std::from_chars(item.data(), item.data() + item.size(), x);
    if (item.empty() || ec != std::errc() || end != item.data() + item.size() || !std::isfinite(x))
      return R::failure(geometry::Status::invalid_argument,
                        "--pose: '" + item + "' is not a finite number (expected x,y,z,roll,pitch,yaw in m and deg)");
    v.push_back(x);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (v.size() != 6)
    return R::failure(geometry::Status::invalid_argument,
                      "--pose: " + std::to_string(v.size()) + " numbers given, 6 needed: x,y,z,roll,pitch,yaw (m, deg)");
  const double k = std::numbers::pi / 180.0;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = (Eigen::AngleAxisd(v[5] * k, Eigen::Vector3d::UnitZ()) *
                   Eigen::AngleAxisd(v[4] * k, Eigen::Vector3d::UnitY()) *
                   Eigen::AngleAxisd(v[3] * k, Eigen::Vector3d::UnitX()))
                      .toRotationMatrix();
  pose.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
  return R::success(pose);
}

SimulateOutcome run_simulate(const SimulateOptions& o) {
  if (o.out_path.empty()) return failure(1, "--out is required");

  auto scenario = sim::load_scenario(o.scenario);
  if (!scenario) return failure(scenario.status == sim::Status::io_error ? 2 : 1, scenario.message);
  auto world = sim::World::make(std::move(scenario).value());
  if (!world) return failure(1, world.message);
  auto shared_world = std::make_shared<const sim::World>(std::move(world).value());

  auto meta = o.sensor_path.empty() ? sensor::nominal_os0_64(o.columns == 0 ? 1024 : o.columns)
                                    : sensor::load_ouster_metadata(o.sensor_path);
  bool resampled = false;  // --columns other than the file's: a recording would not match the file
  if (!o.sensor_path.empty()) {
    if (meta && o.columns != 0 && o.columns != meta.value().columns_per_frame) {
      meta = sensor::with_columns(meta.value(), o.columns);
      resampled = true;
    }
  }
  if (!meta)
    return failure(meta.status == sensor::Status::io_error ? 2 : 1,
                   (o.columns != 0 && meta.status == sensor::Status::invalid_argument ? "--columns: " : "") + meta.message);
  auto geometry = sensor::make_geometry(meta.value());
  if (!geometry) return failure(1, geometry.message);

  Eigen::Isometry3d pose = shared_world->start_pose();
  if (!o.pose.empty()) {
    auto p = parse_pose_xyz_rpy_deg(o.pose);
    if (!p) return failure(1, p.message);
    pose = p.value();
  }
  if (!shared_world->compartment_at(pose.translation())) {
    std::ostringstream os;
    os << "--pose: the sensor at [" << pose.translation().x() << ", " << pose.translation().y() << ", "
       << pose.translation().z() << "] is not inside a compartment of " << o.scenario;
    return failure(1, os.str());
  }

  sim::SimulatorConfig sim_config;
  if (o.backend == "automatic") sim_config.backend = sim::Backend::automatic;
  else if (o.backend == "cgal") sim_config.backend = sim::Backend::cgal;
  else if (o.backend == "embree") sim_config.backend = sim::Backend::embree;
  else return failure(1, "--backend: '" + o.backend + "' is not automatic, cgal or embree");
  sim_config.threads = o.threads;

  sim::RobotOcclusion occlusion;
  if (!o.mask_path.empty()) {
    auto mask = io::load_occlusion_mask(o.mask_path, geometry.value()->rows, geometry.value()->cols);
    if (!mask) return failure(mask.status == io::Status::io_error ? 2 : 1, "--mask: " + mask.message);
    occlusion.mask = std::move(mask).value();
  }
  if (o.cage_struts < 0) return failure(1, "--cage: the strut count must be >= 0");
  if (o.cage_struts > 0) {
    occlusion.frame_model = sim::cage_frame_model(o.cage_struts, o.cage_radius_m, o.cage_strut_radius_m);
    const auto problem = occlusion.frame_model.validate();
    if (!problem.empty()) return failure(1, "--cage: " + problem);
  }
  auto simulator = sim::Simulator::create(shared_world, std::move(occlusion), sim_config);
  if (!simulator) return failure(1, simulator.message);

  sim::SensorConfig config;
  config.seed = o.seed;
  config.range_noise_sigma_m = o.noise_sigma_m;
  config.dropout_probability = o.dropout_probability;
  if (auto why = config.validate(); !why.empty()) return failure(1, why);

  auto frame = simulator->simulate(geometry.value(), pose, config);
  if (!frame) return failure(1, frame.message);
  auto written = io::save_pcd(o.out_path, frame.value());
  if (!written) return failure(written.status == io::Status::io_error ? 2 : 1, written.message);
  if (!o.range_png_path.empty()) {
    auto png = io::save_range_png(o.range_png_path, frame.value());
    if (!png) return failure(png.status == io::Status::io_error ? 2 : 1, png.message);
  }
  std::string pcap_note;
  if (!o.pcap_out_path.empty()) {
    // The same frames as an Ouster recording: one path for recorded and simulated data.
    if (o.sensor_path.empty()) return failure(1, "--pcap-out needs --sensor (the recording is read back with that metadata)");
    if (resampled) return failure(1, "--pcap-out: --columns must be the sensor file's own column count (or left out)");
    if (o.pcap_frames < 1 || o.pcap_frames > 100000) return failure(1, "--pcap-frames: must be in 1..100000");
    std::vector<sensor::Frame> frames{frame.value()};
    for (int k = 1; k < o.pcap_frames; ++k) {
      sim::SensorConfig ck = config;
      ck.seed = config.seed + static_cast<std::uint64_t>(k);
      auto fk = simulator->simulate(geometry.value(), pose, ck);
      if (!fk) return failure(1, fk.message);
      fk.value().timestamp_ns = frame.value().timestamp_ns + 100'000'000LL * k;
      frames.push_back(std::move(fk).value());
    }
    io::PcapWriteOptions wo;
    wo.profile = o.pcap_profile.empty() ? meta.value().udp_profile_lidar : o.pcap_profile;
    auto w = io::write_ouster_pcap(o.pcap_out_path, frames, meta.value(), wo);
    if (!w) return failure(w.status == io::Status::io_error ? 2 : 1, "--pcap-out: " + w.message);
    pcap_note = ", " + std::to_string(w.value()) + " " + wo.profile + " packets to " + o.pcap_out_path;
    if (wo.profile != meta.value().udp_profile_lidar) {
      // The metadata the recording needs: the sensor's file with its profile changed.
      auto text = sensor::read_file(o.sensor_path);
      if (!text) return failure(2, "--sensor: " + text.message);
      try {
        auto j = nlohmann::json::parse(text.value());
        if (j.contains("lidar_data_format")) j["lidar_data_format"]["udp_profile_lidar"] = wo.profile;
        else j["data_format"]["udp_profile_lidar"] = wo.profile;
        std::ofstream mf(o.pcap_out_path + ".json");
        mf << j.dump(2) << "\n";
        mf.close();
        if (!mf) return failure(2, o.pcap_out_path + ".json: cannot write");
      } catch (const std::exception& e) {
        return failure(1, "--sensor: " + std::string(e.what()));
      }
      pcap_note += " (metadata " + o.pcap_out_path + ".json)";
    }
  }
  std::size_t returns = 0;
  for (auto v : frame.value().valid) returns += v;
  std::ostringstream os;
  os << "simulate: " << shared_world->scenario().name << " (" << o.scenario << "), " << geometry.value()->name << ", "
     << frame.value().rows << " x " << frame.value().cols << ", " << returns << " returns, backend "
     << sim::to_string(simulator->backend()) << ", wrote " << o.out_path;
  if (!o.range_png_path.empty()) os << " and " << o.range_png_path;
  os << pcap_note;
  SimulateOutcome out;
  out.ok = true;
  out.exit_code = 0;
  out.summary = os.str();
  return out;
}

}  // namespace manhole::apps
