// SPDX-License-Identifier: GPL-3.0-or-later
#include "fit_command.hpp"
#include "json_text.hpp"

#include <manhole/geometry/oriented_box.hpp>

#include <cmath>

namespace manhole::apps {

FitOutcome run_fit(const geometry::Points3& points, const FitOptions& options) {
  namespace mg = manhole::geometry;
  FitOutcome out;
  if (!(std::isfinite(options.plane_distance_m) && options.plane_distance_m > 0.0)) {
    out.message = "--plane-distance-m must be a finite number > 0";
    return out;
  }
  mg::PlaneFit fit;
  mg::Points3 inliers;
  if (options.robust) {
    mg::RansacConfig cfg;
    cfg.inlier_distance_m = options.plane_distance_m;
    cfg.seed = options.seed;
    auto r = mg::fit_plane_ransac(points, cfg);
    if (!r) {
      out.message = r.message;
      return out;
    }
    fit = r->fit;
    for (auto i : r->inliers) inliers.push_back(points[i]);
  } else {
    auto r = mg::fit_plane_remove_outliers(points, options.plane_distance_m);
    if (!r) {
      out.message = r.message;
      return out;
    }
    fit = r->fit;
    inliers = r->outliers.inliers;
  }
  auto box = mg::planar_min_box_in_plane(inliers, fit.plane);
  if (!box) {
    out.message = box.message;
    return out;
  }
  nlohmann::json rot = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) rot.push_back(nlohmann::json::array({box->box.rotation(r, 0), box->box.rotation(r, 1), box->box.rotation(r, 2)}));
  out.json = {
      {"method", options.robust ? "ransac" : "tls"},
      {"plane", {{"normal", json_vector(fit.plane.normal)}, {"offset", fit.plane.offset}, {"rms_m", fit.rms_m}}},
      {"inliers", inliers.size()},
      {"outliers", points.size() - inliers.size()},
      {"plane_distance_m", options.plane_distance_m},
      {"box", {{"center", json_vector(box->box.center)}, {"rotation", rot}, {"extents_m", json_vector(box->box.extents_m)}}},
  };
  out.ok = true;
  return out;
}

}  // namespace manhole::apps
