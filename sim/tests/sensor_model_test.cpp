// SPDX-License-Identifier: GPL-3.0-or-later
// SensorModel::calibrated (issue 12 §3): range noise grows with the incidence angle, returns go missing at
// grazing incidence, mixed pixels appear at depth edges and nowhere else, and a frame depends only on the
// seed. Each of these fails on the uniform model.
#include <manhole/sim/simulator.hpp>

#include <manhole/sensor/frame.hpp>

#include "test_util.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

namespace manhole::sim {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

Simulator make_sim(std::shared_ptr<const World> w, int threads = 2) {
  auto s = Simulator::create(std::move(w), RobotOcclusion{}, SimulatorConfig{Backend::automatic, threads});
  EXPECT_TRUE(s.ok()) << s.message;
  return std::move(s).value();
}

SensorConfig calibrated() {
  SensorConfig c;
  c.model = SensorModel::calibrated;
  return c;
}

Eigen::Isometry3d at(const Eigen::Vector3d& t) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.translation() = t;
  return p;
}

/// n copies of one ray: n independent draws at one range and incidence.
std::shared_ptr<const sensor::SensorGeometry> copies(const Eigen::Vector3d& direction, int n) {
  return test::rays_geometry(std::vector<Eigen::Vector3d>(static_cast<std::size_t>(n), direction));
}

struct Draws {
  double sigma_m = 0.0;
  double missing = 0.0;  ///< Fraction of the pixels with a hit that have no return.
};

Draws draws(const Simulator& sim, const std::shared_ptr<const sensor::SensorGeometry>& g, const Eigen::Isometry3d& pose,
            const SensorConfig& c) {
  SimulatedPixels px;
  auto f = sim.simulate(g, pose, c, 0, &px);
  EXPECT_TRUE(f.ok()) << f.message;
  Draws d;
  double s2 = 0.0;
  int n = 0, hits = 0;
  for (std::size_t i = 0; i < f.value().size(); ++i) {
    if (!std::isfinite(px.true_range_m[i])) continue;
    ++hits;
    if (!f.value().valid[i]) continue;
    const double e = f.value().range_m[i] - px.true_range_m[i];
    s2 += e * e;
    ++n;
  }
  d.sigma_m = n > 0 ? std::sqrt(s2 / n) : 0.0;
  d.missing = hits > 0 ? 1.0 - static_cast<double>(n) / hits : 0.0;
  return d;
}

// The box's floor is z = 0.01; the sensor 1.19 m above it. Straight down: frontal; 70° from the normal
// along the box's diagonal: 3.5 m to the floor, inside the box.
TEST(SensorModel, NoiseGrowsWithIncidence) {
  auto sim = make_sim(test::world_from_yaml(test::box_world_yaml()));
  const Eigen::Isometry3d pose = at({0.1, 0.1, 1.2});
  const auto frontal = copies({0, 0, -1}, 4000);
  const double a = 70.0 * kDeg;
  const auto oblique = copies({std::sin(a) * 0.8, std::sin(a) * 0.6, -std::cos(a)}, 4000);
  const SensorConfig c = calibrated();
  const Draws f0 = draws(sim, frontal, pose, c), f70 = draws(sim, oblique, pose, c);
  // The model's own σ: 7.7 mm frontal at 1.19 m, 24 mm at 70° and 3.48 m.
  EXPECT_NEAR(f0.sigma_m, c.calibrated.sigma_m(1.19, 1.0), 0.1 * c.calibrated.sigma_m(1.19, 1.0));
  EXPECT_NEAR(f70.sigma_m, c.calibrated.sigma_m(1.19 / std::cos(a), std::cos(a)),
              0.1 * c.calibrated.sigma_m(1.19 / std::cos(a), std::cos(a)));
  EXPECT_GT(f70.sigma_m, 2.5 * f0.sigma_m);
  // The uniform model: the same σ at both.
  SensorConfig u;
  const Draws u0 = draws(sim, frontal, pose, u), u70 = draws(sim, oblique, pose, u);
  EXPECT_NEAR(u70.sigma_m / u0.sigma_m, 1.0, 0.1);
}

// Grazing: 0.05 m above the floor, rays 88° from its normal meet it 1.43 m away; frontal: the far wall.
TEST(SensorModel, ReturnsGoMissingAtGrazingIncidence) {
  auto sim = make_sim(test::world_from_yaml(test::box_world_yaml()));
  const Eigen::Isometry3d pose = at({0.1, 0.1, 0.06});
  const double g = 88.0 * kDeg;
  const auto grazing = copies({std::sin(g) * 0.8, std::sin(g) * 0.6, -std::cos(g)}, 4000);
  const auto frontal = copies({1, 0, 0}, 4000);
  const SensorConfig c = calibrated();
  const Draws dg = draws(sim, grazing, pose, c), df = draws(sim, frontal, pose, c);
  const double expected = c.calibrated.dropout(1.43, std::cos(g));
  EXPECT_GT(expected, 0.7);
  EXPECT_NEAR(dg.missing, expected, 0.03);
  EXPECT_NEAR(df.missing, c.calibrated.dropout_floor, 0.01);
  // 75°: still nearly all there (measured: 1-3 % missing up to 80°).
  const double m = 75.0 * kDeg;
  EXPECT_LT(c.calibrated.dropout(2.0, std::cos(m)), 0.03);
  // The uniform model (dropout_probability 0): nothing missing anywhere.
  SensorConfig u;
  EXPECT_EQ(draws(sim, grazing, pose, u).missing, 0.0);
}

/// The calibrated model without noise and dropouts: only mixed pixels differ from the true range.
SensorConfig mixed_only() {
  SensorConfig c = calibrated();
  c.calibrated.sigma0_m = 0.0;
  c.calibrated.sigma_per_range = 0.0;
  c.calibrated.dropout_floor = 0.0;
  c.calibrated.dropout_half_incidence_rad = 3.0;  // beyond 90°: p ≈ 0
  return c;
}

TEST(SensorModel, MixedPixelsOnlyAtDepthEdges) {
  const auto g = test::real_geometry(1024);
  // The single-manhole tank from its start, 2 m in front of the opening: rim edges with the next
  // compartment metres behind.
  auto world = test::builtin_world("single-manhole");
  auto sim = make_sim(world);
  const SensorConfig c = mixed_only();
  int mixed = 0, edge_pixels = 0;
  for (std::uint64_t frame = 0; frame < 8; ++frame) {
    SimulatedPixels px;
    auto f = sim.simulate(g, world->start_pose(), c, frame, &px);
    ASSERT_TRUE(f.ok()) << f.message;
    for (int row = 0; row < g->rows; ++row)
      for (int col = 0; col < g->cols; ++col) {
        const std::size_t i = g->index(row, col);
        const double r = px.true_range_m[i];
        if (!std::isfinite(r)) continue;
        // The largest true-range step to a 4-neighbour, and that neighbour's range.
        double step = 0.0, other = r;
        const int nb[4][2] = {{row, (col + g->cols - 1) % g->cols}, {row, (col + 1) % g->cols}, {row - 1, col}, {row + 1, col}};
        for (const auto& q : nb) {
          if (q[0] < 0 || q[0] >= g->rows) continue;
          const double rj = px.true_range_m[g->index(q[0], q[1])];
          if (std::isfinite(rj) && std::abs(rj - r) > step) {
            step = std::abs(rj - r);
            other = rj;
          }
        }
        const bool edge = step > c.calibrated.edge_min_step_m;
        edge_pixels += edge && frame == 0;
        ASSERT_TRUE(f.value().valid[i]) << "pixel " << i;
        const double e = f.value().range_m[i] - r;
        if (std::abs(e) < 1e-4) continue;  // float rounding
        ++mixed;
        ASSERT_TRUE(edge) << "a mixed pixel away from any depth edge: pixel " << i << " (" << r << " m, measured "
                          << f.value().range_m[i] << ")";
        // Between its own surface and the other, at most half-way (the footprint's share).
        EXPECT_GT((f.value().range_m[i] - r) / (other - r), 0.0) << i;
        EXPECT_LE((f.value().range_m[i] - r) / (other - r), 0.5 + 1e-3) << i;
      }
  }
  ASSERT_GT(edge_pixels, 200);
  // About w = 3.8 % of the pixels across an edge (8 frames).
  const double rate = static_cast<double>(mixed) / (8.0 * edge_pixels);
  EXPECT_GT(rate, 0.015);
  EXPECT_LT(rate, 0.06);
  // A flat wall has no depth edge: no mixed pixel in the box.
  auto box = make_sim(test::world_from_yaml(test::box_world_yaml()));
  SimulatedPixels px;
  auto f = box.simulate(g, at({1.0, 1.5, 1.2}), c, 0, &px);
  ASSERT_TRUE(f.ok());
  for (std::size_t i = 0; i < f.value().size(); ++i)
    if (std::isfinite(px.true_range_m[i])) {
      EXPECT_NEAR(f.value().range_m[i], px.true_range_m[i], 1e-4) << i;
    }
  // The uniform model without noise: no mixed pixel at the rim either.
  SensorConfig u;
  u.range_noise_sigma_m = 0.0;
  SimulatedPixels pu;
  auto fu = sim.simulate(g, world->start_pose(), u, 0, &pu);
  ASSERT_TRUE(fu.ok());
  int mixed_uniform = 0;
  for (std::size_t i = 0; i < fu.value().size(); ++i)
    if (std::isfinite(pu.true_range_m[i]) && std::abs(fu.value().range_m[i] - pu.true_range_m[i]) > 1e-4) ++mixed_uniform;
  EXPECT_EQ(mixed_uniform, 0);
}

TEST(SensorModel, SameSeedSameFrame) {
  const auto g = test::real_geometry(1024);
  auto world = test::builtin_world("single-manhole");
  const SensorConfig c = calibrated();
  auto one = make_sim(world, 1), two = make_sim(world, 2);
  auto a = one.simulate(g, world->start_pose(), c, 4);
  auto b = two.simulate(g, world->start_pose(), c, 4);
  auto again = two.simulate(g, world->start_pose(), c, 4);
  ASSERT_TRUE(a.ok() && b.ok() && again.ok());
  EXPECT_EQ(a.value().range_m, b.value().range_m);
  EXPECT_EQ(b.value().range_m, again.value().range_m);
  EXPECT_EQ(a.value().valid, b.value().valid);
  SensorConfig other = c;
  other.seed = 2;
  auto d = one.simulate(g, world->start_pose(), other, 4);
  auto e = one.simulate(g, world->start_pose(), c, 5);
  ASSERT_TRUE(d.ok() && e.ok());
  EXPECT_NE(a.value().range_m, d.value().range_m);
  EXPECT_NE(a.value().range_m, e.value().range_m);
  // The calibrated frame differs from the uniform one of the same seed.
  auto u = one.simulate(g, world->start_pose(), SensorConfig{}, 4);
  ASSERT_TRUE(u.ok());
  EXPECT_NE(a.value().range_m, u.value().range_m);
}

TEST(SensorModel, ValidateNamesTheBadMember) {
  SensorConfig c = calibrated();
  EXPECT_EQ(c.validate(), "");
  EXPECT_STREQ(to_string(SensorModel::uniform), "uniform");
  EXPECT_STREQ(to_string(SensorModel::calibrated), "calibrated");
  c.calibrated.sigma0_m = -1.0;
  EXPECT_NE(c.validate().find("calibrated.sigma0_m"), std::string::npos) << c.validate();
  c = calibrated();
  c.calibrated.dropout_incidence_width_rad = 0.0;
  EXPECT_NE(c.validate().find("dropout_incidence_width_rad"), std::string::npos);
  c = calibrated();
  c.calibrated.mixed_footprint_fraction = 1.5;
  EXPECT_NE(c.validate().find("mixed_footprint_fraction"), std::string::npos);
  c = calibrated();
  c.calibrated.sigma_max_incidence_rad = std::numbers::pi;
  EXPECT_NE(c.validate().find("sigma_max_incidence_rad"), std::string::npos);
  c = calibrated();
  c.calibrated.edge_min_step_m = std::nan("");
  EXPECT_NE(c.validate().find("edge_min_step_m"), std::string::npos);
  // The uniform model ignores the calibrated parameters.
  c.model = SensorModel::uniform;
  EXPECT_EQ(c.validate(), "");
  // An unknown model value.
  c.model = static_cast<SensorModel>(7);
  EXPECT_NE(c.validate().find("model"), std::string::npos);
  // simulate() refuses an invalid config.
  auto sim = make_sim(test::world_from_yaml(test::box_world_yaml()));
  SensorConfig bad = calibrated();
  bad.calibrated.dropout_floor = 2.0;
  auto f = sim.simulate(test::nominal_geometry(512), at({1.0, 1.5, 1.2}), bad, 0);
  EXPECT_FALSE(f.ok());
  EXPECT_NE(f.message.find("dropout_floor"), std::string::npos) << f.message;
}

}  // namespace
}  // namespace manhole::sim
