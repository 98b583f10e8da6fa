// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/sensor/ouster.hpp>

#include "test_data.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <utility>
#include <vector>

namespace ms = manhole::sensor;
namespace mt = manhole::sensor::test;
using Eigen::Vector3d;
using json = nlohmann::json;

namespace {

constexpr double kPi = std::numbers::pi;

double deg(double rad) { return rad * 180.0 / kPi; }
double elevation_deg(const Vector3d& d) { return deg(std::asin(d.z())); }
/// a − b wrapped into (−π, π] [rad].
double angle_diff(double a, double b) { return std::remainder(a - b, 2.0 * kPi); }

ms::OusterMetadata load(const std::string& path) {
  auto m = ms::load_ouster_metadata(path);
  EXPECT_TRUE(m.ok()) << path << ": " << m.message;
  return m.value();
}

std::shared_ptr<const ms::SensorGeometry> geometry_of(const ms::OusterMetadata& m) {
  auto g = ms::make_geometry(m);
  EXPECT_TRUE(g.ok()) << g.message;
  return g.value();
}

/// Largest spread over the rows of the azimuth of destaggered column c, over all c [columns].
double worst_column_spread(const ms::SensorGeometry& g) {
  double worst = 0.0;
  for (int c = 0; c < g.cols; ++c) {
    const Vector3d& ref = g.ray(0, c).direction;
    const double ref_az = std::atan2(ref.y(), ref.x());
    double lo = 0.0;
    double hi = 0.0;
    for (int r = 1; r < g.rows; ++r) {
      const Vector3d& d = g.ray(r, c).direction;
      const double diff = angle_diff(std::atan2(d.y(), d.x()), ref_az);
      lo = std::min(lo, diff);
      hi = std::max(hi, diff);
    }
    worst = std::max(worst, (hi - lo) / (2.0 * kPi / g.cols));
  }
  return worst;
}

json read_json(const std::string& path) {
  json j = json::parse(mt::read_text(path), nullptr, false);
  EXPECT_FALSE(j.is_discarded()) << path;
  return j;
}

ms::Result<ms::OusterMetadata> parse(const json& j) { return ms::parse_ouster_metadata(j.dump(), "edited.json"); }

void expect_failure(const ms::Result<ms::OusterMetadata>& r, ms::Status status, const std::string& names) {
  EXPECT_EQ(r.status, status) << ms::to_string(r.status) << ": " << r.message;
  EXPECT_NE(r.message.find(names), std::string::npos) << "message does not name " << names << ": " << r.message;
}

}  // namespace

// ---- the real OS0-64 file of the RMF-Owl ----

TEST(OusterRealFile, LoadsEveryField) {
  const auto m = load(mt::rmf_owl_path());
  EXPECT_EQ(m.source, mt::rmf_owl_path());
  EXPECT_EQ(m.prod_line, "OS-0-64-U13");
  EXPECT_EQ(m.pixels_per_column, 64);
  EXPECT_EQ(m.columns_per_frame, 512);
  ASSERT_EQ(m.beam_altitude_angles_deg.size(), 64u);
  ASSERT_EQ(m.beam_azimuth_angles_deg.size(), 64u);
  ASSERT_EQ(m.pixel_shift_by_row.size(), 64u);
  EXPECT_DOUBLE_EQ(m.beam_altitude_angles_deg.front(), 45.85);
  EXPECT_DOUBLE_EQ(m.beam_altitude_angles_deg.back(), -45.46);
  EXPECT_DOUBLE_EQ(m.beam_azimuth_angles_deg[0], 11.33);
  EXPECT_DOUBLE_EQ(m.beam_azimuth_angles_deg[63], -3.84);
  EXPECT_EQ(m.pixel_shift_by_row[0], 16);
  EXPECT_EQ(m.pixel_shift_by_row[1], -5);
  EXPECT_EQ(m.pixel_shift_by_row[63], -5);
  EXPECT_DOUBLE_EQ(m.lidar_origin_to_beam_origin_mm, 27.67);
  EXPECT_DOUBLE_EQ(m.beam_to_lidar_transform(0, 3), 27.67);
  EXPECT_DOUBLE_EQ(m.beam_to_lidar_transform(2, 3), 0.0);
  Eigen::Matrix4d l2s = Eigen::Matrix4d::Identity();
  l2s(0, 0) = -1;
  l2s(1, 1) = -1;
  l2s(2, 3) = 36.18;
  EXPECT_EQ(m.lidar_to_sensor_transform, l2s);
  EXPECT_EQ(m.column_window_first, 0);
  EXPECT_EQ(m.column_window_last, 511);
  EXPECT_EQ(m.udp_port_lidar, 35198);
  EXPECT_EQ(m.udp_profile_lidar, "LEGACY");
  EXPECT_EQ(m.validate(), "");
}

TEST(OusterRealFile, RowElevationsAreTheBeamAltitudes) {
  const auto m = load(mt::rmf_owl_path());
  const auto g = geometry_of(m);
  ASSERT_TRUE(g);
  ASSERT_EQ(g->rows, 64);
  ASSERT_EQ(g->cols, 512);
  for (int c = 0; c < g->cols; ++c) {
    EXPECT_NEAR(elevation_deg(g->ray(0, c).direction), 45.85, 1e-9);
    EXPECT_NEAR(elevation_deg(g->ray(63, c).direction), -45.46, 1e-9);
  }
  for (int r = 1; r < g->rows; ++r) {
    const double e = elevation_deg(g->ray(r, 100).direction);
    EXPECT_NEAR(e, m.beam_altitude_angles_deg[static_cast<std::size_t>(r)], 1e-9);
    EXPECT_LT(e, elevation_deg(g->ray(r - 1, 100).direction)) << "row 0 must be the highest beam";
  }
}

TEST(OusterRealFile, RaysAreUnitFiniteAndWrap) {
  const auto g = geometry_of(load(mt::rmf_owl_path()));
  ASSERT_TRUE(g);
  EXPECT_EQ(g->validate(), "");
  EXPECT_TRUE(g->wraps_horizontally);
  ASSERT_EQ(g->rays.size(), 64u * 512u);
  for (const auto& ray : g->rays) {
    ASSERT_TRUE(ray.origin.allFinite());
    ASSERT_TRUE(ray.direction.allFinite());
    ASSERT_NEAR(ray.direction.norm(), 1.0, 1e-12);
  }
}

TEST(OusterRealFile, DestaggeredColumnHasOneAzimuthOnEveryRow) {
  // The point of destaggering: the beams' azimuth offsets (−3.8° .. +11.3°, up to 16 columns) are undone.
  const auto g = geometry_of(load(mt::rmf_owl_path()));
  ASSERT_TRUE(g);
  EXPECT_LT(worst_column_spread(*g), 1.0);
  // Adjacent columns are adjacent in azimuth, clockwise seen from above, and W−1 neighbours 0.
  for (int c = 0; c < g->cols; ++c) {
    const Vector3d& a = g->ray(10, c).direction;
    const Vector3d& b = g->ray(10, (c + 1) % g->cols).direction;
    EXPECT_NEAR(angle_diff(std::atan2(b.y(), b.x()), std::atan2(a.y(), a.x())), -2.0 * kPi / g->cols, 1e-12);
  }
}

// REQ: SEN-001
TEST(OusterRealFile, RaysAreOustersLookupTableAtTheStaggeredColumn) {
  // The SDK formula evaluated here on the STAGGERED image (column = measurement), then moved with the
  // public destagger(): it must give make_geometry's rays. This ties the ray table and destagger().
  const auto m = load(mt::rmf_owl_path());
  const auto g = geometry_of(m);
  ASSERT_TRUE(g);
  const int h = m.pixels_per_column;
  const int w = m.columns_per_frame;
  std::vector<Vector3d> staggered(static_cast<std::size_t>(h * w));
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      const double enc = 2.0 * kPi * (1.0 - static_cast<double>(c) / w);
      const double az = -m.beam_azimuth_angles_deg[static_cast<std::size_t>(r)] * kPi / 180.0;
      const double alt = m.beam_altitude_angles_deg[static_cast<std::size_t>(r)] * kPi / 180.0;
      const Vector3d lidar(std::cos(enc + az) * std::cos(alt), std::sin(enc + az) * std::cos(alt), std::sin(alt));
      staggered[static_cast<std::size_t>(r * w + c)] = m.lidar_to_sensor_transform.topLeftCorner<3, 3>() * lidar;
    }
  }
  const auto destaggered = ms::destagger(staggered, h, w, m.pixel_shift_by_row);
  ASSERT_EQ(destaggered.size(), staggered.size());
  for (std::size_t i = 0; i < destaggered.size(); ++i) {
    ASSERT_LT((destaggered[i] - g->rays[i].direction).norm(), 1e-12) << "pixel " << i;
  }
  // Row 0, measurement column 100 (shift 16) is destaggered column 116; in the lidar frame it looks at
  // the encoder angle minus the beam's azimuth offset; the sensor frame is turned 180° about z.
  const Vector3d d = g->ray(0, 116).direction;
  const double expected = 2.0 * kPi * (1.0 - 100.0 / 512.0) - 11.33 * kPi / 180.0 + kPi;
  EXPECT_NEAR(angle_diff(std::atan2(d.y(), d.x()), expected), 0.0, 1e-12);
}

TEST(OusterRealFile, BeamOriginsLieOnTheirCircleAndRangesIncludeIt) {
  // origin + n * direction is the physical beam origin: n = 27.67 mm from the lidar axis, in the lidar's
  // x-y plane, which lidar_to_sensor_transform puts 36.18 mm above the sensor origin. So a point at
  // Ouster range r is at r − n from the beam origin, as the SDK computes it.
  const auto g = geometry_of(load(mt::rmf_owl_path()));
  ASSERT_TRUE(g);
  const double n_m = 0.02767;
  for (const auto& ray : g->rays) {
    const Vector3d beam_origin = ray.origin + n_m * ray.direction;
    ASSERT_NEAR(beam_origin.head<2>().norm(), n_m, 1e-12);
    ASSERT_NEAR(beam_origin.z(), 0.03618, 1e-12);
  }
  // The beam origin sits at the encoder angle, the direction adds the azimuth offset.
  const Vector3d& o = g->ray(0, 116).origin;
  const Vector3d bo = o + n_m * g->ray(0, 116).direction;
  const double enc = 2.0 * kPi * (1.0 - 100.0 / 512.0) + kPi;
  EXPECT_NEAR(angle_diff(std::atan2(bo.y(), bo.x()), enc), 0.0, 1e-9);
}

// ---- the other layouts and sensors ----

TEST(OusterSamples, LegacyFirmware112GetsTheSdkDefaults) {
  const auto m = load(mt::sample_path("os1-64-legacy-1.12.json"));
  EXPECT_EQ(m.prod_line, "OS-1-64");
  EXPECT_EQ(m.pixels_per_column, 64);
  EXPECT_EQ(m.columns_per_frame, 1024);  // From lidar_mode "1024x10": there is no data_format.
  ASSERT_EQ(m.pixel_shift_by_row.size(), 64u);
  for (std::size_t r = 0; r < 64; ++r) EXPECT_EQ(m.pixel_shift_by_row[r], (std::vector<int>{18, 12, 6, 0})[r % 4]);
  EXPECT_DOUBLE_EQ(m.lidar_origin_to_beam_origin_mm, 15.806);  // The SDK's default for "OS-1-...".
  EXPECT_DOUBLE_EQ(m.beam_to_lidar_transform(0, 3), 15.806);
  EXPECT_DOUBLE_EQ(m.lidar_to_sensor_transform(2, 3), 36.18);
  EXPECT_EQ(m.udp_port_lidar, 7502);
  EXPECT_EQ(m.column_window_last, 1023);
  const auto g = geometry_of(m);
  ASSERT_TRUE(g);
  EXPECT_NEAR(elevation_deg(g->ray(0, 0).direction), 16.509, 1e-9);
  // The firmware-1.x default shifts are generic, not this unit's: alignment within 1.5 columns.
  EXPECT_LT(worst_column_spread(*g), 1.5);
}

// REQ: SEN-001
TEST(OusterSamples, NestedLayoutLoads) {
  const auto m = load(mt::sample_path("os1-128-nested-2.5.0.json"));
  EXPECT_EQ(m.prod_line, "OS-1-128");
  EXPECT_EQ(m.pixels_per_column, 128);
  EXPECT_EQ(m.columns_per_frame, 1024);
  ASSERT_EQ(m.pixel_shift_by_row.size(), 128u);
  EXPECT_EQ((std::vector<int>(m.pixel_shift_by_row.begin(), m.pixel_shift_by_row.begin() + 4)),
            (std::vector<int>{12, 4, -4, -12}));
  EXPECT_DOUBLE_EQ(m.beam_to_lidar_transform(0, 3), 15.806);
  EXPECT_DOUBLE_EQ(m.lidar_origin_to_beam_origin_mm, 15.806);
  EXPECT_DOUBLE_EQ(m.lidar_to_sensor_transform(2, 3), 36.18);
  EXPECT_EQ(m.column_window_first, 912);
  EXPECT_EQ(m.column_window_last, 1022);
  EXPECT_EQ(m.udp_port_lidar, 7502);
  EXPECT_EQ(m.udp_profile_lidar, "RNG19_RFL8_SIG16_NIR16");
  const auto g = geometry_of(m);
  ASSERT_TRUE(g);
  EXPECT_EQ(g->validate(), "");
  EXPECT_NEAR(elevation_deg(g->ray(0, 0).direction), 21.34, 1e-9);
  EXPECT_LT(worst_column_spread(*g), 1.0);
}

TEST(OusterSamples, RecordedSensorsLoad) {
  for (const auto& [file, rows, profile] :
       {std::tuple{"os0-32-hall-1024x10.json", 32, "RNG19_RFL8_SIG16_NIR16_DUAL"},
        std::tuple{"os0-128-street-1024x10.json", 128, "RNG15_RFL8_NIR8"}}) {
    const auto m = load(mt::sample_path(file));
    EXPECT_EQ(m.pixels_per_column, rows) << file;
    EXPECT_EQ(m.columns_per_frame, 1024) << file;
    EXPECT_EQ(m.udp_profile_lidar, profile) << file;
    EXPECT_DOUBLE_EQ(m.lidar_origin_to_beam_origin_mm, 27.67) << file;
    const auto g = geometry_of(m);
    ASSERT_TRUE(g) << file;
    EXPECT_EQ(g->validate(), "") << file;
    EXPECT_LT(worst_column_spread(*g), 1.0) << file;
  }
}

// ---- Ouster's own malformed files ----

struct MalformedCase {
  const char* file;
  bool must_refuse;       ///< Required by data/ouster-samples/README.md.
  ms::Status status;      ///< What this loader does (ok = loads).
  const char* names;      ///< The field the message must name.
};

class OusterMalformed : public testing::TestWithParam<MalformedCase> {};

TEST_P(OusterMalformed, RefusedWithTheFieldOrLoadedConsistently) {
  const MalformedCase& c = GetParam();
  const std::string path = mt::sample_path(std::string("malformed-metadata/") + c.file);
  ASSERT_TRUE(std::filesystem::exists(path)) << path;
  const auto m = ms::load_ouster_metadata(path);
  if (c.must_refuse) {
    EXPECT_FALSE(m.ok()) << c.file << " must be refused";
  }
  EXPECT_EQ(m.status, c.status) << c.file << ": " << m.message;
  if (m.ok()) {
    EXPECT_EQ(m->validate(), "");
    const auto g = ms::make_geometry(m.value());
    ASSERT_TRUE(g.ok()) << g.message;
    EXPECT_EQ(g.value()->validate(), "");
  } else {
    EXPECT_EQ(m.message.rfind(path, 0), 0u) << "message starts with the file: " << m.message;
    EXPECT_NE(m.message.find(c.names), std::string::npos) << "message does not name " << c.names << ": " << m.message;
  }
}

INSTANTIATE_TEST_SUITE_P(
    OusterSdkTestFiles, OusterMalformed,
    testing::Values(
        MalformedCase{"incomplete_no_sensor_info_nonlegacy.json", true, ms::Status::missing_field, "sensor_info"},
        MalformedCase{"incomplete_no_calref_nonlegacy.json", true, ms::Status::missing_field, "calibration_status"},
        MalformedCase{"garbled_legacy_and_nonlegacy.json", true, ms::Status::missing_field, "config_params"},
        MalformedCase{"legacy_with_calibration_status.json", true, ms::Status::missing_field, "beam_intrinsics"},
        MalformedCase{"incorrect_nbeam_angles_legacy_113.json", true, ms::Status::size_mismatch, "beam_altitude_angles"},
        // May load or be refused:
        MalformedCase{"complete_but_all_zeros_legacy.json", false, ms::Status::invalid_field, "beam_altitude_angles"},
        MalformedCase{"incomplete_data_format_legacy.json", false, ms::Status::ok, ""},  // columns from lidar_mode
        MalformedCase{"incomplete_data_format_nonlegacy.json", false, ms::Status::missing_field,
                      "lidar_data_format.pixels_per_column"}),
    [](const testing::TestParamInfo<MalformedCase>& param_info) {
      std::string name = param_info.param.file;
      name = name.substr(0, name.find('.'));
      return name;
    });

TEST(OusterMalformed, IncompleteDataFormatLegacyTakesColumnsFromLidarMode) {
  const auto m = load(mt::sample_path("malformed-metadata/incomplete_data_format_legacy.json"));
  EXPECT_EQ(m.columns_per_frame, 1024);
  EXPECT_EQ(m.pixels_per_column, 128);
}

// ---- edited files: every kind of missing, wrong or inconsistent field ----

TEST(OusterParse, NotJsonOrNotAnObjectIsAParseError) {
  for (const char* text : {"", "{", "{\"beam_altitude_angles\": [1, 2,]}", "NaN", "[1, 2]", "42", "\"x\"", "null",
                           "{\"a\": 1} trailing"}) {
    const auto r = ms::parse_ouster_metadata(text, "bad.json");
    EXPECT_EQ(r.status, ms::Status::parse_error) << "'" << text << "': " << r.message;
    EXPECT_EQ(r.message.rfind("bad.json: ", 0), 0u) << r.message;
  }
}

TEST(OusterParse, DeepNestingDoesNotCrash) {
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  EXPECT_EQ(ms::parse_ouster_metadata(deep).status, ms::Status::parse_error);
  const std::string deep_member = "{\"data_format\": " + deep + "}";
  EXPECT_FALSE(ms::parse_ouster_metadata(deep_member).ok());
}

TEST(OusterParse, MissingRequiredFieldsAreNamed) {
  const json base = read_json(mt::rmf_owl_path());
  for (const char* key : {"beam_altitude_angles", "beam_azimuth_angles"}) {
    json j = base;
    j.erase(key);
    expect_failure(parse(j), ms::Status::missing_field, key);
  }
  for (const char* key : {"pixels_per_column", "pixel_shift_by_row"}) {
    json j = base;
    j["data_format"].erase(key);
    expect_failure(parse(j), ms::Status::missing_field, std::string("data_format.") + key);
  }
  json j = base;
  j["data_format"].erase("columns_per_frame");
  j.erase("lidar_mode");
  expect_failure(parse(j), ms::Status::missing_field, "data_format.columns_per_frame");
  j = base;
  j.erase("data_format");
  j.erase("lidar_mode");
  expect_failure(parse(j), ms::Status::missing_field, "lidar_mode");
}

TEST(OusterParse, CountsThatDisagreeAreSizeMismatches) {
  const json base = read_json(mt::rmf_owl_path());
  json j = base;
  j["data_format"]["pixel_shift_by_row"].erase(63);  // 64 altitudes but 63 shifts
  expect_failure(parse(j), ms::Status::size_mismatch, "data_format.pixel_shift_by_row has 63 entries");
  j = base;
  j["beam_azimuth_angles"].push_back(1.0);
  expect_failure(parse(j), ms::Status::size_mismatch, "beam_azimuth_angles has 65 entries");
  j = base;
  j["data_format"]["pixels_per_column"] = 32;
  expect_failure(parse(j), ms::Status::size_mismatch, "data_format.pixels_per_column is 32");
}

TEST(OusterParse, WrongTypesAndValuesAreInvalidFields) {
  const json base = read_json(mt::rmf_owl_path());
  const auto edited = [&](auto edit) {
    json j = base;
    edit(j);
    return parse(j);
  };
  expect_failure(edited([](json& j) { j["data_format"]["columns_per_frame"] = 0; j.erase("lidar_mode"); }),
                 ms::Status::invalid_field, "data_format.columns_per_frame = 0");
  expect_failure(edited([](json& j) { j["data_format"]["columns_per_frame"] = 1024; }), ms::Status::invalid_field,
                 "lidar_mode has 512");
  expect_failure(edited([](json& j) { j["data_format"]["columns_per_frame"] = "512"; }), ms::Status::invalid_field,
                 "expected a number, got string");
  expect_failure(edited([](json& j) { j["data_format"]["pixels_per_column"] = 64.5; }), ms::Status::invalid_field,
                 "data_format.pixels_per_column: expected an integer");
  expect_failure(edited([](json& j) { j["data_format"]["pixels_per_column"] = 1e12; }), ms::Status::invalid_field,
                 "data_format.pixels_per_column");
  expect_failure(edited([](json& j) { j["data_format"]["pixels_per_column"] = -64; }), ms::Status::invalid_field,
                 "data_format.pixels_per_column = -64");
  expect_failure(edited([](json& j) { j["beam_altitude_angles"][3] = nullptr; }), ms::Status::invalid_field,
                 "beam_altitude_angles[3]: expected a number, got null");
  expect_failure(edited([](json& j) { j["beam_altitude_angles"] = "45.85"; }), ms::Status::invalid_field,
                 "beam_altitude_angles: expected an array");
  expect_failure(edited([](json& j) { j["beam_altitude_angles"][0] = 95.0; }), ms::Status::invalid_field,
                 "beam_altitude_angles[0] = 95");
  expect_failure(edited([](json& j) { j["beam_azimuth_angles"][7] = -400.0; }), ms::Status::invalid_field,
                 "beam_azimuth_angles[7] = -400");
  expect_failure(edited([](json& j) { std::swap(j["beam_altitude_angles"][0], j["beam_altitude_angles"][1]); }),
                 ms::Status::invalid_field, "beam_altitude_angles[1] = 45.85 deg is above");
  expect_failure(edited([](json& j) { j["data_format"]["pixel_shift_by_row"][2] = 600; }), ms::Status::invalid_field,
                 "data_format.pixel_shift_by_row[2] = 600");
  expect_failure(edited([](json& j) { j["data_format"]["column_window"] = json::array({0, 512}); }),
                 ms::Status::invalid_field, "data_format.column_window");
  expect_failure(edited([](json& j) { j["data_format"]["column_window"] = json::array({0}); }),
                 ms::Status::invalid_field, "data_format.column_window: has 1 entries");
  expect_failure(edited([](json& j) { j["data_format"] = "fast"; }), ms::Status::invalid_field,
                 "data_format: expected an object");
  expect_failure(edited([](json& j) { j["lidar_mode"] = "fast"; }), ms::Status::invalid_field, "lidar_mode");
  expect_failure(edited([](json& j) { j["lidar_mode"] = "512x"; }), ms::Status::invalid_field, "lidar_mode");
  expect_failure(edited([](json& j) { j["lidar_to_sensor_transform"].erase(15); }), ms::Status::invalid_field,
                 "lidar_to_sensor_transform: has 15 numbers");
  expect_failure(edited([](json& j) { j["lidar_to_sensor_transform"][0] = -2.0; }), ms::Status::invalid_field,
                 "lidar_to_sensor_transform: rotation is not orthonormal");
  expect_failure(edited([](json& j) { j["lidar_to_sensor_transform"][12] = 1.0; }), ms::Status::invalid_field,
                 "lidar_to_sensor_transform: bottom row");
  expect_failure(edited([](json& j) { j["lidar_origin_to_beam_origin_mm"] = true; }), ms::Status::invalid_field,
                 "lidar_origin_to_beam_origin_mm: expected a number, got boolean");
  expect_failure(edited([](json& j) { j["udp_port_lidar"] = 70000; }), ms::Status::invalid_field,
                 "udp_port_lidar = 70000");
  expect_failure(edited([](json& j) { j["prod_line"] = 64; }), ms::Status::invalid_field, "prod_line");
  // Every altitude the same: an uncalibrated sensor (Ouster's complete_but_all_zeros test file).
  expect_failure(edited([](json& j) { for (auto& a : j["beam_altitude_angles"]) a = 0.0; }),
                 ms::Status::invalid_field, "all 64 beams at 0 deg");
}

TEST(OusterParse, OverflowingNumbersAreRefused) {
  // JSON has no NaN or infinity; an overflowing literal must not sneak one in.
  std::string text = mt::read_text(mt::rmf_owl_path());
  const auto at = text.find("45.85");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 5, "1e999");
  const auto r = ms::parse_ouster_metadata(text, "inf.json");
  EXPECT_FALSE(r.ok());
  EXPECT_TRUE(r.status == ms::Status::parse_error || r.status == ms::Status::invalid_field) << r.message;
}

TEST(OusterParse, ColumnsMayComeFromLidarModeAlone) {
  json j = read_json(mt::rmf_owl_path());
  j["data_format"].erase("columns_per_frame");
  const auto r = parse(j);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r->columns_per_frame, 512);
}

TEST(OusterParse, NestedLayoutNeedsAllItsSections) {
  const json base = read_json(mt::sample_path("os1-128-nested-2.5.0.json"));
  ASSERT_TRUE(parse(base).ok());
  for (const char* key : {"sensor_info", "beam_intrinsics", "imu_intrinsics", "lidar_intrinsics", "config_params",
                          "lidar_data_format", "calibration_status"}) {
    json j = base;
    j.erase(key);
    expect_failure(parse(j), ms::Status::missing_field, std::string("but lacks ") + key);
  }
  json j = base;
  j["beam_intrinsics"] = 3;
  expect_failure(parse(j), ms::Status::invalid_field, "beam_intrinsics: expected an object, got number");
  j = base;
  j["lidar_data_format"] = json::array();
  expect_failure(parse(j), ms::Status::invalid_field, "lidar_data_format: expected an object");
  j = base;
  j["beam_intrinsics"]["beam_altitude_angles"].erase(0);
  expect_failure(parse(j), ms::Status::size_mismatch, "beam_intrinsics.beam_altitude_angles has 127 entries");
  j = base;
  j["lidar_data_format"]["pixel_shift_by_row"][5] = "4";
  expect_failure(parse(j), ms::Status::invalid_field, "lidar_data_format.pixel_shift_by_row[5]: expected a number");
}

TEST(OusterParse, NestedBeamOffsetComesFromEitherField) {
  const json base = read_json(mt::sample_path("os1-128-nested-2.5.0.json"));
  json j = base;
  j["beam_intrinsics"].erase("beam_to_lidar_transform");
  auto r = parse(j);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_DOUBLE_EQ(r->beam_to_lidar_transform(0, 3), 15.806);
  j = base;
  j["beam_intrinsics"].erase("lidar_origin_to_beam_origin_mm");
  r = parse(j);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_DOUBLE_EQ(r->lidar_origin_to_beam_origin_mm, 15.806);
  // The udp profile falls back to config_params.
  j = base;
  j["lidar_data_format"].erase("udp_profile_lidar");
  j["config_params"]["udp_profile_lidar"] = "RNG15_RFL8_NIR8";
  r = parse(j);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r->udp_profile_lidar, "RNG15_RFL8_NIR8");
}

TEST(OusterParse, BeamToLidarZOffsetFollowsTheSdk) {
  // Newer sensors give B(2,3) ≠ 0: then n = √(B03² + B23²) and the origin is lifted by B23.
  json j = read_json(mt::sample_path("os1-128-nested-2.5.0.json"));
  j["beam_intrinsics"]["beam_to_lidar_transform"][11] = 4.0;  // row 2, column 3
  const auto r = parse(j);
  ASSERT_TRUE(r.ok()) << r.message;
  const auto g = geometry_of(r.value());
  ASSERT_TRUE(g);
  const double n_m = std::hypot(15.806, 4.0) * 1e-3;
  for (const auto& ray : g->rays) {
    const Vector3d beam_origin = ray.origin + n_m * ray.direction;
    ASSERT_NEAR(beam_origin.head<2>().norm(), 0.015806, 1e-12);
    ASSERT_NEAR(beam_origin.z(), 0.03618 + 0.004, 1e-12);
  }
}

TEST(OusterParse, AnyFieldOfAnyTypeNeverCrashes) {
  // Every member, top-level and nested, replaced by every JSON type: a value or an error, never a crash.
  const std::vector<json> replacements = {nullptr, true, -1, 1e300, "x", json::array(), json::array({1, "a"}),
                                          json::object(), json::object({{"a", 1}})};
  for (const char* file : {"sensors/os0-64-rmf-owl.json", "data/ouster-samples/os1-128-nested-2.5.0.json"}) {
    const json base = read_json((mt::shared_dir() / file).string());
    for (const auto& [key, value] : base.items()) {
      for (const auto& rep : replacements) {
        json j = base;
        j[key] = rep;
        const auto r = parse(j);
        if (!r.ok()) {
          EXPECT_FALSE(r.message.empty()) << key;
        }
        if (value.is_object()) {
          for (const auto& [inner, ignored] : value.items()) {
            json k = base;
            k[key][inner] = rep;
            const auto q = parse(k);
            if (q.ok()) {
              EXPECT_EQ(q.value().validate(), "") << key << "." << inner;
            } else {
              EXPECT_FALSE(q.message.empty()) << key << "." << inner;
            }
          }
        }
      }
    }
  }
}

TEST(OusterLoad, UnreadablePathsAreIoErrors) {
  EXPECT_EQ(ms::load_ouster_metadata("/nonexistent/metadata.json").status, ms::Status::io_error);
  EXPECT_EQ(ms::load_ouster_metadata(mt::shared_dir().string()).status, ms::Status::io_error);
  EXPECT_EQ(ms::load_ouster_metadata("").status, ms::Status::io_error);
}

TEST(OusterValidate, NamesTheMember) {
  auto m = load(mt::rmf_owl_path());
  auto bad = m;
  bad.beam_altitude_angles_deg[5] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(bad.validate().find("beam_altitude_angles_deg[5]"), std::string::npos) << bad.validate();
  EXPECT_EQ(ms::make_geometry(bad).status, ms::Status::invalid_field);
  bad = m;
  bad.beam_azimuth_angles_deg[2] = std::numeric_limits<double>::infinity();
  EXPECT_NE(bad.validate().find("beam_azimuth_angles_deg[2]"), std::string::npos) << bad.validate();
  bad = m;
  bad.pixels_per_column = 0;
  EXPECT_NE(bad.validate().find("pixels_per_column = 0"), std::string::npos) << bad.validate();
  bad = m;
  bad.columns_per_frame = 0;
  EXPECT_NE(bad.validate().find("columns_per_frame = 0"), std::string::npos) << bad.validate();
  bad = m;
  bad.pixel_shift_by_row.pop_back();
  EXPECT_NE(bad.validate().find("pixel_shift_by_row has 63 entries"), std::string::npos) << bad.validate();
  EXPECT_EQ(ms::make_geometry(bad).status, ms::Status::size_mismatch);
  bad = m;
  bad.lidar_origin_to_beam_origin_mm = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(bad.validate().find("lidar_origin_to_beam_origin_mm"), std::string::npos) << bad.validate();
  bad = m;
  bad.beam_to_lidar_transform(0, 3) = std::numeric_limits<double>::infinity();
  EXPECT_NE(bad.validate().find("beam_to_lidar_transform"), std::string::npos) << bad.validate();
  bad = m;
  bad.lidar_to_sensor_transform(0, 1) = 0.5;
  EXPECT_NE(bad.validate().find("lidar_to_sensor_transform"), std::string::npos) << bad.validate();
  bad = m;
  bad.column_window_last = 512;
  EXPECT_NE(bad.validate().find("column_window"), std::string::npos) << bad.validate();
  bad = m;
  bad.udp_port_lidar = -1;
  EXPECT_NE(bad.validate().find("udp_port_lidar"), std::string::npos) << bad.validate();
}

// ---- the nominal profile and other column counts ----

TEST(OusterNominal, UniformBeamsOverPlusMinus45Degrees) {
  const auto m = ms::nominal_os0_64();
  ASSERT_TRUE(m.ok()) << m.message;
  EXPECT_EQ(m->columns_per_frame, 1024);
  EXPECT_EQ(m->pixels_per_column, 64);
  EXPECT_EQ(m->source, "builtin:nominal-os0-64");
  EXPECT_EQ(m->validate(), "");
  const auto g = geometry_of(m.value());
  ASSERT_TRUE(g);
  ASSERT_EQ(g->rows, 64);
  ASSERT_EQ(g->cols, 1024);
  EXPECT_EQ(g->validate(), "");
  for (int r = 0; r < 64; ++r) {
    EXPECT_NEAR(elevation_deg(g->ray(r, 0).direction), 45.0 - 90.0 * r / 63.0, 1e-9);
  }
  for (const auto& ray : g->rays) ASSERT_EQ(ray.origin, Vector3d::Zero());
  EXPECT_LT(worst_column_spread(*g), 1e-9);
}

TEST(OusterNominal, ColumnsFaceLikeARealOuster) {
  // Column W/2 looks forward (+x), W/4 left (+y), 0 backwards, 3W/4 right: as the real file's do.
  const auto g = geometry_of(ms::nominal_os0_64(1024).value());
  ASSERT_TRUE(g);
  const double c45 = std::cos(kPi / 4);
  EXPECT_LT((g->ray(0, 256).direction - Vector3d(0, c45, c45)).norm(), 1e-12);
  EXPECT_LT((g->ray(0, 512).direction - Vector3d(c45, 0, c45)).norm(), 1e-12);
  EXPECT_LT((g->ray(0, 0).direction - Vector3d(-c45, 0, c45)).norm(), 1e-12);
  EXPECT_LT((g->ray(63, 768).direction - Vector3d(0, -c45, -c45)).norm(), 1e-12);
  const auto real = geometry_of(load(mt::rmf_owl_path()));
  ASSERT_TRUE(real);
  const Vector3d& d = real->ray(32, 256).direction;  // destaggered column W/2 of the real file
  EXPECT_NEAR(std::atan2(d.y(), d.x()), 0.0, 2.0 * 2.0 * kPi / 512);
}

TEST(OusterNominal, ColumnCountsAreSelectable) {
  for (int w : {512, 1024, 2048}) {
    const auto m = ms::nominal_os0_64(w);
    ASSERT_TRUE(m.ok()) << m.message;
    EXPECT_EQ(m->columns_per_frame, w);
    EXPECT_EQ(m->column_window_last, w - 1);
    const auto g = geometry_of(m.value());
    ASSERT_TRUE(g);
    EXPECT_EQ(g->cols, w);
  }
  for (int w : {0, -1024, 1000, 4096}) {
    const auto m = ms::nominal_os0_64(w);
    EXPECT_EQ(m.status, ms::Status::invalid_argument) << w;
    EXPECT_NE(m.message.find("columns"), std::string::npos);
  }
}

TEST(OusterColumns, RealFileAt1024And2048StaysAligned) {
  const auto m = load(mt::rmf_owl_path());
  for (int w : {1024, 2048}) {
    const auto m2 = ms::with_columns(m, w);
    ASSERT_TRUE(m2.ok()) << m2.message;
    EXPECT_EQ(m2->columns_per_frame, w);
    EXPECT_EQ(m2->column_window_first, 0);
    EXPECT_EQ(m2->column_window_last, w - 1);
    EXPECT_EQ(m2->beam_altitude_angles_deg, m.beam_altitude_angles_deg);
    EXPECT_EQ(m2->beam_azimuth_angles_deg, m.beam_azimuth_angles_deg);
    // The firmware's rule: round(azimuth · W / 360) (this unit's offset K is 0).
    for (std::size_t r = 0; r < 64; ++r) {
      EXPECT_EQ(m2->pixel_shift_by_row[r], std::lround(m.beam_azimuth_angles_deg[r] * w / 360.0)) << r;
    }
    const auto g = geometry_of(m2.value());
    ASSERT_TRUE(g);
    EXPECT_EQ(g->cols, w);
    EXPECT_LT(worst_column_spread(*g), 1.0);
  }
  // Back to 512: the file's own table.
  const auto back = ms::with_columns(ms::with_columns(m, 2048).value(), 512);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->pixel_shift_by_row, m.pixel_shift_by_row);
}

TEST(OusterColumns, OffsetTablesKeepTheirOffsetAndOtherTablesScale) {
  // os0-128-street: shift = round(az · W / 360) + 32 at 1024 → + 16 at 512.
  const auto street = load(mt::sample_path("os0-128-street-1024x10.json"));
  const auto half = ms::with_columns(street, 512);
  ASSERT_TRUE(half.ok()) << half.message;
  for (std::size_t r = 0; r < 128; ++r) {
    EXPECT_EQ(half->pixel_shift_by_row[r], std::lround(street.beam_azimuth_angles_deg[r] * 512 / 360.0) + 16) << r;
  }
  const auto g = geometry_of(half.value());
  ASSERT_TRUE(g);
  EXPECT_LT(worst_column_spread(*g), 1.0);
  // The firmware-1.x defaults are not of that form: scaled, 18 → 36 at 2048.
  const auto fw1 = load(mt::sample_path("os1-64-legacy-1.12.json"));
  const auto wide = ms::with_columns(fw1, 2048);
  ASSERT_TRUE(wide.ok());
  EXPECT_EQ((std::vector<int>(wide->pixel_shift_by_row.begin(), wide->pixel_shift_by_row.begin() + 4)),
            (std::vector<int>{36, 24, 12, 0}));
  // A partial column window keeps covering the same azimuths.
  const auto nested = load(mt::sample_path("os1-128-nested-2.5.0.json"));
  const auto n512 = ms::with_columns(nested, 512);
  ASSERT_TRUE(n512.ok());
  EXPECT_EQ(n512->column_window_first, 456);
  EXPECT_EQ(n512->column_window_last, 511);
  const auto n2048 = ms::with_columns(nested, 2048);
  ASSERT_TRUE(n2048.ok());
  EXPECT_EQ(n2048->column_window_first, 1824);
  EXPECT_EQ(n2048->column_window_last, 2045);
}

TEST(OusterColumns, BadRequestsAreErrors) {
  const auto m = load(mt::rmf_owl_path());
  EXPECT_EQ(ms::with_columns(m, 100).status, ms::Status::invalid_argument);
  EXPECT_EQ(ms::with_columns(m, 0).status, ms::Status::invalid_argument);
  auto bad = m;
  bad.pixel_shift_by_row.pop_back();
  EXPECT_EQ(ms::with_columns(bad, 1024).status, ms::Status::size_mismatch);
}

// ---- staggering ----

// REQ: SEN-001
TEST(OusterStagger, DestaggerMovesColumnsRightByTheShift) {
  // ouster-sdk destagger: out(r, (c + shift[r]) mod W) = in(r, c).
  const int h = 3;
  const int w = 8;
  std::vector<int> img(static_cast<std::size_t>(h * w), 0);
  img[0 * w + 6] = 1;  // row 0, shift 3 → column 1
  img[1 * w + 0] = 2;  // row 1, shift −2 → column 6
  img[2 * w + 5] = 3;  // row 2, shift 11 (≡ 3) → column 0
  const auto out = ms::destagger(img, h, w, {3, -2, 11});
  ASSERT_EQ(out.size(), img.size());
  EXPECT_EQ(out[0 * w + 1], 1);
  EXPECT_EQ(out[1 * w + 6], 2);
  EXPECT_EQ(out[2 * w + 0], 3);
  EXPECT_EQ(std::count(out.begin(), out.end(), 0), h * w - 3);
}

TEST(OusterStagger, StaggerAndDestaggerAreInverse) {
  const auto m = load(mt::rmf_owl_path());
  const int h = m.pixels_per_column;
  const int w = m.columns_per_frame;
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0.0f, 50.0f);
  std::vector<float> img(static_cast<std::size_t>(h * w));
  for (auto& v : img) v = u(rng);
  for (std::vector<int> shifts : {m.pixel_shift_by_row, std::vector<int>(64, 0), std::vector<int>(64, -700),
                                  std::vector<int>(64, 1537)}) {
    EXPECT_EQ(ms::destagger(ms::stagger(img, h, w, shifts), h, w, shifts), img);
    EXPECT_EQ(ms::stagger(ms::destagger(img, h, w, shifts), h, w, shifts), img);
  }
  EXPECT_NE(ms::destagger(img, h, w, m.pixel_shift_by_row), img);
}

TEST(OusterStagger, WrongSizesGiveEmpty) {
  const std::vector<int> img(12, 1);
  EXPECT_TRUE(ms::destagger(img, 3, 4, {0, 0}).empty());
  EXPECT_TRUE(ms::destagger(img, 3, 5, {0, 0, 0}).empty());
  EXPECT_TRUE(ms::stagger(img, 0, 4, {}).empty());
  EXPECT_TRUE(ms::stagger(img, 4, -3, {0, 0, 0, 0}).empty());
}

// ---- what firmware before 2.0 and Ouster Studio wrote: the SDK loads it, so must we ----

namespace {

/// 64 beams from +16.5° down in 0.5° steps, azimuths alternating ±3°: a plausible firmware-1.x table.
json beam_table(const char* what) {
  json a = json::array();
  for (int r = 0; r < 64; ++r) a.push_back(std::string(what) == "alt" ? 16.5 - 0.5 * r : (r % 2 == 0 ? 3.0 : -3.0));
  return a;
}

/// A flat firmware-1.13 file: angles, lidar_mode, prod_line, lidar_to_sensor_transform, nothing else.
json flat_fw113(const std::string& prod_line) {
  return json{{"prod_line", prod_line},
              {"lidar_mode", "1024x10"},
              {"beam_altitude_angles", beam_table("alt")},
              {"beam_azimuth_angles", beam_table("az")},
              {"lidar_to_sensor_transform", {-1, 0, 0, 0, 0, -1, 0, 0, 0, 0, 1, 36.18, 0, 0, 0, 1}}};
}

/// A nested firmware-1.12 file: the sensor answered the data-format and calibration commands with
/// its error string, and the beam intrinsics hold only the angles.
json nested_fw112() {
  const std::string error = "error: Command not recognized.";
  return json{{"sensor_info", {{"prod_line", "OS-1-64"}, {"build_rev", "v1.12.0"}}},
              {"beam_intrinsics", {{"beam_altitude_angles", beam_table("alt")}, {"beam_azimuth_angles", beam_table("az")}}},
              {"imu_intrinsics", {{"imu_to_sensor_transform", {1, 0, 0, 6.253, 0, 1, 0, -11.775, 0, 0, 1, 7.645, 0, 0, 0, 1}}}},
              {"lidar_intrinsics", {{"lidar_to_sensor_transform", {-1, 0, 0, 0, 0, -1, 0, 0, 0, 0, 1, 36.18, 0, 0, 0, 1}}}},
              {"config_params", {{"lidar_mode", "1024x10"}, {"udp_port_lidar", 60823}}},
              {"lidar_data_format", error},
              {"calibration_status", error}};
}

void expect_firmware1_format(const ms::OusterMetadata& m) {
  EXPECT_EQ(m.pixels_per_column, 64);
  EXPECT_EQ(m.columns_per_frame, 1024);
  ASSERT_EQ(m.pixel_shift_by_row.size(), 64u);
  for (std::size_t r = 0; r < 64; ++r) EXPECT_EQ(m.pixel_shift_by_row[r], (std::vector<int>{18, 12, 6, 0})[r % 4]) << r;
  EXPECT_EQ(m.column_window_first, 0);
  EXPECT_EQ(m.column_window_last, 1023);
  EXPECT_EQ(m.columns_per_packet, 16);
  EXPECT_EQ(m.udp_profile_lidar, "LEGACY");
  EXPECT_TRUE(m.unused_beams.empty());
  EXPECT_EQ(m.validate(), "");
  EXPECT_TRUE(ms::make_geometry(m).ok());
}

/// 64-entry tables of a 16- or 32-beam sensor: only rows r with r % step == step − 1 are real.
json with_unused_channels(json j, int step) {
  for (int r = 0; r < 64; ++r) {
    if (r % step != step - 1) {
      j["beam_altitude_angles"][static_cast<std::size_t>(r)] = 0;
      j["beam_azimuth_angles"][static_cast<std::size_t>(r)] = 0;
    }
  }
  return j;
}

}  // namespace

// REQ: SEN-002
TEST(OusterFirmware1, NestedErrorReplyAsDataFormatGetsTheDefaultsOfLidarMode) {
  const auto r = parse(nested_fw112());
  ASSERT_TRUE(r.ok()) << r.message;
  expect_firmware1_format(r.value());
  EXPECT_EQ(r->prod_line, "OS-1-64");
  EXPECT_DOUBLE_EQ(r->lidar_origin_to_beam_origin_mm, 15.806);  // Neither n nor B given: OS-1's default.
  EXPECT_DOUBLE_EQ(r->beam_to_lidar_transform(0, 3), 15.806);
  EXPECT_EQ(r->udp_port_lidar, 60823);
  // The defaults need lidar_mode.
  json j = nested_fw112();
  j["config_params"].erase("lidar_mode");
  expect_failure(parse(j), ms::Status::missing_field, "config_params.lidar_mode");
  // Only the sensor's error reply stands in for a data format; other strings are still refused.
  j = nested_fw112();
  j["lidar_data_format"] = "fast";
  expect_failure(parse(j), ms::Status::invalid_field, "lidar_data_format: expected an object, got string");
}

TEST(OusterFirmware1, FlatErrorReplyAsDataFormatGetsTheDefaultsOfLidarMode) {
  json j = flat_fw113("OS-1-64");
  j["data_format"] = "error: Command not recognized.";
  const auto r = parse(j);
  ASSERT_TRUE(r.ok()) << r.message;
  expect_firmware1_format(r.value());
  j["lidar_mode"] = "640x10";
  expect_failure(parse(j), ms::Status::invalid_field, "lidar_mode");
}

// REQ: SEN-002
TEST(OusterFirmware1, SixteenAndThirtyTwoBeamSensorsListingZeroForUnusedChannelsLoad) {
  for (const auto& [prod_line, step] : {std::pair{"OS-1-16-A0", 4}, std::pair{"OS-1-32-A02", 2}}) {
    const json j = with_unused_channels(flat_fw113(prod_line), step);
    const auto r = parse(j);
    ASSERT_TRUE(r.ok()) << prod_line << ": " << r.message;
    const ms::OusterMetadata& m = r.value();
    EXPECT_EQ(m.pixels_per_column, 64) << prod_line;  // The packets of firmware 1.x carry 64 channels.
    ASSERT_EQ(m.unused_beams.size(), static_cast<std::size_t>(64 - 64 / step)) << prod_line;
    for (int row : m.unused_beams) {
      EXPECT_NE(row % step, step - 1) << prod_line << " row " << row;
      // The angles of the next real beam below.
      const auto real = static_cast<std::size_t>(row + (step - 1 - row % step));
      EXPECT_EQ(m.beam_altitude_angles_deg[static_cast<std::size_t>(row)], 16.5 - 0.5 * static_cast<double>(real));
      EXPECT_EQ(m.beam_azimuth_angles_deg[static_cast<std::size_t>(row)], j["beam_azimuth_angles"][real].get<double>());
    }
    for (int row = step - 1; row < 64; row += step) {  // The real beams keep their calibration.
      const auto ri = static_cast<std::size_t>(row);
      EXPECT_EQ(m.beam_altitude_angles_deg[ri], j["beam_altitude_angles"][ri].get<double>());
    }
    EXPECT_EQ(m.validate(), "") << prod_line;
    const auto g = ms::make_geometry(m);
    ASSERT_TRUE(g.ok()) << g.message;
    EXPECT_EQ(g.value()->validate(), "");
  }
  // The last rows unused: they take the beam above.
  json j = flat_fw113("OS-1-32-U0");
  for (std::size_t r = 32; r < 64; ++r) j["beam_altitude_angles"][r] = j["beam_azimuth_angles"][r] = 0;
  const auto r = parse(j);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r->unused_beams.front(), 32);
  EXPECT_EQ(r->beam_altitude_angles_deg[63], 16.5 - 0.5 * 31);
}

TEST(OusterFirmware1, ZeroBeamsThatTheProductLineDoesNotExplainAreStillRefused) {
  // No product line, or one whose beam count does not match the zeros: an out-of-order table.
  json j = with_unused_channels(flat_fw113("OS-1-16-A0"), 4);
  j.erase("prod_line");
  expect_failure(parse(j), ms::Status::invalid_field, "beam_altitude_angles[3] = 15 deg is above [2] = 0 deg");
  j["prod_line"] = "OS-1-32-A02";
  expect_failure(parse(j), ms::Status::invalid_field, "is above");
  j["prod_line"] = "OS-1-64";
  expect_failure(parse(j), ms::Status::invalid_field, "is above");
  // validate() checks the rows.
  auto m = parse(with_unused_channels(flat_fw113("OS-1-16-A0"), 4)).value();
  m.unused_beams.push_back(2);
  EXPECT_NE(m.validate().find("unused_beams[48] = 2"), std::string::npos) << m.validate();
}

TEST(OusterReducedConfig, MissingLidarToSensorTransformIsTheSdkDefault) {
  // Ouster Studio's reduced "sensor config": only the beam angles and the lidar mode.
  const json j{{"beam_altitude_angles", beam_table("alt")}, {"beam_azimuth_angles", beam_table("az")},
               {"lidar_mode", "2048x10"}};
  const auto r = parse(j);
  ASSERT_TRUE(r.ok()) << r.message;
  Eigen::Matrix4d expected;
  expected << -1, 0, 0, 0, 0, -1, 0, 0, 0, 0, 1, 36.18, 0, 0, 0, 1;
  EXPECT_EQ(r->lidar_to_sensor_transform, expected);
  EXPECT_EQ(r->columns_per_frame, 2048);
  EXPECT_EQ(r->pixels_per_column, 64);
  EXPECT_EQ(r->udp_port_lidar, 7502);
  EXPECT_EQ(r->udp_profile_lidar, "LEGACY");
  EXPECT_DOUBLE_EQ(r->lidar_origin_to_beam_origin_mm, 12.163);  // No product line: the SDK's Gen-1 default.
  EXPECT_TRUE(ms::make_geometry(r.value()).ok());
  // The nested layout defaults it the same way.
  json n = nested_fw112();
  n["lidar_intrinsics"].erase("lidar_to_sensor_transform");
  const auto q = parse(n);
  ASSERT_TRUE(q.ok()) << q.message;
  EXPECT_EQ(q->lidar_to_sensor_transform, expected);
}

// REQ: SEN-002
TEST(OusterReducedConfig, SharedFirmware20SampleLoads) {
  // os1-64-fw20-1024x10.json: the metadata of os1-64-fw20-1024x10.pcap (LEGACY packets on port 7502).
  const auto m = load(mt::sample_path("os1-64-fw20-1024x10.json"));
  EXPECT_EQ(m.pixels_per_column, 64);
  EXPECT_EQ(m.columns_per_frame, 1024);
  EXPECT_EQ(m.columns_per_packet, 16);
  EXPECT_EQ(m.udp_profile_lidar, "LEGACY");
  EXPECT_EQ(m.udp_port_lidar, 7502);
  EXPECT_DOUBLE_EQ(m.lidar_to_sensor_transform(0, 0), -1.0);
  EXPECT_DOUBLE_EQ(m.lidar_to_sensor_transform(2, 3), 36.18);
  EXPECT_NEAR(m.beam_altitude_angles_deg.front(), 16.46, 1e-12);
  const auto g = geometry_of(m);
  ASSERT_TRUE(g);
  EXPECT_EQ(g->validate(), "");
  EXPECT_LT(worst_column_spread(*g), 1.5);  // The firmware-1.x default shifts: generic, not this unit's.
}

// ---- every metadata file the Ouster SDK's own tests load (firmware 1.12 to 3.0) ----

// REQ: SEN-002
TEST(OusterSdkFiles, EveryFileInTheDirectoryLoads) {
  // The SDK's test files are not in this repository: point MANHOLE_OUSTER_SDK_METADATA_DIR at a
  // directory of them (ouster-sdk tests/metadata/*.json and tests/pcaps/*.json, without the digests).
  const char* dir = std::getenv("MANHOLE_OUSTER_SDK_METADATA_DIR");
  if (dir == nullptr || *dir == '\0') GTEST_SKIP() << "MANHOLE_OUSTER_SDK_METADATA_DIR is not set";
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.is_regular_file() && entry.path().extension() == ".json") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  ASSERT_FALSE(files.empty()) << "no *.json in " << dir;
  int loaded = 0;
  for (const auto& file : files) {
    const auto m = ms::load_ouster_metadata(file.string());
    EXPECT_TRUE(m.ok()) << m.message;
    if (!m.ok()) continue;
    ++loaded;
    EXPECT_EQ(m->validate(), "") << file;
    const auto g = ms::make_geometry(m.value());
    EXPECT_TRUE(g.ok()) << file << ": " << g.message;
  }
  std::cout << loaded << " of " << files.size() << " files in " << dir << " load\n";
}
