// SPDX-License-Identifier: GPL-3.0-or-later
// Scenario variation (sim/vary.hpp): valid worlds within the documented ranges, seeded.

#include <manhole/geometry/random.hpp>
#include <manhole/sim/vary.hpp>
#include <manhole/sim/world.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <set>
#include <string>
#include <vector>

using namespace manhole;

namespace {
sim::Scenario builtin(const std::string& name) {
  auto s = sim::load_scenario("builtin:" + name);
  EXPECT_TRUE(s) << s.message;
  return s.value();
}

const sim::CompartmentSpec* compartment(const sim::Scenario& s, const std::string& id) {
  for (const auto& c : s.compartments)
    if (c.id == id) return &c;
  return nullptr;
}

bool drawn_stiffener(const sim::ObstacleSpec& o) { return o.id.find("-stiffener") != std::string::npos; }

/// Positive-volume overlap of two boxes.
bool overlaps(const Eigen::Vector3d& alo, const Eigen::Vector3d& ahi, const Eigen::Vector3d& blo, const Eigen::Vector3d& bhi) {
  return (alo.array() < bhi.array() - 1e-9).all() && (blo.array() < ahi.array() - 1e-9).all();
}

/// The keep-clear box of an unrotated opening on a plate normal to `axis` (vary.hpp), computed here
/// from the spec's rule rather than with the library's code: width horizontal on a vertical plate (along
/// x on a horizontal one), height vertical (along y).
void keep_clear(const Eigen::Vector3d& center, int axis, double width_m, double height_m, const sim::VaryConfig& cfg,
                Eigen::Vector3d& lo, Eigen::Vector3d& hi) {
  Eigen::Vector3d half = Eigen::Vector3d::Zero();
  if (axis == 2) {
    half = Eigen::Vector3d(0.5 * width_m, 0.5 * height_m, 0.0);
  } else {
    half[1 - axis] = 0.5 * width_m;
    half[2] = 0.5 * height_m;
  }
  half.array() += cfg.stiffener_opening_clearance_m;
  half[axis] = cfg.stiffener_opening_reach_m;
  lo = center - half;
  hi = center + half;
}

int touching_axis(const sim::CompartmentSpec& a, const sim::CompartmentSpec& b) {
  for (int k = 0; k < 3; ++k)
    if (std::abs(a.max_m[k] - b.min_m[k]) < 1e-9 || std::abs(b.max_m[k] - a.min_m[k]) < 1e-9) return k;
  return -1;
}

/// Every drawn stiffener of `v` against the ranges of `cfg`, the openings' and the start's clearances;
/// the rows against their boxes. Returns the number of drawn stiffener boxes.
int check_stiffeners(const sim::Variation& v, const sim::VaryConfig& cfg, const std::string& what) {
  const auto& s = v.scenario;
  const double half = 0.5 * s.plate_thickness_m;
  std::map<std::string, int> pieces_by_row;
  int boxes = 0;
  for (const auto& o : s.obstacles) {
    if (!drawn_stiffener(o)) continue;
    ++boxes;
    const auto at = o.id.find("-stiffener");
    const std::string cid = o.id.substr(0, at), wall = o.id.substr(at + 10, 2);
    ++pieces_by_row[cid + wall];
    const auto* c = compartment(s, cid);
    EXPECT_NE(c, nullptr) << what << ": " << o.id;
    if (c == nullptr) continue;
    const int normal = wall[1] == 'x' ? 0 : 1;
    const bool high = wall[0] == '+';
    const int run = normal == 0 ? 2 : 0, across = normal == 0 ? 1 : 2;
    // Flush with the wall's mid-plane, standing depth off its surface.
    if (high) {
      EXPECT_NEAR(o.max_m[normal], c->max_m[normal], 1e-12) << what << ": " << o.id;
    } else {
      EXPECT_NEAR(o.min_m[normal], c->min_m[normal], 1e-12) << what << ": " << o.id;
    }
    const double depth = o.max_m[normal] - o.min_m[normal] - half;
    EXPECT_GE(depth, cfg.stiffener_depth_min_m - 1e-9) << what << ": " << o.id;
    EXPECT_LE(depth, cfg.stiffener_depth_max_m + 1e-9) << what << ": " << o.id;
    const double thickness = o.max_m[across] - o.min_m[across];
    EXPECT_GE(thickness, cfg.stiffener_thickness_min_m - 1e-9) << what << ": " << o.id;
    EXPECT_LE(thickness, cfg.stiffener_thickness_max_m + 1e-9) << what << ": " << o.id;
    // Within the wall, the row's margin from its ends; the run inside the compartment.
    EXPECT_GE(o.min_m[across], c->min_m[across] + half + cfg.stiffener_edge_margin_m - 1e-9) << what << ": " << o.id;
    EXPECT_LE(o.max_m[across], c->max_m[across] - half - cfg.stiffener_edge_margin_m + 1e-9) << what << ": " << o.id;
    EXPECT_GE(o.min_m[run], c->min_m[run] - 1e-12) << what << ": " << o.id;
    EXPECT_LE(o.max_m[run], c->max_m[run] + 1e-12) << what << ": " << o.id;
    EXPECT_GE(o.max_m[run] - o.min_m[run], cfg.stiffener_min_piece_m - 1e-9) << what << ": " << o.id;
    // Every opening clear (its plate around it, its approach and traversal on both sides).
    for (const auto& m : s.manholes) {
      EXPECT_EQ(m.rotation_deg, 0.0);
      const auto* a = compartment(s, m.between[0]);
      const auto* b = compartment(s, m.between[1]);
      EXPECT_TRUE(a != nullptr && b != nullptr) << m.id;
      if (a == nullptr || b == nullptr) continue;
      Eigen::Vector3d lo, hi;
      keep_clear(m.center_m, touching_axis(*a, *b), m.width_m, m.height_m, cfg, lo, hi);
      EXPECT_FALSE(overlaps(o.min_m, o.max_m, lo, hi)) << what << ": " << o.id << " blocks " << m.id;
    }
    for (const auto& r : s.recesses) {
      EXPECT_EQ(r.rotation_deg, 0.0);
      Eigen::Vector3d lo, hi;
      const int axis = std::abs(r.normal.x()) > 0.5 ? 0 : std::abs(r.normal.y()) > 0.5 ? 1 : 2;
      keep_clear(r.center_m, axis, r.width_m, r.height_m, cfg, lo, hi);
      EXPECT_FALSE(overlaps(o.min_m, o.max_m, lo, hi)) << what << ": " << o.id << " covers " << r.id;
    }
    // The start clear by stiffener_start_clearance_m along some axis (the box is that far on one axis).
    const Eigen::Vector3d gap = (o.min_m - s.start_m).cwiseMax(s.start_m - o.max_m);
    EXPECT_GE(gap.maxCoeff(), cfg.stiffener_start_clearance_m - 1e-9) << what << ": " << o.id << " near the start";
  }
  // The rows: counts and draws within their ranges, the boxes as many as the row's pieces.
  EXPECT_EQ(v.stiffener_walls.size(), 4 * s.compartments.size()) << what;
  int pieces = 0;
  for (const auto& row : v.stiffener_walls) {
    EXPECT_GE(row.drawn, cfg.stiffener_count_min) << what;
    EXPECT_LE(row.drawn, cfg.stiffener_count_max) << what;
    EXPECT_LE(row.placed, row.drawn) << what;
    EXPECT_GE(row.spacing_m, cfg.stiffener_spacing_min_m) << what;
    EXPECT_LT(row.spacing_m, cfg.stiffener_spacing_max_m) << what;
    EXPECT_GE(row.depth_m, cfg.stiffener_depth_min_m) << what;
    EXPECT_LT(row.depth_m, cfg.stiffener_depth_max_m) << what;
    EXPECT_GE(row.thickness_m, cfg.stiffener_thickness_min_m) << what;
    EXPECT_LT(row.thickness_m, cfg.stiffener_thickness_max_m) << what;
    EXPECT_EQ(pieces_by_row[row.compartment + row.wall], row.pieces) << what << " " << row.compartment << row.wall;
    pieces += row.pieces;
  }
  EXPECT_EQ(pieces, boxes) << what;
  return boxes;
}
}  // namespace

// REQ: SIM-005 SIM-006
TEST(VaryScenario, EverySeedOfEveryLayoutIsAValidWorldWithinTheRanges) {
  const sim::VaryConfig cfg;
  for (const std::string name : {"straight", "right-angle", "realistic", "single-manhole"}) {
    const auto base = builtin(name);
    std::set<double> scales;
    int non_default_size = 0, stiffeners = 0;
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
      EXPECT_TRUE(v.value().stiffeners_drawn);
      stiffeners += check_stiffeners(v.value(), cfg, name + " seed " + std::to_string(seed));
      // The world builds (World::make validates and meshes).
      if (seed <= 5) {
        auto w = sim::World::make(v.value().scenario);
        EXPECT_TRUE(w) << name << " seed " << seed << ": " << w.message;
      }
    }
    EXPECT_EQ(scales.size(), 200u) << name;  // every seed a different tank
    EXPECT_GT(stiffeners, 200 * static_cast<int>(base.compartments.size())) << name;  // more than one per compartment on average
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

// REQ: SIM-006
TEST(VaryScenario, StiffenerLayoutsAreDrawnPerSeedNotScaled) {
  // The paper's layouts have no obstacles: scaling alone would give none.
  const auto straight = builtin("straight");
  ASSERT_TRUE(straight.obstacles.empty());
  std::set<std::size_t> counts;
  std::set<double> first_rows, depths;
  std::vector<std::vector<sim::ObstacleSpec>> layouts;
  for (std::uint64_t seed = 1; seed <= 50; ++seed) {
    const auto v = sim::vary_scenario(straight, seed);
    ASSERT_TRUE(v) << v.message;
    EXPECT_FALSE(v.value().scenario.obstacles.empty()) << "seed " << seed;
    counts.insert(v.value().scenario.obstacles.size());
    ASSERT_FALSE(v.value().stiffener_walls.empty());
    first_rows.insert(v.value().stiffener_walls[0].first_m);
    depths.insert(v.value().stiffener_walls[0].depth_m);
    layouts.push_back(v.value().scenario.obstacles);
  }
  EXPECT_GT(counts.size(), 3u);       // the number of stiffeners changes from seed to seed
  EXPECT_EQ(first_rows.size(), 50u);  // and so do their positions and profiles
  EXPECT_EQ(depths.size(), 50u);
  // Two seeds: different layouts, not one layout at two scales.
  ASSERT_GE(layouts.size(), 2u);
  const auto& a = layouts[0];
  const auto& b = layouts[1];
  bool same = a.size() == b.size();
  for (std::size_t i = 0; same && i < a.size(); ++i) same = a[i].id == b[i].id;
  EXPECT_FALSE(same) << "seeds 1 and 2 drew the same stiffeners (" << a.size() << ")";

  // The realistic tank: its 18 flat bars give way to the drawn rows, the deck girder and the floor pipe
  // stay, scaled with the tank.
  const auto realistic = builtin("realistic");
  int bars = 0;
  for (const auto& o : realistic.obstacles) bars += o.id.find("-bar") != std::string::npos ? 1 : 0;
  ASSERT_EQ(bars, 18);
  const auto v = sim::vary_scenario(realistic, 7);
  ASSERT_TRUE(v) << v.message;
  EXPECT_EQ(v.value().base_stiffeners_removed, bars);
  const Eigen::Vector3d k(v.value().scale_x, v.value().scale_y, v.value().scale_z);
  std::set<std::string> kept;
  for (const auto& o : v.value().scenario.obstacles) {
    EXPECT_EQ(o.id.find("-bar"), std::string::npos) << o.id;
    if (drawn_stiffener(o)) continue;
    kept.insert(o.id);
    for (const auto& base : realistic.obstacles)
      if (base.id == o.id) {
        EXPECT_TRUE(o.min_m.isApprox(base.min_m.cwiseProduct(k), 1e-12)) << o.id;
        EXPECT_TRUE(o.max_m.isApprox(base.max_m.cwiseProduct(k), 1e-12)) << o.id;
      }
  }
  EXPECT_EQ(kept, (std::set<std::string>{"c2-deck-girder", "c2-pipe"}));
  // manhole-free: its 7 flat bars go, its deck girder (0.2 m wide) stays.
  const auto free_tank = sim::vary_scenario(builtin("manhole-free"), 7);
  ASSERT_TRUE(free_tank) << free_tank.message;
  EXPECT_EQ(free_tank.value().base_stiffeners_removed, 7);
  int girders = 0;
  for (const auto& o : free_tank.value().scenario.obstacles) girders += o.id == "deck-girder" ? 1 : 0;
  EXPECT_EQ(girders, 1);
}

// REQ: SIM-006
TEST(VaryScenario, StiffenerDrawingOffKeepsTheScaledObstaclesAndTheOtherDrawsAreUnchanged) {
  sim::VaryConfig off;
  off.draw_stiffeners = false;
  off.stiffener_count_min = -1;  // ignored when nothing is drawn
  EXPECT_EQ(off.validate(), "");
  for (const std::string name : {"straight", "realistic"}) {
    const auto base = builtin(name);
    for (std::uint64_t seed = 1; seed <= 20; ++seed) {
      const auto without = sim::vary_scenario(base, seed, off);
      const auto with = sim::vary_scenario(base, seed);
      ASSERT_TRUE(without && with) << without.message << with.message;
      EXPECT_FALSE(without.value().stiffeners_drawn);
      EXPECT_TRUE(without.value().stiffener_walls.empty());
      EXPECT_EQ(without.value().base_stiffeners_removed, 0);
      const Eigen::Vector3d k(without.value().scale_x, without.value().scale_y, without.value().scale_z);
      ASSERT_EQ(without.value().scenario.obstacles.size(), base.obstacles.size());
      for (std::size_t i = 0; i < base.obstacles.size(); ++i) {
        EXPECT_EQ(without.value().scenario.obstacles[i].min_m, base.obstacles[i].min_m.cwiseProduct(k));
        EXPECT_EQ(without.value().scenario.obstacles[i].max_m, base.obstacles[i].max_m.cwiseProduct(k));
      }
      // The stiffener draws come last: the same attempt gives the same scales, manholes and start.
      if (without.value().attempt == with.value().attempt) {
        EXPECT_EQ(without.value().scale_x, with.value().scale_x);
        EXPECT_EQ(without.value().scale_z, with.value().scale_z);
        EXPECT_EQ(without.value().scenario.start_m, with.value().scenario.start_m);
        for (std::size_t i = 0; i < base.manholes.size(); ++i) {
          EXPECT_EQ(without.value().scenario.manholes[i].center_m, with.value().scenario.manholes[i].center_m);
          EXPECT_EQ(without.value().scenario.manholes[i].height_m, with.value().scenario.manholes[i].height_m);
        }
      }
    }
  }
}

// REQ: SIM-006
TEST(VaryScenario, StiffenerDrawsFollowTheDocumentedOrder) {
  const auto base = builtin("straight");
  const sim::VaryConfig cfg;
  const auto v = sim::vary_scenario(base, 42, cfg);
  ASSERT_TRUE(v) << v.message;
  ASSERT_EQ(v.value().attempt, 0);
  // Replays vary.hpp's order with the documented mappings: scales, manholes, start, then per
  // compartment and wall count, spacing, offset, depth, thickness.
  std::mt19937_64 rng(42);
  for (int i = 0; i < 3; ++i) (void)geometry::uniform_real(rng, cfg.scale_min, cfg.scale_max);
  for (std::size_t m = 0; m < base.manholes.size(); ++m) {
    (void)geometry::uniform_index(rng, cfg.sizes.size());
    (void)geometry::uniform_real(rng, -cfg.manhole_shift_m, cfg.manhole_shift_m);
    (void)geometry::uniform_real(rng, -cfg.manhole_shift_m, cfg.manhole_shift_m);
  }
  for (int i = 0; i < 3; ++i) (void)geometry::uniform_unit(rng);
  ASSERT_EQ(v.value().stiffener_walls.size(), 16u);
  const std::vector<std::string> walls{"-x", "+x", "-y", "+y"};
  for (std::size_t w = 0; w < v.value().stiffener_walls.size(); ++w) {
    const auto& row = v.value().stiffener_walls[w];
    EXPECT_EQ(row.compartment, base.compartments[w / 4].id);
    EXPECT_EQ(row.wall, walls[w % 4]);
    const int count = cfg.stiffener_count_min +
                      static_cast<int>(geometry::uniform_index(rng, static_cast<std::uint64_t>(cfg.stiffener_count_max - cfg.stiffener_count_min + 1)));
    EXPECT_EQ(row.drawn, count) << w;
    const double spacing = geometry::uniform_real(rng, cfg.stiffener_spacing_min_m, cfg.stiffener_spacing_max_m);
    EXPECT_EQ(row.spacing_m, spacing) << w;
    (void)geometry::uniform_unit(rng);
    const double depth = geometry::uniform_real(rng, cfg.stiffener_depth_min_m, cfg.stiffener_depth_max_m);
    EXPECT_EQ(row.depth_m, depth) << w;
    const double thickness = geometry::uniform_real(rng, cfg.stiffener_thickness_min_m, cfg.stiffener_thickness_max_m);
    EXPECT_EQ(row.thickness_m, thickness) << w;
  }
}

// REQ: SIM-006
TEST(VaryScenario, StiffenerRangesAreCheckedAndCrowdedRowsFitTheirWalls) {
  const auto base = builtin("right-angle");
  auto expect_invalid = [&](const sim::VaryConfig& c, const std::string& member) {
    const auto r = sim::vary_scenario(base, 1, c);
    EXPECT_EQ(r.status, sim::Status::invalid_argument) << member;
    EXPECT_NE(r.message.find(member), std::string::npos) << r.message;
  };
  sim::VaryConfig c;
  c.stiffener_count_min = 3;
  c.stiffener_count_max = 2;
  expect_invalid(c, "stiffener_count_min");
  c = {};
  c.stiffener_count_max = 21;
  expect_invalid(c, "stiffener_count_max");
  c = {};
  c.stiffener_spacing_min_m = 0.0;
  expect_invalid(c, "stiffener_spacing_min_m");
  c = {};
  c.stiffener_depth_max_m = 0.6;
  expect_invalid(c, "stiffener_depth_max_m");
  c = {};
  c.stiffener_thickness_min_m = std::nan("");
  expect_invalid(c, "stiffener_thickness_min_m");
  c = {};
  c.stiffener_edge_margin_m = -0.1;
  expect_invalid(c, "stiffener_edge_margin_m");
  c = {};
  c.stiffener_opening_clearance_m = -1.0;
  expect_invalid(c, "stiffener_opening_clearance_m");
  c = {};
  c.stiffener_opening_reach_m = INFINITY;
  expect_invalid(c, "stiffener_opening_reach_m");
  c = {};
  c.stiffener_start_clearance_m = -0.5;
  expect_invalid(c, "stiffener_start_clearance_m");
  c = {};
  c.stiffener_min_piece_m = 0.0;
  expect_invalid(c, "stiffener_min_piece_m");

  // Twenty stiffeners 0.5 m apart do not fit a 2-3 m wall: the row is cut to what fits, within the margins.
  sim::VaryConfig crowded;
  crowded.stiffener_count_min = 20;
  crowded.stiffener_count_max = 20;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const auto v = sim::vary_scenario(base, seed, crowded);
    ASSERT_TRUE(v) << v.message;
    (void)check_stiffeners(v.value(), crowded, "crowded seed " + std::to_string(seed));
    for (const auto& row : v.value().stiffener_walls) {
      EXPECT_EQ(row.drawn, 20);
      EXPECT_LT(row.placed, 20);
      EXPECT_GE(row.placed, 2);  // every wall has room for two at the widest spacing
    }
  }
  // None drawn: no stiffener at all.
  sim::VaryConfig none;
  none.stiffener_count_min = 0;
  none.stiffener_count_max = 0;
  const auto v = sim::vary_scenario(base, 3, none);
  ASSERT_TRUE(v) << v.message;
  EXPECT_TRUE(v.value().scenario.obstacles.empty());
  EXPECT_EQ(v.value().stiffener_walls.size(), 16u);
}
