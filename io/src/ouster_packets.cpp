// SPDX-License-Identifier: GPL-3.0-or-later
// Ouster lidar packet layouts (field offsets as in the Ouster SDK's packet format, ouster_core
// parsing.cpp; read there, written here from the documented bit positions).
#include <manhole/io/ouster_packets.hpp>

#include <algorithm>
#include <cstring>
#include <new>

namespace manhole::io {
namespace {

// Little-endian reads and writes from bytes (the wire order of every Ouster field).
inline std::uint64_t get_le(const std::uint8_t* p, int bytes) noexcept {
  std::uint64_t v = 0;
  for (int k = bytes - 1; k >= 0; --k) v = (v << 8) | p[k];
  return v;
}
inline void put_le(std::uint8_t* p, std::uint64_t v, int bytes) noexcept {
  for (int k = 0; k < bytes; ++k) {
    p[k] = static_cast<std::uint8_t>(v & 0xFFu);
    v >>= 8;
  }
}

// Pixel field positions [byte offset, bytes, mask, upshift] per profile.
struct FieldPos {
  int offset = -1;  // -1: the profile has no such field
  int bytes = 0;
  std::uint32_t mask = 0;
  int upshift = 0;
  [[nodiscard]] std::uint32_t read(const std::uint8_t* px) const noexcept {
    return static_cast<std::uint32_t>(get_le(px + offset, bytes) & mask) << upshift;
  }
  void write(std::uint8_t* px, std::uint32_t value) const noexcept {
    const std::uint64_t old = get_le(px + offset, bytes);
    const std::uint64_t v = (static_cast<std::uint64_t>(value >> upshift) & mask) | (old & ~static_cast<std::uint64_t>(mask));
    put_le(px + offset, v, bytes);
  }
};

struct PixelFields {
  FieldPos range, range2, signal, reflectivity, near_ir;
};

PixelFields fields_of(OusterProfile p) noexcept {
  PixelFields f;
  switch (p) {
    case OusterProfile::legacy:  // range bits 0-19, reflectivity bits 32-39, signal 48-63, NIR 64-79
      f.range = {0, 4, 0xFFFFFu, 0};
      f.reflectivity = {4, 1, 0xFFu, 0};
      f.signal = {6, 2, 0xFFFFu, 0};
      f.near_ir = {8, 2, 0xFFFFu, 0};
      break;
    case OusterProfile::rng19_rfl8_sig16_nir16:  // range 0-18, reflectivity 32-39, signal 48-63, NIR 64-79
      f.range = {0, 4, 0x7FFFFu, 0};
      f.reflectivity = {4, 1, 0xFFu, 0};
      f.signal = {6, 2, 0xFFFFu, 0};
      f.near_ir = {8, 2, 0xFFFFu, 0};
      break;
    case OusterProfile::rng19_rfl8_sig16_nir16_dual:  // range 0-18, refl 24-31, range2 32-50, signal 64-79, NIR 96-111
      f.range = {0, 4, 0x7FFFFu, 0};
      f.reflectivity = {3, 1, 0xFFu, 0};
      f.range2 = {4, 4, 0x7FFFFu, 0};
      f.signal = {8, 2, 0xFFFFu, 0};
      f.near_ir = {12, 2, 0xFFFFu, 0};
      break;
    case OusterProfile::rng15_rfl8_nir8:  // range 0-14 (x8 mm), reflectivity 16-23, NIR 24-31 (x16)
      f.range = {0, 2, 0x7FFFu, 3};
      f.reflectivity = {2, 1, 0xFFu, 0};
      f.near_ir = {3, 1, 0xFFu, 4};
      break;
  }
  return f;
}

struct ColumnHeader {
  std::uint64_t timestamp_ns = 0;
  std::uint16_t measurement_id = 0;
  std::uint16_t frame_id = 0;  // LEGACY only
  bool valid = false;
};

ColumnHeader column_header(const std::uint8_t* col, const PacketLayout& L) noexcept {
  ColumnHeader h;
  h.timestamp_ns = get_le(col, 8);
  h.measurement_id = static_cast<std::uint16_t>(get_le(col + 8, 2));
  if (L.profile == OusterProfile::legacy) {
    h.frame_id = static_cast<std::uint16_t>(get_le(col + 10, 2));
    h.valid = (get_le(col + L.column_bytes() - 4, 4) & 0x1u) != 0;  // 0xFFFFFFFF = valid
  } else {
    h.valid = (get_le(col + 10, 2) & 0x1u) != 0;
  }
  return h;
}

}  // namespace

Result<OusterProfile> parse_ouster_profile(std::string_view name) {
  if (name == "LEGACY") return Result<OusterProfile>::success(OusterProfile::legacy);
  if (name == "RNG19_RFL8_SIG16_NIR16") return Result<OusterProfile>::success(OusterProfile::rng19_rfl8_sig16_nir16);
  if (name == "RNG19_RFL8_SIG16_NIR16_DUAL") return Result<OusterProfile>::success(OusterProfile::rng19_rfl8_sig16_nir16_dual);
  if (name == "RNG15_RFL8_NIR8") return Result<OusterProfile>::success(OusterProfile::rng15_rfl8_nir8);
  return fail<OusterProfile>(Status::unsupported,
                                "udp_profile_lidar \"" + std::string(name) +
                                    "\": not one of LEGACY, RNG19_RFL8_SIG16_NIR16, RNG19_RFL8_SIG16_NIR16_DUAL, RNG15_RFL8_NIR8");
}

std::string_view to_string(OusterProfile profile) noexcept {
  switch (profile) {
    case OusterProfile::legacy: return "LEGACY";
    case OusterProfile::rng19_rfl8_sig16_nir16: return "RNG19_RFL8_SIG16_NIR16";
    case OusterProfile::rng19_rfl8_sig16_nir16_dual: return "RNG19_RFL8_SIG16_NIR16_DUAL";
    case OusterProfile::rng15_rfl8_nir8: return "RNG15_RFL8_NIR8";
  }
  return "unknown";
}

Result<PacketLayout> make_packet_layout(const sensor::OusterMetadata& m) {
  auto profile = parse_ouster_profile(m.udp_profile_lidar);
  if (!profile) return fail<PacketLayout>(profile.status, m.source + ": " + profile.message);
  if (m.pixels_per_column < 1 || m.pixels_per_column > 256 || m.columns_per_packet < 1 || m.columns_per_packet > 256 ||
      m.columns_per_frame < 1 || m.columns_per_frame > 65535) {
    return fail<PacketLayout>(Status::invalid_argument,
                                 m.source + ": pixels_per_column " + std::to_string(m.pixels_per_column) +
                                     ", columns_per_packet " + std::to_string(m.columns_per_packet) + ", columns_per_frame " +
                                     std::to_string(m.columns_per_frame) + ": out of range");
  }
  PacketLayout L;
  L.profile = profile.value();
  L.pixels_per_column = m.pixels_per_column;
  L.columns_per_packet = m.columns_per_packet;
  L.columns_per_frame = m.columns_per_frame;
  const bool legacy = L.profile == OusterProfile::legacy;
  L.packet_header = legacy ? 0 : 32;
  L.column_header = legacy ? 16 : 12;
  L.column_footer = legacy ? 4 : 0;
  L.packet_footer = legacy ? 0 : 32;
  switch (L.profile) {
    case OusterProfile::legacy:
    case OusterProfile::rng19_rfl8_sig16_nir16: L.pixel_bytes = 12; break;
    case OusterProfile::rng19_rfl8_sig16_nir16_dual: L.pixel_bytes = 16; break;
    case OusterProfile::rng15_rfl8_nir8: L.pixel_bytes = 4; break;
  }
  return Result<PacketLayout>::success(L);
}

void StaggeredScan::reset(const PacketLayout& L) {
  rows = L.pixels_per_column;
  cols = L.columns_per_frame;
  const auto n = static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols);
  auto zero = [n](auto& v, bool present) {
    if (!present) {
      v.clear();
      return;
    }
    v.assign(n, 0);
  };
  zero(range_mm, true);
  zero(range2_mm, L.has_second_return());
  zero(signal, L.has_signal());
  zero(reflectivity, true);
  zero(near_ir, true);
  column_timestamp_ns.assign(static_cast<std::size_t>(cols), 0);
  column_state.assign(static_cast<std::size_t>(cols), 0);
}

Result<std::uint16_t> packet_frame_id(std::span<const std::uint8_t> packet, const PacketLayout& L) {
  if (packet.size() != L.packet_bytes()) {
    return fail<std::uint16_t>(Status::size_mismatch, "lidar packet of " + std::to_string(packet.size()) + " bytes, the " +
                                                              std::string(to_string(L.profile)) + " layout has " +
                                                              std::to_string(L.packet_bytes()));
  }
  if (L.profile == OusterProfile::legacy) return Result<std::uint16_t>::success(static_cast<std::uint16_t>(get_le(packet.data() + 10, 2)));
  return Result<std::uint16_t>::success(static_cast<std::uint16_t>(get_le(packet.data() + 2, 2)));
}

Result<PacketDecode> decode_lidar_packet(std::span<const std::uint8_t> packet, const PacketLayout& L, StaggeredScan& scan) {
  auto fid = packet_frame_id(packet, L);
  if (!fid) return fail<PacketDecode>(fid.status, fid.message);
  const auto H = static_cast<std::size_t>(L.pixels_per_column);
  const auto W = static_cast<std::size_t>(L.columns_per_frame);
  if (scan.rows != L.pixels_per_column || scan.cols != L.columns_per_frame || scan.range_mm.size() != H * W ||
      scan.column_state.size() != W || scan.column_timestamp_ns.size() != W) {
    return fail<PacketDecode>(Status::invalid_argument, "scan buffer not sized for the layout (call reset)");
  }
  PacketDecode out;
  out.frame_id = fid.value();
  const PixelFields pf = fields_of(L.profile);
  const std::size_t cb = L.column_bytes();
  for (int c = 0; c < L.columns_per_packet; ++c) {
    const std::uint8_t* col = packet.data() + L.packet_header + static_cast<std::size_t>(c) * cb;
    const ColumnHeader h = column_header(col, L);
    if (h.measurement_id >= W) {
      ++out.columns_bad_id;
      continue;
    }
    if (L.profile == OusterProfile::legacy && h.frame_id != out.frame_id) {
      ++out.columns_other_frame;
      continue;
    }
    const std::size_t m = h.measurement_id;
    scan.column_timestamp_ns[m] = static_cast<std::int64_t>(h.timestamp_ns);
    if (!h.valid) {
      // An invalid column is no return: its pixels are zero (a column received twice keeps none).
      if (scan.column_state[m] != 1) scan.column_state[m] = 2;
      for (std::size_t r = 0; r < H; ++r) scan.range_mm[r * W + m] = 0;
      if (!scan.range2_mm.empty())
        for (std::size_t r = 0; r < H; ++r) scan.range2_mm[r * W + m] = 0;
      ++out.columns_invalid;
      continue;
    }
    scan.column_state[m] = 1;
    const std::uint8_t* px = col + L.column_header;
    for (std::size_t r = 0; r < H; ++r, px += L.pixel_bytes) {
      const std::size_t i = r * W + m;
      scan.range_mm[i] = pf.range.read(px);
      scan.reflectivity[i] = static_cast<std::uint16_t>(pf.reflectivity.read(px));
      scan.near_ir[i] = static_cast<std::uint16_t>(pf.near_ir.read(px));
      if (!scan.signal.empty()) scan.signal[i] = static_cast<std::uint16_t>(pf.signal.read(px));
      if (!scan.range2_mm.empty()) scan.range2_mm[i] = pf.range2.read(px);
    }
    ++out.columns_valid;
  }
  return Result<PacketDecode>::success(out);
}

Result<std::vector<std::uint8_t>> encode_lidar_packet(const StaggeredScan& scan, const PacketLayout& L, int first_column,
                                                      std::uint16_t frame_id) {
  using R = Result<std::vector<std::uint8_t>>;
  const auto H = static_cast<std::size_t>(L.pixels_per_column);
  const auto W = static_cast<std::size_t>(L.columns_per_frame);
  if (scan.rows != L.pixels_per_column || scan.cols != L.columns_per_frame || scan.range_mm.size() != H * W ||
      scan.reflectivity.size() != H * W || scan.near_ir.size() != H * W || scan.column_state.size() != W ||
      scan.column_timestamp_ns.size() != W || (L.has_signal() && scan.signal.size() != H * W)) {
    return R::failure(Status::invalid_argument, "scan of " + std::to_string(scan.rows) + " x " + std::to_string(scan.cols) +
                                                    " does not match the packet layout's " + std::to_string(H) + " x " +
                                                    std::to_string(W) + " (or a field is missing)");
  }
  std::vector<std::uint8_t> out;
  try {
    out.assign(L.packet_bytes(), 0);
  } catch (const std::bad_alloc&) {
    return R::failure(Status::too_large, "no memory for a lidar packet");
  }
  const PixelFields pf = fields_of(L.profile);
  const std::uint32_t range_max = (pf.range.mask << pf.range.upshift);
  if (L.profile != OusterProfile::legacy) {
    put_le(out.data(), 0x1, 2);  // packet type: lidar data
    put_le(out.data() + 2, frame_id, 2);
  }
  const std::size_t cb = L.column_bytes();
  for (int c = 0; c < L.columns_per_packet; ++c) {
    const auto m = static_cast<std::size_t>(((first_column + c) % L.columns_per_frame + L.columns_per_frame) % L.columns_per_frame);
    std::uint8_t* col = out.data() + L.packet_header + static_cast<std::size_t>(c) * cb;
    put_le(col, static_cast<std::uint64_t>(scan.column_timestamp_ns[m]), 8);
    put_le(col + 8, m, 2);
    const bool valid = scan.column_state[m] == 1;
    if (L.profile == OusterProfile::legacy) {
      put_le(col + 10, frame_id, 2);
      put_le(col + cb - 4, valid ? 0xFFFFFFFFu : 0u, 4);
    } else {
      put_le(col + 10, valid ? 0x1u : 0u, 2);
    }
    if (!valid) continue;
    std::uint8_t* px = col + L.column_header;
    for (std::size_t r = 0; r < H; ++r, px += L.pixel_bytes) {
      const std::size_t i = r * W + m;
      pf.range.write(px, std::min(scan.range_mm[i], range_max));
      pf.reflectivity.write(px, scan.reflectivity[i]);
      pf.near_ir.write(px, scan.near_ir[i]);
      if (L.has_signal()) pf.signal.write(px, scan.signal[i]);
      if (L.has_second_return() && !scan.range2_mm.empty()) pf.range2.write(px, std::min(scan.range2_mm[i], range_max));
    }
  }
  return R::success(std::move(out));
}

}  // namespace manhole::io
