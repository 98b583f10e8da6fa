// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Shared helpers of the sim tests: built worlds, sensors and the paths ctest passes in. The sensors and
// ../shared are the project's one test set-up (sim/testing/, manhole::sim_testing).

#include <manhole/sensor/ouster.hpp>
#include <manhole/sim/scenario.hpp>
#include <manhole/sim/world.hpp>
#include <manhole/sim_testing/sim_frames.hpp>

#include <gtest/gtest.h>

#include <cstdlib>
#include <memory>
#include <string>

namespace manhole::sim::test {

inline std::string env_dir(const char* name, const char* fallback) {
  const char* v = std::getenv(name);
  return v ? std::string(v) : std::string(fallback);
}
inline std::string source_dir() { return env_dir("MANHOLE_SOURCE_DIR", MANHOLE_SIM_TEST_SOURCE_DIR); }
using sim_testing::nominal_geometry;
using sim_testing::real_geometry;
using sim_testing::shared_dir;

inline std::shared_ptr<const World> world_from_yaml(const std::string& yaml) {
  auto s = parse_scenario(yaml, "test.yaml");
  EXPECT_TRUE(s.ok()) << s.message;
  auto w = World::make(s.value());
  EXPECT_TRUE(w.ok()) << w.message;
  return std::make_shared<const World>(std::move(w).value());
}

inline std::shared_ptr<const World> builtin_world(const std::string& name) {
  auto s = load_scenario("builtin:" + name);
  EXPECT_TRUE(s.ok()) << s.message;
  auto w = World::make(s.value());
  EXPECT_TRUE(w.ok()) << w.message;
  return std::make_shared<const World>(std::move(w).value());
}

/// One closed 4 x 3 x 2.5 m box, plate 0.02 m: the inner surfaces are x = 0.01, 3.99, y = 0.01, 2.99, z = 0.01, 2.49.
inline const char* box_world_yaml() {
  return "version: 1\nname: box\nplate_thickness_m: 0.02\n"
         "compartments:\n  - {id: c1, min: [0, 0, 0], max: [4, 3, 2.5]}\n"
         "start: [1.0, 1.5, 1.2]\n";
}

/// A geometry of single rays (1 x n), all from `origin`.
inline std::shared_ptr<const sensor::SensorGeometry> rays_geometry(const std::vector<Eigen::Vector3d>& directions,
                                                                   const Eigen::Vector3d& origin = Eigen::Vector3d::Zero()) {
  auto g = std::make_shared<sensor::SensorGeometry>();
  g->name = "test rays";
  g->rows = 1;
  g->cols = static_cast<int>(directions.size());
  for (const auto& d : directions) g->rays.push_back(sensor::Ray{origin, d.normalized()});
  return g;
}

}  // namespace manhole::sim::test
