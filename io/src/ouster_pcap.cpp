// SPDX-License-Identifier: GPL-3.0-or-later
// Ouster recordings through libpcap: link layers, IPv4 reassembly, UDP, frame assembly.
#include <manhole/io/ouster_pcap.hpp>

#include <pcap/pcap.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <deque>
#include <limits>
#include <new>
#include <utility>

namespace manhole::io {
namespace {

inline std::uint32_t be16(const std::uint8_t* p) noexcept { return (std::uint32_t{p[0]} << 8) | p[1]; }
inline std::uint32_t be32(const std::uint8_t* p) noexcept {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) | p[3];
}

// One IPv4 datagram waiting for its fragments.
struct Pending {
  std::uint32_t src = 0, dst = 0;
  std::uint16_t id = 0;
  std::uint8_t protocol = 0;
  std::vector<std::uint8_t> bytes;                  // the IP payload as far as known
  std::vector<std::pair<std::size_t, std::size_t>> have;  // received [begin, end) ranges
  std::size_t total = 0;                            // payload length once the last fragment arrived
  bool have_last = false;
  std::uint64_t count = 0;                          // fragments held
  [[nodiscard]] bool complete() const {
    if (!have_last) return false;
    std::size_t covered = 0;
    for (const auto& [b, e] : have) {  // kept sorted and disjoint
      if (b > covered) return false;
      covered = std::max(covered, e);
    }
    return covered >= total;
  }
  [[nodiscard]] bool overlaps(std::size_t b, std::size_t e) const {
    for (const auto& [hb, he] : have)
      if (b < he && hb < e) return true;
    return false;
  }
};

}  // namespace

std::string PcapReaderConfig::validate() const {
  if (udp_port < -1 || udp_port > 65535) return "udp_port " + std::to_string(udp_port) + ": must be -1, 0 or a port 1..65535";
  if (max_pending_datagrams < 1 || max_pending_datagrams > 4096)
    return "max_pending_datagrams " + std::to_string(max_pending_datagrams) + ": must be in 1..4096";
  return {};
}

struct OusterPcapReader::Impl {
  pcap_t* pcap = nullptr;
  int link = 0;
  int port = 0;
  int max_pending = 64;
  sensor::OusterMetadata meta;
  std::shared_ptr<const sensor::SensorGeometry> geometry;
  PacketLayout layout;
  PcapStats stats;
  std::deque<Pending> pending;
  StaggeredScan scan;
  bool have_frame = false;
  std::uint16_t frame_id = 0;
  bool have_previous_id = false;
  std::uint16_t previous_id = 0;
  int frames_out = 0;
  bool eof = false;
  std::optional<OusterScan> ready;
  std::vector<std::uint8_t> datagram;  // a reassembled datagram's IP payload

  ~Impl() {
    if (pcap != nullptr) pcap_close(pcap);
  }

  // The IPv4 packet in a link-layer record, or null.
  const std::uint8_t* ip_of(const std::uint8_t* d, std::size_t n, std::size_t& ip_len) const {
    std::size_t off = 0;
    std::uint32_t ethertype = 0;
    switch (link) {
      case DLT_EN10MB:
        if (n < 14) return nullptr;
        ethertype = be16(d + 12);
        off = 14;
        while ((ethertype == 0x8100 || ethertype == 0x88A8) && n >= off + 4) {  // VLAN tags
          ethertype = be16(d + off + 2);
          off += 4;
        }
        if (ethertype != 0x0800) return nullptr;
        break;
      case DLT_LINUX_SLL:
        if (n < 16) return nullptr;
        if (be16(d + 14) != 0x0800) return nullptr;
        off = 16;
        break;
      case DLT_NULL:
        if (n < 4) return nullptr;
        if (d[0] != 2 && d[3] != 2) return nullptr;  // AF_INET in either byte order
        off = 4;
        break;
      default:  // DLT_RAW
        off = 0;
        break;
    }
    if (n <= off) return nullptr;
    ip_len = n - off;
    return d + off;
  }

  // Hands a complete UDP datagram (IP payload) to the frame assembly.
  void udp(const std::uint8_t* u, std::size_t n) {
    if (n < 8) {
      ++stats.malformed;
      return;
    }
    const std::uint32_t dport = be16(u + 2);
    const std::size_t ulen = be16(u + 4);
    if (port != 0 && dport != static_cast<std::uint32_t>(port)) {
      ++stats.other_port;
      return;
    }
    std::size_t payload = n - 8;
    if (ulen >= 8 && ulen - 8 < payload) payload = ulen - 8;  // Ethernet padding after a short datagram
    lidar(std::span<const std::uint8_t>(u + 8, payload));
  }

  void lidar(std::span<const std::uint8_t> p) {
    auto fid = packet_frame_id(p, layout);
    if (!fid) {
      ++stats.wrong_size;
      return;
    }
    if (have_frame && fid.value() != frame_id) finish();
    if (!have_frame) {
      scan.reset(layout);
      have_frame = true;
      frame_id = fid.value();
      if (have_previous_id && frame_id != static_cast<std::uint16_t>(previous_id + 1)) ++stats.frame_id_jumps;
      have_previous_id = true;
      previous_id = frame_id;
    }
    auto dec = decode_lidar_packet(p, layout, scan);
    if (!dec) {
      ++stats.wrong_size;
      return;
    }
    ++stats.lidar_packets;
    stats.invalid_columns += static_cast<std::uint64_t>(dec.value().columns_invalid);
    stats.bad_measurement_id += static_cast<std::uint64_t>(dec.value().columns_bad_id);
    stats.other_frame_columns += static_cast<std::uint64_t>(dec.value().columns_other_frame);
  }

  void ipv4(const std::uint8_t* ip, std::size_t n) {
    if (n < 20 || (ip[0] >> 4) != 4) {
      ++stats.not_udp;
      return;
    }
    const std::size_t ihl = static_cast<std::size_t>(ip[0] & 0x0F) * 4;
    const std::size_t total = be16(ip + 2);
    if (ihl < 20 || total < ihl || n < ihl) {
      ++stats.malformed;
      return;
    }
    const std::size_t len = std::min(n, total) - ihl;  // the IP payload present
    if (total > n) {  // cut short by the capture: nothing reliable in it
      ++stats.malformed;
      return;
    }
    if (ip[9] != 17) {
      ++stats.not_udp;
      return;
    }
    const std::uint32_t flags_offset = be16(ip + 6);
    const bool more = (flags_offset & 0x2000u) != 0;
    const std::size_t offset = static_cast<std::size_t>(flags_offset & 0x1FFFu) * 8;
    const std::uint8_t* payload = ip + ihl;
    if (!more && offset == 0) {
      udp(payload, len);
      return;
    }
    ++stats.fragments;
    fragment(be32(ip + 12), be32(ip + 16), static_cast<std::uint16_t>(be16(ip + 4)), ip[9], offset, more, payload, len);
  }

  void drop(Pending& e) { stats.fragments_dropped += e.count; }

  void fragment(std::uint32_t src, std::uint32_t dst, std::uint16_t id, std::uint8_t proto, std::size_t offset, bool more,
                const std::uint8_t* data, std::size_t len) {
    const std::size_t end = offset + len;
    if (end > 65535 || (more && len % 8 != 0)) {
      ++stats.fragments_dropped;
      return;
    }
    auto it = std::find_if(pending.begin(), pending.end(), [&](const Pending& e) {
      return e.src == src && e.dst == dst && e.id == id && e.protocol == proto;
    });
    // A fragment that overlaps what the entry holds (identification numbers repeat) starts a new
    // datagram: the old one was an orphan.
    if (it != pending.end() && it->overlaps(offset, end)) {
      drop(*it);
      pending.erase(it);
      it = pending.end();
    }
    if (it == pending.end()) {
      if (static_cast<int>(pending.size()) >= max_pending) {
        drop(pending.front());
        pending.pop_front();
      }
      Pending e;
      e.src = src;
      e.dst = dst;
      e.id = id;
      e.protocol = proto;
      pending.push_back(std::move(e));
      it = std::prev(pending.end());
    }
    Pending& e = *it;
    if (e.bytes.size() < end) e.bytes.resize(end);
    std::memcpy(e.bytes.data() + offset, data, len);
    e.have.emplace_back(offset, end);
    std::sort(e.have.begin(), e.have.end());
    ++e.count;
    if (!more) {
      e.have_last = true;
      e.total = end;
    }
    if (e.have_last && e.bytes.size() > e.total) {  // data beyond the last fragment: inconsistent
      drop(e);
      pending.erase(it);
      return;
    }
    if (e.complete()) {
      ++stats.reassembled;
      datagram.swap(e.bytes);
      datagram.resize(e.total);
      pending.erase(it);
      udp(datagram.data(), datagram.size());
    }
  }

  void finish() {
    if (!have_frame) return;
    have_frame = false;
    OusterScan out;
    out.frame_id = frame_id;
    out.index = frames_out++;
    const int W = layout.columns_per_frame;
    const int H = layout.pixels_per_column;
    const int first = meta.column_window_first, last = meta.column_window_last;
    out.columns_expected = last >= first ? last - first + 1 : W - first + last + 1;
    for (int k = 0; k < out.columns_expected; ++k) {
      const auto c = static_cast<std::size_t>((first + k) % W);
      if (scan.column_state[c] == 1) ++out.columns_received;
    }
    out.complete = out.columns_received == out.columns_expected;
    std::uint64_t never = 0;
    for (int k = 0; k < out.columns_expected; ++k)
      if (scan.column_state[static_cast<std::size_t>((first + k) % W)] == 0) ++never;
    stats.missing_columns += never;
    ++stats.frames;
    if (!out.complete) ++stats.frames_incomplete;
    const auto& shift = meta.pixel_shift_by_row;
    out.range_mm = sensor::destagger(scan.range_mm, H, W, shift);
    out.reflectivity = sensor::destagger(scan.reflectivity, H, W, shift);
    out.near_ir = sensor::destagger(scan.near_ir, H, W, shift);
    if (!scan.signal.empty()) out.signal = sensor::destagger(scan.signal, H, W, shift);
    out.column_timestamp_ns = scan.column_timestamp_ns;
    std::vector<float> range_m(out.range_mm.size());
    for (std::size_t i = 0; i < range_m.size(); ++i) range_m[i] = static_cast<float>(out.range_mm[i]) * 0.001f;
    std::int64_t t0 = 0;
    for (std::size_t c = 0; c < scan.column_state.size(); ++c)
      if (scan.column_state[c] == 1 && (t0 == 0 || scan.column_timestamp_ns[c] < t0)) t0 = scan.column_timestamp_ns[c];
    auto f = sensor::frame_from_ranges(geometry, std::move(range_m), Eigen::Isometry3d::Identity(), t0);
    if (f) out.frame = std::move(f).value();
    out.staggered = std::move(scan);
    scan = StaggeredScan{};
    ready = std::move(out);
  }

  // Reads records until a frame is ready or the file ends.
  void pump() {
    while (!ready && !eof) {
      pcap_pkthdr* hdr = nullptr;
      const u_char* data = nullptr;
      const int rc = pcap_next_ex(pcap, &hdr, &data);
      if (rc == PCAP_ERROR_BREAK || rc == -2) {
        eof = true;
        break;
      }
      if (rc < 0) {  // a truncated or damaged file: keep what was read
        stats.truncated = true;
        stats.last_error = pcap_geterr(pcap);
        eof = true;
        break;
      }
      if (rc == 0) continue;
      ++stats.records;
      if (hdr->caplen < hdr->len) {  // cut by the capture's snap length
        ++stats.malformed;
        continue;
      }
      std::size_t ip_len = 0;
      const std::uint8_t* ip = ip_of(data, hdr->caplen, ip_len);
      if (ip == nullptr) {
        ++stats.not_udp;
        continue;
      }
      ipv4(ip, ip_len);
    }
    if (!ready && eof) {
      finish();
      for (auto& e : pending) drop(e);
      pending.clear();
    }
  }
};

OusterPcapReader::OusterPcapReader() = default;
OusterPcapReader::OusterPcapReader(OusterPcapReader&&) noexcept = default;
OusterPcapReader& OusterPcapReader::operator=(OusterPcapReader&&) noexcept = default;
OusterPcapReader::~OusterPcapReader() = default;

Result<OusterPcapReader> OusterPcapReader::open(const std::string& path, const sensor::OusterMetadata& metadata,
                                                PcapReaderConfig config) {
  return open_impl(path, metadata, config, [&path](char* err) {
    return pcap_open_offline_with_tstamp_precision(path.c_str(), PCAP_TSTAMP_PRECISION_NANO, err);
  });
}

Result<OusterPcapReader> OusterPcapReader::open_bytes(std::string_view bytes, const sensor::OusterMetadata& metadata,
                                                      PcapReaderConfig config) {
  return open_impl("<memory>", metadata, config, [bytes](char* err) -> pcap_t* {
    if (bytes.empty()) {
      std::snprintf(err, PCAP_ERRBUF_SIZE, "no bytes");
      return nullptr;
    }
    // fmemopen reads the caller's bytes in place; libpcap closes the stream with the handle.
    FILE* f = fmemopen(const_cast<char*>(bytes.data()), bytes.size(), "rb");
    if (f == nullptr) {
      std::snprintf(err, PCAP_ERRBUF_SIZE, "fmemopen failed");
      return nullptr;
    }
    pcap_t* p = pcap_fopen_offline_with_tstamp_precision(f, PCAP_TSTAMP_PRECISION_NANO, err);
    if (p == nullptr) std::fclose(f);
    return p;
  });
}

Result<OusterPcapReader> OusterPcapReader::open_impl(const std::string& what, const sensor::OusterMetadata& metadata,
                                                     const PcapReaderConfig& config,
                                                     const std::function<pcap_t*(char*)>& open_pcap) {
  using R = Result<OusterPcapReader>;
  if (auto why = config.validate(); !why.empty()) return R::failure(Status::invalid_argument, "pcap reader: " + why);
  auto layout = make_packet_layout(metadata);
  if (!layout) return R::failure(layout.status, layout.message);
  auto geometry = sensor::make_geometry(metadata);
  if (!geometry) return R::failure(Status::invalid_argument, geometry.message);
  try {
    auto impl = std::make_unique<Impl>();
    char err[PCAP_ERRBUF_SIZE] = {0};
    impl->pcap = open_pcap(err);
    if (impl->pcap == nullptr) return R::failure(Status::io_error, what + ": " + err);
    impl->link = pcap_datalink(impl->pcap);
    if (impl->link != DLT_EN10MB && impl->link != DLT_LINUX_SLL && impl->link != DLT_RAW && impl->link != DLT_NULL) {
      return R::failure(Status::unsupported, what + ": link type " + std::to_string(impl->link) +
                                                 " (expected Ethernet, Linux cooked capture, loopback or raw IPv4)");
    }
    impl->port = config.udp_port < 0 ? metadata.udp_port_lidar : config.udp_port;
    impl->max_pending = config.max_pending_datagrams;
    impl->meta = metadata;
    impl->geometry = geometry.value();
    impl->layout = layout.value();
    OusterPcapReader r;
    r.impl_ = std::move(impl);
    return R::success(std::move(r));
  } catch (const std::bad_alloc&) {
    return R::failure(Status::too_large, what + ": out of memory");
  }
}

Result<std::optional<OusterScan>> OusterPcapReader::next() {
  using R = Result<std::optional<OusterScan>>;
  if (!impl_) return R::failure(Status::invalid_argument, "pcap reader: not opened (use OusterPcapReader::open)");
  try {
    impl_->pump();
    std::optional<OusterScan> out = std::move(impl_->ready);
    impl_->ready.reset();
    return R::success(std::move(out));
  } catch (const std::bad_alloc&) {
    return R::failure(Status::too_large, "pcap reader: out of memory");
  }
}

const PcapStats& OusterPcapReader::stats() const noexcept {
  static const PcapStats none;
  return impl_ ? impl_->stats : none;
}

const PacketLayout& OusterPcapReader::layout() const noexcept {
  static const PacketLayout none;
  return impl_ ? impl_->layout : none;
}

namespace {

Result<std::vector<OusterScan>> read_all(Result<OusterPcapReader> reader, PcapStats* stats) {
  using R = Result<std::vector<OusterScan>>;
  if (!reader) return R::failure(reader.status, reader.message);
  std::vector<OusterScan> out;
  try {
    for (;;) {
      auto s = reader.value().next();
      if (!s) return R::failure(s.status, s.message);
      if (!s.value()) break;
      out.push_back(std::move(*s.value()));
    }
  } catch (const std::bad_alloc&) {
    return R::failure(Status::too_large, "pcap reader: out of memory");
  }
  if (stats != nullptr) *stats = reader.value().stats();
  return R::success(std::move(out));
}

}  // namespace

Result<std::vector<OusterScan>> read_ouster_pcap(const std::string& path, const sensor::OusterMetadata& metadata,
                                                 PcapReaderConfig config, PcapStats* stats) {
  return read_all(OusterPcapReader::open(path, metadata, config), stats);
}

Result<std::vector<OusterScan>> read_ouster_pcap_bytes(std::string_view bytes, const sensor::OusterMetadata& metadata,
                                                       PcapReaderConfig config, PcapStats* stats) {
  return read_all(OusterPcapReader::open_bytes(bytes, metadata, config), stats);
}

namespace {

void put_be16(std::uint8_t* p, std::uint32_t v) {
  p[0] = static_cast<std::uint8_t>(v >> 8);
  p[1] = static_cast<std::uint8_t>(v);
}

std::uint16_t ip_checksum(const std::uint8_t* h, std::size_t n) {
  std::uint32_t sum = 0;
  for (std::size_t i = 0; i + 1 < n; i += 2) sum += be16(h + i);
  while ((sum >> 16) != 0) sum = (sum & 0xFFFF) + (sum >> 16);
  return static_cast<std::uint16_t>(~sum);
}

}  // namespace

Result<std::uint64_t> write_ouster_pcap(const std::string& path, const std::vector<sensor::Frame>& frames,
                                        const sensor::OusterMetadata& metadata, const PcapWriteOptions& options) {
  using R = Result<std::uint64_t>;
  sensor::OusterMetadata m = metadata;
  m.udp_profile_lidar = options.profile;
  auto layout = make_packet_layout(m);
  if (!layout) return R::failure(layout.status, layout.message);
  const PacketLayout& L = layout.value();
  const int H = L.pixels_per_column, W = L.columns_per_frame;
  if (W % L.columns_per_packet != 0)
    return R::failure(Status::invalid_argument, "columns_per_frame is not a multiple of columns_per_packet");
  for (const auto& f : frames) {
    const std::size_t n = static_cast<std::size_t>(H) * static_cast<std::size_t>(W);
    if (f.rows != H || f.cols != W || f.range_m.size() != n) {
      return R::failure(Status::invalid_argument, "frame of " + std::to_string(f.rows) + " x " + std::to_string(f.cols) +
                                                      ", the metadata's " + std::to_string(H) + " x " + std::to_string(W));
    }
    if (f.valid.size() != n) {
      return R::failure(Status::invalid_argument, "frame with " + std::to_string(f.valid.size()) + " valid flags for " +
                                                      std::to_string(n) + " pixels");
    }
  }
  pcap_t* dead = pcap_open_dead_with_tstamp_precision(DLT_EN10MB, 65535, PCAP_TSTAMP_PRECISION_NANO);
  if (dead == nullptr) return R::failure(Status::io_error, path + ": libpcap could not start a writer");
  pcap_dumper_t* dump = pcap_dump_open(dead, path.c_str());
  if (dump == nullptr) {
    std::string e = pcap_geterr(dead);
    pcap_close(dead);
    return R::failure(Status::io_error, path + ": " + e);
  }
  std::uint64_t packets = 0;
  std::uint16_t ip_id = 1;
  auto emit = [&](const std::vector<std::uint8_t>& udp_payload, std::int64_t t_ns) {
    // The IP payload: UDP header + data; then one or more IPv4 packets in Ethernet frames.
    std::vector<std::uint8_t> ipp(8 + udp_payload.size());
    put_be16(ipp.data(), 7502);
    put_be16(ipp.data() + 2, static_cast<std::uint32_t>(m.udp_port_lidar));
    put_be16(ipp.data() + 4, static_cast<std::uint32_t>(std::min<std::size_t>(ipp.size(), 65535)));
    std::memcpy(ipp.data() + 8, udp_payload.data(), udp_payload.size());
    const std::size_t chunk = options.fragment ? 1480 : ipp.size();
    for (std::size_t off = 0; off < ipp.size(); off += chunk) {
      const std::size_t len = std::min(chunk, ipp.size() - off);
      const bool more = off + len < ipp.size();
      std::vector<std::uint8_t> rec(14 + 20 + len, 0);
      rec[12] = 0x08;  // ethertype IPv4
      std::uint8_t* ip = rec.data() + 14;
      ip[0] = 0x45;
      put_be16(ip + 2, static_cast<std::uint32_t>(std::min<std::size_t>(20 + len, 65535)));
      put_be16(ip + 4, ip_id);
      put_be16(ip + 6, static_cast<std::uint32_t>((more ? 0x2000u : 0u) | ((off / 8) & 0x1FFFu)));
      ip[8] = 64;
      ip[9] = 17;
      ip[12] = 10, ip[13] = 5, ip[14] = 5, ip[15] = 77;  // 10.5.5.77 → 10.5.5.1 (Ouster's defaults)
      ip[16] = 10, ip[17] = 5, ip[18] = 5, ip[19] = 1;
      put_be16(ip + 10, ip_checksum(ip, 20));
      std::memcpy(ip + 20, ipp.data() + off, len);
      pcap_pkthdr h{};
      h.ts.tv_sec = static_cast<decltype(h.ts.tv_sec)>(t_ns / 1'000'000'000);
      h.ts.tv_usec = static_cast<decltype(h.ts.tv_usec)>(t_ns % 1'000'000'000);  // nanoseconds (nano precision)
      h.caplen = h.len = static_cast<bpf_u_int32>(rec.size());
      pcap_dump(reinterpret_cast<u_char*>(dump), &h, rec.data());
    }
    ++ip_id;
    ++packets;
  };
  try {
    StaggeredScan s;
    for (std::size_t k = 0; k < frames.size(); ++k) {
      const auto& f = frames[k];
      s.reset(L);
      std::vector<std::uint32_t> mm(f.range_m.size(), 0);
      for (std::size_t i = 0; i < mm.size(); ++i) {
        const float r = f.range_m[i];
        const bool ok = f.valid[i] != 0 && std::isfinite(r) && r > 0.0f;
        mm[i] = ok ? static_cast<std::uint32_t>(std::min(std::lround(static_cast<double>(r) * 1000.0), 0x7FFFFFL)) : 0u;
      }
      s.range_mm = sensor::stagger(mm, H, W, m.pixel_shift_by_row);
      for (int c = 0; c < W; ++c) {
        const bool in_window = m.column_window_last >= m.column_window_first
                                   ? (c >= m.column_window_first && c <= m.column_window_last)
                                   : (c >= m.column_window_first || c <= m.column_window_last);
        s.column_state[static_cast<std::size_t>(c)] = in_window ? 1 : 0;
        s.column_timestamp_ns[static_cast<std::size_t>(c)] = f.timestamp_ns + options.frame_period_ns * c / W;
      }
      const auto fid = static_cast<std::uint16_t>(options.first_frame_id + k);
      for (int c0 = 0; c0 < W; c0 += L.columns_per_packet) {
        auto p = encode_lidar_packet(s, L, c0, fid);
        if (!p) {
          pcap_dump_close(dump);
          pcap_close(dead);
          return R::failure(p.status, p.message);
        }
        emit(p.value(), s.column_timestamp_ns[static_cast<std::size_t>(c0)]);
      }
    }
  } catch (const std::bad_alloc&) {
    pcap_dump_close(dump);
    pcap_close(dead);
    return R::failure(Status::too_large, path + ": out of memory");
  }
  const bool flushed = pcap_dump_flush(dump) == 0;
  pcap_dump_close(dump);
  pcap_close(dead);
  if (!flushed) return R::failure(Status::io_error, path + ": write failed");
  return R::success(packets);
}

}  // namespace manhole::io
