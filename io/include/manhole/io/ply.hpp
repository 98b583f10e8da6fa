// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// PLY (Stanford polygon format) point read and write, to and from sensor::Frame.
///
/// Reading: `format ascii 1.0` and `format binary_little_endian 1.0` (binary_big_endian gives
/// unsupported); `element vertex N` with properties x, y, z of type float / float32 or double / float64
/// (in any order, converted to float); every other property, list property and element (faces, edges,
/// ...) is skipped, but parsed, so that a file whose counts disagree with its data is an error. The
/// frame is unorganized, 1 x N, with sensor::frame_from_organized_points semantics (range = |xyz|, a
/// vertex at the origin is not valid); identity pose, timestamp 0, no geometry. A PLY has no notion of
/// a missing point: a NaN or infinite coordinate (or a double beyond the float range) is invalid_value.
/// Limits, checked before allocating: N at most max_points, and N vertices must fit in the bytes given
/// (binary: N * vertex size; ascii: at least 2 bytes per value).

#include <manhole/io/export.hpp>
#include <manhole/io/status.hpp>
#include <manhole/sensor/frame.hpp>

#include <string>
#include <string_view>

namespace manhole::io {

/// How encode_ply stores the vertices.
enum class PlyEncoding {
  ascii,                 ///< One line per vertex, shortest round-trip decimals.
  binary_little_endian,  ///< Three little-endian floats per vertex.
};

/// What encode_ply writes.
struct MANHOLE_IO_EXPORT PlyWriteOptions {
  PlyEncoding encoding = PlyEncoding::binary_little_endian;  ///< Vertex data layout.
};

/// Parses a whole PLY file held in memory; never throws, never reads outside `bytes`.
[[nodiscard]] MANHOLE_IO_EXPORT Result<sensor::Frame> parse_ply(std::string_view bytes);

/// Reads the file at `path` (io_error if it cannot be read or exceeds max_file_bytes) and parses it.
[[nodiscard]] MANHOLE_IO_EXPORT Result<sensor::Frame> load_ply(const std::string& path);

/// Encodes the valid pixels of a frame (sensor-frame xyz, float x y z, in frame index order) as
/// `element vertex`. Errors: invalid_argument for a frame whose array sizes disagree with rows * cols;
/// empty when no pixel is valid.
[[nodiscard]] MANHOLE_IO_EXPORT Result<std::string> encode_ply(const sensor::Frame& frame, const PlyWriteOptions& options = {});

/// encode_ply, then writes the bytes to `path` (io_error if that fails). The value is the byte count.
[[nodiscard]] MANHOLE_IO_EXPORT Result<std::size_t> save_ply(const std::string& path, const sensor::Frame& frame,
                                           const PlyWriteOptions& options = {});

}  // namespace manhole::io
