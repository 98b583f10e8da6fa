// SPDX-License-Identifier: GPL-3.0-or-later
// Known answers for the seeded index sampler: the numbers below were computed from the formula in
// random.hpp by an independent implementation (mt19937_64 as the standard specifies it, Lemire's
// multiply-high with rejection), so any standard library must reproduce them exactly.
#include <manhole/geometry/plane.hpp>
#include <manhole/geometry/random.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <random>
#include <vector>

namespace mg = manhole::geometry;

namespace {

std::vector<std::uint64_t> draws(std::uint64_t seed, std::uint64_t n, int count) {
  std::mt19937_64 engine(seed);
  std::vector<std::uint64_t> v;
  for (int i = 0; i < count; ++i) v.push_back(mg::uniform_index(engine, n));
  return v;
}

/// Counts the engine's outputs, to see rejections.
struct CountingEngine {
  using result_type = std::uint64_t;
  static constexpr result_type min() { return 0; }
  static constexpr result_type max() { return ~result_type{0}; }
  std::mt19937_64 engine;
  int calls = 0;
  result_type operator()() {
    ++calls;
    return engine();
  }
};

}  // namespace

TEST(UniformIndex, TheEngineIsTheStandardOne) {
  // [rand.predef]: the 10000th output of a default-constructed mt19937_64.
  std::mt19937_64 engine;
  engine.discard(9999);
  EXPECT_EQ(engine(), 9981545732273789042u);
}

TEST(UniformIndex, MultiplyHighIsExact) {
  const auto max = mg::multiply_64x64(~std::uint64_t{0}, ~std::uint64_t{0});  // (2^64 - 1)^2 = 2^128 - 2^65 + 1
  EXPECT_EQ(max.high, ~std::uint64_t{0} - 1);
  EXPECT_EQ(max.low, 1u);
  const auto p = mg::multiply_64x64(0x123456789abcdef0u, 0x0fedcba987654321u);
  EXPECT_EQ(p.high, 0x0121fa00ad77d742u);
  EXPECT_EQ(p.low, 0x2236d88fe5618cf0u);
}

// REQ: GEO-002
TEST(UniformIndex, KnownAnswersForFixedSeeds) {
  EXPECT_EQ(draws(1, 10, 12), (std::vector<std::uint64_t>{1, 1, 4, 0, 3, 9, 4, 0, 5, 6, 0, 5}));
  EXPECT_EQ(draws(1, 50, 9), (std::vector<std::uint64_t>{6, 6, 22, 1, 17, 45, 23, 3, 28}));
  EXPECT_EQ(draws(42, 1000, 6), (std::vector<std::uint64_t>{755, 639, 752, 136, 903, 94}));
  EXPECT_EQ(draws(~std::uint64_t{0}, 7, 8), (std::vector<std::uint64_t>{0, 5, 0, 3, 6, 3, 1, 2}));
  EXPECT_EQ(draws(5, 20, 3), (std::vector<std::uint64_t>{13, 0, 4}));
  std::mt19937_64 engine(1);
  EXPECT_EQ(mg::uniform_index(engine, 0), 0u);
  EXPECT_EQ(mg::uniform_index(engine, 1), 0u);
}

TEST(UniformIndex, RejectionKeepsExactUniformity) {
  // n = 2^63 + 1: 2^64 mod n = 2^63 - 1, so about half the draws are rejected; 6 indices took 13 words.
  CountingEngine e{std::mt19937_64(3)};
  std::vector<std::uint64_t> v;
  for (int i = 0; i < 6; ++i) v.push_back(mg::uniform_index(e, (std::uint64_t{1} << 63) + 1));
  EXPECT_EQ(v, (std::vector<std::uint64_t>{1805601941493796083u, 3194689311659319114u, 6499940509925093669u,
                                           1532330634730337793u, 5453744999835802785u, 5239988583282302760u}));
  EXPECT_EQ(e.calls, 13);
}

/// Always returns the same word.
struct ConstantEngine {
  using result_type = std::uint64_t;
  static constexpr result_type min() { return 0; }
  static constexpr result_type max() { return ~result_type{0}; }
  result_type word = 0;
  result_type operator()() const { return word; }
};

// The doubles' mapping (x >> 11) · 2^-53: the top 53 bits of each word, computed for these seeds by the
// same independent mt19937_64 as above. Every value is exact (a 53-bit integer times a power of two).
TEST(UniformUnit, KnownAnswersForFixedSeeds) {
  std::mt19937_64 one(1), forty_two(42);
  for (const std::uint64_t k : {1205853608176909u, 1228645356299039u, 4064182545636552u, 189369414526648u}) {
    EXPECT_EQ(mg::uniform_unit(one), static_cast<double>(k) * 0x1.0p-53);
  }
  for (const std::uint64_t k : {6801836353641660u, 5755883094484128u, 6774721691634639u, 1227435214455642u}) {
    EXPECT_EQ(mg::uniform_unit(forty_two), static_cast<double>(k) * 0x1.0p-53);
  }
  // uniform_real is lo + (hi - lo) · uniform_unit, one word per value, in the engine's order.
  std::mt19937_64 a(1), b(1);
  for (int i = 0; i < 4; ++i) {
    const double u = mg::uniform_unit(b);
    EXPECT_EQ(mg::uniform_real(a, -0.25, 0.75), -0.25 + 1.0 * u);
  }
  EXPECT_EQ(a(), b());
}

TEST(UniformUnit, TheEndsOfTheRange) {
  ConstantEngine zero{0}, low_bits{(std::uint64_t{1} << 11) - 1}, all_ones{~std::uint64_t{0}};
  EXPECT_EQ(mg::uniform_unit(zero), 0.0);
  EXPECT_EQ(mg::uniform_unit(low_bits), 0.0);  // the low 11 bits are dropped
  const double top = mg::uniform_unit(all_ones);
  EXPECT_LT(top, 1.0);
  EXPECT_EQ(top, 1.0 - 0x1.0p-53);
  EXPECT_EQ(mg::uniform_real(all_ones, 2.0, 2.0), 2.0);
  EXPECT_LT(mg::uniform_real(all_ones, -1.0, 3.0), 3.0);
}

// RANSAC draws its triplets through uniform_index: with one iteration, seed 5 and 20 points the triplet
// is indices {13, 0, 4} on every platform. The points lie on the twisted cubic (t, t^2, t^3), t = 0..19,
// where no four are coplanar (every other point is > 5 mm off a triplet's plane), so with d_thp = 1 mm
// the consensus set is exactly the triplet drawn.
TEST(UniformIndex, RansacDrawsTheSpecifiedTriplet) {
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 20; ++i) pts.emplace_back(i, i * i, i * i * i);
  mg::RansacConfig c;
  c.inlier_distance_m = 0.001;
  c.max_iterations = 1;
  c.seed = 5;
  const auto r = mg::fit_plane_ransac(pts, c);
  ASSERT_TRUE(r.ok()) << r.message;
  auto inliers = r->inliers;
  std::sort(inliers.begin(), inliers.end());
  EXPECT_EQ(inliers, (std::vector<std::size_t>{0, 4, 13}));
  EXPECT_EQ(r->iterations, 1);
}
