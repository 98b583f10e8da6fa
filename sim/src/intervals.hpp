// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// One interval helper for the seeded variations (vary.cpp) and the tank generator (generate.cpp).
#include <algorithm>
#include <utility>
#include <vector>

namespace manhole::sim::detail {

/// The intervals of [lo, hi] left after removing every interval of `cuts` from it, each at least
/// `min_length` long.
inline std::vector<std::pair<double, double>> cut_interval(double lo, double hi, std::vector<std::pair<double, double>> cuts,
                                                           double min_length) {
  std::sort(cuts.begin(), cuts.end());
  std::vector<std::pair<double, double>> out;
  double from = lo;
  for (const auto& [a, b] : cuts) {
    if (b <= from) continue;
    if (a >= hi) break;
    if (a > from && a - from >= min_length) out.emplace_back(from, a);
    from = std::max(from, b);
  }
  if (hi > from && hi - from >= min_length) out.emplace_back(from, hi);
  return out;
}

}  // namespace manhole::sim::detail
