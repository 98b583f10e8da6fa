// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// Ouster lidar UDP packets: the layouts of the LEGACY, RNG19_RFL8_SIG16_NIR16,
/// RNG19_RFL8_SIG16_NIR16_DUAL and RNG15_RFL8_NIR8 profiles (as the Ouster SDK's packet format defines
/// them), decoding one packet into a staggered scan buffer, and encoding one (for simulated recordings).
/// Pure functions of bytes: no file, no network, never throws, never reads outside the given span.

#include <manhole/io/export.hpp>
#include <manhole/io/status.hpp>
#include <manhole/sensor/ouster.hpp>

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace manhole::io {

/// The lidar packet profiles this library reads and writes.
enum class OusterProfile : std::uint8_t {
  legacy,                       ///< No packet header; 16-byte column header, 12-byte pixels, 4-byte column status.
  rng19_rfl8_sig16_nir16,       ///< 32-byte packet header/footer, 12-byte column header, 12-byte pixels.
  rng19_rfl8_sig16_nir16_dual,  ///< As above with 16-byte pixels holding two returns.
  rng15_rfl8_nir8,              ///< As above with 4-byte pixels, range in units of 8 mm.
};

/// The profile named `name` (the metadata's udp_profile_lidar), or unsupported naming it.
[[nodiscard]] MANHOLE_IO_EXPORT Result<OusterProfile> parse_ouster_profile(std::string_view name);
/// The profile's name as Ouster's metadata spells it, e.g. "RNG19_RFL8_SIG16_NIR16" (the inverse of
/// parse_ouster_profile); "unknown" for a value outside the enum.
[[nodiscard]] MANHOLE_IO_EXPORT std::string_view to_string(OusterProfile profile) noexcept;

/// Byte layout of one lidar packet.
struct MANHOLE_IO_EXPORT PacketLayout {
  OusterProfile profile = OusterProfile::legacy;  ///< Which fields a pixel holds and how they are packed.
  int pixels_per_column = 64;        ///< H.
  int columns_per_packet = 16;       ///< Measurement columns in each packet.
  int columns_per_frame = 1024;      ///< W: measurement ids are 0 .. W - 1.
  std::size_t packet_header = 0;     ///< [bytes]
  std::size_t column_header = 16;    ///< [bytes]
  std::size_t pixel_bytes = 12;      ///< [bytes]
  std::size_t column_footer = 4;     ///< [bytes] (LEGACY's column status)
  std::size_t packet_footer = 0;     ///< [bytes]
  /// The size of one column: header, H pixels, footer [bytes].
  [[nodiscard]] std::size_t column_bytes() const noexcept {
    return column_header + static_cast<std::size_t>(pixels_per_column) * pixel_bytes + column_footer;
  }
  /// The exact size of a lidar packet of this layout [bytes].
  [[nodiscard]] std::size_t packet_bytes() const noexcept {
    return packet_header + static_cast<std::size_t>(columns_per_packet) * column_bytes() + packet_footer;
  }
  /// Whether the pixels hold a signal field (every profile but RNG15_RFL8_NIR8).
  [[nodiscard]] bool has_signal() const noexcept { return profile != OusterProfile::rng15_rfl8_nir8; }
  /// Whether the pixels hold a second return (the DUAL profile only).
  [[nodiscard]] bool has_second_return() const noexcept { return profile == OusterProfile::rng19_rfl8_sig16_nir16_dual; }
};

/// The layout the metadata describes (profile, H, W, columns per packet); unsupported for a
/// profile this library does not decode, invalid_argument for sizes out of range.
[[nodiscard]] MANHOLE_IO_EXPORT Result<PacketLayout> make_packet_layout(const sensor::OusterMetadata& metadata);

/// One frame's fields as measured (staggered: column = measurement id), row-major H x W. Fields the
/// profile lacks stay empty. Zero range = no return (as Ouster reports it).
struct MANHOLE_IO_EXPORT StaggeredScan {
  int rows = 0;  ///< H (the layout's pixels per column).
  int cols = 0;  ///< W (the layout's columns per frame).
  std::vector<std::uint32_t> range_mm;        ///< First return [mm].
  std::vector<std::uint32_t> range2_mm;       ///< Second return [mm] (DUAL only).
  std::vector<std::uint16_t> signal;          ///< Signal photons (not RNG15_RFL8_NIR8).
  std::vector<std::uint16_t> reflectivity;    ///< Calibrated reflectivity.
  std::vector<std::uint16_t> near_ir;         ///< Ambient near-infrared photons.
  std::vector<std::int64_t> column_timestamp_ns;  ///< Per measurement id; 0 where no column arrived.
  std::vector<std::uint8_t> column_state;     ///< Per measurement id: 0 not received, 1 valid, 2 received invalid.

  /// Sizes the buffers for `layout` and clears them (no allocation when the size is unchanged).
  void reset(const PacketLayout& layout);
};

/// What one packet brought.
struct MANHOLE_IO_EXPORT PacketDecode {
  std::uint16_t frame_id = 0;   ///< The packet's frame id (LEGACY: the first column's).
  int columns_valid = 0;        ///< Columns written with their pixels.
  int columns_invalid = 0;      ///< Columns whose status says not valid (their pixels stay zero).
  int columns_bad_id = 0;       ///< Measurement id ≥ W: skipped.
  int columns_other_frame = 0;  ///< LEGACY: a column whose frame id differs from the packet's: skipped.
};

/// The frame id of a lidar packet (the packet header's, or LEGACY's first column's); size_mismatch for a
/// span of the wrong size.
[[nodiscard]] MANHOLE_IO_EXPORT Result<std::uint16_t> packet_frame_id(std::span<const std::uint8_t> packet, const PacketLayout& layout);

/// Decodes one lidar packet into `scan` (sized for `layout` with StaggeredScan::reset): each valid
/// column's pixels and timestamp at its measurement id. size_mismatch when the packet is not exactly
/// layout.packet_bytes() long (nothing written).
[[nodiscard]] MANHOLE_IO_EXPORT Result<PacketDecode> decode_lidar_packet(std::span<const std::uint8_t> packet, const PacketLayout& layout,
                                                       StaggeredScan& scan);

/// Encodes columns first .. first + columns_per_packet - 1 of `scan` (measurement ids taken mod W) as one
/// lidar packet of `layout` with frame id `frame_id`; ranges are clamped to the profile's field (and
/// rounded down to 8 mm for RNG15_RFL8_NIR8); columns whose column_state is not 1 are written invalid.
/// invalid_argument when the scan's size does not match the layout.
[[nodiscard]] MANHOLE_IO_EXPORT Result<std::vector<std::uint8_t>> encode_lidar_packet(const StaggeredScan& scan, const PacketLayout& layout,
                                                                    int first_column, std::uint16_t frame_id);

}  // namespace manhole::io
