// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/geometry/statistics.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

using manhole::geometry::median;
using manhole::geometry::percentile;

namespace {
double p(std::vector<double> v, double q) { return percentile(v, q); }
double med(std::vector<double> v) { return median(v); }
}  // namespace

// REQ: GEO-008
TEST(Statistics, NearestRankPercentileOddCount) {
  const std::vector<double> v{5.0, 1.0, 4.0, 2.0, 3.0};
  EXPECT_EQ(p(v, 0.0), 1.0);   // rank clamped to 1: the minimum
  EXPECT_EQ(p(v, 0.5), 3.0);   // ceil(2.5) = 3rd
  EXPECT_EQ(p(v, 0.99), 5.0);  // ceil(4.95) = 5th
  EXPECT_EQ(p(v, 1.0), 5.0);
  EXPECT_EQ(p(v, 0.2), 1.0);   // ceil(1.0) = 1st
  EXPECT_EQ(p(v, 0.75), 4.0);  // ceil(3.75) = 4th
}

TEST(Statistics, NearestRankPercentileEvenCount) {
  const std::vector<double> v{4.0, 1.0, 3.0, 2.0};
  EXPECT_EQ(p(v, 0.0), 1.0);
  EXPECT_EQ(p(v, 0.5), 2.0);   // ceil(2) = 2nd: the lower middle
  EXPECT_EQ(p(v, 0.99), 4.0);
  EXPECT_EQ(p(v, 1.0), 4.0);
  EXPECT_EQ(p(v, 0.25), 1.0);
  EXPECT_EQ(p(v, 0.75), 3.0);
  std::vector<double> hundred;
  for (int i = 100; i >= 1; --i) hundred.push_back(i);
  EXPECT_EQ(p(hundred, 0.99), 99.0);  // not 100: 0.99 · 100 is 99.00000000000001 in double
  EXPECT_EQ(p(hundred, 0.95), 95.0);
  EXPECT_EQ(p({7.0}, 0.0), 7.0);
  EXPECT_EQ(p({7.0}, 1.0), 7.0);
  EXPECT_TRUE(std::isnan(p({}, 0.5)));
}

// REQ: GEO-008
TEST(Statistics, MedianIsTheMiddleOrTheMeanOfTheTwoMiddle) {
  EXPECT_EQ(med({4.0, 1.0, 3.0}), 3.0);
  EXPECT_EQ(med({4.0, 1.0, 3.0, 2.0}), 2.5);
  EXPECT_EQ(med({2.0, 2.0, 9.0, 2.0}), 2.0);
  EXPECT_EQ(med({-1.0, 1.0}), 0.0);
  EXPECT_EQ(med({7.0}), 7.0);
  EXPECT_TRUE(std::isnan(med({})));
}
