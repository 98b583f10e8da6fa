// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The one simulated-frame setup of the tests and benchmarks (target manhole::sim_testing, not installed):
// the real OS0-64 calibration from ../shared/sensors/ (at 1024 columns unless asked otherwise), a
// ballast-tank world and its simulator from a built-in name or YAML text, and poses aimed at a manhole.
// A failure throws std::runtime_error with the library's message: these are test and benchmark set-ups,
// where a missing calibration file is a broken checkout (gtest reports the exception; benchmarks catch it).

#include <manhole/geometry/rigid_pose.hpp>
#include <manhole/sensor/ouster.hpp>
#include <manhole/sim/scenario.hpp>
#include <manhole/sim/simulator.hpp>
#include <manhole/sim/world.hpp>

#include <Eigen/Geometry>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>

namespace manhole::sim_testing {

/// The folder beside the source tree that holds the recordings and calibrations: MANHOLE_SHARED_DIR (ctest
/// sets it), else the path compiled in by the target (MANHOLE_TESTING_SHARED_DIR).
inline std::string shared_dir() {
  if (const char* d = std::getenv("MANHOLE_SHARED_DIR")) return d;
#ifdef MANHOLE_TESTING_SHARED_DIR
  return MANHOLE_TESTING_SHARED_DIR;
#else
  return "../shared";
#endif
}

/// The real OS0-64 calibration file (metadata JSON of the RMF Owl recordings).
inline std::string real_calibration_path() { return shared_dir() + "/sensors/os0-64-rmf-owl.json"; }

/// The real calibration, resampled to `columns`.
inline std::shared_ptr<const sensor::SensorGeometry> real_geometry(int columns = 1024) {
  auto meta = sensor::load_ouster_metadata(real_calibration_path());
  if (!meta) throw std::runtime_error(meta.message);
  if (meta.value().columns_per_frame != columns) {
    auto m = sensor::with_columns(meta.value(), columns);
    if (!m) throw std::runtime_error(m.message);
    meta = std::move(m);
  }
  auto g = sensor::make_geometry(meta.value());
  if (!g) throw std::runtime_error(g.message);
  return g.value();
}

/// The data sheet's OS0-64 (uniform beams), at `columns`.
inline std::shared_ptr<const sensor::SensorGeometry> nominal_geometry(int columns = 1024) {
  auto meta = sensor::nominal_os0_64(columns);
  if (!meta) throw std::runtime_error(meta.message);
  auto g = sensor::make_geometry(meta.value());
  if (!g) throw std::runtime_error(g.message);
  return g.value();
}

/// Two 4 x 4 x 3 m compartments, c1 and c2 sharing the wall x = 4 (plates 0.01 m): a scenario's YAML up to
/// its manholes, for the worlds below.
inline std::string two_compartments_yaml(const std::string& name) {
  return "version: 1\nname: " + name + R"(
plate_thickness_m: 0.01
compartments:
  - {id: c1, min: [0.0, 0.0, 0.0], max: [4.0, 4.0, 3.0]}
  - {id: c2, min: [4.0, 0.0, 0.0], max: [8.0, 4.0, 3.0]}
)";
}

/// Two compartments joined by one tall 0.6 x 1.2 m manhole m1 (corner radius 0.1 m) in the wall x = 4,
/// centre 1.3 m high; the start in c1.
inline std::string tall_manhole_yaml() {
  return two_compartments_yaml("tall") + R"(manholes:
  - {id: m1, between: [c1, c2], center: [4.0, 2.0, 1.3], width_m: 0.6, height_m: 1.2, corner_radius_m: 0.1}
start: [2.0, 2.0, 1.2]
)";
}

/// Two compartments joined by a 0.6 x 0.8 m manhole m1 (square corners) centred at (4, 2, 1.2), and one
/// obstacle, `obstacle` a YAML flow map ("{id: pipe, min: [...], max: [...]}"), typically in c2 just behind
/// the opening (issue 11 §3: what is seen through a manhole); the start in c1 at (2.5, 2, 1.2).
inline std::string obstacle_behind_manhole_yaml(const std::string& obstacle) {
  return two_compartments_yaml("behind") + R"(manholes:
  - {id: m1, between: [c1, c2], center: [4.0, 2.0, 1.2], width_m: 0.6, height_m: 0.8}
obstacles:
  - )" + obstacle + R"(
start: [2.5, 2.0, 1.2]
)";
}

/// A world and its simulator from a built-in name ("builtin:NAME") or YAML text.
struct SimWorld {
  std::shared_ptr<const sim::World> world;
  sim::Simulator simulator;

  static SimWorld from(const std::string& spec_or_yaml, sim::RobotOcclusion occlusion = {}) {
    auto scenario = spec_or_yaml.rfind("builtin:", 0) == 0 ? sim::load_scenario(spec_or_yaml)
                                                            : sim::parse_scenario(spec_or_yaml, "<test>");
    if (!scenario) throw std::runtime_error(scenario.message);
    auto world = sim::World::make(std::move(scenario).value());
    if (!world) throw std::runtime_error(world.message);
    auto shared = std::make_shared<const sim::World>(std::move(world).value());
    auto s = sim::Simulator::create(shared, std::move(occlusion));
    if (!s) throw std::runtime_error(s.message);
    return SimWorld{std::move(shared), std::move(s).value()};
  }

  /// The opening `id` of the world (throws if there is none).
  const sim::OpeningTruth& opening(const std::string& id) const {
    for (const auto& o : world->openings())
      if (o.id == id) return o;
    throw std::runtime_error("no opening " + id);
  }

  /// One frame with the default sensor model but `seed` and a range noise of `sigma_m` [m].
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
    return std::move(f).value();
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

}  // namespace manhole::sim_testing
