// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/detection/config_members.hpp>
#include <manhole/detection/config_yaml.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <set>
#include <string>

using namespace manhole::detection;

TEST(DetectorConfig, DefaultsValidate) { EXPECT_EQ(DetectorConfig{}.validate(), ""); }

TEST(DetectorConfig, ValidateNamesTheMember) {
  DetectorConfig c;
  c.plane_distance_m = -1;
  EXPECT_NE(c.validate().find("plane_distance_m"), std::string::npos);
  c = {};
  c.sizes.clear();
  EXPECT_NE(c.validate().find("sizes"), std::string::npos);
  c = {};
  c.sizes[2].height_m = std::nan("");
  EXPECT_NE(c.validate().find("sizes[2]"), std::string::npos);
  c = {};
  c.canny_high = c.canny_low / 2;
  EXPECT_NE(c.validate().find("canny_high"), std::string::npos);
  c = {};
  c.min_open_fraction = 1.5;
  EXPECT_NE(c.validate().find("min_open_fraction"), std::string::npos);
  EXPECT_FALSE(Detector::create(c));
  EXPECT_EQ(Detector::create(c).status, Status::invalid_config);
}

TEST(DetectorConfigYaml, EmptyTextGivesTheDefaults) {
  auto c = parse_detector_config("");
  ASSERT_TRUE(c) << c.message;
  EXPECT_EQ(to_yaml(c.value()), to_yaml(DetectorConfig{}));
}

TEST(DetectorConfigYaml, RoundTripsEveryKey) {
  DetectorConfig c;
  c.canny_low = 12.5;
  c.canny_high = 40;
  c.wrap = WrapMode::no_wrap;
  c.sizes = {{0.55, 0.75}, {0.6, 1.0}};
  c.refine_edges = false;
  c.seed = 99;
  c.min_depth_behind_m = 0.25;
  const auto text = to_yaml(c);
  auto back = parse_detector_config(text);
  ASSERT_TRUE(back) << back.message;
  EXPECT_EQ(to_yaml(back.value()), text);
  EXPECT_EQ(back.value().wrap, WrapMode::no_wrap);
  ASSERT_EQ(back.value().sizes.size(), 2u);
  EXPECT_DOUBLE_EQ(back.value().sizes[1].height_m, 1.0);
}

// REQ: DET-012
TEST(DetectorConfigYaml, EveryUint64SeedRoundTripsExactly) {
  // Beyond 2^53 a double cannot hold every integer: the seed is read as an integer, not through double.
  for (const std::uint64_t seed : {std::uint64_t{0}, (std::uint64_t{1} << 53) + 1, std::uint64_t{18446744073709551615u},
                                   std::uint64_t{18446744073709551614u}}) {
    DetectorConfig c;
    c.seed = seed;
    const auto text = to_yaml(c);
    EXPECT_NE(text.find("seed: " + std::to_string(seed) + "\n"), std::string::npos) << text;
    auto back = parse_detector_config(text);
    ASSERT_TRUE(back) << seed << ": " << back.message;
    EXPECT_EQ(back.value().seed, seed);
  }
  auto hex = parse_detector_config("seed: 0xffffffffffffffff\n");
  ASSERT_TRUE(hex) << hex.message;
  EXPECT_EQ(hex.value().seed, std::uint64_t{18446744073709551615u});
  auto plus = parse_detector_config("seed: +9007199254740993\n");
  ASSERT_TRUE(plus) << plus.message;
  EXPECT_EQ(plus.value().seed, (std::uint64_t{1} << 53) + 1);
  // 2^64 and beyond, negative, fractional and inexact (1e19 is not written digit for digit) seeds are refused.
  for (const char* bad : {"seed: 18446744073709551616\n", "seed: -1\n", "seed: 2.5\n", "seed: 1e19\n",
                          "seed: 0x1ffffffffffffffff\n", "seed: abc\n", "seed: [1]\n"}) {
    auto r = parse_detector_config(bad);
    EXPECT_FALSE(r) << bad;
    EXPECT_NE(r.message.find("seed"), std::string::npos) << bad << " -> " << r.message;
  }
  // Small integers in other YAML spellings still read as before.
  auto e = parse_detector_config("seed: 1e3\n");
  ASSERT_TRUE(e) << e.message;
  EXPECT_EQ(e.value().seed, 1000u);
}

TEST(DetectorConfigYaml, SizesAsMaps) {
  auto c = parse_detector_config("sizes:\n  - {width_m: 0.6, height_m: 0.9}\n");
  ASSERT_TRUE(c) << c.message;
  ASSERT_EQ(c.value().sizes.size(), 1u);
  EXPECT_DOUBLE_EQ(c.value().sizes[0].height_m, 0.9);
}

struct BadCase {
  const char* yaml;
  Status status;
  const char* names;
};

TEST(DetectorConfigYaml, BadFilesNameTheKey) {
  const BadCase cases[] = {
      {"canny_lo: 20\n", Status::unknown_key, "canny_lo"},
      {"plane_distance_m: abc\n", Status::parse_error, "plane_distance_m"},
      {"plane_distance_m: .nan\n", Status::parse_error, "plane_distance_m"},
      {"plane_distance_m: -0.1\n", Status::invalid_config, "plane_distance_m"},
      {"min_rim_points: 2.5\n", Status::invalid_config, "min_rim_points"},
      {"wrap: sometimes\n", Status::invalid_config, "wrap"},
      {"refine_edges: maybe\n", Status::parse_error, "refine_edges"},
      {"sizes: 3\n", Status::parse_error, "sizes"},
      {"sizes: [[0.6]]\n", Status::parse_error, "sizes[0]"},
      {"sizes: [{width_m: 0.6, depth_m: 1}]\n", Status::unknown_key, "depth_m"},
      {"sizes: []\n", Status::invalid_config, "sizes"},
      {"- a\n- b\n", Status::parse_error, "mapping"},
      {"canny_low: [1, 2\n", Status::parse_error, "<string>"},
  };
  for (const auto& c : cases) {
    auto r = parse_detector_config(c.yaml);
    EXPECT_FALSE(r) << c.yaml;
    EXPECT_EQ(r.status, c.status) << c.yaml << " -> " << r.message;
    EXPECT_NE(r.message.find(c.names), std::string::npos) << c.yaml << " -> " << r.message;
  }
}

TEST(DetectorConfigYaml, DeepNestingIsRefusedNotRecursed) {
  const std::string deep = "sizes: " + std::string(100000, '[');
  auto r = parse_detector_config(deep);
  EXPECT_FALSE(r);
  EXPECT_EQ(r.status, Status::parse_error);
}

TEST(DetectorConfigYaml, MissingFileIsAnIoError) {
  auto r = load_detector_config("/nonexistent/detector.yaml");
  EXPECT_EQ(r.status, Status::io_error);
  EXPECT_NE(r.message.find("/nonexistent/detector.yaml"), std::string::npos);
}

// REQ: DET-012
TEST(DetectorConfigMembers, EveryMemberOfTheTableRoundTripsThroughYaml) {
  // Each member set to a valid non-default value on its own, written by to_yaml and read back.
  std::set<std::string> yaml_keys;
  for (const auto& m : kConfigMembers) {
    DetectorConfig c;
    switch (m.kind) {
      case MemberKind::real: c.*m.real = c.*m.real * 0.75; break;
      case MemberKind::integer: c.*m.integer = c.*m.integer + 1; break;
      case MemberKind::boolean: c.*m.boolean = !(c.*m.boolean); break;
      case MemberKind::seed: c.seed = (std::uint64_t{1} << 60) + 3; break;
      case MemberKind::wrap: c.wrap = WrapMode::no_wrap; break;
      case MemberKind::sizes: c.sizes = {{0.45, 0.65}}; break;
    }
    ASSERT_EQ(c.validate(), "") << m.name;
    const auto text = to_yaml(c);
    EXPECT_NE(text.find(std::string(m.name) + ":"), std::string::npos) << m.name;
    auto back = parse_detector_config(text);
    ASSERT_TRUE(back) << m.name << ": " << back.message;
    EXPECT_EQ(to_yaml(back.value()), text) << m.name;
    EXPECT_NE(text, to_yaml(DetectorConfig{})) << m.name << " did not change the text";
    switch (m.kind) {
      case MemberKind::real: EXPECT_EQ(back.value().*m.real, c.*m.real) << m.name; break;
      case MemberKind::integer: EXPECT_EQ(back.value().*m.integer, c.*m.integer) << m.name; break;
      case MemberKind::boolean: EXPECT_EQ(back.value().*m.boolean, c.*m.boolean) << m.name; break;
      case MemberKind::seed: EXPECT_EQ(back.value().seed, c.seed); break;
      case MemberKind::wrap: EXPECT_EQ(back.value().wrap, WrapMode::no_wrap); break;
      case MemberKind::sizes: {
        ASSERT_EQ(back.value().sizes.size(), 1u);
        EXPECT_EQ(back.value().sizes[0].height_m, 0.65);
        break;
      }
    }
    yaml_keys.insert(std::string(m.name));
  }
  EXPECT_EQ(yaml_keys.size(), kConfigMembers.size());  // no name twice
}

TEST(DetectorConfigMembers, ValidateKeepsItsMessages) {
  DetectorConfig c;
  c.image_max_range_m = c.image_min_range_m;
  EXPECT_EQ(c.validate(), "image_max_range_m: must be > image_min_range_m and <= 1000 (0.3)");
  c = {};
  c.max_contour_pixels = 10;
  EXPECT_EQ(c.validate(), "max_contour_pixels: must be >= min_contour_pixels (10)");
  c = {};
  c.size_tolerance_m = 1.0;
  EXPECT_EQ(c.validate(), "size_tolerance_m: must be in (0, 1) (1)");
  c = {};
  c.max_plate_around_angle_deg = 0.0;
  EXPECT_EQ(c.validate(), "");
  c.max_incidence_deg = std::nan("");
  EXPECT_EQ(c.validate(), "max_incidence_deg: must be in (0, 90] (nan)");
  c = {};
  c.ransac_max_iterations = 0;
  EXPECT_EQ(c.validate(), "ransac_max_iterations: must be in [1, 100000] (0)");
  c = {};
  c.wrap = static_cast<WrapMode>(7);
  EXPECT_EQ(c.validate(), "wrap: unknown mode (7)");
}
