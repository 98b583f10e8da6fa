// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/io/lzf.hpp>

#include "detail.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

namespace manhole::io {
namespace {

constexpr std::size_t kMaxLiteral = 32;     // c < 32: c + 1 literal bytes.
constexpr std::size_t kMaxOffset = 8192;    // D - 1 has 13 bits.
constexpr std::size_t kMaxMatch = 264;      // L - 2 = 7 + 255.
constexpr std::size_t kMaxExpansion = 88;   // 3 bytes -> 264 bytes.
constexpr unsigned kHashBits = 14;

std::uint32_t hash3(const unsigned char* p) {
  const std::uint32_t v = (std::uint32_t{p[0]} << 16) | (std::uint32_t{p[1]} << 8) | std::uint32_t{p[2]};
  return (v * 2654435761u) >> (32 - kHashBits);
}

void flush_literals(std::string& out, const unsigned char* in, std::size_t begin, std::size_t end) {
  while (begin < end) {
    const std::size_t n = std::min(kMaxLiteral, end - begin);
    out += static_cast<char>(n - 1);
    out.append(reinterpret_cast<const char*>(in + begin), n);
    begin += n;
  }
}

}  // namespace

std::string lzf_compress(std::string_view input) {
  const auto* in = detail::bytes_of(input);
  const std::size_t n = input.size();
  std::string out;
  out.reserve(n + n / kMaxLiteral + 1);
  // Last position + 1 of each 3-byte prefix hash (0 = none).
  std::vector<std::size_t> table(std::size_t{1} << kHashBits, 0);
  std::size_t literal_start = 0;
  std::size_t i = 0;
  while (i + 2 < n) {
    const std::uint32_t h = hash3(in + i);
    const std::size_t candidate = table[h];
    table[h] = i + 1;
    if (candidate != 0) {
      const std::size_t ref = candidate - 1;
      const std::size_t distance = i - ref;  // D >= 1
      if (distance <= kMaxOffset && in[ref] == in[i] && in[ref + 1] == in[i + 1] && in[ref + 2] == in[i + 2]) {
        std::size_t len = 3;
        const std::size_t max_len = std::min(kMaxMatch, n - i);
        while (len < max_len && in[ref + len] == in[i + len]) ++len;
        flush_literals(out, in, literal_start, i);
        const std::size_t code = len - 2;  // 1..262
        const std::size_t off = distance - 1;
        const auto hi = static_cast<unsigned>(off >> 8);
        if (code < 7) {
          out += static_cast<char>(static_cast<unsigned char>((code << 5) | hi));
        } else {
          out += static_cast<char>(static_cast<unsigned char>((7u << 5) | hi));
          out += static_cast<char>(static_cast<unsigned char>(code - 7));
        }
        out += static_cast<char>(static_cast<unsigned char>(off & 0xffu));
        // Index the positions inside the match too, so that later repeats find them.
        for (std::size_t k = i + 1; k < i + len && k + 2 < n; ++k) table[hash3(in + k)] = k + 1;
        i += len;
        literal_start = i;
        continue;
      }
    }
    ++i;
  }
  flush_literals(out, in, literal_start, n);
  return out;
}

Result<std::string> lzf_decompress(std::string_view compressed, std::size_t uncompressed_size) {
  return detail::guarded<std::string>("lzf", [&]() -> Result<std::string> {
    const std::size_t in_size = compressed.size();
    const auto bound = detail::mul(in_size, kMaxExpansion);
    if (!bound || uncompressed_size > *bound) {
      return fail<std::string>(
          Status::too_large, "lzf: " + std::to_string(in_size) + " compressed bytes cannot expand to " +
                                 std::to_string(uncompressed_size) + " (at most " + std::to_string(kMaxExpansion) +
                                 " times the input)");
    }
    std::string out(uncompressed_size, '\0');
    auto* op = reinterpret_cast<unsigned char*>(out.data());
    const auto* ip = detail::bytes_of(compressed);
    std::size_t i = 0;  // input position
    std::size_t o = 0;  // output position
    const auto overflow = [&](std::size_t need) {
      return fail<std::string>(Status::size_mismatch,
                                       "lzf: the stream expands to more than the declared " +
                                           std::to_string(uncompressed_size) + " bytes (a token at input byte " +
                                           std::to_string(i) + " needs " + std::to_string(need) + " more)");
    };
    while (i < in_size) {
      const std::size_t token = i;
      const unsigned ctrl = ip[i++];
      if (ctrl < 32) {
        const std::size_t len = ctrl + 1u;
        if (in_size - i < len) {
          return fail<std::string>(Status::truncated, "lzf: literal run of " + std::to_string(len) +
                                                                  " bytes at input byte " + std::to_string(token) +
                                                                  " is cut off by the end of the stream");
        }
        if (uncompressed_size - o < len) return overflow(len);
        std::copy_n(ip + i, len, op + o);
        i += len;
        o += len;
        continue;
      }
      std::size_t len = ctrl >> 5;
      if (len == 7) {
        if (i >= in_size) {
          return fail<std::string>(Status::truncated, "lzf: back reference at input byte " +
                                                                  std::to_string(token) + " is cut off");
        }
        len += ip[i++];
      }
      if (i >= in_size) {
        return fail<std::string>(Status::truncated,
                                         "lzf: back reference at input byte " + std::to_string(token) + " is cut off");
      }
      const std::size_t distance = ((std::size_t{ctrl} & 0x1fu) << 8) + ip[i++] + 1;
      len += 2;
      if (distance > o) {
        return fail<std::string>(Status::parse_error, "lzf: back reference at input byte " +
                                                                  std::to_string(token) + " points " +
                                                                  std::to_string(distance) + " bytes back, before "
                                                                  "the start of the output (at byte " +
                                                                  std::to_string(o) + ")");
      }
      if (uncompressed_size - o < len) return overflow(len);
      // Byte by byte: the source may overlap the bytes being written (a run).
      for (std::size_t k = 0; k < len; ++k, ++o) op[o] = op[o - distance];
    }
    if (o != uncompressed_size) {
      return fail<std::string>(Status::size_mismatch, "lzf: the stream expands to " + std::to_string(o) +
                                                                  " bytes, not the declared " +
                                                                  std::to_string(uncompressed_size));
    }
    return succeed(std::move(out));
  });
}

}  // namespace manhole::io
