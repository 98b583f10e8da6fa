// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Simulated frames for the detector tests: the real OS0-64 calibration from ../shared/sensors/ (at 1024
// columns unless asked otherwise), the ballast-tank simulator, poses aimed at a manhole.

#include <manhole/geometry/rigid_pose.hpp>
#include <manhole/sensor/ouster.hpp>
#include <manhole/sim/scenario.hpp>
#include <manhole/sim/simulator.hpp>
#include <manhole/sim/world.hpp>

#include <Eigen/Geometry>

#include <cmath>
#include <cstdlib>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>

namespace manhole::test {

inline std::string shared_dir() {
  if (const char* d = std::getenv("MANHOLE_SHARED_DIR")) return d;
#ifdef MANHOLE_DETECTION_TEST_SHARED_DIR
  return MANHOLE_DETECTION_TEST_SHARED_DIR;
#else
  return "../shared";
#endif
}

/// The real calibration file, resampled to `columns`.
inline std::shared_ptr<const sensor::SensorGeometry> real_geometry(int columns = 1024) {
  auto meta = sensor::load_ouster_metadata(shared_dir() + "/sensors/os0-64-rmf-owl.json");
  if (!meta) throw std::runtime_error(meta.message);
  if (meta.value.columns_per_frame != columns) {
    auto m = sensor::with_columns(meta.value, columns);
    if (!m) throw std::runtime_error(m.message);
    meta = std::move(m);
  }
  auto g = sensor::make_geometry(meta.value);
  if (!g) throw std::runtime_error(g.message);
  return g.value;
}

inline std::shared_ptr<const sensor::SensorGeometry> nominal_geometry(int columns = 1024) {
  auto meta = sensor::nominal_os0_64(columns);
  if (!meta) throw std::runtime_error(meta.message);
  auto g = sensor::make_geometry(meta.value);
  if (!g) throw std::runtime_error(g.message);
  return g.value;
}

/// A world and its simulator from a built-in name or YAML text.
struct SimWorld {
  std::shared_ptr<const sim::World> world;
  sim::Simulator simulator;

  static SimWorld from(const std::string& spec_or_yaml, sim::RobotOcclusion occlusion = {}) {
    auto scenario = spec_or_yaml.rfind("builtin:", 0) == 0 ? sim::load_scenario(spec_or_yaml)
                                                            : sim::parse_scenario(spec_or_yaml, "<test>");
    if (!scenario) throw std::runtime_error(scenario.message);
    auto world = sim::World::make(scenario.value);
    if (!world) throw std::runtime_error(world.message);
    SimWorld w;
    w.world = std::make_shared<const sim::World>(std::move(world.value));
    auto s = sim::Simulator::create(w.world, std::move(occlusion));
    if (!s) throw std::runtime_error(s.message);
    w.simulator = std::move(s.value);
    return w;
  }

  const sim::OpeningTruth& opening(const std::string& id) const {
    for (const auto& o : world->openings())
      if (o.id == id) return o;
    throw std::runtime_error("no opening " + id);
  }

  sensor::Frame frame(const std::shared_ptr<const sensor::SensorGeometry>& g, const Eigen::Isometry3d& pose,
                      std::uint64_t seed = 1, double sigma_m = 0.015, std::uint64_t index = 0) const {
    sim::SensorConfig sc;
    sc.seed = seed;
    sc.range_noise_sigma_m = sigma_m;
    return frame(g, pose, sc, index);
  }
  sensor::Frame frame(const std::shared_ptr<const sensor::SensorGeometry>& g, const Eigen::Isometry3d& pose,
                      const sim::SensorConfig& sc, std::uint64_t index = 0) const {
    auto f = simulator.simulate(g, pose, sc, index);
    if (!f) throw std::runtime_error(f.message);
    return std::move(f.value);
  }
};


/// Sensor pose at distance `distance_m` in front of an opening (on the side its rim is seen from, i.e.
/// against its normal from `compartment`), viewing direction at azimuth / elevation [deg] from the
/// opening normal, the sensor level and facing the opening centre.
inline Eigen::Isometry3d in_front_of(const sim::OpeningTruth& o, const std::string& compartment, double distance_m,
                                     double azimuth_deg = 0.0, double elevation_deg = 0.0) {
  const Eigen::Vector3d c = o.rim_center_seen_from(compartment);
  const Eigen::Vector3d toward = o.from_compartment == compartment || o.blind ? -o.normal : o.normal;
  const Eigen::Vector3d toward_sensor = (o.blind ? o.normal : toward);
  const double az = azimuth_deg * std::numbers::pi / 180.0, el = elevation_deg * std::numbers::pi / 180.0;
  const Eigen::Vector3d dir = std::cos(el) * (std::cos(az) * toward_sensor + std::sin(az) * o.width_axis) +
                              std::sin(el) * o.height_axis;
  return geometry::looking_at(c + distance_m * dir, c, geometry::LookPitch::level);
}

}  // namespace manhole::test
