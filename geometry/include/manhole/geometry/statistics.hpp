// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// The one definition of median and percentile in the project (issue 11 §5), for any unit:
/// - percentile: nearest rank. The q-quantile (q in [0, 1]) of N values is the ceil(q · N)-th smallest,
///   the rank clamped to [1, N]: q = 0 is the minimum, q = 1 the maximum, q = 0.5 the lower middle value.
///   A tolerance of 1e-9 on q · N keeps 0.99 · 100 (99.00000000000001 in double) at rank 99.
/// - median: the middle value for an odd N, the mean of the two middle values for an even N.
/// Both reorder their argument (std::nth_element, O(N), no allocation) and give NaN for no values.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <span>

namespace manhole::geometry {

/// The nearest-rank q-quantile of `values` (q in [0, 1], clamped): the ceil(q · N)-th smallest, rank in
/// [1, N]. Reorders `values`; NaN when empty or q is NaN.
[[nodiscard]] inline double percentile(std::span<double> values, double q) {
  if (values.empty() || std::isnan(q)) return std::numeric_limits<double>::quiet_NaN();
  const double n = static_cast<double>(values.size());
  const double rank = std::ceil(std::clamp(q, 0.0, 1.0) * n - 1e-9);
  const auto r = static_cast<std::size_t>(std::clamp(rank, 1.0, n));
  const auto at = values.begin() + static_cast<std::ptrdiff_t>(r - 1);
  std::nth_element(values.begin(), at, values.end());
  return *at;
}

/// The median of `values`: the middle one (odd N) or the mean of the two middle ones (even N).
/// Reorders `values`; NaN when empty.
[[nodiscard]] inline double median(std::span<double> values) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  const auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), mid, values.end());
  if (values.size() % 2 == 1) return *mid;
  const double lower = *std::max_element(values.begin(), mid);  // the largest of the lower half
  return 0.5 * (lower + *mid);
}

}  // namespace manhole::geometry
