// SPDX-License-Identifier: GPL-3.0-or-later
// Reports name the files they were made from; a file name need not be UTF-8 (Linux names are bytes), and
// nlohmann::json::dump() throws type_error 316 on such a string. Every report is written with invalid
// bytes replaced by U+FFFD instead: the run finishes and its report is there.
#include "ablation.hpp"
#include "explore_command.hpp"
#include "json_text.hpp"

#include <manhole/sim/scenario.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

using namespace manhole::apps;

namespace {

const std::string kReplacement = "\xEF\xBF\xBD";  // U+FFFD in UTF-8

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream os;
  os << f.rdbuf();
  return os.str();
}

/// builtin:single-manhole copied to a file whose name has the byte 0xFF (not UTF-8).
std::string non_utf8_scenario() {
  const auto path = (std::filesystem::temp_directory_path() / "manhole_scenario_\xff.yaml").string();
  std::ofstream(path, std::ios::binary) << manhole::sim::builtin_scenario_yaml("single-manhole");
  return path;
}

}  // namespace

// REQ: APP-005
TEST(JsonText, InvalidUtf8IsReplacedNotThrown) {
  const nlohmann::json j = {{"file", std::string("a\xff" "b")}};
  std::string text;
  EXPECT_NO_THROW(text = json_text(j));
  EXPECT_EQ(text, "{\n  \"file\": \"a" + kReplacement + "b\"\n}\n");
}

// The commands' one number and vector writer: finite values as numbers, NaN and infinity as null.
TEST(JsonText, NumbersAndVectorsWithoutNanOrInfinity) {
  EXPECT_EQ(json_number(0.25), nlohmann::json(0.25));
  EXPECT_TRUE(json_number(std::nan("")).is_null());
  EXPECT_TRUE(json_number(-HUGE_VAL).is_null());
  EXPECT_EQ(json_vector(Eigen::Vector3d(1.0, -2.5, 0.0)).dump(), "[1.0,-2.5,0.0]");
  EXPECT_EQ(json_vector(Eigen::Vector3d(1.0, std::nan(""), HUGE_VAL)).dump(), "[1.0,null,null]");
}

TEST(ReportJson, ViewingAngleSummaryWithANonUtf8ScenarioPath) {
  AblationSetup s;
  s.scenario = non_utf8_scenario();
  s.frames = 1;
  s.jobs = 1;
  s.progress = false;
  ViewingAngleOptions o;
  o.azimuth_min_deg = o.azimuth_max_deg = 0;
  o.elevation_min_deg = o.elevation_max_deg = 0;
  o.distance_min_m = o.distance_max_m = 1.5;
  const auto dir = (std::filesystem::temp_directory_path() / "manhole_report_json_va").string();
  std::filesystem::remove_all(dir);
  AblationOutcome r;
  ASSERT_NO_THROW(r = run_viewing_angle_study(s, o, dir));
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_NE(slurp(dir + "/summary.json").find("manhole_scenario_" + kReplacement + ".yaml"), std::string::npos);
  std::filesystem::remove(s.scenario);
}

TEST(ReportJson, ExploreReportWithANonUtf8ScenarioPath) {
  ExploreOptions o;
  o.scenario = non_utf8_scenario();
  o.time_limit_s = 0.05;
  o.progress = false;
  o.report_path = (std::filesystem::temp_directory_path() / "manhole_report_json_explore.json").string();
  std::filesystem::remove(o.report_path);
  ExploreOutcome r;
  ASSERT_NO_THROW(r = run_explore(o));
  ASSERT_EQ(r.exit_code, 0) << r.message;
  EXPECT_NE(slurp(o.report_path).find("manhole_scenario_" + kReplacement + ".yaml"), std::string::npos);
  std::filesystem::remove(o.scenario);
}
