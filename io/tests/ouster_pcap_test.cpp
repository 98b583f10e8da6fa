// SPDX-License-Identifier: GPL-3.0-or-later
// Ouster recordings: the real sample recordings of ../shared/data/ouster-samples/ decode exactly as
// Ouster's SDK decodes them (its own MD5 digests of the staggered fields), frames assemble by frame id,
// damaged input is counted and never read out of bounds, and simulated frames round-trip through
// recordings of every profile.
#include <manhole/io/ouster_packets.hpp>
#include <manhole/io/ouster_pcap.hpp>
#include <manhole/sensor/ouster.hpp>

#include "test_util.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <openssl/evp.h>

#include <cstdlib>
#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <string>
#include <vector>

namespace manhole::io {
namespace {

std::string samples() {
  const char* d = std::getenv("MANHOLE_SHARED_DIR");
  return std::string(d != nullptr ? d : "../shared") + "/data/ouster-samples/";
}

sensor::OusterMetadata meta(const std::string& name) {
  auto m = sensor::load_ouster_metadata(samples() + name + ".json");
  EXPECT_TRUE(m) << m.message;
  return m.value();
}

template <class T>
std::string md5_of(const std::vector<T>& v) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int len = 0;
  EVP_Digest(v.data(), v.size() * sizeof(T), digest, &len, EVP_md5(), nullptr);
  std::ostringstream os;
  for (unsigned int i = 0; i < len; ++i) os << std::hex << std::setw(2) << std::setfill('0') << static_cast<int>(digest[i]);
  return os.str();
}

std::string golden(const std::string& name, const std::string& field) {
  std::ifstream in(samples() + name + ".digest.json");
  const auto j = nlohmann::json::parse(in);
  return j.at("scans").at(0).at(field).get<std::string>();
}

std::vector<OusterScan> read_all(const std::string& pcap, const sensor::OusterMetadata& m, PcapStats* stats = nullptr) {
  auto r = read_ouster_pcap(samples() + pcap, m, {}, stats);
  EXPECT_TRUE(r) << r.message;
  return r.value();
}

struct Golden {
  const char* name;
  int rows;
};
void PrintTo(const Golden& g, std::ostream* os) { *os << g.name; }

class RealRecording : public ::testing::TestWithParam<Golden> {};

// Ouster's own digests: scans[0].RANGE is the MD5 of the first frame's staggered RANGE as uint32 [mm].
// REQ: IO-004
TEST_P(RealRecording, DecodesExactlyAsOustersSdk) {
  const auto m = meta(GetParam().name);
  PcapStats stats;
  const auto scans = read_all(std::string(GetParam().name) + ".pcap", m, &stats);
  ASSERT_GE(scans.size(), 1u);
  const auto& s = scans[0];
  EXPECT_EQ(s.staggered.rows, GetParam().rows);
  EXPECT_TRUE(s.complete) << s.columns_received << " of " << s.columns_expected;
  EXPECT_EQ(md5_of(s.staggered.range_mm), golden(GetParam().name, "RANGE"));
  EXPECT_EQ(std::to_string(s.frame_id), golden(GetParam().name, "FRAME_ID"));
  EXPECT_EQ(stats.wrong_size, 0u);
  EXPECT_FALSE(stats.truncated);
  // The frame: destaggered, metres, the metadata's rays.
  ASSERT_EQ(s.frame.rows, GetParam().rows);
  ASSERT_EQ(s.frame.cols, 1024);
  ASSERT_TRUE(s.frame.geometry);
  auto check = sensor::check_frame(s.frame);
  EXPECT_TRUE(check) << check.message;
  const auto& shift = m.pixel_shift_by_row;
  for (int r = 0; r < s.frame.rows; r += 7) {
    for (int c = 0; c < 1024; c += 37) {
      const int sc = ((c - shift[static_cast<std::size_t>(r)]) % 1024 + 1024) % 1024;
      const auto mm = s.staggered.range_mm[static_cast<std::size_t>(r) * 1024 + static_cast<std::size_t>(sc)];
      EXPECT_FLOAT_EQ(s.frame.range_m[s.frame.index(r, c)], static_cast<float>(mm) * 0.001f);
      EXPECT_EQ(s.frame.valid[s.frame.index(r, c)], mm > 0 ? 1 : 0);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Samples, RealRecording,
                         ::testing::Values(Golden{"os0-32-hall-1024x10", 32}, Golden{"os0-128-street-1024x10", 128},
                                           Golden{"os1-32-legacy-1024x10", 32}),
                         [](const auto& param_info) {
                           std::string n = param_info.param.name;
                           for (auto& ch : n)
                             if (ch == '-') ch = '_';
                           return n;
                         });

// REQ: IO-004
TEST(OusterPcap, DualProfileSecondReturnAndSignalMatchTheDigests) {
  const auto scans = read_all("os0-32-hall-1024x10.pcap", meta("os0-32-hall-1024x10"));
  ASSERT_EQ(scans.size(), 1u);
  EXPECT_EQ(md5_of(scans[0].staggered.range2_mm), golden("os0-32-hall-1024x10", "RANGE2"));
  EXPECT_EQ(md5_of(scans[0].staggered.signal), golden("os0-32-hall-1024x10", "SIGNAL"));
  EXPECT_EQ(md5_of(scans[0].staggered.near_ir), golden("os0-32-hall-1024x10", "NEAR_IR"));
}

// REQ: IO-005
TEST(OusterPcap, ThreeFramesWithImuPacketsOnAnotherPort) {
  PcapStats stats;
  const auto scans = read_all("os1-128-with-imu-1024x10.pcap", meta("os1-128-with-imu-1024x10"), &stats);
  ASSERT_EQ(scans.size(), 3u);
  EXPECT_GT(stats.other_port, 0u);
  for (std::size_t k = 1; k < scans.size(); ++k) {
    EXPECT_EQ(scans[k].frame_id, static_cast<std::uint16_t>(scans[k - 1].frame_id + 1));
    EXPECT_EQ(scans[k].index, static_cast<int>(k));
    EXPECT_GT(scans[k].frame.timestamp_ns, scans[k - 1].frame.timestamp_ns);
  }
  EXPECT_EQ(stats.frame_id_jumps, 0u);
}

// REQ: IO-005
TEST(OusterPcap, ColumnsOutsideTheColumnWindowAreNoReturnsNotErrors) {
  const auto m = meta("os0-128-column-window-512x10");
  ASSERT_EQ(m.column_window_first, 1);
  ASSERT_EQ(m.column_window_last, 256);
  const auto scans = read_all("os0-128-column-window-512x10.pcap", m);
  ASSERT_GE(scans.size(), 1u);
  const auto& s = scans[0];
  EXPECT_EQ(s.columns_expected, 256);
  EXPECT_TRUE(s.complete) << s.columns_received;
  for (int c = 0; c < 512; ++c) {
    if (c >= 1 && c <= 256) continue;
    for (int r = 0; r < 128; ++r) ASSERT_EQ(s.staggered.range_mm[static_cast<std::size_t>(r * 512 + c)], 0u) << r << "," << c;
  }
}

// The SDK's own test expects exactly one frame, frame id 1778, from this file.
// REQ: IO-005
TEST(OusterPcap, FragmentedDatagramsAreReassembledAndOrphansDropped) {
  PcapStats stats;
  const auto scans = read_all("os2-128-ip-fragments.pcap", meta("os2-128-ip-fragments"), &stats);
  ASSERT_EQ(scans.size(), 1u);
  EXPECT_EQ(scans[0].frame_id, 1778);
  EXPECT_GT(stats.fragments, 0u);
  EXPECT_GT(stats.reassembled, 0u);
  EXPECT_GT(stats.fragments_dropped, 0u);  // the orphan first fragment
}

TEST(OusterPcap, EmptyRecordingGivesNoFrame) {
  PcapStats stats;
  const auto scans = read_all("empty.pcap", meta("empty"), &stats);
  EXPECT_TRUE(scans.empty());
  EXPECT_EQ(stats.records, 0u);
}

// REQ: IO-006
TEST(OusterPcap, ASinglePacketIsAnIncompleteFrame) {
  PcapStats stats;
  const auto scans = read_all("os0-32-hall-single-packet.pcap", meta("os0-32-hall-1024x10"), &stats);
  ASSERT_EQ(scans.size(), 1u);
  EXPECT_FALSE(scans[0].complete);
  EXPECT_EQ(scans[0].columns_received, 16);
  EXPECT_EQ(stats.frames_incomplete, 1u);
  EXPECT_EQ(stats.missing_columns, 1024u - 16u);
}

// REQ: IO-006
TEST(OusterPcap, ATruncatedFileEndsWithWhatWasRead) {
  std::ifstream in(samples() + "os0-32-hall-1024x10.pcap", std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string path = test::temp_path("truncated.pcap");
  for (std::size_t cut : {bytes.size() / 2 + 3, std::size_t{24 + 8}, std::size_t{10}}) {
    {
      std::ofstream out(path, std::ios::binary);
      out.write(bytes.data(), static_cast<std::streamsize>(cut));
    }
    PcapStats stats;
    auto r = read_ouster_pcap(path, meta("os0-32-hall-1024x10"), {}, &stats);
    if (cut < 24) {
      EXPECT_FALSE(r);  // not even a pcap header
      EXPECT_EQ(r.status, Status::io_error);
      continue;
    }
    ASSERT_TRUE(r) << r.message;
    EXPECT_TRUE(stats.truncated) << cut;
    EXPECT_FALSE(stats.last_error.empty());
    if (cut > 1000) {
      ASSERT_EQ(r.value().size(), 1u);
      EXPECT_FALSE(r.value()[0].complete);
    }
  }
}

// REQ: IO-006
TEST(OusterPcap, APacketOfTheWrongSizeIsCountedAndSkipped) {
  auto m = meta("os0-32-hall-1024x10");
  m.udp_profile_lidar = "RNG19_RFL8_SIG16_NIR16";  // 12-byte pixels: every 16-byte-pixel packet is the wrong size
  PcapStats stats;
  auto r = read_ouster_pcap(samples() + "os0-32-hall-1024x10.pcap", m, {}, &stats);
  ASSERT_TRUE(r) << r.message;
  EXPECT_TRUE(r.value().empty());
  EXPECT_EQ(stats.wrong_size, 64u);
  EXPECT_EQ(stats.lidar_packets, 0u);
}

// REQ: IO-006
TEST(OusterPackets, DecodeRefusesEveryWrongLengthWithoutReading) {
  auto L = make_packet_layout(meta("os0-32-hall-1024x10"));
  ASSERT_TRUE(L) << L.message;
  StaggeredScan s;
  s.reset(L.value());
  std::vector<std::uint8_t> p(L.value().packet_bytes() + 1, 0xFF);
  for (std::size_t n : {std::size_t{0}, std::size_t{1}, L.value().packet_bytes() - 1, L.value().packet_bytes() + 1}) {
    auto d = decode_lidar_packet(std::span<const std::uint8_t>(p.data(), n), L.value(), s);
    EXPECT_FALSE(d);
    EXPECT_EQ(d.status, Status::size_mismatch);
  }
  // Measurement ids beyond W (all bytes 0xFF) are counted, nothing written.
  auto d = decode_lidar_packet(std::span<const std::uint8_t>(p.data(), L.value().packet_bytes()), L.value(), s);
  ASSERT_TRUE(d) << d.message;
  EXPECT_EQ(d.value().columns_bad_id, 16);
  for (auto v : s.range_mm) ASSERT_EQ(v, 0u);
}

TEST(OusterPackets, UnknownProfileIsRefusedByName) {
  auto m = meta("os0-32-hall-1024x10");
  m.udp_profile_lidar = "FUSA_RNG15_RFL8_NIR8_DUAL";
  auto L = make_packet_layout(m);
  EXPECT_FALSE(L);
  EXPECT_EQ(L.status, Status::unsupported);
  EXPECT_NE(L.message.find("FUSA_RNG15_RFL8_NIR8_DUAL"), std::string::npos);
}

// Frames written as a recording and read back: the same ranges (to the profile's resolution).
class WrittenRecording : public ::testing::TestWithParam<std::tuple<std::string, bool>> {};

// REQ: IO-007
TEST_P(WrittenRecording, RoundTripsTheRanges) {
  const auto& [profile, fragment] = GetParam();
  const auto m = meta("os0-128-street-1024x10");
  const auto scans = read_all("os0-128-street-1024x10.pcap", m);
  ASSERT_EQ(scans.size(), 1u);
  std::vector<sensor::Frame> frames{scans[0].frame, scans[0].frame};
  frames[1].timestamp_ns += 100'000'000;
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("manhole_written_" + profile + (fragment ? "_frag_" : "_") + std::to_string(::getpid()) + ".pcap"))
                               .string();
  PcapWriteOptions o;
  o.profile = profile;
  o.fragment = fragment;
  o.first_frame_id = 65535;  // wraps to 0 on the second frame
  auto w = write_ouster_pcap(path, frames, m, o);
  ASSERT_TRUE(w) << w.message;
  EXPECT_EQ(w.value(), 2u * 1024u / 16u);
  auto m2 = m;
  m2.udp_profile_lidar = profile;
  PcapStats stats;
  auto r = read_ouster_pcap(path, m2, {}, &stats);
  ASSERT_TRUE(r) << r.message;
  ASSERT_EQ(r.value().size(), 2u);
  EXPECT_EQ(stats.frame_id_jumps, 0u);
  EXPECT_EQ(r.value()[1].frame_id, 0);
  if (fragment) {
    EXPECT_GT(stats.reassembled, 0u);
  }
  const std::uint32_t step = profile == "RNG15_RFL8_NIR8" ? 8 : 1;
  for (const auto& s : r.value()) {
    EXPECT_TRUE(s.complete);
    for (std::size_t i = 0; i < s.range_mm.size(); ++i) {
      const auto want = scans[0].range_mm[i];
      const auto got = s.range_mm[i];
      ASSERT_LE(got, want) << i;
      ASSERT_LT(want - got, step) << i;
    }
  }
}

// REQ: IO-007
// A frame whose valid flags do not cover its pixels is refused before anything is read or written
// (the writer read valid[i] for every range: past the end of a short vector).
TEST(OusterPcapWrite, AFrameWithTooFewValidFlagsIsRefused) {
  const auto m = meta("os0-128-street-1024x10");
  const auto scans = read_all("os0-128-street-1024x10.pcap", m);
  ASSERT_EQ(scans.size(), 1u);
  std::vector<sensor::Frame> frames{scans[0].frame};
  frames[0].valid.resize(10);
  const auto path = std::filesystem::temp_directory_path() / ("manhole_short_valid_" + std::to_string(::getpid()) + ".pcap");
  auto w = write_ouster_pcap(path.string(), frames, m, {});
  ASSERT_FALSE(w);
  EXPECT_EQ(w.status, Status::invalid_argument);
  EXPECT_NE(w.message.find("10 valid flags"), std::string::npos) << w.message;
  EXPECT_FALSE(std::filesystem::exists(path));
}

INSTANTIATE_TEST_SUITE_P(Profiles, WrittenRecording,
                         ::testing::Combine(::testing::Values("LEGACY", "RNG19_RFL8_SIG16_NIR16", "RNG19_RFL8_SIG16_NIR16_DUAL",
                                                              "RNG15_RFL8_NIR8"),
                                            ::testing::Bool()));

}  // namespace
}  // namespace manhole::io
