// SPDX-License-Identifier: GPL-3.0-or-later
// Simulated frames: the points lie on the world's surfaces, rays pass through manholes and stop at the
// back of recesses, the real calibration gives consistent hits, and the frame depends only on the seed.
#include <manhole/sim/simulator.hpp>

#include <manhole/sensor/frame.hpp>
#include <manhole/sensor/pinhole.hpp>

#include <manhole/sim_testing/capped_memory.hpp>

#include "test_util.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <numbers>
#include <system_error>
#include <thread>


namespace manhole::sim {
namespace {

SensorConfig exact() {
  SensorConfig c;
  c.range_noise_sigma_m = 0.0;
  return c;
}

Simulator make_sim(std::shared_ptr<const World> w, Backend b = Backend::automatic, int threads = 2,
                   RobotOcclusion occlusion = {}) {
  auto s = Simulator::create(std::move(w), std::move(occlusion), SimulatorConfig{b, threads});
  EXPECT_TRUE(s.ok()) << s.message;
  return std::move(s).value();
}

Eigen::Isometry3d pose_rpy(const Eigen::Vector3d& t, double roll_deg, double pitch_deg, double yaw_deg) {
  const double k = std::numbers::pi / 180.0;
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.linear() = (Eigen::AngleAxisd(yaw_deg * k, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(pitch_deg * k, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(roll_deg * k, Eigen::Vector3d::UnitX())).toRotationMatrix();
  p.translation() = t;
  return p;
}

double box_plane_distance(const Eigen::Vector3d& p) {
  return std::min({std::abs(p.x() - 0.01), std::abs(p.x() - 3.99), std::abs(p.y() - 0.01), std::abs(p.y() - 2.99),
                   std::abs(p.z() - 0.01), std::abs(p.z() - 2.49)});
}

TEST(Simulator, NoiseFreePointsLieOnTheBoxPlanes) {
  auto sim = make_sim(test::world_from_yaml(test::box_world_yaml()));
  const auto pose = pose_rpy({1.3, 1.1, 1.4}, 10, -20, 35);
  for (auto geometry : {test::nominal_geometry(512), test::real_geometry(1024)}) {
    SimulatedPixels px;
    auto f = sim.simulate(geometry, pose, exact(), 0, &px);
    ASSERT_TRUE(f.ok()) << f.message;
    ASSERT_TRUE(sensor::check_frame(f.value()).ok()) << sensor::check_frame(f.value()).message;
    std::size_t valid = 0;
    for (std::size_t i = 0; i < f->size(); ++i) {
      if (!f->valid[i]) continue;
      ++valid;
      const Eigen::Vector3d p_exact = pose * geometry->point(static_cast<int>(i) / f->cols, static_cast<int>(i) % f->cols,
                                                             px.true_range_m[i]);
      ASSERT_LE(box_plane_distance(p_exact), 1e-9) << "pixel " << i;
      const Eigen::Vector3d p = pose * f->xyz[i].cast<double>();
      ASSERT_LE(box_plane_distance(p), 1e-6) << "pixel " << i;  // float storage
    }
    EXPECT_EQ(valid, f->size());  // a closed box, nothing nearer than 0.3 m: every pixel returns
    EXPECT_EQ(f->pose.matrix(), pose.matrix());
  }
}

TEST(Simulator, PinholeCameraFramesToo) {
  // The paper: the method works with any depth sensor. The same simulator fills a pinhole frame.
  auto sim = make_sim(test::world_from_yaml(test::box_world_yaml()));
  auto geometry = sensor::make_geometry(sensor::PinholeIntrinsics{});
  ASSERT_TRUE(geometry.ok()) << geometry.message;
  const auto pose = pose_rpy({1.0, 1.5, 1.2}, 0, 10, 5);
  auto f = sim.simulate(geometry.value(), pose, exact());
  ASSERT_TRUE(f.ok()) << f.message;
  EXPECT_EQ(f->rows, 480);
  EXPECT_EQ(f->cols, 640);
  for (std::size_t i = 0; i < f->size(); ++i) {
    ASSERT_TRUE(f->valid[i]);
    ASSERT_LE(box_plane_distance(pose * f->xyz[i].cast<double>()), 1e-6) << "pixel " << i;
  }
  // The centre pixel looks along the camera's optical axis (sensor x): the wall x = 3.99 ahead.
  const Eigen::Vector3d axis = pose.linear() * Eigen::Vector3d::UnitX();
  const double expected = (3.99 - 1.0) / axis.x();
  EXPECT_NEAR(f->range_m[f->index(240, 320)], expected, 0.02);
}

TEST(Simulator, NoiseHasTheConfiguredSigma) {
  auto sim = make_sim(test::world_from_yaml(test::box_world_yaml()));
  SensorConfig c;  // σ = 0.015
  SimulatedPixels px;
  auto f = sim.simulate(test::nominal_geometry(1024), Eigen::Translation3d(2.0, 1.5, 1.25) * Eigen::Isometry3d::Identity(), c, 3, &px);
  ASSERT_TRUE(f.ok());
  double sum = 0.0, sum2 = 0.0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < f->size(); ++i) {
    if (!f->valid[i]) continue;
    const double e = static_cast<double>(f->range_m[i]) - px.true_range_m[i];
    sum += e;
    sum2 += e * e;
    ++n;
  }
  ASSERT_GT(n, 60000u);
  const double mean = sum / static_cast<double>(n);
  const double sigma = std::sqrt(sum2 / static_cast<double>(n) - mean * mean);
  EXPECT_NEAR(mean, 0.0, 0.0005);
  EXPECT_NEAR(sigma, 0.015, 0.0005);
}

TEST(Simulator, RaysThroughAManholeReachTheNextCompartment) {
  auto world = test::builtin_world("single-manhole");
  auto sim = make_sim(world);
  const auto geometry = test::real_geometry(1024);
  const Eigen::Isometry3d pose = world->start_pose();  // 2 m in front of the manhole, sensor x towards it
  SimulatedPixels px;
  auto f = sim.simulate(geometry, pose, exact(), 0, &px);
  ASSERT_TRUE(f.ok()) << f.message;
  const auto& m = world->openings()[0];
  int through = 0, blocked = 0;
  for (std::size_t i = 0; i < f->size(); ++i) {
    const auto& ray = geometry->rays[i];
    const Eigen::Vector3d o = pose * ray.origin;
    const Eigen::Vector3d d = pose.linear() * ray.direction;
    if (d.x() <= 0.1) continue;
    // Where the ray crosses the plate's mid-plane, relative to the opening centre.
    const Eigen::Vector3d q = o + (m.center_m.x() - o.x()) / d.x() * d - m.center_m;
    const bool inside = std::abs(q.y()) < 0.5 * m.width_m - 0.02 && std::abs(q.z()) < 0.5 * m.height_m - 0.02;
    const bool outside = std::abs(q.y()) > 0.5 * m.width_m + 0.02 || std::abs(q.z()) > 0.5 * m.height_m + 0.02;
    ASSERT_TRUE(f->valid[i]);
    const Eigen::Vector3d p = pose * f->xyz[i].cast<double>();
    if (inside) {
      ++through;
      EXPECT_EQ(world->compartment_id_at(p + 1e-4 * (o - p).normalized()), "c2") << "pixel " << i;
      EXPECT_GT(p.x(), 4.0);
    } else if (outside && std::abs(q.y()) < 1.5 && std::abs(q.z()) < 1.0) {
      ++blocked;
      EXPECT_NEAR(p.x(), 3.995, 1e-6) << "pixel " << i;  // the plate's c1 surface
    }
  }
  EXPECT_GT(through, 100);  // ~0.6 x 0.8 m at 2 m: several hundred pixels of 65536
  EXPECT_GT(blocked, 100);
}

TEST(Simulator, BlindRecessReturnsFromItsBack) {
  auto world = test::builtin_world("realistic");
  auto sim = make_sim(world);
  const auto& r = world->openings().back();
  ASSERT_TRUE(r.blind);
  // Rays from 1 m in front of the recess straight at it: the back is depth_m behind the wall surface.
  const Eigen::Vector3d sensor = r.rim_center_seen_from("c1") + 1.0 * r.normal;
  std::vector<Eigen::Vector3d> dirs;
  for (double dw : {-0.2, 0.0, 0.2})
    for (double dh : {-0.3, 0.0, 0.3}) dirs.push_back((-r.normal + dw * r.width_axis + dh * r.height_axis).normalized());
  const auto geometry = test::rays_geometry(dirs);
  auto f = sim.simulate(geometry, Eigen::Translation3d(sensor) * Eigen::Isometry3d::Identity(), exact());
  ASSERT_TRUE(f.ok()) << f.message;
  for (std::size_t i = 0; i < dirs.size(); ++i) {
    ASSERT_TRUE(f->valid[i]);
    const double cos_angle = dirs[i].dot(-r.normal);
    EXPECT_NEAR(f->range_m[i], (1.0 + r.depth_m) / cos_angle, 1e-5) << "ray " << i;
  }
}

TEST(Simulator, RealCalibrationHitsAreConsistent) {
  const auto geometry = test::real_geometry(1024);
  ASSERT_EQ(geometry->rows, 64);
  for (const auto& name : {"straight", "realistic"}) {
    auto world = test::builtin_world(name);
    auto sim = make_sim(world);
    const auto pose = pose_rpy(world->scenario().start_m, 3, -5, 20);
    SimulatedPixels px;
    auto f = sim.simulate(geometry, pose, exact(), 0, &px);
    ASSERT_TRUE(f.ok()) << f.message;
    ASSERT_TRUE(sensor::check_frame(f.value()).ok()) << sensor::check_frame(f.value()).message;
    std::size_t valid = 0;
    for (std::size_t i = 0; i < f->size(); ++i) {
      if (!f->valid[i]) continue;
      ++valid;
      const auto& ray = geometry->rays[i];
      // The return is where the ray meets the surface it names, and the segment before it is free:
      // the point just before the hit lies in a compartment's free space (or an opening's depth).
      const Eigen::Vector3d o = pose * ray.origin;
      const Eigen::Vector3d d = pose.linear() * ray.direction;
      const Eigen::Vector3d p = o + px.true_range_m[i] * d;
      EXPECT_NEAR((pose * f->xyz[i].cast<double>() - p).norm(), 0.0, 1e-5);  // float storage
      const Eigen::Vector3d before = p - 1e-3 * d;
      const auto& surf = world->mesh().surfaces[px.surface[i]];
      if (surf.kind == SurfaceKind::wall) {
        EXPECT_EQ(world->compartment_id_at(before), surf.owner) << name << " pixel " << i;
      }
      EXPECT_FALSE(world->inside_obstacle(before)) << name << " pixel " << i;
    }
    EXPECT_EQ(valid, f->size()) << name;  // closed tanks: every ray ends on something
  }
}

// REQ: SIM-002
TEST(Simulator, BackendsGiveTheSameFrame) {
  if (!backend_available(Backend::embree)) GTEST_SKIP() << "this build has no Embree";
  auto world = test::builtin_world("realistic");
  const auto geometry = test::real_geometry(1024);
  auto a = make_sim(world, Backend::cgal).simulate(geometry, world->start_pose(), SensorConfig{});
  auto b = make_sim(world, Backend::embree).simulate(geometry, world->start_pose(), SensorConfig{});
  ASSERT_TRUE(a.ok() && b.ok());
  std::size_t differ = 0;
  for (std::size_t i = 0; i < a->size(); ++i) {
    ASSERT_EQ(a->valid[i], b->valid[i]) << i;
    if (a->range_m[i] != b->range_m[i]) {
      ++differ;
      EXPECT_NEAR(a->range_m[i], b->range_m[i], 1e-5) << i;
    }
  }
  EXPECT_LE(differ, a->size() / 1000);
}

// REQ: SIM-003 CMP-004
TEST(Simulator, ThreadCountDoesNotChangeTheFrame) {
  auto world = test::builtin_world("realistic");
  const auto geometry = test::real_geometry(512);
  SensorConfig c;
  c.dropout_probability = 0.1;
  c.seed = 42;
  const auto reference = make_sim(world, Backend::automatic, 1).simulate(geometry, world->start_pose(), c, 5);
  ASSERT_TRUE(reference.ok());
  for (int threads : {2, 3, 7, 64}) {
    auto f = make_sim(world, Backend::automatic, threads).simulate(geometry, world->start_pose(), c, 5);
    ASSERT_TRUE(f.ok());
    EXPECT_EQ(0, std::memcmp(f->range_m.data(), reference->range_m.data(), f->range_m.size() * sizeof(float)))
        << threads << " threads";
    EXPECT_EQ(f->valid, reference->valid);
  }
}

// REQ: SIM-003
TEST(Simulator, SeedAndFrameIndexDriveTheNoise) {
  auto world = test::builtin_world("straight");
  auto sim = make_sim(world);
  const auto geometry = test::nominal_geometry(512);
  SensorConfig c;
  const auto a = sim.simulate(geometry, world->start_pose(), c, 0);
  const auto a2 = sim.simulate(geometry, world->start_pose(), c, 0);
  const auto b = sim.simulate(geometry, world->start_pose(), c, 1);
  c.seed = 2;
  const auto s2 = sim.simulate(geometry, world->start_pose(), c, 0);
  ASSERT_TRUE(a.ok() && a2.ok() && b.ok() && s2.ok());
  EXPECT_EQ(a->range_m, a2->range_m);
  EXPECT_NE(a->range_m, b->range_m);
  EXPECT_NE(a->range_m, s2->range_m);
  EXPECT_EQ(b->timestamp_ns, 100'000'000);
}

TEST(Simulator, RangeLimitsAndDropouts) {
  auto world = test::builtin_world("straight");
  auto sim = make_sim(world);
  const auto geometry = test::nominal_geometry(1024);
  SensorConfig c = exact();
  c.max_range_m = 2.0;
  SimulatedPixels px;
  auto f = sim.simulate(geometry, world->start_pose(), c, 0, &px);
  ASSERT_TRUE(f.ok());
  std::size_t valid = 0, near = 0;
  for (std::size_t i = 0; i < f->size(); ++i) {
    if (f->valid[i]) {
      ++valid;
      EXPECT_LE(f->range_m[i], 2.0f);
    }
    near += px.true_range_m[i] <= 2.0;
  }
  EXPECT_EQ(valid, near);
  EXPECT_GT(valid, 1000u);
  EXPECT_LT(valid, f->size());

  c = SensorConfig{};
  c.min_range_m = 1.5;
  f = sim.simulate(geometry, world->start_pose(), c);
  ASSERT_TRUE(f.ok());
  for (std::size_t i = 0; i < f->size(); ++i) {
    if (f->valid[i]) {
      EXPECT_GE(f->range_m[i], 1.5f - 0.1f);  // true range ≥ 1.5, plus noise
    }
  }

  c = SensorConfig{};
  c.dropout_probability = 0.3;
  f = sim.simulate(geometry, world->start_pose(), c);
  ASSERT_TRUE(f.ok());
  std::size_t kept = 0;
  for (auto v : f->valid) kept += v;
  EXPECT_NEAR(static_cast<double>(kept) / static_cast<double>(f->size()), 0.7, 0.01);
}

TEST(Simulator, Errors) {
  auto world = test::builtin_world("straight");
  auto sim = make_sim(world);
  const auto geometry = test::nominal_geometry(512);
  SensorConfig c;
  c.range_noise_sigma_m = -1.0;
  auto r = sim.simulate(geometry, world->start_pose(), c);
  EXPECT_EQ(r.status, Status::invalid_argument);
  EXPECT_NE(r.message.find("range_noise_sigma_m"), std::string::npos) << r.message;
  SensorConfig inverted;
  inverted.min_range_m = 5.0;
  inverted.max_range_m = 4.0;
  EXPECT_NE(inverted.validate().find("max_range_m"), std::string::npos);
  SensorConfig dropout;
  dropout.dropout_probability = 1.5;
  EXPECT_NE(dropout.validate().find("dropout_probability"), std::string::npos);
  EXPECT_EQ(sim.simulate(nullptr, world->start_pose(), SensorConfig{}).status, Status::invalid_argument);
  Eigen::Isometry3d sheared = Eigen::Isometry3d::Identity();
  sheared.linear()(0, 1) = 0.5;
  EXPECT_EQ(sim.simulate(geometry, sheared, SensorConfig{}).status, Status::invalid_argument);
  EXPECT_EQ(Simulator::create(nullptr).status, Status::invalid_argument);
  EXPECT_EQ(Simulator::create(world, {}, SimulatorConfig{Backend::automatic, -1}).status, Status::invalid_argument);
}

TEST(Simulator, PixelRandomIsDeterministicAndSpread) {
  EXPECT_EQ(pixel_random(1, 2, 3).normal, pixel_random(1, 2, 3).normal);
  EXPECT_NE(pixel_random(1, 2, 3).normal, pixel_random(1, 2, 4).normal);
  EXPECT_NE(pixel_random(1, 2, 3).normal, pixel_random(2, 2, 3).normal);
  EXPECT_NE(pixel_random(1, 2, 3).normal, pixel_random(1, 3, 3).normal);
  double below = 0.0;
  for (std::uint64_t i = 0; i < 100000; ++i) below += pixel_random(9, 0, i).uniform < 0.25;
  EXPECT_NEAR(below / 100000.0, 0.25, 0.005);
}

}  // namespace
}  // namespace manhole::sim

namespace manhole::sim {
namespace {

// A worker thread that cannot be started (std::thread throws std::system_error; here its stack finds no
// address space under RLIMIT_AS) must not terminate the process: the simulator computes those rows on the
// calling thread and returns the same frame. Run in a fresh process ("threadsafe" death test: re-executed,
// so no thread stacks cached by earlier tests let std::thread succeed under the limit). The child exits
// with 0 when the frame with 8 worker threads, none of which can be started, equals the one-thread
// frame; 10-15 name the step that went wrong (13: the limit did not stop a thread, so nothing is shown).
[[noreturn]] void simulate_without_thread_starts() {
  auto world = test::builtin_world("straight");
  const auto geometry = test::nominal_geometry(512);
  SensorConfig c;
  c.dropout_probability = 0.1;
  const auto reference = make_sim(world, Backend::automatic, 1).simulate(geometry, world->start_pose(), c, 3);
  Simulator many = make_sim(world, Backend::automatic, 8);
  if (!reference.ok()) std::_Exit(10);
  // Address space for small allocations, not for another 8 MiB thread stack.
  if (!sim_testing::cap_address_space(std::size_t{4} << 20)) std::_Exit(12);
  bool start_fails = false;
  try {
    std::thread probe([] {});
    probe.join();
  } catch (const std::system_error&) {
    start_fails = true;
  }
  if (!start_fails) std::_Exit(13);  // the limit did not stop a thread: the test proves nothing
  const auto f = many.simulate(geometry, world->start_pose(), c, 3);
  if (!f.ok()) std::_Exit(14);
  const bool same = f->range_m.size() == reference->range_m.size() &&
                    std::memcmp(f->range_m.data(), reference->range_m.data(), f->range_m.size() * sizeof(float)) == 0 &&
                    f->valid == reference->valid;
  std::_Exit(same ? 0 : 15);
}

// REQ: SIM-004
TEST(SimulatorDeathTest, FailedThreadStartFallsBackToTheCallingThread) {
  if (sim_testing::under_emulation()) {
    GTEST_SKIP() << "under emulation (qemu-user): RLIMIT_AS caps the emulator's reservation of the guest "
                    "address space, not the thread stacks; run natively (on the board)";
  }
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(simulate_without_thread_starts(), ::testing::ExitedWithCode(0), "");
}

}  // namespace
}  // namespace manhole::sim
