// SPDX-License-Identifier: GPL-3.0-or-later
// Scenario variation (sim/vary.hpp): valid worlds within the documented ranges, seeded.

#include <manhole/sim/vary.hpp>
#include <manhole/sim/world.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>
#include <string>

using namespace manhole;

namespace {
sim::Scenario builtin(const std::string& name) {
  auto s = sim::load_scenario("builtin:" + name);
  EXPECT_TRUE(s) << s.message;
  return s.value();
}
}  // namespace

// REQ: SIM-005
TEST(VaryScenario, EverySeedOfEveryLayoutIsAValidWorldWithinTheRanges) {
  const sim::VaryConfig cfg;
  for (const std::string name : {"straight", "right-angle", "realistic", "single-manhole"}) {
    const auto base = builtin(name);
    std::set<double> scales;
    int non_default_size = 0;
    for (std::uint64_t seed = 1; seed <= 200; ++seed) {
      const auto v = sim::vary_scenario(base, seed, cfg);
      ASSERT_TRUE(v) << name << " seed " << seed << ": " << v.message;
      EXPECT_EQ(sim::validate_scenario(v.value().scenario), "") << name << " seed " << seed;
      for (double k : {v.value().scale_x, v.value().scale_y, v.value().scale_z}) {
        EXPECT_GE(k, cfg.scale_min);
        EXPECT_LT(k, cfg.scale_max);
      }
      scales.insert(v.value().scale_x);
      ASSERT_EQ(v.value().scenario.compartments.size(), base.compartments.size());
      for (std::size_t i = 0; i < base.compartments.size(); ++i) {
        const Eigen::Vector3d extent = v.value().scenario.compartments[i].max_m - v.value().scenario.compartments[i].min_m;
        const Eigen::Vector3d was = base.compartments[i].max_m - base.compartments[i].min_m;
        EXPECT_NEAR(extent.x() / was.x(), v.value().scale_x, 1e-9);
        EXPECT_NEAR(extent.z() / was.z(), v.value().scale_z, 1e-9);
      }
      ASSERT_EQ(v.value().scenario.manholes.size(), base.manholes.size());
      for (std::size_t i = 0; i < base.manholes.size(); ++i) {
        const auto& m = v.value().scenario.manholes[i];
        bool in_catalogue = false;
        for (const auto& sz : cfg.sizes)
          in_catalogue |= m.width_m == sz.width_m && m.height_m == sz.height_m && m.corner_radius_m == sz.corner_radius_m;
        EXPECT_TRUE(in_catalogue) << m.width_m << " x " << m.height_m;
        non_default_size += m.height_m != 0.8 ? 1 : 0;
        // The shift from the scaled centre stays within the range on every axis.
        const Eigen::Vector3d scaled = base.manholes[i].center_m.cwiseProduct(Eigen::Vector3d(v.value().scale_x, v.value().scale_y, v.value().scale_z));
        EXPECT_LE((m.center_m - scaled).cwiseAbs().maxCoeff(), cfg.manhole_shift_m + 1e-9);
      }
      // The world builds (World::make validates and meshes).
      if (seed <= 5) {
        auto w = sim::World::make(v.value().scenario);
        EXPECT_TRUE(w) << name << " seed " << seed << ": " << w.message;
      }
    }
    EXPECT_EQ(scales.size(), 200u) << name;  // every seed a different tank
    if (!base.manholes.empty()) {
      EXPECT_GT(non_default_size, 0) << name;
    }
  }
}

TEST(VaryScenario, TheSameSeedGivesTheSameScenarioAndTheDrawsAreFixedByTheFile) {
  const auto base = builtin("straight");
  const auto a = sim::vary_scenario(base, 42), b = sim::vary_scenario(base, 42), c = sim::vary_scenario(base, 43);
  ASSERT_TRUE(a && b && c);
  EXPECT_EQ(a.value().scale_x, b.value().scale_x);
  EXPECT_EQ(a.value().scenario.start_m, b.value().scenario.start_m);
  EXPECT_EQ(a.value().scenario.manholes[1].center_m, b.value().scenario.manholes[1].center_m);
  EXPECT_NE(a.value().scale_x, c.value().scale_x);
  EXPECT_EQ(a.value().scenario.name, "straight~v42");
  // The first draw is the engine's first output mapped as documented: std::mt19937_64 is specified by
  // the standard, so this holds on every platform.
  std::mt19937_64 rng(42);
  const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;
  if (a.value().attempt == 0) {
    EXPECT_DOUBLE_EQ(a.value().scale_x, 0.85 + 0.3 * u);
  }
}

TEST(VaryScenario, BadConfigsAndImpossibleRangesAreStatuses) {
  const auto base = builtin("straight");
  sim::VaryConfig bad;
  bad.scale_min = 1.2;
  bad.scale_max = 1.1;
  auto r = sim::vary_scenario(base, 1, bad);
  EXPECT_EQ(r.status, sim::Status::invalid_argument);
  EXPECT_NE(r.message.find("scale_min"), std::string::npos) << r.message;
  sim::VaryConfig none;
  none.sizes.clear();
  EXPECT_EQ(sim::vary_scenario(base, 1, none).status, sim::Status::invalid_argument);
  // A manhole too large for any plate: no draw validates, and the message says why.
  sim::VaryConfig huge;
  huge.sizes = {{3.0, 3.0, 0.0}};
  huge.max_attempts = 3;
  r = sim::vary_scenario(base, 1, huge);
  EXPECT_EQ(r.status, sim::Status::invalid_scenario);
  EXPECT_NE(r.message.find("3 draws"), std::string::npos) << r.message;
  sim::Scenario broken = base;
  broken.compartments.clear();
  EXPECT_EQ(sim::vary_scenario(broken, 1).status, sim::Status::invalid_scenario);
}
