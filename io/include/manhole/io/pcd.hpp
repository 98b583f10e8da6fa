// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// PCD v0.7 (the Point Cloud Library's format) read and write, to and from sensor::Frame.
///
/// Reading: `DATA ascii`, `binary` and `binary_compressed` (LZF, field-major as PCL writes it);
/// organized (HEIGHT > 1: the frame is HEIGHT rows x WIDTH columns, point (v, u) at index v * WIDTH + u)
/// and unorganized (HEIGHT 1: a 1 x WIDTH frame). Fields are matched by name in any order and read with
/// their SIZE / TYPE / COUNT; x, y, z are required, `range`, `intensity` and `ring` are optional, every
/// other field (PCL's `_` padding, Ouster's `t`, `reflectivity`, `ambient`, ...) is skipped.
///  - `range` of TYPE F is in metres; of TYPE U or I in millimetres (the Ouster ROS driver's uint32).
///  - Without `range`: sensor::frame_from_organized_points semantics, range = |xyz|, valid where the
///    point is finite and not at the origin, other pixels xyz = NaN and range 0.
///  - With `range`: valid where xyz is finite and the range finite and > 0; an invalid pixel keeps a
///    range of 0 or NaN as stored (anything else becomes NaN) and NaN xyz as stored (a finite point
///    becomes quiet NaN), so a frame that already satisfies Frame's invariants is read bit for bit.
///  - VIEWPOINT tx ty tz qw qx qy qz is the sensor pose (x_world = pose * x_sensor; absent = identity).
///    The quaternion is normalised and must have a finite norm within 1e-3 of 1 (invalid_value).
///  - `# manhole timestamp_ns N` and `# manhole pose r00 r01 r02 tx r10 ... tz` comments (written by
///    encode_pcd, ignored by other readers) give Frame::timestamp_ns and the exact pose matrix; the
///    pose comment is used only when VIEWPOINT is exactly what encode_pcd writes for it, so a
///    VIEWPOINT edited by another tool always wins.
/// The frame has no sensor geometry (a PCD has none): attach one with sensor::frame_from_ranges.
/// Limits, all checked before allocating: WIDTH and HEIGHT at most INT_MAX, POINTS = WIDTH * HEIGHT at
/// most max_points, and the data section must hold exactly POINTS points: binary POINTS * point size
/// bytes, ascii POINTS non-empty lines of sum(COUNT) values, binary_compressed one block whose declared
/// uncompressed size is POINTS * point size.

#include <manhole/io/export.hpp>
#include <manhole/io/status.hpp>
#include <manhole/sensor/frame.hpp>

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace manhole::io {

/// A frame read from a PCD with the per-point attributes that the frame type does not carry.
struct MANHOLE_IO_EXPORT PcdCloud {
  sensor::Frame frame;                ///< Points, ranges, validity, pose, timestamp; geometry null.
  std::vector<float> intensity;       ///< Per pixel (frame index), empty when the file has no `intensity`.
  std::vector<std::uint16_t> ring;    ///< Per pixel beam index, empty when the file has no `ring`.
  bool has_range = false;             ///< The file has a `range` field (else frame.range_m is |xyz|).
};

/// How the data section is stored.
enum class PcdEncoding {
  ascii,              ///< One line per point, shortest round-trip decimals (`nan` for NaN).
  binary,             ///< Point-major little-endian records.
  binary_compressed,  ///< Field-major, one LZF block, the layout PCL writes and reads.
};

/// What encode_pcd writes.
struct MANHOLE_IO_EXPORT PcdWriteOptions {
  PcdEncoding encoding = PcdEncoding::binary;  ///< Data section layout.
  bool write_range = true;   ///< Adds the F4 `range` field [m] (range_m as is); without it, readers use |xyz|.
  bool valid_only = false;   ///< Unorganized output: only the valid pixels, HEIGHT 1, WIDTH = their count.
};

/// Parses a whole PCD file held in memory; never throws, never reads outside `bytes`.
[[nodiscard]] MANHOLE_IO_EXPORT Result<PcdCloud> parse_pcd(std::string_view bytes);

/// Reads the file at `path` (io_error if it cannot be read or exceeds max_file_bytes) and parses it;
/// messages start with the path.
[[nodiscard]] MANHOLE_IO_EXPORT Result<PcdCloud> load_pcd(const std::string& path);

/// Encodes a frame: fields x y z [range] [intensity] [ring] (F4, F4, F4, U2), VIEWPOINT from the pose
/// (canonical quaternion with qw >= 0) and the two `# manhole` comments. `intensity` and `ring`, when
/// not empty, must have one entry per pixel. Errors: invalid_argument for a frame whose array sizes
/// disagree with rows * cols, a non-positive size, a non-finite or non-rigid pose (tolerance 1e-6), or
/// attribute arrays of the wrong size; empty when `valid_only` and no pixel is valid.
[[nodiscard]] MANHOLE_IO_EXPORT Result<std::string> encode_pcd(const sensor::Frame& frame, const PcdWriteOptions& options = {},
                                             std::span<const float> intensity = {},
                                             std::span<const std::uint16_t> ring = {});
/// encode_pcd of a cloud with its attributes.
[[nodiscard]] MANHOLE_IO_EXPORT Result<std::string> encode_pcd(const PcdCloud& cloud, const PcdWriteOptions& options = {});

/// encode_pcd, then writes the bytes to `path` (io_error if that fails). The value is the byte count.
[[nodiscard]] MANHOLE_IO_EXPORT Result<std::size_t> save_pcd(const std::string& path, const sensor::Frame& frame,
                                           const PcdWriteOptions& options = {});
/// save_pcd of a cloud with its attributes.
[[nodiscard]] MANHOLE_IO_EXPORT Result<std::size_t> save_pcd(const std::string& path, const PcdCloud& cloud,
                                           const PcdWriteOptions& options = {});

}  // namespace manhole::io
