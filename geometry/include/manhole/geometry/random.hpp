// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// Random integers and doubles whose sequence is fixed by this file, not by the standard library.
/// std::mt19937_64's output is specified by the C++ standard, but std::uniform_int_distribution's mapping
/// of it to a range is each library's choice (libstdc++, libc++ and MSVC draw different indices from the
/// same engine; std::uniform_real_distribution likewise), so "same seed, same result" would hold on one
/// platform only. The project's seeded samplers map the engine's 64-bit outputs through
/// uniform_index (integers) or uniform_unit / uniform_real (doubles).

#include <manhole/geometry/export.hpp>

#include <cstdint>
#include <limits>

namespace manhole::geometry {

/// The 128-bit product a · b as its high and low 64-bit halves, in 32-bit limbs (portable: no __int128).
struct MANHOLE_GEOMETRY_EXPORT Product128 {
  std::uint64_t high = 0;  ///< Bits 127..64 of the product, i.e. ⌊a · b / 2^64⌋.
  std::uint64_t low = 0;   ///< Bits 63..0 of the product, i.e. a · b mod 2^64.
};
/// The exact 128-bit product a · b (schoolbook multiplication of 32-bit limbs; no overflow, no __int128).
[[nodiscard]] constexpr Product128 multiply_64x64(std::uint64_t a, std::uint64_t b) noexcept {
  const std::uint64_t a_lo = a & 0xffffffffu, a_hi = a >> 32;
  const std::uint64_t b_lo = b & 0xffffffffu, b_hi = b >> 32;
  const std::uint64_t lo_lo = a_lo * b_lo, hi_lo = a_hi * b_lo, lo_hi = a_lo * b_hi, hi_hi = a_hi * b_hi;
  const std::uint64_t middle = (lo_lo >> 32) + (hi_lo & 0xffffffffu) + lo_hi;  // < 3 · 2^32 · 2^32: no overflow
  return {hi_hi + (hi_lo >> 32) + (middle >> 32), (middle << 32) | (lo_lo & 0xffffffffu)};
}

/// A uniformly distributed index in [0, n) from `engine`, a generator of full 64-bit words (min() == 0,
/// max() == 2^64 − 1, e.g. std::mt19937_64). Lemire's multiply-high with rejection (D. Lemire, "Fast
/// random integer generation in an interval", ACM TOMACS 2019): x = engine(), m = x · n (128 bits),
/// the index is m >> 64; when the low half of m is below 2^64 mod n the draw is rejected and x redrawn,
/// which makes every index exactly equally likely (a rejection happens with probability < n / 2^64,
/// i.e. practically never for point counts). n = 0 gives 0 without drawing.
template <class Engine>
[[nodiscard]] std::uint64_t uniform_index(Engine& engine, std::uint64_t n) {
  static_assert(Engine::min() == 0 && Engine::max() == std::numeric_limits<std::uint64_t>::max(),
                "uniform_index needs an engine of full 64-bit words");
  if (n == 0) return 0;
  Product128 m = multiply_64x64(static_cast<std::uint64_t>(engine()), n);
  if (m.low < n) {
    const std::uint64_t threshold = (std::uint64_t{0} - n) % n;  // 2^64 mod n
    while (m.low < threshold) m = multiply_64x64(static_cast<std::uint64_t>(engine()), n);
  }
  return m.high;
}

/// A uniformly distributed double in [0, 1) from one output x of `engine` (a generator of full 64-bit words):
/// (x >> 11) · 2^-53, the top 53 bits as the significand, so every value is a multiple of 2^-53 and 1 is
/// never reached. One engine output per call.
template <class Engine>
[[nodiscard]] double uniform_unit(Engine& engine) {
  static_assert(Engine::min() == 0 && Engine::max() == std::numeric_limits<std::uint64_t>::max(),
                "uniform_unit needs an engine of full 64-bit words");
  return static_cast<double>(static_cast<std::uint64_t>(engine()) >> 11) * 0x1.0p-53;
}

/// lo + (hi − lo) · uniform_unit(engine): uniform in [lo, hi) (lo itself when lo == hi), except that the
/// rounding of the sum can give hi itself when |lo| is much larger than hi − lo. One engine output.
template <class Engine>
[[nodiscard]] double uniform_real(Engine& engine, double lo, double hi) {
  return lo + (hi - lo) * uniform_unit(engine);
}

}  // namespace manhole::geometry
