// SPDX-License-Identifier: GPL-3.0-or-later
// Both ray-casting backends: hits lie on the analytic planes, and the two agree ray for ray.
#include <manhole/sim/ray_caster.hpp>

#include "test_util.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace manhole::sim {
namespace {

std::vector<Backend> backends() {
  std::vector<Backend> b{Backend::cgal};
  if (backend_available(Backend::embree)) b.push_back(Backend::embree);
  return b;
}

Eigen::Vector3d random_direction(std::mt19937_64& rng) {
  std::normal_distribution<double> n;
  return Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
}

TEST(RayCaster, BoxHitsLieOnThePlanes) {
  auto w = test::world_from_yaml(test::box_world_yaml());
  for (Backend b : backends()) {
    auto caster = RayCaster::create(w->mesh(), b);
    ASSERT_TRUE(caster.ok()) << caster.message;
    EXPECT_EQ(caster->backend(), b);
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(0.2, 0.8);
    for (int i = 0; i < 5000; ++i) {
      const Eigen::Vector3d o(4.0 * u(rng), 3.0 * u(rng), 2.5 * u(rng));
      const Eigen::Vector3d d = random_direction(rng);
      const RayHit hit = caster->cast(o, d);
      ASSERT_TRUE(hit.hit()) << to_string(b) << " ray " << i << " leaked out of the closed box";
      const Eigen::Vector3d p = o + hit.distance_m * d;
      const double plane_distance = std::min({std::abs(p.x() - 0.01), std::abs(p.x() - 3.99), std::abs(p.y() - 0.01),
                                              std::abs(p.y() - 2.99), std::abs(p.z() - 0.01), std::abs(p.z() - 2.49)});
      EXPECT_LE(plane_distance, 1e-9) << to_string(b) << " ray " << i;
      EXPECT_EQ(caster->mesh().surfaces[hit.surface].kind, SurfaceKind::wall);
    }
  }
}

// REQ: SIM-002
TEST(RayCaster, BackendsGiveTheSameHits) {
  if (!backend_available(Backend::embree)) GTEST_SKIP() << "this build has no Embree";
  for (const auto& name : builtin_scenario_names()) {
    auto w = test::builtin_world(name);
    auto cgal = RayCaster::create(w->mesh(), Backend::cgal);
    auto embree = RayCaster::create(w->mesh(), Backend::embree);
    ASSERT_TRUE(cgal.ok() && embree.ok());
    std::mt19937_64 rng(11);
    int different = 0;
    const int n = 20000;
    for (int i = 0; i < n; ++i) {
      // From the start and from random points of the first compartment, in every direction.
      Eigen::Vector3d o = w->scenario().start_m;
      if (i % 2) {
        const auto box = w->free_box(0);
        std::uniform_real_distribution<double> u(0.05, 0.95);
        o = box.min() + Eigen::Vector3d(u(rng), u(rng), u(rng)).cwiseProduct(box.sizes());
        if (w->inside_obstacle(o)) continue;
      }
      const Eigen::Vector3d d = random_direction(rng);
      const RayHit a = cgal->cast(o, d, 50.0);
      const RayHit b = embree->cast(o, d, 50.0);
      ASSERT_EQ(a.hit(), b.hit()) << name << " ray " << i;
      if (a.triangle != b.triangle) {
        // Only a ray through an edge shared by two triangles may pick a different (equally right) one.
        EXPECT_NEAR(a.distance_m, b.distance_m, 1e-6) << name << " ray " << i;
        ++different;
      } else {
        EXPECT_EQ(a.distance_m, b.distance_m) << name << " ray " << i;  // same triangle: the same double code
      }
    }
    EXPECT_LE(different, n / 1000) << name;
  }
}

TEST(RayCaster, MaxDistanceAndMisses) {
  auto w = test::world_from_yaml(test::box_world_yaml());
  for (Backend b : backends()) {
    auto caster = RayCaster::create(w->mesh(), b);
    ASSERT_TRUE(caster.ok());
    const Eigen::Vector3d o(1.0, 1.5, 1.2);
    EXPECT_NEAR(caster->cast(o, Eigen::Vector3d::UnitX()).distance_m, 2.99, 1e-12);
    EXPECT_FALSE(caster->cast(o, Eigen::Vector3d::UnitX(), 2.5).hit());
    EXPECT_TRUE(caster->cast(o, Eigen::Vector3d::UnitX(), 3.0).hit());
    EXPECT_FALSE(caster->cast(Eigen::Vector3d(10, 10, 10), Eigen::Vector3d::UnitX()).hit());  // outside, facing away
  }
  auto empty = RayCaster::create(TriangleMesh{});
  ASSERT_TRUE(empty.ok());
  EXPECT_FALSE(empty->cast(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX()).hit());
}

TEST(RayCaster, Errors) {
  TriangleMesh bad;
  bad.vertices = {Eigen::Vector3d::Zero()};
  bad.triangles = {{0, 1, 2}};
  bad.surface_of_triangle = {0};
  bad.surfaces = {Surface{}};
  auto r = RayCaster::create(bad);
  EXPECT_EQ(r.status, Status::invalid_argument);
  EXPECT_NE(r.message.find("triangles[0]"), std::string::npos) << r.message;
  if (!backend_available(Backend::embree)) {
    auto e = RayCaster::create(TriangleMesh{}, Backend::embree);
    EXPECT_EQ(e.status, Status::unsupported);
  }
  EXPECT_EQ(to_string(default_backend()), backend_available(Backend::embree) ? "embree" : "cgal");
}

}  // namespace
}  // namespace manhole::sim
