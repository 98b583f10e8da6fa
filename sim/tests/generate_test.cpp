// SPDX-License-Identifier: GPL-3.0-or-later
// Generated ship-sized tanks (sim/generate.hpp): valid for every K, deterministic, written as YAML that
// reads back to the same scenario, every feature drawn over a set of seeds, and the reachability rule.
// The geometric checks here are written from the documented rules, not with the generator's code.

#include <manhole/sim/generate.hpp>
#include <manhole/sim/world.hpp>

#include "test_util.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

using namespace manhole;

namespace {

sim::Scenario generated(std::uint64_t seed, int k) {
  sim::TankGeneratorConfig c;
  c.seed = seed;
  c.compartments = k;
  auto s = sim::generate_tank(c);
  EXPECT_TRUE(s.ok()) << s.message;
  return s.ok() ? s.value() : sim::Scenario{};
}

const sim::CompartmentSpec& compartment(const sim::Scenario& s, const std::string& id) {
  for (const auto& c : s.compartments)
    if (c.id == id) return c;
  ADD_FAILURE() << "no compartment " << id;
  return s.compartments.front();
}

/// The axis along which a and b touch, or -1.
int touching_axis(const sim::CompartmentSpec& a, const sim::CompartmentSpec& b) {
  for (int k = 0; k < 3; ++k)
    if (std::abs(a.max_m[k] - b.min_m[k]) < 1e-9 || std::abs(b.max_m[k] - a.min_m[k]) < 1e-9) return k;
  return -1;
}

/// Euclidean distance from point p to box [lo, hi].
double point_box_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  const Eigen::Vector3d q = p.cwiseMax(lo).cwiseMin(hi);
  return (p - q).norm();
}

/// Smallest distance from the segment centre ± reach · e_axis to the box: a ternary search along the
/// segment (the distance is convex along it), independent of the library's closed form.
double segment_box_distance(const Eigen::Vector3d& centre, int axis, double reach, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  const auto at = [&](double t) {
    Eigen::Vector3d p = centre;
    p[axis] += t;
    return point_box_distance(p, lo, hi);
  };
  double a = -reach, b = reach;
  for (int i = 0; i < 100; ++i) {
    const double m1 = a + (b - a) / 3.0, m2 = b - (b - a) / 3.0;
    if (at(m1) <= at(m2))
      b = m2;
    else
      a = m1;
  }
  return std::min({at(-reach), at(reach), at(0.5 * (a + b))});
}

bool is_narrow(const sim::ManholeSpec& m) { return std::min(m.width_m, m.height_m) < 2 * 0.22; }

void expect_same(const sim::Scenario& a, const sim::Scenario& b) {
  EXPECT_EQ(a.version, b.version);
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.source, b.source);
  EXPECT_EQ(a.plate_thickness_m, b.plate_thickness_m);
  ASSERT_EQ(a.compartments.size(), b.compartments.size());
  for (std::size_t i = 0; i < a.compartments.size(); ++i) {
    EXPECT_EQ(a.compartments[i].id, b.compartments[i].id);
    EXPECT_EQ(a.compartments[i].min_m, b.compartments[i].min_m);
    EXPECT_EQ(a.compartments[i].max_m, b.compartments[i].max_m);
  }
  ASSERT_EQ(a.manholes.size(), b.manholes.size());
  for (std::size_t i = 0; i < a.manholes.size(); ++i) {
    const auto &x = a.manholes[i], &y = b.manholes[i];
    EXPECT_EQ(x.id, y.id);
    EXPECT_EQ(x.between, y.between);
    EXPECT_EQ(x.center_m, y.center_m);
    EXPECT_EQ(x.width_m, y.width_m);
    EXPECT_EQ(x.height_m, y.height_m);
    EXPECT_EQ(x.corner_radius_m, y.corner_radius_m);
    EXPECT_EQ(x.rotation_deg, y.rotation_deg);
  }
  ASSERT_EQ(a.obstacles.size(), b.obstacles.size());
  for (std::size_t i = 0; i < a.obstacles.size(); ++i) {
    EXPECT_EQ(a.obstacles[i].id, b.obstacles[i].id);
    EXPECT_EQ(a.obstacles[i].min_m, b.obstacles[i].min_m);
    EXPECT_EQ(a.obstacles[i].max_m, b.obstacles[i].max_m);
  }
  ASSERT_EQ(a.recesses.size(), b.recesses.size());
  for (std::size_t i = 0; i < a.recesses.size(); ++i) {
    const auto &x = a.recesses[i], &y = b.recesses[i];
    EXPECT_EQ(x.id, y.id);
    EXPECT_EQ(x.compartment, y.compartment);
    EXPECT_EQ(x.center_m, y.center_m);
    EXPECT_EQ(x.normal, y.normal);
    EXPECT_EQ(x.width_m, y.width_m);
    EXPECT_EQ(x.height_m, y.height_m);
    EXPECT_EQ(x.depth_m, y.depth_m);
    EXPECT_EQ(x.corner_radius_m, y.corner_radius_m);
    EXPECT_EQ(x.rotation_deg, y.rotation_deg);
  }
  EXPECT_EQ(a.start_m, b.start_m);
}

/// Every rule the generator promises (generate.hpp, docs/scenario-format.md "Generated tanks").
void expect_generated_rules(const sim::Scenario& s, int k, const std::string& what) {
  SCOPED_TRACE(what);
  const sim::TankGeneratorConfig cfg;
  ASSERT_EQ(static_cast<int>(s.compartments.size()), k);
  EXPECT_EQ(sim::validate_scenario(s), "");
  const double half = 0.5 * s.plate_thickness_m;
  // The start: inside c1, at least start_clearance_m from every obstacle.
  const auto& c1 = s.compartments.front();
  EXPECT_TRUE((s.start_m.array() > c1.min_m.array() + half).all() && (s.start_m.array() < c1.max_m.array() - half).all());
  for (const auto& o : s.obstacles) EXPECT_GE(point_box_distance(s.start_m, o.min_m, o.max_m), cfg.start_clearance_m - 1e-9) << o.id;
  // Every compartment joined to c1 by openings (whatever their size).
  std::set<std::string> joined{c1.id};
  for (bool grew = true; grew;) {
    grew = false;
    for (const auto& m : s.manholes)
      if (joined.count(m.between[0]) != joined.count(m.between[1])) grew = joined.insert(m.between[0]).second || joined.insert(m.between[1]).second;
  }
  EXPECT_EQ(static_cast<int>(joined.size()), k);
  std::set<std::string> beyond_ids;
  for (std::size_t i = 0; i < s.manholes.size(); ++i) {
    const auto& m = s.manholes[i];
    const auto& a = compartment(s, m.between[0]);
    const auto& b = compartment(s, m.between[1]);
    const int axis = touching_axis(a, b);
    ASSERT_GE(axis, 0) << m.id;
    // Inside its face with the margin: the face is the common rectangle of the two boxes.
    Eigen::Vector3d ext = Eigen::Vector3d::Zero();
    if (axis == 2) {
      ext = {m.width_m, m.height_m, 0.0};
    } else {
      ext[1 - axis] = m.width_m;
      ext.z() = m.height_m;
    }
    for (int d = 0; d < 3; ++d) {
      if (d == axis) continue;
      const double lo = std::max(a.min_m[d], b.min_m[d]) + half + cfg.opening_margin_m, hi = std::min(a.max_m[d], b.max_m[d]) - half - cfg.opening_margin_m;
      EXPECT_GE(m.center_m[d] - 0.5 * ext[d], lo - 1e-9) << m.id;
      EXPECT_LE(m.center_m[d] + 0.5 * ext[d], hi + 1e-9) << m.id;
    }
    EXPECT_GE(m.corner_radius_m, 0.0);
    EXPECT_LE(m.corner_radius_m, 0.5 * std::min(m.width_m, m.height_m));
    // Catalogue sizes only.
    const double lo_side = std::min(m.width_m, m.height_m), hi_side = std::max(m.width_m, m.height_m);
    const bool catalogue = (lo_side == 0.6 && hi_side == 0.8) || (lo_side == 0.6 && hi_side == 1.2) || (lo_side == 0.4 && hi_side == 0.6) ||
                           (lo_side == 0.32 && hi_side == 0.5);
    EXPECT_TRUE(catalogue) << m.id << " " << m.width_m << " x " << m.height_m;
    // No obstacle in the corridor (0.22 m around the axis, 1 m to both sides) but the opening's own "-beyond".
    for (const auto& o : s.obstacles) {
      const double d = segment_box_distance(m.center_m, axis, 1.0, o.min_m, o.max_m);
      if (o.id == m.id + "-beyond") {
        EXPECT_LT(d, 0.22) << o.id << " does not block " << m.id;
        EXPECT_FALSE(is_narrow(m)) << o.id;
        // On the far side (between[1]), 0.3-0.6 m past the plate's surface.
        const double sign = b.min_m[axis] >= a.max_m[axis] - 1e-9 ? 1.0 : -1.0;
        const double near = sign > 0 ? o.min_m[axis] : -o.max_m[axis];
        const double surface = sign * m.center_m[axis] + half;
        EXPECT_GE(near - surface, 0.3 - 1e-9) << o.id;
        EXPECT_LE(near - surface, 0.6 + 1e-9) << o.id;
        EXPECT_TRUE((o.min_m.array() >= b.min_m.array() - 1e-9).all() && (o.max_m.array() <= b.max_m.array() + 1e-9).all()) << o.id;
        EXPECT_EQ(sim::manhole_corridor_obstacle(s, i, 0.19), o.id);
        beyond_ids.insert(o.id);
      } else {
        EXPECT_GE(d, 0.22) << o.id << " is in the corridor of " << m.id << " (" << m.center_m.transpose() << ", " << m.width_m << " x "
                           << m.height_m << "; obstacle " << o.min_m.transpose() << " .. " << o.max_m.transpose() << ")";
      }
    }
  }
  for (const auto& o : s.obstacles)
    if (o.id.size() > 7 && o.id.compare(o.id.size() - 7, 7, "-beyond") == 0) {
      EXPECT_TRUE(beyond_ids.count(o.id)) << o.id;
    }
}

TEST(GenerateTank, ConfigRangesAreRefusedByName) {
  sim::TankGeneratorConfig c;
  EXPECT_EQ(c.validate(), "");
  for (int k : {-1, 0, 3, 31, 100}) {
    c.compartments = k;
    const auto r = sim::generate_tank(c);
    ASSERT_FALSE(r.ok()) << k;
    EXPECT_EQ(r.status, sim::Status::invalid_argument);
    EXPECT_NE(r.message.find("compartments: " + std::to_string(k) + " is outside 4..30"), std::string::npos) << r.message;
  }
  c = {};
  c.narrow_probability = 0.6;
  c.large_probability = 0.6;
  EXPECT_NE(c.validate().find("narrow_probability"), std::string::npos);
  c = {};
  c.cell_length_min_m = 1.0;
  EXPECT_NE(c.validate().find("cell_length_min_m"), std::string::npos);
  c = {};
  c.beyond_distance_max_m = std::nan("");
  EXPECT_NE(c.validate().find("beyond_distance"), std::string::npos);
  c = {};
  c.stiffeners_per_wall_max = 7;
  EXPECT_NE(c.validate().find("stiffeners_per_wall_max"), std::string::npos);
}

TEST(GenerateTank, EveryKFrom4To30IsValidForSeveralSeeds) {
  for (int k = 4; k <= 30; ++k)
    for (std::uint64_t seed : {1u, 2u, 3u, 17u}) {
      const auto s = generated(seed, k);
      expect_generated_rules(s, k, "K " + std::to_string(k) + " seed " + std::to_string(seed));
    }
}

TEST(GenerateTank, ThirtyCompartmentsMakeAWorld) {
  const auto s = generated(1, 30);
  auto w = sim::World::make(s);
  ASSERT_TRUE(w.ok()) << w.message;
  EXPECT_EQ(w.value().openings().size(), s.manholes.size() + s.recesses.size());
}

TEST(GenerateTank, SameSeedSameBytesOtherSeedOtherTank) {
  sim::TankGeneratorConfig c;
  c.seed = 7;
  c.compartments = 17;
  const auto a = sim::generate_tank_yaml(c), b = sim::generate_tank_yaml(c);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a.value(), b.value());
  c.seed = 8;
  const auto other = sim::generate_tank_yaml(c);
  ASSERT_TRUE(other.ok());
  EXPECT_NE(other.value(), a.value());
  // The header says what made it and what is reachable.
  EXPECT_NE(a.value().find("manhole generate --seed 7 --compartments 17"), std::string::npos);
  EXPECT_NE(a.value().find("# Reachable by a 0.19 m robot"), std::string::npos);
}

// The checked-in example is what the generator makes today, byte for byte: a change to the generator (or a
// platform whose numbers differ) shows here. Regenerate with
// `manhole generate --seed 1 --compartments 30 --out docs/examples/generated-30.yaml`.
TEST(GenerateTank, TheDocumentedExampleIsCurrent) {
  const std::string path = sim::test::source_dir() + "/docs/examples/generated-30.yaml";
  std::ifstream f(path, std::ios::binary);
  ASSERT_TRUE(f) << path;
  std::stringstream text;
  text << f.rdbuf();
  sim::TankGeneratorConfig c;
  c.seed = 1;
  c.compartments = 30;
  const auto y = sim::generate_tank_yaml(c);
  ASSERT_TRUE(y.ok()) << y.message;
  EXPECT_EQ(text.str(), y.value());
}

TEST(ScenarioYaml, GeneratedTanksReadBackTheSame) {
  for (int k : {4, 9, 30})
    for (std::uint64_t seed : {1u, 5u}) {
      const auto s = generated(seed, k);
      const std::string text = sim::scenario_to_yaml(s, "a comment\nof two lines");
      auto back = sim::parse_scenario(text, s.source);
      ASSERT_TRUE(back.ok()) << back.message;
      expect_same(s, back.value());
      EXPECT_EQ(sim::scenario_to_yaml(back.value(), "a comment\nof two lines"), text);
      // The generator's own text too (its header is comments only).
      sim::TankGeneratorConfig c;
      c.seed = seed;
      c.compartments = k;
      auto again = sim::parse_scenario(sim::generate_tank_yaml(c).value(), s.source);
      ASSERT_TRUE(again.ok()) << again.message;
      expect_same(s, again.value());
    }
}

TEST(ScenarioYaml, BuiltinScenariosReadBackTheSame) {
  for (const auto& name : sim::builtin_scenario_names()) {
    auto s = sim::load_scenario("builtin:" + name);
    ASSERT_TRUE(s.ok()) << s.message;
    auto back = sim::parse_scenario(sim::scenario_to_yaml(s.value()), s.value().source);
    ASSERT_TRUE(back.ok()) << name << ": " << back.message;
    expect_same(s.value(), back.value());
  }
}

TEST(ScenarioYaml, OddIdsAndNumbersAreQuotedOrExact) {
  sim::Scenario s;
  s.name = "null";
  s.plate_thickness_m = 0.1 + 0.2;  // 0.30000000000000004
  s.compartments = {{"a: b", {0, 0, 0}, {10.0 / 3.0, 2, 2}}, {"#2", {10.0 / 3.0, 0, 0}, {6, 2, 2}}};
  s.manholes = {{"true", {"a: b", "#2"}, {10.0 / 3.0, 1, 1}, 0.6, 0.8, 0.1, 12.5}};
  s.start_m = {1, 1, 1};
  auto back = sim::parse_scenario(sim::scenario_to_yaml(s), s.source);
  ASSERT_TRUE(back.ok()) << back.message << "\n" << sim::scenario_to_yaml(s);
  expect_same(s, back.value());
}

TEST(GenerateTank, EveryFeatureAppearsOverTwentySeeds) {
  std::map<std::string, int> seen;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const auto s = generated(seed, 12);
    const double half = 0.5 * s.plate_thickness_m;
    int passable = 0;
    for (const auto& m : s.manholes) {
      const auto& a = compartment(s, m.between[0]);
      const auto& b = compartment(s, m.between[1]);
      const int axis = touching_axis(a, b);
      const bool side_a = a.min_m.z() > 0, side_b = b.min_m.z() > 0;
      if (axis == 2) ++seen[side_a && side_b ? "deck manhole on a stringer deck" : "deck manhole in the inner bottom"];
      if (axis != 2 && side_a && side_b) ++seen["wall manhole between side tanks"];
      if (std::min(m.width_m, m.height_m) == 0.32) ++seen["narrow 0.32 x 0.5"];
      if (std::min(m.width_m, m.height_m) == 0.4) ++seen["lightening hole 0.4 x 0.6"];
      if (std::max(m.width_m, m.height_m) == 1.2) ++seen["0.6 x 1.2"];
      if (m.corner_radius_m > 0) ++seen["rounded corners"];
      if (axis != 2) {
        const double h = m.height_m;
        const double floor = std::max(a.min_m.z(), b.min_m.z()) + half, top = std::min(a.max_m.z(), b.max_m.z()) - half;
        if (m.center_m.z() - 0.5 * h < floor + 0.13) ++seen["manhole at floor level"];
        if (m.center_m.z() + 0.5 * h > top - 0.13) ++seen["manhole at the top of a wall"];
      }
      passable += is_narrow(m) ? 0 : 1;
    }
    if (static_cast<int>(s.manholes.size()) > 11) ++seen["loops"];
    for (const auto& o : s.obstacles) {
      if (o.id.find("-beyond") != std::string::npos) ++seen["obstacle just beyond"];
      if (o.id.find("-stiffener") != std::string::npos) ++seen["stiffeners"];
      if (o.id.find("-pipe") != std::string::npos) ++seen["floor pipes"];
      if (o.id.find("-bracket") != std::string::npos) ++seen["brackets"];
    }
    for (const auto& r : s.recesses) ++seen[r.normal.z() != 0 ? "recess in a floor or deck" : "recess in a wall"];
    const auto reachable = sim::reachable_compartments(s, 0.19).size();
    if (reachable < s.compartments.size()) ++seen["unreachable compartments"];
    seen["(reachable compartments of 240)"] += static_cast<int>(reachable);
    EXPECT_GT(passable, 0);
  }
  for (const char* f : {"deck manhole on a stringer deck", "deck manhole in the inner bottom", "wall manhole between side tanks",
                        "narrow 0.32 x 0.5", "lightening hole 0.4 x 0.6", "0.6 x 1.2", "rounded corners", "manhole at floor level",
                        "manhole at the top of a wall", "loops", "obstacle just beyond", "stiffeners", "floor pipes", "brackets",
                        "recess in a wall", "recess in a floor or deck", "unreachable compartments"})
    EXPECT_GT(seen[f], 0) << f;
  for (const auto& [name, n] : seen) std::printf("  %-36s %d\n", name.c_str(), n);
}

// The reachability rule on a hand-made tank: c1 | c2 | c3 | c4 in a line, c5 on top of c2.
TEST(ReachableCompartments, NarrowAndBlockedOpeningsCutTheTank) {
  auto s = sim::parse_scenario(R"(version: 1
plate_thickness_m: 0.01
compartments:
  - {id: c1, min: [0, 0, 0], max: [3, 3, 2.5]}
  - {id: c2, min: [3, 0, 0], max: [6, 3, 2.5]}
  - {id: c3, min: [6, 0, 0], max: [9, 3, 2.5]}
  - {id: c4, min: [9, 0, 0], max: [12, 3, 2.5]}
  - {id: c5, min: [3, 0, 2.5], max: [6, 3, 5]}
manholes:
  - {id: m1, between: [c1, c2], center: [3, 1.5, 1], width_m: 0.6, height_m: 0.8}
  - {id: m2, between: [c2, c3], center: [6, 1.5, 1], width_m: 0.4, height_m: 0.6}
  - {id: m3, between: [c3, c4], center: [9, 1.5, 1], width_m: 0.6, height_m: 0.8}
  - {id: m4, between: [c2, c5], center: [4.5, 1.5, 2.5], width_m: 0.6, height_m: 0.8}
start: [1.5, 1.5, 1.2]
)");
  ASSERT_TRUE(s.ok()) << s.message;
  auto t = s.value();
  using V = std::vector<std::string>;
  // m2's half width 0.2 m: enough for a 0.15 m robot (0.18 with the margin), not for 0.19 m (0.22).
  EXPECT_EQ(sim::reachable_compartments(t, 0.19), (V{"c1", "c2", "c5"}));
  EXPECT_EQ(sim::reachable_compartments(t, 0.15), (V{"c1", "c2", "c3", "c4", "c5"}));
  EXPECT_EQ(sim::reachable_compartments(t, 0.15, 0.06), (V{"c1", "c2", "c5"}));
  // A pipe 0.4 m above the deck manhole blocks it; moved 0.25 m aside (beyond 0.22 m of the axis) it does not;
  // 1.23 m above the plate (past the 1 m corridor and the robot) it does not either.
  t.obstacles = {{"m4-beyond", {4.0, 1.4, 2.905}, {5.0, 1.6, 3.1}}};
  EXPECT_EQ(sim::manhole_corridor_obstacle(t, 3, 0.19), "m4-beyond");
  EXPECT_EQ(sim::manhole_corridor_obstacle(t, 0, 0.19), "");
  EXPECT_EQ(sim::reachable_compartments(t, 0.19), (V{"c1", "c2"}));
  t.obstacles = {{"aside", {4.0, 1.75, 2.905}, {5.0, 1.95, 3.1}}};
  EXPECT_EQ(sim::reachable_compartments(t, 0.19), (V{"c1", "c2", "c5"}));
  EXPECT_EQ(sim::manhole_corridor_obstacle(t, 3, 0.19, 0.07), "aside");  // 0.25 < 0.19 + 0.07
  // The corridor's end is round: 1 m above the plate plus 0.22 m.
  t.obstacles = {{"high", {4.0, 1.4, 3.73}, {5.0, 1.6, 3.9}}};
  EXPECT_EQ(sim::reachable_compartments(t, 0.19), (V{"c1", "c2", "c5"}));
  EXPECT_EQ(sim::manhole_corridor_obstacle(t, 3, 0.19, 0.03, 1.1), "high");
  // The start outside every compartment: nothing is reachable.
  t.start_m = {-1, 0, 0};
  EXPECT_TRUE(sim::reachable_compartments(t, 0.19).empty());
}

TEST(GeneratedCompartmentCount, InRangeDeterministicAndCoveringIt) {
  std::set<int> ks;
  for (std::uint64_t seed = 1; seed <= 200; ++seed) {
    const int k = sim::generated_compartment_count(seed, 4, 30);
    EXPECT_GE(k, 4);
    EXPECT_LE(k, 30);
    EXPECT_EQ(k, sim::generated_compartment_count(seed, 4, 30));
    ks.insert(k);
  }
  EXPECT_EQ(ks.size(), 27u);
  EXPECT_EQ(sim::generated_compartment_count(5, 12, 12), 12);
}

}  // namespace
