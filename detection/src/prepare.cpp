// SPDX-License-Identifier: GPL-3.0-or-later
#include "prepare.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <sstream>

namespace manhole::detection::detail {
namespace {

std::string describe_first_problem(const sensor::Frame& f) {
  const std::size_t n = f.size();
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t vld = f.valid[i];
    if (vld == 0) continue;
    std::ostringstream os;
    if (vld != 1) {
      os << "frame: valid[" << i << "] is neither 0 nor 1";
      return os.str();
    }
    const float r = f.range_m[i];
    const auto& p = f.xyz[i];
    if (!(r > 0.0f) || !std::isfinite(r) || !std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.z())) {
      os << "frame: pixel (" << i / static_cast<std::size_t>(f.cols) << ", " << i % static_cast<std::size_t>(f.cols)
         << ") is valid but its range or point is not finite and positive";
      return os.str();
    }
  }
  return "frame: a pixel is not well formed";  // not reached: the fast pass found one
}

// Four lanes of 32 bits or floats, sixteen of bytes: GCC's vector extensions, which compile to SSE2 on
// x86-64 and to NEON on aarch64 (the same results: integer and IEEE single operations only).
using U32x4 = std::uint32_t __attribute__((vector_size(16)));
using I32x4 = std::int32_t __attribute__((vector_size(16)));
using F32x4 = float __attribute__((vector_size(16)));
using U8x16 = std::uint8_t __attribute__((vector_size(16)));

// For four valid flags (bit k of the index = pixel k's flag is 1), the lane masks of their twelve point
// coordinates as they lie in memory: x0 y0 z0 x1 | y1 z1 x2 y2 | z2 x3 y3 z3.
struct PointLaneMasks {
  U32x4 a[16], b[16], c[16];
  U32x4 pixel[16];  ///< Lane k = pixel k's flag.
  PointLaneMasks() noexcept {
    for (unsigned m = 0; m < 16; ++m) {
      std::uint32_t v[4];
      for (unsigned k = 0; k < 4; ++k) v[k] = (m >> k & 1u) != 0 ? ~0u : 0u;
      a[m] = U32x4{v[0], v[0], v[0], v[1]};
      b[m] = U32x4{v[1], v[1], v[2], v[2]};
      c[m] = U32x4{v[2], v[3], v[3], v[3]};
      pixel[m] = U32x4{v[0], v[1], v[2], v[3]};
    }
  }
};
const PointLaneMasks kPointLanes;
static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float), "the points are read as packed floats");
static_assert(std::endian::native == std::endian::little, "pixel k of a group is byte k of the flags' word");

constexpr int kChunk = 256;  // columns per pass pair: the index buffer stays in L1

// One row in chunks of kChunk columns, each in two passes:
// 1. eight pixels' flags at a time (their vector part in two groups of four, or one of eight when
//    `Wide`), then groups of four: the valid flags and the mask give `usable`; a valid pixel's range must be
//    finite and positive and its point finite (exponent bits not all ones, masked by the flags); the
//    range becomes a table index, clamped, and a pixel without a usable return gets index `blank`
//    (the table's 255 entry);
// 2. the table lookup (the only gather), eight bytes per store.
// Measured against the one-pixel-at-a-time loop it replaced: docs/detector.md. Returns false when a
// valid flag is neither 0 nor 1 or a valid pixel's range or point is bad; the caller then describes
// the first such pixel. `usable`, `row` and the count are meaningful only when it returns true.
// `Wide`: eight pixels per vector step (x86-64 with AVX2, prepare_row_avx2); the same operations lane for
// lane, so the same result.
template <bool Masked, bool Wide>
[[gnu::always_inline]] inline bool prepare_row_impl(std::size_t base, int W, const std::uint8_t* valid, const float* ranges,
                                                    const Eigen::Vector3f* points, const std::uint8_t* mask, const std::uint8_t* lut,
                                                    std::int32_t blank, float lut_scale, float last, std::uint8_t* row,
                                                    std::uint8_t* usable, int& count) noexcept {
  const std::uint8_t* const vr = valid + base;
  const float* const rr = ranges + base;
  const float* const pr = points[base].data();  // Eigen::Vector3f is three packed floats
  const std::uint8_t* const mr = Masked ? mask + base : nullptr;
  std::uint8_t* const ur = usable + base;
  const U32x4 exponent = {0x7f800000u, 0x7f800000u, 0x7f800000u, 0x7f800000u};
  const F32x4 zero = {0.0f, 0.0f, 0.0f, 0.0f};
  const F32x4 largest = {3.0e38f, 3.0e38f, 3.0e38f, 3.0e38f};  // +inf and NaN fail `<=`
  const F32x4 scale = {lut_scale, lut_scale, lut_scale, lut_scale};
  const F32x4 top = {last, last, last, last};
  const I32x4 blanks = {blank, blank, blank, blank};
  U32x4 bad = {0, 0, 0, 0};
  std::uint32_t flags = 0;
  int n_use = 0;
  alignas(16) std::int32_t index[kChunk];
  // Four pixels' points, range and table index (the vector part), given their valid and usable bits.
  auto four = [&](int col, int c0, unsigned vbits, unsigned ubits) __attribute__((always_inline)) {
    U32x4 p0, p1, p2;
    std::memcpy(&p0, pr + 3 * col, 16);
    std::memcpy(&p1, pr + 3 * col + 4, 16);
    std::memcpy(&p2, pr + 3 * col + 8, 16);
    bad |= (reinterpret_cast<U32x4>((p0 & exponent) == exponent) & kPointLanes.a[vbits]) |
           (reinterpret_cast<U32x4>((p1 & exponent) == exponent) & kPointLanes.b[vbits]) |
           (reinterpret_cast<U32x4>((p2 & exponent) == exponent) & kPointLanes.c[vbits]);
    F32x4 r;
    std::memcpy(&r, rr + col, 16);
    bad |= ~reinterpret_cast<U32x4>((r > zero) & (r <= largest)) & kPointLanes.pixel[vbits];
    F32x4 q = r * scale;
    q = q > zero ? q : zero;  // NaN and negative → 0 (such a pixel is unused or a problem)
    q = q < top ? q : top;
    const I32x4 qi = __builtin_convertvector(q, I32x4);
    const I32x4 use = reinterpret_cast<I32x4>(kPointLanes.pixel[ubits]);  // lanes of all ones or zeros
    const I32x4 idx = (qi & use) | (blanks & ~use);
    std::memcpy(index + (col - c0), &idx, 16);
  };
  // The low bit of each of 4 bytes, gathered into 4 bits by one multiplication: byte k's bit lands on
  // bit 21 + k (the 16 partial products 8i + 7j are distinct bits, so nothing carries).
  auto low_bits = [](std::uint32_t bytes01) __attribute__((always_inline)) { return (bytes01 * 0x00204081u) >> 21 & 0xfu; };
  // The flags of sizeof(Word) pixels from `col`, one byte each: `low` = the valid bytes' low bits,
  // `use` = those of the usable ones (valid and not masked), written to `usable`; the raw valid bytes
  // go into `flags` (a byte other than 0 or 1 is a problem) and the usable count into n_use.
  auto word_flags = [&]<class Word>(int col, Word& low, Word& use) __attribute__((always_inline)) {
    constexpr Word ones = static_cast<Word>(~Word{0}) / 0xff;  // 0x01 in every byte
    constexpr int last_byte = 8 * (static_cast<int>(sizeof(Word)) - 1);
    Word v;
    std::memcpy(&v, vr + col, sizeof(Word));
    if constexpr (sizeof(Word) == 8) flags |= static_cast<std::uint32_t>(v) | static_cast<std::uint32_t>(v >> 32);
    else flags |= v;
    low = v & ones;
    use = low;
    if constexpr (Masked) {
      Word m;
      std::memcpy(&m, mr + col, sizeof(Word));
      // The top bit of each byte of `nz` is set exactly when that mask byte is non-zero (no carry
      // crosses a byte: each byte sum is at most 0x7f + 0x7f).
      const Word nz = (((m & (ones * 0x7f)) + ones * 0x7f) | m) >> 7 & ones;
      use &= ~nz;
    }
    std::memcpy(ur + col, &use, sizeof(Word));
    n_use += static_cast<int>((use * ones) >> last_byte);  // the byte sum (each 0 or 1); no popcnt on baseline x86-64
  };
  for (int c0 = 0; c0 < W; c0 += kChunk) {
    const int c1 = std::min(W, c0 + kChunk);
    int col = c0;
    // Eight pixels' flags in 64-bit words, then their two groups of four.
    for (; col + 8 <= c1; col += 8) {
      std::uint64_t low8 = 0, u8 = 0;
      word_flags(col, low8, u8);
      if constexpr (Wide) {
        // The 8 low bits in one multiplication (byte k's bit lands on bit 56 + k; the partial products
        // 8i + 7j, j = 1..8, are distinct bits). Lanes of the points' three vectors belong to pixels
        // 0 0 0 1 1 1 2 2 | 2 3 3 3 4 4 4 5 | 5 5 6 6 6 7 7 7: a lane's mask is its pixel's bit.
        using U32x8 = std::uint32_t __attribute__((vector_size(32)));
        using I32x8 = std::int32_t __attribute__((vector_size(32)));
        using F32x8 = float __attribute__((vector_size(32)));
        constexpr std::uint64_t kGather8 = 0x0102040810204080u;
        const auto vb = static_cast<std::uint32_t>((low8 * kGather8) >> 56);
        const auto ub = Masked ? static_cast<std::uint32_t>((u8 * kGather8) >> 56) : vb;
        const U32x8 bits_v = {vb, vb, vb, vb, vb, vb, vb, vb}, bits_u = {ub, ub, ub, ub, ub, ub, ub, ub};
        const U32x8 lane_a = {1, 1, 1, 2, 2, 2, 4, 4}, lane_b = {4, 8, 8, 8, 16, 16, 16, 32},
                    lane_c = {32, 32, 64, 64, 64, 128, 128, 128}, lane_p = {1, 2, 4, 8, 16, 32, 64, 128};
        const U32x8 none = {0, 0, 0, 0, 0, 0, 0, 0};
        const U32x8 exp8 = {0x7f800000u, 0x7f800000u, 0x7f800000u, 0x7f800000u, 0x7f800000u, 0x7f800000u, 0x7f800000u, 0x7f800000u};
        U32x8 p0, p1, p2;
        std::memcpy(&p0, pr + 3 * col, 32);
        std::memcpy(&p1, pr + 3 * col + 8, 32);
        std::memcpy(&p2, pr + 3 * col + 16, 32);
        const U32x8 pix_v = reinterpret_cast<U32x8>((bits_v & lane_p) != none);
        U32x8 bad8 = (reinterpret_cast<U32x8>((p0 & exp8) == exp8) & reinterpret_cast<U32x8>((bits_v & lane_a) != none)) |
                     (reinterpret_cast<U32x8>((p1 & exp8) == exp8) & reinterpret_cast<U32x8>((bits_v & lane_b) != none)) |
                     (reinterpret_cast<U32x8>((p2 & exp8) == exp8) & reinterpret_cast<U32x8>((bits_v & lane_c) != none));
        F32x8 r;
        std::memcpy(&r, rr + col, 32);
        const F32x8 zero8 = {0, 0, 0, 0, 0, 0, 0, 0};
        const F32x8 largest8 = {3.0e38f, 3.0e38f, 3.0e38f, 3.0e38f, 3.0e38f, 3.0e38f, 3.0e38f, 3.0e38f};
        const F32x8 scale8 = {lut_scale, lut_scale, lut_scale, lut_scale, lut_scale, lut_scale, lut_scale, lut_scale};
        const F32x8 top8 = {last, last, last, last, last, last, last, last};
        const I32x8 blanks8 = {blank, blank, blank, blank, blank, blank, blank, blank};
        bad8 |= ~reinterpret_cast<U32x8>((r > zero8) & (r <= largest8)) & pix_v;
        F32x8 q = r * scale8;
        q = q > zero8 ? q : zero8;  // as `four`
        q = q < top8 ? q : top8;
        const I32x8 qi = __builtin_convertvector(q, I32x8);
        const I32x8 use = reinterpret_cast<I32x8>((bits_u & lane_p) != none);
        const I32x8 idx = (qi & use) | (blanks8 & ~use);
        std::memcpy(index + (col - c0), &idx, 32);
        U32x4 lo, hi;
        std::memcpy(&lo, &bad8, 16);
        std::memcpy(&hi, reinterpret_cast<const char*>(&bad8) + 16, 16);
        bad |= lo | hi;
      } else {
        // Byte order: the first pixel is the lowest byte (x86-64 and aarch64 are little-endian).
        const unsigned vb0 = low_bits(static_cast<std::uint32_t>(low8)), vb1 = low_bits(static_cast<std::uint32_t>(low8 >> 32));
        // Without a mask the usable flags are the valid flags' low bits.
        const unsigned ub0 = Masked ? low_bits(static_cast<std::uint32_t>(u8)) : vb0;
        const unsigned ub1 = Masked ? low_bits(static_cast<std::uint32_t>(u8 >> 32)) : vb1;
        four(col, c0, vb0, ub0);
        four(col + 4, c0, vb1, ub1);
      }
    }
    for (; col + 4 <= c1; col += 4) {
      std::uint32_t low4 = 0, u4 = 0;
      word_flags(col, low4, u4);
      const unsigned vbits = low_bits(low4);
      four(col, c0, vbits, Masked ? low_bits(u4) : vbits);
    }
    for (; col < c1; ++col) {  // the tail of a width that is not a multiple of 4
      const std::uint32_t vld = vr[col];
      flags |= vld;
      const float range = rr[col];
      const float* p = pr + 3 * static_cast<std::size_t>(col);
      const bool point_bad = !std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]);
      if (vld != 0 && (point_bad || !(range > 0.0f && range <= 3.0e38f))) bad[0] |= 1u;
      std::uint32_t use = vld & 1u;
      if constexpr (Masked) use &= static_cast<std::uint32_t>(mr[col] == 0);
      ur[col] = static_cast<std::uint8_t>(use);
      n_use += static_cast<int>(use);
      float q = range * lut_scale;
      q = q > 0.0f ? q : 0.0f;
      q = q < last ? q : last;
      index[col - c0] = use != 0 ? static_cast<std::int32_t>(q) : blank;
    }
    // The lookups eight at a time, written with one 8-byte store: a byte store per pixel was the
    // pass's largest cost (a third of it under `perf record`).
    int k = c0;
    for (; k + 8 <= c1; k += 8) {
      const std::int32_t* const ix = index + (k - c0);
      const std::uint8_t bytes[8] = {lut[ix[0]], lut[ix[1]], lut[ix[2]], lut[ix[3]],
                                     lut[ix[4]], lut[ix[5]], lut[ix[6]], lut[ix[7]]};
      std::memcpy(row + k, bytes, 8);
    }
    for (; k < c1; ++k) row[k] = lut[index[k - c0]];
  }
  count += n_use;
  return (bad[0] | bad[1] | bad[2] | bad[3]) == 0 && (flags & 0xfefefefeu) == 0;
}

template <bool Masked>
bool prepare_row(std::size_t base, int W, const std::uint8_t* valid, const float* ranges, const Eigen::Vector3f* points,
                 const std::uint8_t* mask, const std::uint8_t* lut, std::int32_t blank, float lut_scale, float last,
                 std::uint8_t* row, std::uint8_t* usable, int& count) noexcept {
  return prepare_row_impl<Masked, false>(base, W, valid, ranges, points, mask, lut, blank, lut_scale, last, row, usable, count);
}

#if defined(__x86_64__)
// The same pass, compiled for AVX2 (eight lanes): chosen at run time where the processor has it.
template <bool Masked>
__attribute__((target("avx2"))) bool prepare_row_avx2(std::size_t base, int W, const std::uint8_t* valid, const float* ranges,
                                                      const Eigen::Vector3f* points, const std::uint8_t* mask,
                                                      const std::uint8_t* lut, std::int32_t blank, float lut_scale, float last,
                                                      std::uint8_t* row, std::uint8_t* usable, int& count) noexcept {
  return prepare_row_impl<Masked, true>(base, W, valid, ranges, points, mask, lut, blank, lut_scale, last, row, usable, count);
}
bool have_avx2() noexcept {
  __builtin_cpu_init();  // this runs during static initialisation, possibly before libgcc's own
  return __builtin_cpu_supports("avx2") != 0;
}
const bool kHaveAvx2 = have_avx2();
#else
constexpr bool kHaveAvx2 = false;
#endif

using RowPass = bool (*)(std::size_t, int, const std::uint8_t*, const float*, const Eigen::Vector3f*, const std::uint8_t*,
                         const std::uint8_t*, std::int32_t, float, float, std::uint8_t*, std::uint8_t*, int&) noexcept;
RowPass row_pass(bool masked, PassWidth width) noexcept {
#if defined(__x86_64__)
  if (width == PassWidth::automatic && kHaveAvx2) return masked ? &prepare_row_avx2<true> : &prepare_row_avx2<false>;
#else
  (void)width;
#endif
  return masked ? &prepare_row<true> : &prepare_row<false>;
}

}  // namespace

bool prepare_has_wide_pass() noexcept { return kHaveAvx2; }

PreparedRows prepare_rows(const sensor::Frame& f, const std::uint8_t* mask, const std::uint8_t* lut, std::size_t lut_size,
                          float lut_scale, int pad, std::uint8_t* image, std::size_t image_step, std::uint8_t* usable,
                          int row_begin, int row_end, PassWidth width) noexcept {
  // The table's last entry is 255 (no return); the range entries are the ones before it.
  PreparedRows out;
  const RowPass pass = row_pass(mask != nullptr, width);
  const int W = f.cols;
  const Eigen::Vector3f* const xyz = f.xyz.data();
  const float last = static_cast<float>(lut_size - 2);
  const auto blank = static_cast<std::int32_t>(lut_size - 1);
  int count = 0;
  for (int r = std::max(0, row_begin); r < std::min(f.rows, row_end); ++r) {
    std::uint8_t* const row = image + static_cast<std::size_t>(r) * image_step;
    const std::size_t base = static_cast<std::size_t>(r) * static_cast<std::size_t>(W);
    const bool ok = pass(base, W, f.valid.data(), f.range_m.data(), xyz, mask, lut, blank, lut_scale, last, row, usable, count);
    if (!ok) {
      out.ok = false;
      return out;
    }
    if (pad > 0) std::memcpy(row + W, row, static_cast<std::size_t>(pad));
  }
  out.usable = count;
  return out;
}

std::string describe_problem(const sensor::Frame& f) noexcept {
  try {
    return describe_first_problem(f);
  } catch (...) {
    return "frame: a pixel is not well formed (and no memory to say which)";
  }
}

Prepared prepare_pixels(const sensor::Frame& f, const std::uint8_t* mask, const std::uint8_t* lut, std::size_t lut_size,
                        float lut_scale, int pad, std::uint8_t* image, std::size_t image_step,
                        std::uint8_t* usable, PassWidth width) noexcept {
  Prepared out;
  const PreparedRows rows = prepare_rows(f, mask, lut, lut_size, lut_scale, pad, image, image_step, usable, 0, f.rows, width);
  if (!rows.ok) {
    out.problem = describe_problem(f);
    return out;
  }
  out.usable = rows.usable;
  return out;
}

int fill_isolated_holes(int rows, int cols, bool wraps, int pad, int min_neighbours, const std::uint8_t* usable,
                        std::uint8_t* filled, std::uint8_t* image, std::size_t image_step) noexcept {
  const auto W = static_cast<std::size_t>(cols);
  // Only the entries of pixels without a usable return are written (FrameView::hole reads no other):
  // the first and last rows are never filled, and a row whose every pixel returns is skipped whole.
  if (rows > 0) {
    std::memset(filled, 0, W);
    std::memset(filled + (static_cast<std::size_t>(rows) - 1) * W, 0, W);
  }
  int count = 0;
  for (int r = 1; r + 1 < rows; ++r) {
    const std::size_t base = static_cast<std::size_t>(r) * W;
    const std::uint8_t* const u = usable + base;
    if (std::memchr(u, 0, W) == nullptr) continue;  // the common row: every pixel has a return
    const std::uint8_t* const rows3[3] = {image + (static_cast<std::size_t>(r) - 1) * image_step,
                                          image + static_cast<std::size_t>(r) * image_step,
                                          image + (static_cast<std::size_t>(r) + 1) * image_step};
    const std::uint8_t* const use3[3] = {u - W, u, u + W};
    for (int c = 0; c < cols; ++c) {
      if (u[c] != 0) continue;
      filled[base + static_cast<std::size_t>(c)] = 0;
      int left = c - 1, right = c + 1;
      if (wraps) {
        if (left < 0) left = cols - 1;
        if (right >= cols) right = 0;
      } else if (left < 0 || right >= cols) {
        continue;
      }
      const int xs[3] = {left, c, right};
      std::uint8_t v[8];
      int k = 0;
      for (int dy = 0; dy < 3; ++dy)
        for (int dx = 0; dx < 3; ++dx) {
          if (dy == 1 && dx == 1) continue;
          if (use3[dy][xs[dx]] != 0) v[k++] = rows3[dy][xs[dx]];
        }
      if (k < min_neighbours) continue;
      for (int a = 1; a < k; ++a)  // at most 8 values: an insertion sort (std::sort trips -Warray-bounds)
        for (int b = a; b > 0 && v[b - 1] > v[b]; --b) std::swap(v[b - 1], v[b]);
      // The original values only: a filled neighbour has no return and is not among them, so the order
      // of the pass does not matter.
      std::uint8_t* const out = image + static_cast<std::size_t>(r) * image_step;
      out[c] = v[k / 2];
      if (c < pad) out[cols + c] = v[k / 2];
      filled[base + static_cast<std::size_t>(c)] = 1;
      ++count;
    }
  }
  return count;
}

}  // namespace manhole::detection::detail
