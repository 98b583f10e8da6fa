// SPDX-License-Identifier: GPL-3.0-or-later
// The robot's own occlusion: a mask PNG blanks pixels, a frame model returns the occluder's range.
#include <manhole/sim/occlusion.hpp>
#include <manhole/sim/simulator.hpp>

#include "test_util.hpp"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <filesystem>

namespace manhole::sim {
namespace {

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("manhole_sim_" + name)).string();
}

TEST(Occlusion, MaskPngBlanksItsPixels) {
  const auto geometry = test::nominal_geometry(512);
  cv::Mat png(geometry->rows, geometry->cols, CV_8UC1, cv::Scalar(0));
  png(cv::Rect(100, 10, 50, 20)).setTo(255);  // 50 columns x 20 rows occluded
  const std::string path = temp_path("mask.png");
  ASSERT_TRUE(cv::imwrite(path, png));
  auto mask = io::load_occlusion_mask(path, geometry->rows, geometry->cols);  // the reader is io's
  ASSERT_TRUE(mask.ok()) << mask.message;
  std::size_t occluded = 0;
  for (auto m : mask->occluded) occluded += m;
  EXPECT_EQ(occluded, 1000u);

  auto world = test::builtin_world("straight");
  auto sim = Simulator::create(world, RobotOcclusion{mask.value(), {}});
  ASSERT_TRUE(sim.ok()) << sim.message;
  auto f = sim->simulate(geometry, world->start_pose(), SensorConfig{});
  ASSERT_TRUE(f.ok()) << f.message;
  for (int r = 0; r < f->rows; ++r)
    for (int c = 0; c < f->cols; ++c) {
      const bool inside = r >= 10 && r < 30 && c >= 100 && c < 150;
      EXPECT_EQ(f->valid[f->index(r, c)], inside ? 0 : 1) << r << ", " << c;
    }
  // The same mask on a frame of another size is refused at simulate time.
  auto g1024 = test::nominal_geometry(1024);
  EXPECT_EQ(sim->simulate(g1024, world->start_pose(), SensorConfig{}).status, Status::size_mismatch);
  std::filesystem::remove(path);
}

// The mask reader's own tests (layouts, depths, errors) are io/tests/occlusion_mask_test.cpp.

TEST(Occlusion, CageStrutsReturnTheirRange) {
  auto world = test::builtin_world("single-manhole");
  const FrameModel cage = cage_frame_model(4, 0.25, 0.01, 0.3, 45.0);
  ASSERT_EQ(cage.validate(), "");
  auto sim = Simulator::create(world, RobotOcclusion{{}, cage});
  ASSERT_TRUE(sim.ok()) << sim.message;
  SensorConfig c;
  c.range_noise_sigma_m = 0.0;
  c.min_range_m = 0.1;
  const auto geometry = test::nominal_geometry(1024);
  SimulatedPixels px;
  auto f = sim->simulate(geometry, world->start_pose(), c, 0, &px);
  ASSERT_TRUE(f.ok()) << f.message;
  const auto world_surfaces = world->mesh().surfaces.size();
  std::size_t strut_pixels = 0;
  for (std::size_t i = 0; i < f->size(); ++i) {
    if (px.surface[i] < world_surfaces) continue;
    ++strut_pixels;
    ASSERT_TRUE(f->valid[i]);
    EXPECT_GT(f->range_m[i], 0.235f);  // the strut's near side: 0.25 − 0.01, a polygon slightly inside
    EXPECT_LT(f->range_m[i], 0.35f);  // up to 0.25 / cos 45° at the top and bottom beams
  }
  // 4 struts of 2 cm at 0.25 m cover 4 x ~4.6° of azimuth, i.e. ~13 columns each, over the rows that see them.
  EXPECT_GT(strut_pixels, 4u * 8u * 20u);
  // With the default minimum range (0.3 m) the struts' near parts are blind spots, not returns.
  auto g = sim->simulate(geometry, world->start_pose(), SensorConfig{}, 0, &px);
  ASSERT_TRUE(g.ok());
  for (std::size_t i = 0; i < g->size(); ++i) {
    if (px.surface[i] >= world_surfaces) {
      EXPECT_EQ(g->valid[i], px.true_range_m[i] < 0.3 ? 0 : 1);
    }
  }
}

TEST(Occlusion, FrameModelValidation) {
  FrameModel m;
  m.cylinders.push_back(OccluderCylinder{"bad", Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 0.01});
  EXPECT_NE(m.validate().find("cylinders[0] (bad)"), std::string::npos);
  FrameModel b;
  b.boxes.push_back(OccluderBox{"flat", Eigen::Isometry3d::Identity(), Eigen::Vector3d(0.1, 0.0, 0.1)});
  EXPECT_NE(b.validate().find("boxes[0] (flat)"), std::string::npos);
  auto world = test::builtin_world("straight");
  EXPECT_EQ(Simulator::create(world, RobotOcclusion{{}, m}).status, Status::invalid_argument);
  FrameModel ok;
  ok.boxes.push_back(OccluderBox{"battery", Eigen::Isometry3d(Eigen::Translation3d(0, 0, -0.15)), Eigen::Vector3d(0.2, 0.1, 0.05)});
  EXPECT_EQ(ok.validate(), "");
  EXPECT_EQ(ok.triangulate().triangles.size(), 12u);
  EXPECT_NEAR(ok.triangulate().area(), 2 * (0.2 * 0.1 + 0.1 * 0.05 + 0.05 * 0.2), 1e-12);
}

}  // namespace
}  // namespace manhole::sim
