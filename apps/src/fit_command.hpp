// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// `manhole fit`: plane fit, outlier removal beyond d_thp, planar minimal box, as JSON.

#include <manhole/geometry/plane.hpp>
#include <manhole/geometry/points.hpp>

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>

namespace manhole::apps {

struct FitOptions {
  double plane_distance_m = 0.10;  ///< d_thp [m] (the published detector's value).
  /// First plane: seeded RANSAC (default; robust to the returns seen through the opening) or the
  /// paper's literal total-least-squares fit. Both refit by TLS on the points within d_thp.
  bool robust = true;
  std::uint64_t seed = 1;          ///< RANSAC seed.
};

struct FitOutcome {
  bool ok = false;
  std::string message;   ///< Why not, one line.
  nlohmann::json json;   ///< The document written by `manhole fit`.
};

/// Fits and boxes; `json` has "plane", "inliers", "outliers", "box" and "method".
FitOutcome run_fit(const geometry::Points3& points, const FitOptions& options);

}  // namespace manhole::apps
