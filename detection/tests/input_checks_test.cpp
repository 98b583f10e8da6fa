// SPDX-License-Identifier: GPL-3.0-or-later
// The detection module's smaller entry points and their bad inputs: status names, oversized frames and
// geometries, config files too large or read back from disk, the heap setting of the real-time path.
#include <manhole/detection/allocator.hpp>
#include <manhole/detection/config_yaml.hpp>
#include <manhole/detection/detector.hpp>
#include <manhole/sensor/sensor_geometry.hpp>

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <tuple>
#include <type_traits>
#include <utility>

namespace det = manhole::detection;

namespace {

manhole::sensor::Frame small_frame(int rows, int cols) {
  manhole::sensor::Frame f;
  f.rows = rows;
  f.cols = cols;
  f.range_m.assign(f.size(), 2.0f);
  f.valid.assign(f.size(), 1);
  f.xyz.assign(f.size(), Eigen::Vector3f(2.0f, 0.0f, 0.0f));
  return f;
}

std::filesystem::path temp_file(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("manhole_detection_input_checks_" + std::to_string(::getpid()) + "_" + name);
}

}  // namespace

// REQ: DET-009
TEST(DetectionStatus, EveryStatusAndWrapModeHasItsName) {
  EXPECT_EQ(det::to_string(det::Status::ok), "ok");
  EXPECT_EQ(det::to_string(det::Status::invalid_frame), "invalid_frame");
  EXPECT_EQ(det::to_string(det::Status::invalid_config), "invalid_config");
  EXPECT_EQ(det::to_string(det::Status::size_mismatch), "size_mismatch");
  EXPECT_EQ(det::to_string(det::Status::parse_error), "parse_error");
  EXPECT_EQ(det::to_string(det::Status::unknown_key), "unknown_key");
  EXPECT_EQ(det::to_string(det::Status::io_error), "io_error");
  EXPECT_EQ(det::to_string(det::Status::not_found), "not_found");
  EXPECT_EQ(det::to_string(det::Status::capacity_exceeded), "capacity_exceeded");
  EXPECT_EQ(det::to_string(det::Status::internal_error), "internal_error");
  EXPECT_EQ(det::to_string(static_cast<det::Status>(77)), "unknown");
  EXPECT_EQ(det::to_string(det::WrapMode::automatic), "automatic");
  EXPECT_EQ(det::to_string(det::WrapMode::wrap), "wrap");
  EXPECT_EQ(det::to_string(det::WrapMode::no_wrap), "no_wrap");
  EXPECT_EQ(det::to_string(static_cast<det::WrapMode>(7)), "unknown");
}

// REQ: DET-012
TEST(DetectorConfigYaml, ConfigFilesAreReadBackAndTooLargeOnesRefused) {
  det::DetectorConfig c;
  c.wrap = det::WrapMode::wrap;
  c.plane_distance_m = 0.125;
  const auto path = temp_file("config.yaml");
  {
    std::ofstream out(path);
    out << det::to_yaml(c);
  }
  auto back = det::load_detector_config(path.string());
  ASSERT_TRUE(back.ok()) << back.message;
  EXPECT_EQ(back.value().wrap, det::WrapMode::wrap);
  EXPECT_EQ(back.value().plane_distance_m, 0.125);
  EXPECT_EQ(det::to_yaml(back.value()), det::to_yaml(c));
  // Over 1 MiB, as text and as a file: refused before YAML sees it.
  const std::string big = "# " + std::string((std::size_t{1} << 20), 'x') + "\n";
  auto text = det::parse_detector_config(big, "big.yaml");
  EXPECT_EQ(text.status, det::Status::parse_error);
  EXPECT_NE(text.message.find("big.yaml: larger than 1 MiB"), std::string::npos) << text.message;
  {
    std::ofstream out(path);
    out << big;
  }
  auto file = det::load_detector_config(path.string());
  EXPECT_EQ(file.status, det::Status::parse_error);
  EXPECT_NE(file.message.find("larger than 1 MiB"), std::string::npos) << file.message;
  std::filesystem::remove(path);
}

// mallopt changes only when freed memory goes back to the system, not what any test computes.
// AddressSanitizer's allocator replaces glibc's and refuses mallopt: there the call must say false.
TEST(Allocator, TheRealTimeHeapSettingIsAcceptedOnGlibc) {
#if defined(__SANITIZE_ADDRESS__)
  EXPECT_FALSE(det::keep_heap_for_realtime());
#elif defined(__GLIBC__)
  EXPECT_TRUE(det::keep_heap_for_realtime());
  EXPECT_TRUE(det::keep_heap_for_realtime());  // idempotent
#else
  EXPECT_FALSE(det::keep_heap_for_realtime());
#endif
}

// REQ: DET-009
TEST(Detector, OversizedFramesAndDisagreeingGeometriesAreInvalidFrames) {
  auto d = det::Detector::create();
  ASSERT_TRUE(d.ok()) << d.message;
  // Too large to allocate for: refused on the sizes alone, before the arrays are looked at.
  for (const auto& [rows, cols] : {std::pair{1, 65537}, std::pair{65537, 1}, std::pair{8193, 8193}}) {
    manhole::sensor::Frame f;
    f.rows = rows;
    f.cols = cols;
    auto r = d.value().detect(f);
    EXPECT_EQ(r.status, det::Status::invalid_frame) << rows << " x " << cols;
    EXPECT_NE(r.message.find("more than 2^26 pixels"), std::string::npos) << r.message;
  }
  // A sensor geometry of another size than the frame.
  const auto f = small_frame(4, 8);
  for (const auto& [rows, cols, rays] : {std::tuple{4, 9, 32}, std::tuple{4, 8, 31}}) {
    auto g = std::make_shared<manhole::sensor::SensorGeometry>();
    g->rows = rows;
    g->cols = cols;
    g->rays.resize(static_cast<std::size_t>(rays));
    auto with = f;
    with.geometry = g;
    auto r = d.value().detect(with);
    EXPECT_EQ(r.status, det::Status::invalid_frame);
    EXPECT_NE(r.message.find("frame: geometry is"), std::string::npos) << r.message;
  }
  // A moved-from detector (the only one without buffers: there is no public default constructor) says
  // so instead of crashing; one moved back into it works.
  static_assert(!std::is_default_constructible_v<det::Detector>);
  det::Detector kept = std::move(d).value();
  auto none = d.value().detect(f);
  EXPECT_EQ(none.status, det::Status::invalid_config);
  EXPECT_NE(none.message.find("not created"), std::string::npos) << none.message;
  d.value() = std::move(kept);
  EXPECT_TRUE(d.value().detect(f).ok());
}
