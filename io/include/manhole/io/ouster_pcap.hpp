// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// Ouster recordings: frames from pcap files of lidar UDP packets (libpcap), streamed one frame at a
/// time with bounded memory, and simulated frames written as such recordings.
///
/// Frames are assembled by frame id and measurement id, destaggered with the metadata's
/// pixel_shift_by_row, and returned as `sensor::Frame`s with the metadata's exact rays. IPv4 fragments
/// are reassembled; packets of other ports, other protocols, wrong sizes, and columns of other frames
/// are counted in `PcapStats` and skipped; a truncated file ends the stream with what was read. Nothing
/// throws; nothing is read out of bounds.

#include <manhole/io/export.hpp>
#include <manhole/io/ouster_packets.hpp>
#include <manhole/io/status.hpp>
#include <manhole/sensor/frame.hpp>
#include <manhole/sensor/ouster.hpp>

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

struct pcap;  // libpcap's handle (pcap_t), opaque here

namespace manhole::io {

/// What a reader saw, summed over the recording so far.
struct MANHOLE_IO_EXPORT PcapStats {
  std::uint64_t records = 0;             ///< pcap records read.
  std::uint64_t lidar_packets = 0;       ///< UDP payloads to the lidar port of the right size, decoded.
  std::uint64_t other_port = 0;          ///< UDP datagrams to another port (IMU packets among them).
  std::uint64_t not_udp = 0;             ///< Records that are not IPv4/UDP (ARP, IPv6, TCP, ...).
  std::uint64_t malformed = 0;           ///< Records too short for their headers, bad IP header lengths.
  std::uint64_t wrong_size = 0;          ///< Lidar-port payloads whose size is not the profile's packet size.
  std::uint64_t fragments = 0;           ///< IPv4 fragments seen.
  std::uint64_t reassembled = 0;         ///< Datagrams rebuilt from fragments.
  std::uint64_t fragments_dropped = 0;   ///< Fragments of datagrams never completed (orphans, overlaps, evicted).
  std::uint64_t frames = 0;              ///< Frames returned.
  std::uint64_t frames_incomplete = 0;   ///< Of those, frames missing columns of the column window.
  std::uint64_t missing_columns = 0;     ///< Window columns never received, summed over returned frames.
  std::uint64_t invalid_columns = 0;     ///< Columns received with their status not valid.
  std::uint64_t bad_measurement_id = 0;  ///< Columns with a measurement id ≥ columns_per_frame.
  std::uint64_t other_frame_columns = 0; ///< LEGACY columns whose frame id is not their packet's.
  std::uint64_t frame_id_jumps = 0;      ///< Frame ids that are not the previous one + 1 (mod 2^16).
  bool truncated = false;                ///< The file ended inside a record (what came before was used).
  std::string last_error;                ///< libpcap's message for a truncated or unreadable file.
};

/// One assembled frame of a recording.
struct MANHOLE_IO_EXPORT OusterScan {
  sensor::Frame frame;                        ///< Destaggered ranges [m], points, valid; rays from the metadata.
  std::vector<std::uint32_t> range_mm;        ///< Destaggered first-return range [mm] (0 = no return).
  std::vector<std::uint16_t> signal;          ///< Destaggered; empty when the profile has none.
  std::vector<std::uint16_t> reflectivity;    ///< Destaggered.
  std::vector<std::uint16_t> near_ir;         ///< Destaggered.
  StaggeredScan staggered;                    ///< As measured (column = measurement id), every field.
  std::vector<std::int64_t> column_timestamp_ns;  ///< Per measurement id (as measured), 0 where none arrived [ns].
  std::uint16_t frame_id = 0;                 ///< The 16-bit frame id of the packets it was assembled from.
  int index = 0;                              ///< Position in the recording, from 0.
  int columns_received = 0;                   ///< Window columns that arrived valid.
  int columns_expected = 0;                   ///< Columns of the metadata's column window.
  bool complete = false;                      ///< Every window column arrived valid.
};

/// Options of a recording reader.
struct MANHOLE_IO_EXPORT PcapReaderConfig {
  int udp_port = -1;                   ///< Lidar port; -1 = the metadata's udp_port_lidar; 0 = any port.
  int max_pending_datagrams = 64;      ///< Fragmented datagrams kept while waiting for their other fragments.
  /// Empty when valid (udp_port -1, 0 or 1..65535; max_pending_datagrams in 1..4096), else the member and why.
  [[nodiscard]] std::string validate() const;
};

/// Reads a recording frame by frame. Holds one frame in assembly and the pending fragments: memory
/// does not grow with the recording's length.
class MANHOLE_IO_EXPORT OusterPcapReader {
 public:
  /// Opens `path` for `metadata` (whose profile, sizes, shifts and rays are used). io_error when the file
  /// cannot be opened or is not a pcap (libpcap's message), unsupported for a link type other than
  /// Ethernet, Linux cooked capture or raw IPv4, the layout's error for an unsupported profile, and
  /// invalid_argument for an invalid `config` or metadata whose rays cannot be built.
  [[nodiscard]] static Result<OusterPcapReader> open(const std::string& path, const sensor::OusterMetadata& metadata,
                                                     PcapReaderConfig config = {});
  /// The same over bytes in memory (they must outlive the reader).
  [[nodiscard]] static Result<OusterPcapReader> open_bytes(std::string_view bytes, const sensor::OusterMetadata& metadata,
                                                           PcapReaderConfig config = {});
  /// Takes over `other`'s recording and assembly state; the moved-from reader's next() fails with
  /// invalid_argument ("not opened"), its stats() and layout() are default values.
  OusterPcapReader(OusterPcapReader&&) noexcept;
  /// Takes over `other`'s recording and assembly state (as the move constructor).
  OusterPcapReader& operator=(OusterPcapReader&&) noexcept;
  ~OusterPcapReader();

  /// The next frame, or an empty optional at the end of the recording. A frame is returned when a
  /// packet of another frame id arrives or the recording ends, complete or not (see OusterScan::complete).
  /// Errors only for what stops the reader itself (out of memory); a damaged recording ends early with
  /// stats().truncated set.
  [[nodiscard]] Result<std::optional<OusterScan>> next();
  /// What the reader has seen so far (updated by next()).
  [[nodiscard]] const PcapStats& stats() const noexcept;
  /// The packet layout of the metadata's profile, used to decode the packets.
  [[nodiscard]] const PacketLayout& layout() const noexcept;

 struct Impl;  ///< Internal (libpcap handle, assembly state).

 private:
  OusterPcapReader();  // open_impl() fills it
  [[nodiscard]] static Result<OusterPcapReader> open_impl(const std::string& what, const sensor::OusterMetadata& metadata,
                                                          const PcapReaderConfig& config,
                                                          const std::function<::pcap*(char*)>& open_pcap);
  std::unique_ptr<Impl> impl_;
};

/// Every frame of a recording (for tests and small files; use OusterPcapReader for long recordings).
[[nodiscard]] MANHOLE_IO_EXPORT Result<std::vector<OusterScan>> read_ouster_pcap(const std::string& path, const sensor::OusterMetadata& metadata,
                                                               PcapReaderConfig config = {}, PcapStats* stats = nullptr);

/// The same from the bytes of a pcap file in memory (for the fuzz target and for callers that hold the
/// file already); io_error when the bytes are not a pcap.
[[nodiscard]] MANHOLE_IO_EXPORT Result<std::vector<OusterScan>> read_ouster_pcap_bytes(std::string_view bytes, const sensor::OusterMetadata& metadata,
                                                                     PcapReaderConfig config = {}, PcapStats* stats = nullptr);

/// Options of write_ouster_pcap.
struct MANHOLE_IO_EXPORT PcapWriteOptions {
  std::string profile = "RNG19_RFL8_SIG16_NIR16";  ///< Lidar packet profile, as the metadata's udp_profile_lidar names it.
  std::uint16_t first_frame_id = 1;                ///< Frame id of the first frame; +1 per frame (mod 2^16).
  std::int64_t frame_period_ns = 100'000'000;      ///< Time of one rotation, spread over the columns [ns].
  bool fragment = false;                           ///< Split datagrams beyond the Ethernet MTU into IPv4 fragments.
};
/// Writes `frames` (their range_m, in the sensor's destaggered layout W x H of `metadata`) as a pcap of
/// Ethernet/IPv4/UDP lidar packets of `profile` to the metadata's lidar port, one frame id per frame
/// (first_frame_id, +1, ...), column timestamps from each frame's timestamp_ns and the frame rate
/// (`frame_period_ns` per frame spread over the columns). Packets larger than the Ethernet MTU (1500)
/// are written as IPv4 fragments when `fragment` is true, as one large datagram otherwise.
/// Returns the number of lidar packets (UDP datagrams) written. Errors: the layout's (unsupported for an
/// unknown profile, invalid_argument for sizes out of range), invalid_argument for frames of another size
/// or columns_per_frame not a multiple of columns_per_packet, io_error when the file cannot be written,
/// too_large when memory runs out.
[[nodiscard]] MANHOLE_IO_EXPORT Result<std::uint64_t> write_ouster_pcap(const std::string& path, const std::vector<sensor::Frame>& frames,
                                                      const sensor::OusterMetadata& metadata, const PcapWriteOptions& options = {});

}  // namespace manhole::io
