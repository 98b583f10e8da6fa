// SPDX-License-Identifier: GPL-3.0-or-later
/// \file
/// Google Benchmark programs for manhole::geometry: plane fits (TLS, RANSAC, fit + removeOutliers),
/// the three oriented boxes (planar minimum, also in a given plane; CGAL 3-D OBB; PCA baseline) and
/// corridor clearance, each at 100, 1 000 and 10 000 points.
/// Run through scripts/bench; results in docs/benchmarks.md.
///
/// Inputs are synthetic and deterministic (std::mt19937_64 with a fixed seed, generated once per size
/// and outside the timed loop):
///  - rim: a rectangular manhole opening 0.8 m × 0.6 m in a plate, the rim being a 5 cm lip around it,
///    Gaussian noise σ = 1.5 cm on every coordinate, rotated off-axis and placed ~2.5 m from the sensor;
///  - rim with outliers: the same with every 4th point (25 %) replaced by a return from a wall 1–3 m
///    behind the plate, seen through the opening;
///  - plate: a 1.6 m × 1.6 m plate with the 0.8 m × 0.6 m hole (same noise and pose) and a 3-vertex
///    path in front of the hole → hole centre → behind the hole (bent sideways by 10 cm).
///
/// Besides time and items/s, counters carry what the numbers mean: the normal error of each plane
/// fit against the true normal, and for the boxes the face area of all three methods, so that the
/// speed/quality trade-off of planar_min_box vs oriented_box_3d vs pca_box is visible in the JSON.

#include <manhole/geometry/clearance.hpp>
#include <manhole/geometry/oriented_box.hpp>
#include <manhole/geometry/plane.hpp>
#include <manhole/geometry/points.hpp>
#include <manhole/geometry/pose.hpp>

#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <map>
#include <numbers>
#include <random>
#include <string>

namespace {

namespace geo = manhole::geometry;

constexpr std::uint64_t kSeed = 0x6d616e686f6c65;  // "manhole"; fixed so every run sees the same points.
constexpr double kOpeningLongM = 0.8;   ///< Long side of the opening [m].
constexpr double kOpeningShortM = 0.6;  ///< Short side of the opening [m].
constexpr double kRimLipM = 0.05;       ///< Width of the plate band around the opening that the rim is [m].
constexpr double kNoiseSigmaM = 0.015;  ///< Range noise, every coordinate [m].
constexpr double kPlateHalfM = 0.8;     ///< Half side of the plate of the clearance scene [m].
constexpr double kOutlierMinM = 1.0;    ///< Nearest wall return behind the plate [m].
constexpr double kOutlierMaxM = 3.0;    ///< Farthest wall return behind the plate [m].
constexpr double kDthpM = 0.10;         ///< d_thp of the outlier-removal and RANSAC fits [m].
constexpr double kSweepRadiusM = 0.20;  ///< Radius of the swept sphere (the vehicle) [m].
constexpr double kSweepMarginM = 0.05;  ///< Required margin beyond the radius [m].

/// Pose of the plate in the sensor frame: off every axis so that no box method gets aligned input.
struct PlatePose {
  Eigen::Matrix3d rotation;
  Eigen::Vector3d translation;
  Eigen::Vector3d normal;  ///< True plate normal (local z), facing the sensor at the origin.
  Eigen::Vector3d behind;  ///< Unit direction away from the sensor through the plate (= −normal).
};

PlatePose plate_pose() {
  PlatePose p;
  p.rotation = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1.0, 2.0, 0.5).normalized()).toRotationMatrix();
  p.translation = Eigen::Vector3d(2.5, 0.4, -0.3);
  p.normal = p.rotation.col(2);
  if (p.normal.dot(-p.translation) < 0.0) p.normal = -p.normal;
  p.behind = -p.normal;
  return p;
}

Eigen::Vector3d to_sensor(const PlatePose& pose, const Eigen::Vector3d& local) {
  return pose.rotation * local + pose.translation;
}

Eigen::Vector3d noise(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, kNoiseSigmaM);
  const double x = g(rng), y = g(rng), z = g(rng);
  return {x, y, z};
}

/// A point of the rim lip around the opening, in the plate frame (z = 0), uniform along the perimeter.
Eigen::Vector3d rim_point_local(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> along(0.0, 2.0 * (kOpeningLongM + kOpeningShortM));
  std::uniform_real_distribution<double> lip(0.0, kRimLipM);
  double s = along(rng);
  const double w = lip(rng);
  const double hx = 0.5 * kOpeningLongM, hy = 0.5 * kOpeningShortM;
  if (s < kOpeningLongM) return {-hx + s, -hy - w, 0.0};
  s -= kOpeningLongM;
  if (s < kOpeningShortM) return {hx + w, -hy + s, 0.0};
  s -= kOpeningShortM;
  if (s < kOpeningLongM) return {hx - s, hy + w, 0.0};
  s -= kOpeningLongM;
  return {-hx - w, hy - s, 0.0};
}

struct RimScene {
  geo::Points3 rim;                ///< n rim points.
  geo::Points3 rim_with_outliers;  ///< n points, every 4th a wall return 1–3 m behind the plate.
  Eigen::Vector3d true_normal;
};

struct PlateScene {
  geo::Points3 plate;  ///< n points of the plate around the hole.
  geo::Points3 path;   ///< 3 vertices through the hole.
};

const RimScene& rim_scene(std::size_t n) {
  static std::map<std::size_t, RimScene> cache;
  if (auto it = cache.find(n); it != cache.end()) return it->second;
  const PlatePose pose = plate_pose();
  std::mt19937_64 rng(kSeed);
  RimScene s;
  s.true_normal = pose.normal;
  s.rim.reserve(n);
  s.rim_with_outliers.reserve(n);
  for (std::size_t i = 0; i < n; ++i) s.rim.push_back(to_sensor(pose, rim_point_local(rng)) + noise(rng));
  // The wall behind is seen through the opening; by perspective it covers a larger area than the hole.
  std::uniform_real_distribution<double> wx(-0.75 * kOpeningLongM, 0.75 * kOpeningLongM);
  std::uniform_real_distribution<double> wy(-0.75 * kOpeningShortM, 0.75 * kOpeningShortM);
  std::uniform_real_distribution<double> depth(kOutlierMinM, kOutlierMaxM);
  for (std::size_t i = 0; i < n; ++i) {
    if (i % 4 == 3) {
      const double x = wx(rng), y = wy(rng), d = depth(rng);
      s.rim_with_outliers.push_back(to_sensor(pose, {x, y, 0.0}) + d * pose.behind + noise(rng));
    } else {
      s.rim_with_outliers.push_back(s.rim[i]);
    }
  }
  return cache.emplace(n, std::move(s)).first->second;
}

const PlateScene& plate_scene(std::size_t n) {
  static std::map<std::size_t, PlateScene> cache;
  if (auto it = cache.find(n); it != cache.end()) return it->second;
  const PlatePose pose = plate_pose();
  std::mt19937_64 rng(kSeed + 1);
  std::uniform_real_distribution<double> u(-kPlateHalfM, kPlateHalfM);
  PlateScene s;
  s.plate.reserve(n);
  while (s.plate.size() < n) {
    const double x = u(rng), y = u(rng);
    if (std::abs(x) < 0.5 * kOpeningLongM && std::abs(y) < 0.5 * kOpeningShortM) continue;  // the hole
    s.plate.push_back(to_sensor(pose, {x, y, 0.0}) + noise(rng));
  }
  const Eigen::Vector3d centre = pose.translation;
  s.path = {centre + 1.0 * pose.normal, centre,
            centre + 1.0 * pose.behind + 0.10 * pose.rotation.col(0)};
  return cache.emplace(n, std::move(s)).first->second;
}

std::size_t point_count(const benchmark::State& state) { return static_cast<std::size_t>(state.range(0)); }

void set_items(benchmark::State& state) { state.SetItemsProcessed(state.iterations() * state.range(0)); }

double rad_to_deg(double a) { return a * 180.0 / std::numbers::pi; }

/// Face areas of the three box methods on the same rim, computed once per size (not timed).
struct BoxComparison {
  double planar_area_m2 = 0.0;
  double obb3d_area_m2 = 0.0;
  double pca_area_m2 = 0.0;
  double planar_thickness_m = 0.0;
  double obb3d_thickness_m = 0.0;
  double pca_thickness_m = 0.0;
  std::string error;  ///< Non-empty when one of the methods failed.
};

const BoxComparison& box_comparison(std::size_t n) {
  static std::map<std::size_t, BoxComparison> cache;
  if (auto it = cache.find(n); it != cache.end()) return it->second;
  const auto& pts = rim_scene(n).rim;
  BoxComparison c;
  const auto planar = geo::planar_min_box(pts);
  const auto obb = geo::oriented_box_3d(pts, geo::Obb3Config{});
  const auto pca = geo::pca_box(pts);
  if (!planar) c.error = "planar_min_box: " + planar.message;
  if (!obb) c.error = "oriented_box_3d: " + obb.message;
  if (!pca) c.error = "pca_box: " + pca.message;
  if (c.error.empty()) {
    c.planar_area_m2 = planar->box.face_area_m2();
    c.obb3d_area_m2 = obb->face_area_m2();
    c.pca_area_m2 = pca->face_area_m2();
    c.planar_thickness_m = planar->box.extents_m[0];
    c.obb3d_thickness_m = obb->extents_m[0];
    c.pca_thickness_m = pca->extents_m[0];
  }
  return cache.emplace(n, std::move(c)).first->second;
}

/// Sets the comparison counters; false (and the benchmark skipped) when a method failed.
bool set_box_counters(benchmark::State& state, double own_thickness_m) {
  const BoxComparison& c = box_comparison(point_count(state));
  if (!c.error.empty()) {
    state.SkipWithError(c.error.c_str());
    return false;
  }
  state.counters["planar_area_m2"] = c.planar_area_m2;
  state.counters["obb3d_area_m2"] = c.obb3d_area_m2;
  state.counters["pca_area_m2"] = c.pca_area_m2;
  state.counters["obb3d_over_planar"] = c.obb3d_area_m2 / c.planar_area_m2;
  state.counters["pca_over_planar"] = c.pca_area_m2 / c.planar_area_m2;
  state.counters["thickness_m"] = own_thickness_m;
  return true;
}

// ---- plane fits -------------------------------------------------------------------------------

void BM_FitPlane(benchmark::State& state) {
  const RimScene& s = rim_scene(point_count(state));
  const auto check = geo::fit_plane(s.rim);
  if (!check) {
    state.SkipWithError(check.message.c_str());
    return;
  }
  for (auto _ : state) {
    auto r = geo::fit_plane(s.rim);
    benchmark::DoNotOptimize(r);
  }
  set_items(state);
  state.counters["normal_error_deg"] = rad_to_deg(geo::angle_mod_flip_rad(check->plane.normal, s.true_normal));
}

void BM_FitPlaneRansac(benchmark::State& state) {
  const RimScene& s = rim_scene(point_count(state));
  geo::RansacConfig config;
  config.inlier_distance_m = kDthpM;
  config.seed = 7;
  const auto check = geo::fit_plane_ransac(s.rim_with_outliers, config);
  if (!check) {
    state.SkipWithError(check.message.c_str());
    return;
  }
  for (auto _ : state) {
    auto r = geo::fit_plane_ransac(s.rim_with_outliers, config);
    benchmark::DoNotOptimize(r);
  }
  set_items(state);
  state.counters["normal_error_deg"] = rad_to_deg(geo::angle_mod_flip_rad(check->fit.plane.normal, s.true_normal));
  state.counters["inlier_fraction"] =
      static_cast<double>(check->inliers.size()) / static_cast<double>(s.rim_with_outliers.size());
  state.counters["ransac_iterations"] = check->iterations;
}

void BM_FitPlaneRemoveOutliers(benchmark::State& state) {
  const RimScene& s = rim_scene(point_count(state));
  const auto check = geo::fit_plane_remove_outliers(s.rim_with_outliers, kDthpM);
  if (!check) {
    state.SkipWithError(check.message.c_str());
    return;
  }
  for (auto _ : state) {
    auto r = geo::fit_plane_remove_outliers(s.rim_with_outliers, kDthpM);
    benchmark::DoNotOptimize(r);
  }
  set_items(state);
  // Same input as BM_FitPlaneRansac: this shows how far one TLS pass + d_thp cut is from the truth.
  state.counters["normal_error_deg"] = rad_to_deg(geo::angle_mod_flip_rad(check->fit.plane.normal, s.true_normal));
  state.counters["inlier_fraction"] =
      static_cast<double>(check->outliers.kept.size()) / static_cast<double>(s.rim_with_outliers.size());
}

// ---- boxes ------------------------------------------------------------------------------------

void BM_PlanarMinBox(benchmark::State& state) {
  const RimScene& s = rim_scene(point_count(state));
  const auto check = geo::planar_min_box(s.rim);
  if (!check) {
    state.SkipWithError(check.message.c_str());
    return;
  }
  if (!set_box_counters(state, check->box.extents_m[0])) return;
  for (auto _ : state) {
    auto r = geo::planar_min_box(s.rim);
    benchmark::DoNotOptimize(r);
  }
  set_items(state);
  state.counters["hull_vertices"] = static_cast<double>(check->hull_vertices);
}

// What the detector runs after RANSAC: the box in a plane it already has (no second TLS fit).
void BM_PlanarMinBoxInPlane(benchmark::State& state) {
  const RimScene& s = rim_scene(point_count(state));
  const auto plane = geo::fit_plane(s.rim);
  if (!plane) {
    state.SkipWithError(plane.message.c_str());
    return;
  }
  const auto check = geo::planar_min_box_in_plane(s.rim, plane->plane);
  if (!check) {
    state.SkipWithError(check.message.c_str());
    return;
  }
  if (!set_box_counters(state, check->box.extents_m[0])) return;
  for (auto _ : state) {
    auto r = geo::planar_min_box_in_plane(s.rim, plane->plane);
    benchmark::DoNotOptimize(r);
  }
  set_items(state);
}

void BM_OrientedBox3d(benchmark::State& state) {
  const RimScene& s = rim_scene(point_count(state));
  geo::Obb3Config config;
  config.seed = 1;
  const auto check = geo::oriented_box_3d(s.rim, config);
  if (!check) {
    state.SkipWithError(check.message.c_str());
    return;
  }
  if (!set_box_counters(state, check->extents_m[0])) return;
  for (auto _ : state) {
    auto r = geo::oriented_box_3d(s.rim, config);
    benchmark::DoNotOptimize(r);
  }
  set_items(state);
}

void BM_PcaBox(benchmark::State& state) {
  const RimScene& s = rim_scene(point_count(state));
  const auto check = geo::pca_box(s.rim);
  if (!check) {
    state.SkipWithError(check.message.c_str());
    return;
  }
  if (!set_box_counters(state, check->extents_m[0])) return;
  for (auto _ : state) {
    auto r = geo::pca_box(s.rim);
    benchmark::DoNotOptimize(r);
  }
  set_items(state);
}

// ---- clearance --------------------------------------------------------------------------------

void BM_PathClearance(benchmark::State& state) {
  const PlateScene& s = plate_scene(point_count(state));
  const auto check = geo::path_clearance(s.path, s.plate);
  if (!check) {
    state.SkipWithError(check.message.c_str());
    return;
  }
  for (auto _ : state) {
    auto r = geo::path_clearance(s.path, s.plate);
    benchmark::DoNotOptimize(r);
  }
  set_items(state);
  state.counters["clearance_m"] = check->distance_m;
}

void BM_SphereSweepClear(benchmark::State& state) {
  const PlateScene& s = plate_scene(point_count(state));
  const auto check = geo::sphere_sweep_clear(s.path, s.plate, kSweepRadiusM, kSweepMarginM);
  if (!check) {
    state.SkipWithError(check.message.c_str());
    return;
  }
  for (auto _ : state) {
    auto r = geo::sphere_sweep_clear(s.path, s.plate, kSweepRadiusM, kSweepMarginM);
    benchmark::DoNotOptimize(r);
  }
  set_items(state);
  state.counters["slack_m"] = check->slack_m;
  state.counters["clear"] = check->clear ? 1.0 : 0.0;
}

/// 100, 1 000 and 10 000 points, reported in microseconds.
void point_sizes(benchmark::internal::Benchmark* b) {
  b->RangeMultiplier(10)->Range(100, 10'000)->ArgName("n")->Unit(benchmark::kMicrosecond);
}

BENCHMARK(BM_FitPlane)->Apply(point_sizes);
BENCHMARK(BM_FitPlaneRansac)->Apply(point_sizes);
BENCHMARK(BM_FitPlaneRemoveOutliers)->Apply(point_sizes);
BENCHMARK(BM_PlanarMinBox)->Apply(point_sizes);
BENCHMARK(BM_PlanarMinBoxInPlane)->Apply(point_sizes);
BENCHMARK(BM_OrientedBox3d)->Apply(point_sizes);
BENCHMARK(BM_PcaBox)->Apply(point_sizes);
BENCHMARK(BM_PathClearance)->Apply(point_sizes);
BENCHMARK(BM_SphereSweepClear)->Apply(point_sizes);

}  // namespace

BENCHMARK_MAIN();
