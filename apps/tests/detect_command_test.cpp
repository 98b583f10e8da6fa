// SPDX-License-Identifier: GPL-3.0-or-later
#include "detect_command.hpp"
#include "simulate_command.hpp"

#include <manhole/detection/config_members.hpp>
#include <manhole/detection/config_yaml.hpp>
#include <manhole/io/detector_frame.hpp>
#include <manhole/io/range_png.hpp>
#include <manhole/sensor/ouster.hpp>
#include <manhole/sim_testing/sim_frames.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <string>

namespace {

namespace apps = manhole::apps;
namespace sensor = manhole::sensor;

std::shared_ptr<const sensor::SensorGeometry> nominal(int columns) { return manhole::sim_testing::nominal_geometry(columns); }

/// A cloud as io::load_pcd gives it: a 3 m sphere seen by `g`, a few pixels without a return.
manhole::io::PcdCloud sphere_cloud(const std::shared_ptr<const sensor::SensorGeometry>& g) {
  std::vector<float> ranges(static_cast<std::size_t>(g->rows) * static_cast<std::size_t>(g->cols), 3.0f);
  ranges[5] = 0.0f;
  ranges[77] = std::numeric_limits<float>::quiet_NaN();
  auto f = sensor::frame_from_ranges(g, ranges);
  EXPECT_TRUE(f.ok()) << f.message;
  manhole::io::PcdCloud cloud;
  cloud.frame = f.value();
  cloud.frame.geometry = nullptr;  // a PCD has none
  return cloud;
}

}  // namespace

TEST(DetectCommand, NearestRankPercentileAndMedian) {
  std::vector<double> hundred;
  for (int i = 100; i >= 1; --i) hundred.push_back(i);
  EXPECT_EQ(apps::nearest_rank_percentile(hundred, 99.0), 99.0);
  EXPECT_EQ(apps::nearest_rank_percentile(hundred, 50.0), 50.0);
  EXPECT_EQ(apps::nearest_rank_percentile(hundred, 100.0), 100.0);
  EXPECT_EQ(apps::nearest_rank_percentile({3.0, 1.0, 2.0, 5.0, 4.0}, 99.0), 5.0);  // ceil(4.95) = 5th
  EXPECT_EQ(apps::nearest_rank_percentile({7.0}, 99.0), 7.0);
  EXPECT_EQ(apps::nearest_rank_percentile({}, 99.0), 0.0);

  const auto odd = apps::summarize_latency({4.0, 1.0, 3.0});
  EXPECT_EQ(odd.min_ms, 1.0);
  EXPECT_EQ(odd.median_ms, 3.0);
  EXPECT_EQ(odd.p99_ms, 4.0);
  EXPECT_EQ(odd.max_ms, 4.0);
  EXPECT_EQ(apps::summarize_latency({4.0, 1.0, 3.0, 2.0}).median_ms, 2.5);
}

TEST(DetectCommand, ConfigJsonHasExactlyTheYamlKeys) {
  const manhole::detection::DetectorConfig config;
  std::set<std::string> yaml_keys;
  std::istringstream yaml(manhole::detection::to_yaml(config));
  for (std::string line; std::getline(yaml, line);) {
    if (line.empty() || line[0] == ' ' || line[0] == '-') continue;
    yaml_keys.insert(line.substr(0, line.find(':')));
  }
  std::set<std::string> json_keys;
  const auto json = apps::config_to_json(config);
  for (const auto& [key, value] : json.items()) json_keys.insert(key);
  json_keys.erase("occlusion_mask_pixels");  // the mask is not a YAML key
  EXPECT_EQ(json_keys, yaml_keys);
  EXPECT_EQ(json["sizes"][0][1].get<double>(), config.sizes[0].height_m);
}

TEST(DetectCommand, ConfigJsonHasEveryMemberOfTheTable) {
  const manhole::detection::DetectorConfig config;
  const auto json = apps::config_to_json(config);
  for (const auto& m : manhole::detection::kConfigMembers) {
    EXPECT_TRUE(json.contains(std::string(m.name))) << m.name;
  }
  EXPECT_EQ(json.size(), manhole::detection::kConfigMembers.size() + 1);  // + occlusion_mask_pixels
  EXPECT_EQ(json["seed"].get<std::uint64_t>(), config.seed);
  EXPECT_EQ(json["wrap"].get<std::string>(), "automatic");
  EXPECT_EQ(json["min_open_pixels"].get<int>(), config.min_open_pixels);
}

// REQ: APP-005
TEST(DetectCommand, JsonWritesNullForNonFiniteNumbersAndLatencyStatistics) {
  const auto g = nominal(512);
  auto frame = manhole::io::frame_for_detection(sphere_cloud(g), nullptr);
  ASSERT_TRUE(frame.ok()) << frame.message;
  manhole::detection::DetectionResult result;
  manhole::detection::Candidate c;
  c.reason = manhole::detection::Reason::not_planar;
  c.plane_rms_m = std::numeric_limits<double>::quiet_NaN();
  c.size_m = {std::numeric_limits<double>::infinity(), 0.5};
  result.candidates.push_back(c);
  manhole::detection::StageTimings t;
  t.total_ms = 1.0;

  const auto one = apps::detection_json(frame.value(), result, {}, {0.5}, {t});
  EXPECT_TRUE(one["candidates"][0]["plane_rms_m"].is_null());
  EXPECT_TRUE(one["candidates"][0]["size_m"][0].is_null());
  EXPECT_EQ(one["candidates"][0]["reason"], "not_planar");
  EXPECT_EQ(one["latency_ms"].get<double>(), 0.5);
  EXPECT_EQ(one["stages_ms"]["total"].get<double>(), 1.0);
  EXPECT_EQ(one["frame"]["rows"].get<int>(), 64);
  EXPECT_EQ(one["frame"]["pose"]["orientation"][0].get<double>(), 1.0);
  EXPECT_TRUE(nlohmann::json::accept(one.dump()));

  auto t2 = t;
  t2.total_ms = 3.0;
  const auto three = apps::detection_json(frame.value(), result, {}, {0.5, 0.2, 0.9}, {t, t2, t2});
  EXPECT_EQ(three["latency_ms"]["median"].get<double>(), 0.5);
  EXPECT_EQ(three["latency_ms"]["p99"].get<double>(), 0.9);
  EXPECT_EQ(three["stages_ms"]["total"].get<double>(), 3.0);
  EXPECT_EQ(three["runs"].get<int>(), 3);
}

TEST(DetectCommand, OptionErrors) {
  apps::DetectOptions o;
  o.json_path = "/nonexistent/out.json";
  auto no_cloud = apps::run_detect(o);
  EXPECT_FALSE(no_cloud.ok);
  EXPECT_EQ(no_cloud.exit_code, 1);
  EXPECT_NE(no_cloud.message.find("--cloud"), std::string::npos);

  o.cloud_path = "/nonexistent/frame.pcd";
  o.repeat = 0;
  auto zero = apps::run_detect(o);
  EXPECT_EQ(zero.exit_code, 1);
  EXPECT_NE(zero.message.find("--repeat"), std::string::npos) << zero.message;

  o.repeat = 1;
  auto missing = apps::run_detect(o);
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.message.find("/nonexistent/frame.pcd"), std::string::npos) << missing.message;

  apps::DetectOptions print;
  print.print_config = true;
  auto yaml = apps::run_detect(print);
  ASSERT_TRUE(yaml.ok) << yaml.message;
  EXPECT_EQ(yaml.output, manhole::detection::to_yaml({}));
}

// REQ: DET-013
TEST(DetectCommand, MaskOverTheManholeHidesIt) {
  const std::string dir = ::testing::TempDir();
  apps::SimulateOptions sim;
  sim.scenario = "builtin:single-manhole";  // the manhole 2 m ahead, at columns ~488-537, rows ~24-40
  sim.out_path = dir + "/detect_mask_frame.pcd";
  const auto simulated = apps::run_simulate(sim);
  ASSERT_TRUE(simulated.ok) << simulated.message;

  auto mask_png = [&](const std::string& name, int row0, int row1, int col0, int col1) {
    manhole::io::RangeImage mask;
    mask.rows = 64;
    mask.cols = 1024;
    mask.range_m.assign(64 * 1024, 0.0f);
    for (int r = row0; r <= row1; ++r)
      for (int c = col0; c <= col1; ++c) mask.range_m[static_cast<std::size_t>(r * 1024 + c)] = 1.0f;
    const auto png = manhole::io::encode_range_png(mask);
    EXPECT_TRUE(png.ok()) << png.message;
    const std::string path = dir + "/" + name;
    std::ofstream(path, std::ios::binary) << png.value();
    return path;
  };

  apps::DetectOptions o;
  o.cloud_path = sim.out_path;
  o.json_path = dir + "/detect_mask.json";
  for (const auto& [mask, expected] : {std::pair{mask_png("mask_top.png", 0, 5, 0, 1023), 1},
                                       std::pair{mask_png("mask_manhole.png", 16, 48, 460, 570), 0}}) {
    o.mask_path = mask;
    const auto out = apps::run_detect(o);
    ASSERT_TRUE(out.ok) << out.message;
    std::ifstream in(o.json_path);
    const auto doc = nlohmann::json::parse(in);
    EXPECT_EQ(doc["detections"].size(), static_cast<std::size_t>(expected)) << mask << ": " << out.output;
    EXPECT_GT(doc["config"]["occlusion_mask_pixels"].get<int>(), 0);
    EXPECT_LT(doc["frame"]["valid_pixels"].get<int>(), doc["frame"]["returns"].get<int>());
  }
}
