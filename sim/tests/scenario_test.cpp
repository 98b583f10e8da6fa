// SPDX-License-Identifier: GPL-3.0-or-later
// Scenario files: the built-ins load and are the shipped files; every bad case names what is wrong.
#include <manhole/sim/scenario.hpp>

#include <manhole/sim_testing/capped_memory.hpp>

#include "test_util.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>


namespace manhole::sim {
namespace {

// REQ: SIM-001
TEST(Scenario, EveryBuiltinLoadsAndValidates) {
  const auto names = builtin_scenario_names();
  ASSERT_EQ(names.size(), 8u);
  for (const auto& name : names) {
    auto s = load_scenario("builtin:" + name);
    ASSERT_TRUE(s.ok()) << name << ": " << s.message;
    EXPECT_EQ(s->name, name);
    EXPECT_EQ(s->source, "builtin:" + name);
    EXPECT_EQ(validate_scenario(s.value()), "");
    auto w = World::make(s.value());
    ASSERT_TRUE(w.ok()) << w.message;
    EXPECT_EQ(w->mesh().validate(), "");
    EXPECT_TRUE(w->compartment_at(s->start_m).has_value()) << name;
  }
}

TEST(Scenario, BuiltinsAreTheShippedFiles) {
  for (const auto& name : builtin_scenario_names()) {
    const std::string path = test::source_dir() + "/sim/scenarios/" + name + ".yaml";
    std::ifstream in(path, std::ios::binary);
    ASSERT_TRUE(in) << path;
    std::stringstream text;
    text << in.rdbuf();
    EXPECT_EQ(text.str(), std::string(builtin_scenario_yaml(name))) << path;
    auto from_file = load_scenario(path);
    ASSERT_TRUE(from_file.ok()) << from_file.message;
    EXPECT_EQ(from_file->compartments.size(), load_scenario("builtin:" + name)->compartments.size());
  }
}

TEST(Scenario, BuiltinContents) {
  auto straight = load_scenario("builtin:straight");
  ASSERT_TRUE(straight.ok());
  ASSERT_EQ(straight->compartments.size(), 4u);
  ASSERT_EQ(straight->manholes.size(), 3u);
  for (const auto& c : straight->compartments)
    EXPECT_TRUE((c.max_m - c.min_m).isApprox(Eigen::Vector3d(3.0, 3.6, 2.5), 1e-12)) << c.id;
  for (const auto& m : straight->manholes) {
    EXPECT_DOUBLE_EQ(m.width_m, 0.6);
    EXPECT_DOUBLE_EQ(m.height_m, 0.8);
    EXPECT_DOUBLE_EQ(m.center_m.y(), 1.8);  // all on one line
    EXPECT_DOUBLE_EQ(m.center_m.z(), 1.0);
  }
  auto right = load_scenario("builtin:right-angle");
  ASSERT_TRUE(right.ok());
  ASSERT_EQ(right->manholes.size(), 3u);
  for (const auto& c : right->compartments)
    EXPECT_TRUE((c.max_m - c.min_m).isApprox(Eigen::Vector3d(3.0, 2.4, 2.5), 1e-12)) << c.id;
  auto w = World::make(right.value());
  ASSERT_TRUE(w.ok());
  EXPECT_EQ(w->compartment_id_at(right->start_m), "c1");  // not joined to c4, the last
  auto realistic = load_scenario("builtin:realistic");
  ASSERT_TRUE(realistic.ok());
  EXPECT_GE(realistic->obstacles.size(), 10u);
  EXPECT_EQ(realistic->recesses.size(), 1u);
  bool wide = false, deck = false;
  auto rw = World::make(realistic.value());
  ASSERT_TRUE(rw.ok());
  for (const auto& o : rw->openings()) {
    wide = wide || (!o.blind && o.width_m == 1.2 && o.height_m == 0.6);
    deck = deck || (!o.blind && std::abs(o.normal.z()) == 1.0);
  }
  EXPECT_TRUE(wide);
  EXPECT_TRUE(deck);
}

struct BadCase {
  const char* name;
  std::string yaml;
  Status status;
  std::vector<std::string> says;  // every one must appear in the message
};

std::string base(const std::string& extra_top, const std::string& manholes = "", const std::string& start = "[1, 1.8, 1.2]") {
  return "version: 1\nname: t\nplate_thickness_m: 0.01\n" + extra_top +
         "compartments:\n"
         "  - {id: c1, min: [0, 0, 0], max: [3, 3.6, 2.5]}\n"
         "  - {id: c2, min: [3, 0, 0], max: [6, 3.6, 2.5]}\n"
         "  - {id: c3, min: [0, 3.6, 0], max: [3, 7.2, 2.5]}\n" +
         (manholes.empty() ? "" : "manholes:\n" + manholes) + "start: " + start + "\n";
}

TEST(Scenario, BadCasesNameTheProblem) {
  const std::string ok_manhole = "  - {id: m1, between: [c1, c2], center: [3, 1.8, 1.0], width_m: 0.6, height_m: 0.8}\n";
  ASSERT_TRUE(parse_scenario(base("", ok_manhole)).ok()) << parse_scenario(base("", ok_manhole)).message;
  const std::vector<BadCase> cases = {
      {"not yaml", "version: 1\ncompartments: [\n", Status::parse_error, {"test.yaml:", "not YAML"}},
      {"empty", "", Status::missing_field, {"empty"}},
      {"top-level typo", base("plate_thickness: 0.01\n"), Status::unknown_key, {"unknown key 'plate_thickness'"}},
      {"manhole typo",
       base("", "  - {id: m1, between: [c1, c2], center: [3, 1.8, 1.0], widht_m: 0.6, height_m: 0.8}\n"),
       Status::unknown_key, {"manholes[0] (m1)", "'widht_m'"}},
      {"missing start", "version: 1\ncompartments:\n  - {id: c1, min: [0, 0, 0], max: [3, 3, 3]}\n",
       Status::missing_field, {"start is missing"}},
      {"missing width", base("", "  - {id: m1, between: [c1, c2], center: [3, 1.8, 1.0], height_m: 0.8}\n"),
       Status::missing_field, {"manholes[0] (m1).width_m is missing"}},
      {"version 2", "version: 2\ncompartments: []\nstart: [0, 0, 0]\n", Status::invalid_field, {"version 2"}},
      {"vector of 2", base("", "  - {id: m1, between: [c1, c2], center: [3, 1.8], width_m: 0.6, height_m: 0.8}\n"),
       Status::invalid_field, {"manholes[0] (m1).center", "3 numbers"}},
      {"text for number", base("", "  - {id: m1, between: [c1, c2], center: [3, 1.8, 1], width_m: wide, height_m: 0.8}\n"),
       Status::invalid_field, {"manholes[0] (m1).width_m must be a number"}},
      {"nan", base("", "  - {id: m1, between: [c1, c2], center: [3, 1.8, 1], width_m: .nan, height_m: 0.8}\n"),
       Status::invalid_field, {"width_m must be finite"}},
      {"overlap",
       "version: 1\ncompartments:\n  - {id: a, min: [0, 0, 0], max: [3, 3, 3]}\n  - {id: b, min: [2, 0, 0], max: [5, 3, 3]}\n"
       "start: [1, 1, 1]\n",
       Status::invalid_scenario, {"compartments[0] (a)", "compartments[1] (b)", "overlap"}},
      {"manhole off the plate", base("", "  - {id: m1, between: [c1, c2], center: [2.9, 1.8, 1.0], width_m: 0.6, height_m: 0.8}\n"),
       Status::invalid_scenario, {"manholes[0] (m1).center", "not on the plate", "x = 3"}},
      {"manhole outside the face", base("", "  - {id: m1, between: [c1, c2], center: [3, 3.5, 1.0], width_m: 0.6, height_m: 0.8}\n"),
       Status::invalid_scenario, {"manholes[0] (m1)", "not inside the face shared by 'c1' and 'c2'"}},
      {"manhole between strangers", base("", "  - {id: m1, between: [c2, c3], center: [3, 3.6, 1.0], width_m: 0.6, height_m: 0.8}\n"),
       Status::invalid_scenario, {"manholes[0] (m1)", "'c2' and 'c3' share no face"}},
      {"unknown compartment", base("", "  - {id: m1, between: [c1, c9], center: [3, 1.8, 1.0], width_m: 0.6, height_m: 0.8}\n"),
       Status::invalid_scenario, {"manholes[0] (m1).between[1]", "no compartment 'c9'"}},
      {"corner radius", base("", "  - {id: m1, between: [c1, c2], center: [3, 1.8, 1.0], width_m: 0.6, height_m: 0.8, corner_radius_m: 0.4}\n"),
       Status::invalid_scenario, {"manholes[0] (m1).corner_radius_m"}},
      {"overlapping openings",
       base("", ok_manhole + "  - {id: m2, between: [c1, c2], center: [3, 2.0, 1.2], width_m: 0.6, height_m: 0.8}\n"),
       Status::invalid_scenario, {"manholes[1] (m2) overlaps manholes[0] (m1)"}},
      {"duplicate id", base("", ok_manhole + "  - {id: m1, between: [c1, c3], center: [1.5, 3.6, 1.0], width_m: 0.6, height_m: 0.8}\n"),
       Status::invalid_scenario, {"manholes[1] (m1).id 'm1' is already used"}},
      {"start outside", base("", ok_manhole, "[7, 1, 1]"), Status::invalid_scenario, {"start [7, 1, 1]", "not inside any compartment"}},
      {"start in a plate", base("", ok_manhole, "[3.0, 1, 1]"), Status::invalid_scenario, {"not inside any compartment"}},
      {"start in an obstacle", base("obstacles:\n  - {id: crate, min: [0.5, 1.5, 1.0], max: [1.5, 2.0, 1.5]}\n", ok_manhole),
       Status::invalid_scenario, {"inside obstacles[0] (crate)"}},
      {"obstacle inverted", base("obstacles:\n  - {min: [0.5, 1.5, 1.0], max: [0.4, 2.0, 1.5]}\n", ok_manhole),
       Status::invalid_scenario, {"obstacles[0]", "max.x"}},
      {"recess normal", base("recesses:\n  - {compartment: c1, center: [0, 1.8, 1], normal: [1, 1, 0], width_m: 0.6, height_m: 0.8, depth_m: 0.1}\n"),
       Status::invalid_scenario, {"recesses[0].normal", "±x"}},
      {"recess facing out", base("recesses:\n  - {compartment: c1, center: [0, 1.8, 1], normal: [-1, 0, 0], width_m: 0.6, height_m: 0.8, depth_m: 0.1}\n"),
       Status::invalid_scenario, {"recesses[0].center", "not on the wall of 'c1'"}},
      {"recess into a neighbour", base("recesses:\n  - {id: r1, compartment: c1, center: [3, 1.8, 1], normal: [-1, 0, 0], width_m: 0.6, height_m: 0.8, depth_m: 0.1}\n"),
       Status::invalid_scenario, {"recesses[0] (r1)", "reaches into compartment 'c2'"}},
      {"recess typo", base("recesses:\n  - {compartment: c1, centre: [0, 1.8, 1], normal: [1, 0, 0], width_m: 0.6, height_m: 0.8, depth_m: 0.1}\n"),
       Status::unknown_key, {"recesses[0]", "'centre'"}},
      {"plate thickness", base("", ok_manhole).replace(base("", ok_manhole).find("0.01"), 4, "0"), Status::invalid_scenario,
       {"plate_thickness_m"}},
      {"compartments not a list", "version: 1\ncompartments: {id: c1}\nstart: [0, 0, 0]\n", Status::invalid_field,
       {"compartments must be a list"}},
  };
  for (const auto& c : cases) {
    auto r = parse_scenario(c.yaml, "test.yaml");
    EXPECT_FALSE(r.ok()) << c.name;
    EXPECT_EQ(r.status, c.status) << c.name << ": " << r.message;
    for (const auto& s : c.says) EXPECT_NE(r.message.find(s), std::string::npos) << c.name << ": '" << r.message << "' lacks '" << s << "'";
    EXPECT_EQ(r.message.rfind("test.yaml", 0), 0u) << c.name << ": " << r.message;
  }
}

TEST(Scenario, LoadErrors) {
  auto unknown = load_scenario("builtin:curved");
  EXPECT_EQ(unknown.status, Status::invalid_argument);
  EXPECT_NE(unknown.message.find("straight"), std::string::npos) << unknown.message;
  auto missing = load_scenario("/nonexistent/tank.yaml");
  EXPECT_EQ(missing.status, Status::io_error);
  EXPECT_NE(missing.message.find("/nonexistent/tank.yaml"), std::string::npos);
}

// REQ: SIM-001
TEST(Scenario, LineNumbersInMessages) {
  auto r = parse_scenario(base("", "  - {id: m1, between: [c1, c2], center: [3, 1.8, 1.0], width_m: 0.6, height_m: 0.8, colour: red}\n"),
                          "tank.yaml");
  ASSERT_EQ(r.status, Status::unknown_key);
  EXPECT_EQ(r.message.rfind("tank.yaml:9:", 0), 0u) << r.message;
}

}  // namespace
}  // namespace manhole::sim

// Not under AddressSanitizer: its allocator aborts on an exhausted address space instead of throwing.
#if !defined(__SANITIZE_ADDRESS__)
namespace manhole::sim {
namespace {

/// The child of the test below: under an address-space limit a few MiB above what the process uses, a
/// parse that must copy 8 MiB of text and a file load that must hold the same 8 MiB (sensor::read_file
/// grows its buffer as it reads) run out of memory. Exit code 0 when both return internal_error (a
/// value), 11-14 when a step went wrong; an escaping std::bad_alloc fails the death test as "threw an
/// exception".
[[noreturn]] void scenario_reader_out_of_memory() {
  std::string big(builtin_scenario_yaml("straight"));
  big += "\n# " + std::string(std::size_t{8} << 20, 'x') + "\n";
  const std::string path = (std::filesystem::temp_directory_path() / "manhole_scenario_oom.yaml").string();
  std::ofstream(path) << big;
  if (!sim_testing::cap_address_space(std::size_t{3} << 20)) std::_Exit(11);
  const auto parsed = parse_scenario(big, "big.yaml");
  if (parsed.status != Status::internal_error) std::_Exit(12);
  const auto loaded = load_scenario_file(path);
  if (loaded.status != Status::internal_error) std::_Exit(13);
  std::_Exit(parsed.message.find("big.yaml") != std::string::npos ? 0 : 14);
}

// Not only YAML::Exception: any std::exception (here std::bad_alloc) from reading a scenario is a status.
TEST(ScenarioDeathTest, OutOfMemoryIsAStatusNotAnException) {
  if (sim_testing::under_emulation()) {
    GTEST_SKIP() << "under emulation (qemu-user): RLIMIT_AS caps the emulator's reservation of the guest "
                    "address space, not the reader's allocations; run natively (on the board)";
  }
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(scenario_reader_out_of_memory(), ::testing::ExitedWithCode(0), "");
}

}  // namespace
}  // namespace manhole::sim
#endif
