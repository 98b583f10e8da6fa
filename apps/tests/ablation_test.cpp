// SPDX-License-Identifier: GPL-3.0-or-later
// The ablation studies on tiny grids: the CSV's shape, a frontal close cell detects, an edge-on cell does
// not, and the job count does not change a byte of the output.
#include "ablation.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

using namespace manhole::apps;

namespace {

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream os;
  os << f.rdbuf();
  return os.str();
}

std::string out_dir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("manhole_ablation_test_" + name);
  std::filesystem::remove_all(d);
  return d.string();
}

AblationSetup setup(int jobs) {
  AblationSetup s;
  s.frames = 3;
  s.jobs = jobs;
  s.progress = false;
  return s;  // the real calibration when ../shared is there (MANHOLE_SHARED_DIR under ctest)
}

}  // namespace

TEST(ViewingAngleStudy, OneRowPerCellFrontalDetectsEdgeOnDoesNot) {
  ViewingAngleOptions o;
  o.azimuth_min_deg = 0;
  o.azimuth_max_deg = 90;
  o.azimuth_step_deg = 90;  // 0 and 90
  o.elevation_min_deg = 0;
  o.elevation_max_deg = 0;
  o.distance_min_m = 1.0;
  o.distance_max_m = 1.5;
  o.distance_step_m = 0.5;  // 1.0 and 1.5
  std::vector<ViewingCell> cells;
  const auto dir = out_dir("cells");
  const auto r = run_viewing_angle_study(setup(2), o, dir, &cells);
  ASSERT_TRUE(r.ok) << r.message;
  ASSERT_EQ(cells.size(), 4u);
  const auto csv = slurp(dir + "/viewing_angle.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 5);  // header + one row per cell
  EXPECT_EQ(csv.rfind("azimuth_deg,elevation_deg,distance_m,frames,detected,rate,mean_position_error_m,mean_normal_error_deg", 0), 0u);
  for (const auto& c : cells) {
    ASSERT_EQ(c.frames, 3) << c.azimuth_deg << " " << c.distance_m;
    if (c.azimuth_deg == 0.0) {
      EXPECT_EQ(c.detected, 3) << "frontal at " << c.distance_m << " m";
    }
    if (c.azimuth_deg == 90.0) {
      EXPECT_EQ(c.detected, 0) << "edge-on at " << c.distance_m << " m";
    }
  }
  EXPECT_TRUE(std::filesystem::file_size(dir + "/viewing_angle_heatmap.png") > 1000);
  EXPECT_NE(slurp(dir + "/summary.json").find("rate_within_30deg_and_3m"), std::string::npos);
}

// REQ: APP-003 CMP-004
TEST(ViewingAngleStudy, JobCountDoesNotChangeTheCsv) {
  ViewingAngleOptions o;
  o.azimuth_min_deg = -60;
  o.azimuth_max_deg = 0;
  o.azimuth_step_deg = 30;
  o.elevation_min_deg = 0;
  o.elevation_max_deg = 30;
  o.elevation_step_deg = 30;
  o.distance_min_m = 1.0;
  o.distance_max_m = 3.0;
  o.distance_step_m = 2.0;
  const auto a = out_dir("jobs1"), b = out_dir("jobs3");
  ASSERT_TRUE(run_viewing_angle_study(setup(1), o, a).ok);
  ASSERT_TRUE(run_viewing_angle_study(setup(3), o, b).ok);
  EXPECT_EQ(slurp(a + "/viewing_angle.csv"), slurp(b + "/viewing_angle.csv"));
  EXPECT_EQ(slurp(a + "/summary.json"), slurp(b + "/summary.json"));
}

TEST(ViewingAngleStudy, BadGridsAreErrors) {
  ViewingAngleOptions o;
  o.azimuth_step_deg = 0;
  EXPECT_FALSE(run_viewing_angle_study(setup(1), o, out_dir("bad")).ok);
  o = {};
  o.azimuth_min_deg = -120;
  const auto r = run_viewing_angle_study(setup(1), o, out_dir("bad"));
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("azimuth"), std::string::npos);
  AblationSetup s = setup(1);
  s.manhole_id = "m9";
  const auto m = run_viewing_angle_study(s, ViewingAngleOptions{}, out_dir("bad"));
  EXPECT_FALSE(m.ok);
  EXPECT_NE(m.message.find("m9"), std::string::npos);
}

TEST(OcclusionStudy, CageCostsYawSectorsAndOutputsAreWritten) {
  OcclusionOptions o;
  o.distance_min_m = 1.0;
  o.distance_max_m = 2.0;
  o.distance_step_m = 1.0;
  o.lateral_max_m = 0.0;
  o.lateral_step_m = 1.0;
  o.yaw_step_deg = 45.0;
  std::vector<OcclusionPose> poses;
  const auto dir = out_dir("occlusion");
  AblationSetup s = setup(2);
  s.frames = 2;
  const auto r = run_occlusion_study(s, o, dir, &poses);
  ASSERT_TRUE(r.ok) << r.message;
  ASSERT_EQ(poses.size(), 2u * 1u * 8u);
  int detected = 0;
  for (const auto& p : poses) detected += p.detected;
  EXPECT_GT(detected, 0);
  const auto csv = slurp(dir + "/occlusion.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 17);
  EXPECT_TRUE(std::filesystem::file_size(dir + "/occlusion_topdown.png") > 1000);
  const auto summary = slurp(dir + "/summary.json");
  EXPECT_NE(summary.find("recommended_alignment_distance_m"), std::string::npos);
  EXPECT_NE(summary.find("yaw_sectors_lost"), std::string::npos);
}

// A picture that cannot be written is an error (exit 2, naming the file), not a file listed as written.
// The path is taken by a directory, so the CSV beside it is written and only cv::imwrite fails.
TEST(ViewingAngleStudy, UnwritableHeatmapIsAnError) {
  ViewingAngleOptions o;
  o.azimuth_min_deg = o.azimuth_max_deg = 0;
  o.elevation_min_deg = o.elevation_max_deg = 0;
  o.distance_min_m = o.distance_max_m = 1.5;
  const auto dir = out_dir("unwritable_heatmap");
  const std::string png = dir + "/viewing_angle_heatmap.png";
  std::filesystem::create_directories(png);
  AblationSetup s = setup(1);
  s.frames = 1;
  const auto r = run_viewing_angle_study(s, o, dir);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.message.find(png), std::string::npos) << r.message;
  EXPECT_EQ(std::find(r.files.begin(), r.files.end(), png), r.files.end());
}

TEST(OcclusionStudy, UnwritableTopDownPictureIsAnError) {
  OcclusionOptions o;
  o.distance_min_m = o.distance_max_m = 1.5;
  o.lateral_max_m = 0.0;
  o.yaw_step_deg = 180.0;
  const auto dir = out_dir("unwritable_topdown");
  const std::string png = dir + "/occlusion_topdown.png";
  std::filesystem::create_directories(png);
  AblationSetup s = setup(1);
  s.frames = 1;
  const auto r = run_occlusion_study(s, o, dir);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.message.find(png), std::string::npos) << r.message;
  EXPECT_EQ(std::find(r.files.begin(), r.files.end(), png), r.files.end());
}

TEST(OcclusionStudy, UnwritableRangeImageIsAnError) {
  OcclusionOptions o;
  o.distance_min_m = o.distance_max_m = 1.5;
  o.lateral_max_m = 0.0;
  o.yaw_step_deg = 180.0;
  const auto dir = out_dir("unwritable_range");
  const std::string png = dir + "/occlusion_range_yaw0.png";
  std::filesystem::create_directories(png);
  AblationSetup s = setup(1);
  s.frames = 1;
  const auto r = run_occlusion_study(s, o, dir);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.message.find(png), std::string::npos) << r.message;
}

// The occlusion study's yaw grid is 0, step, ..., 360 - step; yaw y's sector is y ± step / 2.
std::vector<YawSector> sectors_of(std::initializer_list<double> yaws, double step) {
  std::vector<YawSector> v;
  for (double y : yaws) v.push_back({y - 0.5 * step, y + 0.5 * step, step});
  return v;
}

TEST(OcclusionStudy, LostYawSectorsMergeAcrossZero) {
  // Yaws 350, 0 and 10 lost (10° grid): one sector from 345 through 0 to 15, not [-5, 15] and [345, 355].
  const auto m = merge_yaw_sectors(sectors_of({0.0, 10.0, 350.0}, 10.0));
  ASSERT_EQ(m.size(), 1u);
  EXPECT_DOUBLE_EQ(m[0].from_deg, 345.0);
  EXPECT_DOUBLE_EQ(m[0].to_deg, 15.0);
  EXPECT_DOUBLE_EQ(m[0].width_deg, 30.0);
  // The sector spanning 350° - 10° on a 20° grid (yaw 0 alone) is written 350 -> 10, not -10 -> 10.
  const auto z = merge_yaw_sectors(sectors_of({0.0}, 20.0));
  ASSERT_EQ(z.size(), 1u);
  EXPECT_DOUBLE_EQ(z[0].from_deg, 350.0);
  EXPECT_DOUBLE_EQ(z[0].to_deg, 10.0);
  EXPECT_DOUBLE_EQ(z[0].width_deg, 20.0);
  // Two separate sectors stay two, sorted; the wrapping one joins with its neighbour at 340.
  const auto two = merge_yaw_sectors(sectors_of({0.0, 90.0, 100.0, 340.0}, 20.0));
  ASSERT_EQ(two.size(), 2u);
  EXPECT_DOUBLE_EQ(two[0].from_deg, 80.0);
  EXPECT_DOUBLE_EQ(two[0].to_deg, 110.0);
  EXPECT_DOUBLE_EQ(two[1].from_deg, 330.0);
  EXPECT_DOUBLE_EQ(two[1].to_deg, 10.0);
  EXPECT_DOUBLE_EQ(two[1].width_deg, 40.0);
  // Every yaw lost: the whole turn, once.
  const auto all = merge_yaw_sectors(sectors_of({0.0, 90.0, 180.0, 270.0}, 90.0));
  ASSERT_EQ(all.size(), 1u);
  EXPECT_DOUBLE_EQ(all[0].width_deg, 360.0);
  EXPECT_DOUBLE_EQ(all[0].from_deg, 0.0);
  EXPECT_DOUBLE_EQ(all[0].to_deg, 360.0);
  EXPECT_TRUE(merge_yaw_sectors({}).empty());
}
