// SPDX-License-Identifier: GPL-3.0-or-later
// libFuzzer target for the Ouster recording reader: any bytes as a pcap file (link layers, IPv4
// fragments, UDP, lidar packets of the profile picked by the first byte) give frames or an error,
// never a crash or a read out of bounds. Every returned frame has the metadata's size, and its
// counters add up. A second pass decodes the bytes after the first as one lidar packet of each layout.
#include <manhole/io/ouster_packets.hpp>
#include <manhole/io/ouster_pcap.hpp>
#include <manhole/sensor/ouster.hpp>

#include "fuzz_check.hpp"

#include <array>
#include <cstdint>
#include <span>
#include <string_view>

namespace {

namespace mio = manhole::io;

// The layouts of the sample recordings: LEGACY 32 x 1024 (OS1-32), RNG19_RFL8_SIG16_NIR16 64 x 1024,
// RNG19_RFL8_SIG16_NIR16_DUAL 32 x 1024 (the hall), RNG15_RFL8_NIR8 128 x 1024 (the street).
const manhole::sensor::OusterMetadata& metadata(int k) {
  static const auto all = [] {
    std::array<manhole::sensor::OusterMetadata, 4> m;
    const std::array<const char*, 4> profiles{"LEGACY", "RNG19_RFL8_SIG16_NIR16", "RNG19_RFL8_SIG16_NIR16_DUAL", "RNG15_RFL8_NIR8"};
    const std::array<int, 4> beams{32, 64, 32, 128};
    for (std::size_t i = 0; i < m.size(); ++i) {
      auto nominal = manhole::sensor::nominal_os0_64(1024);
      MANHOLE_FUZZ_CHECK(nominal);
      m[i] = nominal.value();
      const int h = beams[i];
      m[i].pixels_per_column = h;
      m[i].beam_altitude_angles_deg.resize(static_cast<std::size_t>(h));
      for (int r = 0; r < h; ++r) m[i].beam_altitude_angles_deg[static_cast<std::size_t>(r)] = 45.0 - 90.0 * r / (h - 1);
      m[i].beam_azimuth_angles_deg.assign(static_cast<std::size_t>(h), 0.0);
      m[i].pixel_shift_by_row.assign(static_cast<std::size_t>(h), 0);
      m[i].udp_profile_lidar = profiles[i];
      m[i].udp_port_lidar = 7502;
      MANHOLE_FUZZ_CHECK(m[i].validate().empty());
    }
    return m;
  }();
  return all[static_cast<std::size_t>(k) % all.size()];
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const auto& m = metadata(data[0]);
  const std::string_view bytes(reinterpret_cast<const char*>(data + 1), size - 1);
  mio::PcapStats stats;
  mio::PcapReaderConfig config;
  config.udp_port = (data[0] & 0x10) != 0 ? 0 : -1;  // any port, or the metadata's
  auto r = mio::read_ouster_pcap_bytes(bytes, m, config, &stats);
  if (r) {
    MANHOLE_FUZZ_CHECK(stats.frames == r.value().size());
    for (const auto& s : r.value()) {
      MANHOLE_FUZZ_CHECK(s.frame.rows == m.pixels_per_column && s.frame.cols == m.columns_per_frame);
      MANHOLE_FUZZ_CHECK(s.range_mm.size() == static_cast<std::size_t>(m.pixels_per_column * m.columns_per_frame));
      MANHOLE_FUZZ_CHECK(s.columns_received <= s.columns_expected);
      MANHOLE_FUZZ_CHECK(s.complete == (s.columns_received == s.columns_expected));
    }
    MANHOLE_FUZZ_CHECK(stats.frames_incomplete <= stats.frames);
  }
  // The same bytes as one packet of each layout.
  for (int k = 0; k < 4; ++k) {
    auto L = mio::make_packet_layout(metadata(k));
    MANHOLE_FUZZ_CHECK(L);
    mio::StaggeredScan scan;
    scan.reset(L.value());
    auto d = mio::decode_lidar_packet(std::span<const std::uint8_t>(data + 1, size - 1), L.value(), scan);
    if (!d) {
      MANHOLE_FUZZ_CHECK(size - 1 != L.value().packet_bytes());
      continue;
    }
    MANHOLE_FUZZ_CHECK(d.value().columns_valid + d.value().columns_invalid + d.value().columns_bad_id + d.value().columns_other_frame ==
                       L.value().columns_per_packet);
  }
  return 0;
}
