// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// LZF, the compression of PCD `DATA binary_compressed` (liblzf 3.x stream format, as PCL writes it).
/// A stream is a sequence of tokens, each starting with a control byte c:
///  - c < 32: a literal run; the next c + 1 bytes are copied to the output;
///  - c >= 32: a back reference of length L = (c >> 5) + 2, or, when c >> 5 == 7, L = 9 + the next byte;
///    then one byte b; the L bytes start D = ((c & 31) << 8) + b + 1 bytes back in the output (they may
///    overlap the bytes being written, which repeats them).
/// So L is 3..264 and D is 1..8192; the output is at most 88 times the input.

#include <manhole/io/export.hpp>
#include <manhole/io/status.hpp>

#include <cstddef>
#include <string>
#include <string_view>

namespace manhole::io {

/// Compresses `input` into an LZF stream that lzf_decompress (and liblzf's lzf_decompress) expands
/// back to `input`. Greedy matching over a hash of 3-byte prefixes; deterministic. Incompressible
/// input grows by one byte per 32. Empty input gives an empty stream.
[[nodiscard]] MANHOLE_IO_EXPORT std::string lzf_compress(std::string_view input);

/// Expands an LZF stream that must produce exactly `uncompressed_size` bytes. Errors (never reads or
/// writes out of bounds): truncated when a literal run or back reference is cut off by the end of the
/// stream, parse_error for a back reference before the start of the output, size_mismatch when the
/// stream expands to more or fewer than `uncompressed_size` bytes, too_large when `uncompressed_size`
/// exceeds 88 times the stream (no LZF stream can expand that far; checked before allocating).
[[nodiscard]] MANHOLE_IO_EXPORT Result<std::string> lzf_decompress(std::string_view compressed, std::size_t uncompressed_size);

}  // namespace manhole::io
