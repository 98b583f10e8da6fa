// SPDX-License-Identifier: GPL-3.0-or-later
// Measured detection quality on simulated frames (real OS0-64 calibration, sigma 1.5 cm): the table of
// docs/detector.md. Not a test and not timed: it writes JSON and CSV for people and prints the table.
//
//   build/bench/bench/detection_quality [--out DIR] [--frames-rate 100] [--frames-fp 500] [--seed 1]
//
// 1. frontal manhole at 1.5 m, 50 seeds: position, normal and size errors;
// 2. detection rate over N frames at 1-3 m, |azimuth| and |elevation| <= 30 deg (uniform, seeded);
// 3. false positives over M frames in manhole-free compartments with stiffeners and blind recesses
//    (random positions and yaw, seeded);
// 4. objects behind the opening: an 8 cm pipe (vertical or horizontal) or a 0.15 x 0.2 m girder
//    0.2-0.5 m behind a 0.6 x 0.8 m manhole, K frames at 1-3 m within ±30°: the manhole found, and
//    phantoms (a detection > 0.2 m from it or tilted > 10°).
// 5. accuracy (issue 11 §2): five cases over viewing-angle cells at 1-3 m, F seeded frames per cell
//    (--frames-accuracy, default 3): frontal, oblique (azimuth ±15/30°, elevation ±20°), across the 360°
//    seam, the realistic tank's deck manhole m3 (0.6 x 0.8, corner radius 0.1, plate 12 mm) seen from below at
//    25-35° elevation from five horizontal directions (the sensor level, as the mission sees it at 30°;
//    20° as a sixth case), and a 0.6 x 1.2 m manhole (corner radius
//    0.1). Per case: mean / p95 / max of the position error and of the short (width) and long (height)
//    side's error; accuracy.json and accuracy.csv (one row per frame) in --out. `--parts accuracy` runs
//    this part alone.
// Progress on stderr.

#include <manhole/detection/detector.hpp>
#include <manhole/geometry/statistics.hpp>
#include <manhole/geometry/pose.hpp>
#include <manhole/geometry/rigid_pose.hpp>
#include <manhole/sensor/ouster.hpp>
#include <manhole/sensor/frame.hpp>
#include <manhole/sim/scenario.hpp>
#include <manhole/sim/simulator.hpp>
#include <manhole/sim_testing/sim_frames.hpp>
#include <manhole/sim/world.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <numbers>
#include <random>
#include <string>
#include <vector>

using namespace manhole;

namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

[[noreturn]] void die(const std::string& m) {
  std::cerr << "detection_quality: " << m << "\n";
  std::exit(1);
}

// The tests' simulated-frame setup (sim/testing/): a world and its simulator, the real calibration. Its
// failures throw; main() turns them into one line and exit 1.
using Sim = sim_testing::SimWorld;
Sim make_sim(const std::string& yaml_or_builtin) { return Sim::from(yaml_or_builtin); }

// A level sensor (as on the robot) yawed towards `target`: the project's one looking_at, yaw only.
Eigen::Isometry3d looking_at(const Eigen::Vector3d& p, const Eigen::Vector3d& target) {
  return manhole::geometry::looking_at(p, target, manhole::geometry::LookPitch::level);
}

// Nearest rank (geometry/statistics.hpp, the project's one definition); NaN when empty.
double percentile(std::vector<double> v, double q) { return manhole::geometry::percentile(v, q); }
double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? std::nan("") : s / static_cast<double>(v.size());
}

// ---- 5: accuracy (issue 11 §2) ----
struct AccuracyCell {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  double distance_m = 0, azimuth_deg = 0, elevation_deg = 0;
};
struct AccuracyCase {
  std::string name;
  Sim* sim = nullptr;
  const sim::OpeningTruth* opening = nullptr;
  std::string compartment;
  std::vector<AccuracyCell> cells;
};

nlohmann::json stats_json(const std::vector<double>& v) {
  auto num = [](double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); };
  return {{"mean", num(mean(v))}, {"p95", num(percentile(v, 0.95))}, {"max", num(percentile(v, 1.0))}};
}

// What the frame's sampling alone allows (issue 11 §2's size goal). The noise-free rays of `g` at `pose`
// meet the opening's near surface (the rim plane at `center`) and its far surface (`o.plate_thickness_m`
// further along the line of sight); a ray passes through only if it is inside the opening on both
// (else it hits the plate's face or the opening's side face). Along a side's outward axis the farther of
// the two hits decides, so the edge lies between the outermost such coordinate of a through ray and the
// innermost one of a plate ray, over the rays within the middle half of that side. The midpoint of that
// interval is the least worst-case estimate with no size prior (any point of it is as likely), for an
// estimator that knows the thickness and every ray's class exactly. Returns the errors [m] of the sizes
// so estimated along the opening's width and height axes; NaN where a side has no interval of at most
// 0.2 m (no ray near it: outside the field of view, or hidden).
Eigen::Vector2d sampling_bound(const std::shared_ptr<const sensor::SensorGeometry>& g, const Eigen::Isometry3d& pose,
                               const sim::OpeningTruth& o, const Eigen::Vector3d& center) {
  const double hw = 0.5 * o.width_m, hh = 0.5 * o.height_m;
  const Eigen::Vector3d away = o.normal.dot(center - pose.translation()) >= 0.0 ? o.normal : Eigen::Vector3d(-o.normal);
  const Eigen::Vector3d far_center = center + o.plate_thickness_m * away;
  // Sides: -width, +width, -height, +height; per side the outermost through and innermost plate
  // coordinate, as distances from the centre along the side's outward axis.
  double through[4], plate[4];
  for (int k = 0; k < 4; ++k) {
    through[k] = -std::numeric_limits<double>::infinity();
    plate[k] = std::numeric_limits<double>::infinity();
  }
  for (int r = 0; r < g->rows; ++r)
    for (int c = 0; c < g->cols; ++c) {
      const auto& ray = g->ray(r, c);
      const Eigen::Vector3d p0 = pose * ray.origin, d = pose.linear() * ray.direction;
      const double den = o.normal.dot(d);
      if (std::abs(den) < 1e-9) continue;
      const double t_near = o.normal.dot(center - p0) / den, t_far = o.normal.dot(far_center - p0) / den;
      if (!(t_near > 0.0)) continue;
      const Eigen::Vector3d qn = p0 + t_near * d - center, qf = p0 + t_far * d - center;
      const double an = qn.dot(o.width_axis), bn = qn.dot(o.height_axis);
      const double af = qf.dot(o.width_axis), bf = qf.dot(o.height_axis);
      const bool inside = std::abs(an) <= hw && std::abs(bn) <= hh && std::abs(af) <= hw && std::abs(bf) <= hh;
      auto note = [&](int side, double along) {
        if (inside) through[side] = std::max(through[side], along);
        else plate[side] = std::min(plate[side], along);
      };
      if (std::abs(bn) <= 0.5 * hh) {  // the middle half of the two width-bounding sides
        if (an < 0.0) note(0, std::max(-an, -af));
        else note(1, std::max(an, af));
      }
      if (std::abs(an) <= 0.5 * hw) {  // the middle half of the two height-bounding sides
        if (bn < 0.0) note(2, std::max(-bn, -bf));
        else note(3, std::max(bn, bf));
      }
    }
  double mid[4];
  for (int k = 0; k < 4; ++k)  // a side whose rays leave more than 0.2 m open is not sampled near it: NaN
    mid[k] = std::isfinite(through[k]) && std::isfinite(plate[k]) && plate[k] - through[k] <= 0.2
                 ? 0.5 * (through[k] + plate[k])
                 : std::numeric_limits<double>::quiet_NaN();
  return {mid[0] + mid[1] - o.width_m, mid[2] + mid[3] - o.height_m};
}

void accuracy_study(const std::shared_ptr<const sensor::SensorGeometry>& g, detection::Detector& detector, std::uint64_t seed,
                    int frames_per_cell, const std::string& out_dir) {
  Sim single = make_sim("builtin:single-manhole");
  Sim realistic = make_sim("builtin:realistic");
  Sim tall = make_sim(sim_testing::tall_manhole_yaml());
  auto find = [](const Sim& s, const std::string& id) { return &s.opening(id); };
  const std::vector<double> distances{1.0, 1.5, 2.0, 2.5, 3.0};
  const std::vector<double> fine{1.0, 1.25, 1.5, 1.75, 2.0, 2.25, 2.5, 2.75, 3.0};  // frontal: the beams' phase at each edge
  // A level sensor at `p` yawed towards `target`, `extra_yaw` more (the seam).
  auto level_at = [](const Eigen::Vector3d& p, const Eigen::Vector3d& target, double extra_yaw) {
    Eigen::Isometry3d pose = looking_at(p, target);
    pose.linear() = Eigen::AngleAxisd(extra_yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * pose.linear();
    return pose;
  };
  auto wall_cells = [&](const Sim& s, const sim::OpeningTruth& o, const std::vector<double>& az, const std::vector<double>& el,
                        bool skip_frontal, double extra_yaw, const std::vector<double>& dist) {
    std::vector<AccuracyCell> cells;
    const Eigen::Vector3d c = o.rim_center_seen_from(o.from_compartment);
    for (double d : dist)
      for (double e : el)
        for (double a : az) {
          if (skip_frontal && a == 0.0 && e == 0.0) continue;
          const Eigen::Vector3d dir = std::cos(e / kDeg) * (std::cos(a / kDeg) * -o.normal + std::sin(a / kDeg) * o.width_axis) +
                                      std::sin(e / kDeg) * o.height_axis;
          const Eigen::Vector3d p = c + d * dir;
          if (s.world->compartment_id_at(p) != o.from_compartment || p.z() < 0.2) continue;
          cells.push_back({level_at(p, c, extra_yaw), d, a, e});
        }
    return cells;
  };
  // The seam's azimuth in the sensor frame: between column W-1 and column 0 of the middle row.
  const int mid = g->rows / 2;
  const Eigen::Vector3d seam_dir = g->ray(mid, 0).direction + g->ray(mid, g->cols - 1).direction;
  const double seam_az = std::atan2(seam_dir.y(), seam_dir.x());

  std::vector<AccuracyCase> cases(6);
  const sim::OpeningTruth* m1 = find(single, "m1");
  cases[0] = {"frontal", &single, m1, "c1", wall_cells(single, *m1, {0.0}, {0.0}, false, 0.0, fine)};
  cases[1] = {"oblique", &single, m1, "c1", wall_cells(single, *m1, {-30.0, -15.0, 0.0, 15.0, 30.0}, {-20.0, 0.0, 20.0}, true, 0.0, distances)};
  cases[2] = {"seam", &single, m1, "c1", wall_cells(single, *m1, {-15.0, 0.0, 15.0}, {0.0}, false, -seam_az, fine)};
  // Deck: m3 in the deck of c2, seen from below: the line of sight `e` above the horizontal (25-35°, the
  // mission's 30° ± 5°; 20° = 70° incidence as a case of its own) from five horizontal directions; only
  // viewpoints inside c2, 0.2 m off its walls and floor.
  auto deck_cells = [&](std::initializer_list<double> elevations) {
    const sim::OpeningTruth* m3 = find(realistic, "m3");
    const Eigen::Vector3d c = m3->rim_center_seen_from("c2");
    std::vector<AccuracyCell> cells;
    const auto box = realistic.world->free_box(1);
    for (double d : distances)
      for (double e : elevations)
        for (double a : {-135.0, -90.0, -45.0, 0.0, 180.0}) {  // azimuth of the viewpoint about the vertical (0 = +x)
          const Eigen::Vector3d h(std::cos(a / kDeg), std::sin(a / kDeg), 0.0);
          const Eigen::Vector3d p = c + d * (std::cos(e / kDeg) * h - std::sin(e / kDeg) * Eigen::Vector3d::UnitZ());
          if (realistic.world->compartment_id_at(p) != "c2") continue;
          if ((p.array() < box.min().array() + 0.2).any() || (p.array() > box.max().array() - 0.2).any()) continue;
          cells.push_back({level_at(p, c, 0.0), d, a, e});
        }
    return cells;
  };
  const sim::OpeningTruth* m3 = find(realistic, "m3");
  cases[3] = {"deck", &realistic, m3, "c2", deck_cells({25.0, 30.0, 35.0})};
  const sim::OpeningTruth* mt = find(tall, "m1");
  cases[4] = {"0.6x1.2", &tall, mt, "c1", wall_cells(tall, *mt, {-30.0, -15.0, 0.0, 15.0, 30.0}, {-20.0, 0.0, 20.0}, false, 0.0, distances)};
  cases[5] = {"deck_20deg", &realistic, m3, "c2", deck_cells({20.0})};

  std::ofstream csv(out_dir + "/accuracy.csv");
  csv << "case,cell,frame,distance_m,azimuth_deg,elevation_deg,detected,position_error_m,error_along_width_m,error_along_height_m,"
         "error_along_normal_m,width_error_m,height_error_m,width_m,height_m,matched_long_m,matched_short_m,"
         "bound_width_error_m,bound_height_error_m\n";
  nlohmann::json jcases = nlohmann::json::array();
  std::printf("\n| case | cells | frames | detected | position error mean / p95 / max | width error | height error | width, height signed mean "
              "| size error (the worse side's mean) | the sampling's bound (the same) |\n"
              "|---|---|---|---|---|---|---|---|---|---|\n");
  sim::SensorConfig sc;
  for (std::size_t ci = 0; ci < cases.size(); ++ci) {
    const auto& cs = cases[ci];
    const auto& o = *cs.opening;
    const Eigen::Vector3d truth = o.rim_center_seen_from(cs.compartment);
    const double t_short = std::min(o.width_m, o.height_m), t_long = std::max(o.width_m, o.height_m);
    const Eigen::Vector3d short_axis = o.width_m <= o.height_m ? o.width_axis : o.height_axis;
    const Eigen::Vector3d long_axis = o.width_m <= o.height_m ? o.height_axis : o.width_axis;
    std::vector<double> pos, wabs, habs, wsig, hsig, bound_wabs, bound_habs;
    int frames = 0, detected = 0;
    for (std::size_t k = 0; k < cs.cells.size(); ++k) {
      const auto& cell = cs.cells[k];
      for (int fi = 0; fi < frames_per_cell; ++fi) {
        sc.seed = seed * 1000003 + ci * 100000 + k * 100 + static_cast<std::uint64_t>(fi);
        auto f = cs.sim->simulator.simulate(g, cell.pose, sc, 0);
        if (!f) die(f.message);
        auto r = detector.detect(f.value());
        if (!r) die(r.message);
        ++frames;
        const detection::Detection* best = nullptr;
        for (const auto& d : r.value().detections) {
          if (std::abs(d.normal.dot(o.normal)) < 0.9) continue;
          if (!best || (d.position_m - truth).norm() < (best->position_m - truth).norm()) best = &d;
        }
        const bool ok = best && (best->position_m - truth).norm() < 0.3;
        csv << cs.name << "," << k << "," << fi << "," << cell.distance_m << "," << cell.azimuth_deg << "," << cell.elevation_deg << ","
            << ok;
        // The sampling bound, short side first as the detection's errors.
        const Eigen::Vector2d bwh = sampling_bound(g, cell.pose, o, truth);
        const double b_short = o.width_m <= o.height_m ? bwh.x() : bwh.y();
        const double b_long = o.width_m <= o.height_m ? bwh.y() : bwh.x();
        if (!ok) {
          csv << ",,,,,,,,,,," << b_short << "," << b_long << "\n";
          continue;
        }
        ++detected;
        const Eigen::Vector3d e = best->position_m - truth;
        const double w = std::min(best->width_m, best->height_m), h = std::max(best->width_m, best->height_m);
        pos.push_back(e.norm());
        wsig.push_back(w - t_short);
        hsig.push_back(h - t_long);
        wabs.push_back(std::abs(w - t_short));
        habs.push_back(std::abs(h - t_long));
        if (std::isfinite(b_short) && std::isfinite(b_long)) {
          bound_wabs.push_back(std::abs(b_short));
          bound_habs.push_back(std::abs(b_long));
        }
        csv << "," << e.norm() << "," << e.dot(short_axis) << "," << e.dot(long_axis) << "," << e.dot(o.normal) << "," << w - t_short << ","
            << h - t_long << "," << w << "," << h << "," << std::max(best->matched_width_m, best->matched_height_m) << ","
            << std::min(best->matched_width_m, best->matched_height_m) << "," << b_short << "," << b_long << "\n";
      }
    }
    jcases.push_back({{"case", cs.name},
                      {"opening_m", {t_short, t_long}},
                      {"corner_radius_m", o.corner_radius_m},
                      {"cells", cs.cells.size()},
                      {"frames", frames},
                      {"detected", detected},
                      {"position_error_m", stats_json(pos)},
                      {"width_error_m", stats_json(wabs)},
                      {"height_error_m", stats_json(habs)},
                      {"width_error_signed_m_mean", mean(wsig)},
                      {"height_error_signed_m_mean", mean(hsig)},
                      {"sampling_bound_width_error_m", stats_json(bound_wabs)},
                      {"sampling_bound_height_error_m", stats_json(bound_habs)}});
    std::printf("| %s | %zu | %d | %d | %.2f / %.2f / %.2f cm | %.2f / %.2f / %.2f cm | %.2f / %.2f / %.2f cm | %+.2f, %+.2f cm "
                "| %.2f cm | %.2f cm |\n",
                cs.name.c_str(), cs.cells.size(), frames, detected, 100 * mean(pos), 100 * percentile(pos, 0.95),
                100 * percentile(pos, 1.0), 100 * mean(wabs), 100 * percentile(wabs, 0.95), 100 * percentile(wabs, 1.0),
                100 * mean(habs), 100 * percentile(habs, 0.95), 100 * percentile(habs, 1.0), 100 * mean(wsig), 100 * mean(hsig),
                100 * std::max(mean(wabs), mean(habs)), 100 * std::max(mean(bound_wabs), mean(bound_habs)));
    std::fflush(stdout);
    std::cerr << "accuracy: " << cs.name << " " << detected << "/" << frames << " detected, position error mean " << 100 * mean(pos)
              << " cm\n";
  }
  nlohmann::json j;
  j["sensor"] = "os0-64-rmf-owl.json at 1024 columns, range noise sigma 0.015 m";
  j["frames_per_cell"] = frames_per_cell;
  j["seed"] = seed;
  j["width_is"] = "the short side, height the long side (detection's min / max of width_m, height_m)";
  j["cases"] = jcases;
  std::ofstream(out_dir + "/accuracy.json") << j.dump(2) << "\n";
  std::cerr << "written: " << out_dir << "/accuracy.json, " << out_dir << "/accuracy.csv\n";
}

}  // namespace

static int run(int argc, char** argv) {
  std::string out_dir = "build/quality";
  int frames_rate = 100, frames_fp = 500, frames_behind = 120, frames_accuracy = 3;
  std::string parts = "all";
  std::uint64_t seed = 1;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    if (k == "--out") out_dir = argv[i + 1];
    else if (k == "--frames-rate") frames_rate = std::atoi(argv[i + 1]);
    else if (k == "--frames-fp") frames_fp = std::atoi(argv[i + 1]);
    else if (k == "--frames-behind") frames_behind = std::atoi(argv[i + 1]);
    else if (k == "--frames-accuracy") frames_accuracy = std::atoi(argv[i + 1]);
    else if (k == "--parts") parts = argv[i + 1];
    else if (k == "--seed") seed = std::strtoull(argv[i + 1], nullptr, 10);
    else die("unknown option " + k);
  }
  std::filesystem::create_directories(out_dir);
  const auto g = sim_testing::real_geometry(1024);  // MANHOLE_SHARED_DIR or the folder beside the source tree
  auto det = detection::Detector::create();
  if (!det) die(det.message);
  auto& detector = det.value();
  if (parts == "accuracy") {
    accuracy_study(g, detector, seed, frames_accuracy, out_dir);
    return 0;
  }
  if (parts != "all") die("--parts: all or accuracy, not " + parts);
  sim::SensorConfig sc;  // sigma 1.5 cm, the defaults
  std::ofstream csv(out_dir + "/detection_quality.csv");
  csv << "experiment,frame,distance_m,azimuth_deg,elevation_deg,detected,position_error_m,normal_error_deg,width_error_m,height_error_m,false_positives\n";

  // ---- 1 and 2: single-manhole ----
  Sim single = make_sim("builtin:single-manhole");
  const auto& o = single.world->openings().front();
  const Eigen::Vector3d c = o.rim_center_seen_from(o.from_compartment);
  auto raw_det = detection::Detector::create([] {
    detection::DetectorConfig raw;
    raw.refine_edges = false;
    raw.size_tolerance_m = 0.25;
    return raw;
  }());
  if (!raw_det) die(raw_det.message);
  double centroid_err = 0.0, raw_w = 0.0, raw_h = 0.0;  // of the last evaluate() that found it
  bool raw_ok = false;
  auto evaluate = [&](const Eigen::Isometry3d& pose, std::uint64_t frame_seed, double& pos_err, double& n_err,
                      double& w_err, double& h_err) -> bool {
    sc.seed = frame_seed;
    auto f = single.simulator.simulate(g, pose, sc, 0);
    if (!f) die(f.message);
    raw_ok = false;
    if (auto raw = raw_det.value().detect(f.value()); raw) {
      for (const auto& d : raw.value().detections)
        if ((d.position_m - c).norm() < 0.3) {
          raw_ok = true;
          raw_w = d.width_m - o.width_m;
          raw_h = d.height_m - o.height_m;
        }
    }
    auto r = detector.detect(f.value());
    if (!r) die(r.message);
    const detection::Detection* best = nullptr;
    for (const auto& d : r.value().detections)
      if (!best || (d.position_m - c).norm() < (best->position_m - c).norm()) best = &d;
    if (!best || (best->position_m - c).norm() > 0.3) return false;
    pos_err = (best->position_m - c).norm();
    const auto& cand = r.value().candidates[static_cast<std::size_t>(best->candidate_index)];
    centroid_err = (f.value().pose * cand.inlier_centroid_sensor_m - c).norm();
    n_err = geometry::angle_rad(best->normal, -o.normal) * kDeg;
    w_err = best->width_m - o.width_m;
    h_err = best->height_m - o.height_m;
    return true;
  };

  std::vector<double> fpos, fnorm, fw, fh, fcentroid, fraw_w, fraw_h, rcentroid;
  int frontal_found = 0;
  const int frontal_frames = 50;
  for (int i = 0; i < frontal_frames; ++i) {
    double pe, ne, we, he;
    const auto pose = looking_at(c - 1.5 * o.normal, c);
    const bool ok = evaluate(pose, seed * 1000 + static_cast<std::uint64_t>(i), pe, ne, we, he);
    if (ok) {
      ++frontal_found;
      fpos.push_back(pe);
      fnorm.push_back(ne);
      fw.push_back(std::abs(we));
      fh.push_back(std::abs(he));
      fcentroid.push_back(centroid_err);
      if (raw_ok) {
        fraw_w.push_back(std::abs(raw_w));
        fraw_h.push_back(std::abs(raw_h));
      }
    }
    csv << "frontal_1.5m," << i << ",1.5,0,0," << ok << "," << (ok ? pe : NAN) << "," << (ok ? ne : NAN) << ","
        << (ok ? we : NAN) << "," << (ok ? he : NAN) << ",\n";
  }
  std::cerr << "frontal 1.5 m: " << frontal_found << "/" << frontal_frames << " detected\n";

  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  int rate_found = 0;
  std::vector<double> rpos, rnorm, rsize;
  for (int i = 0; i < frames_rate; ++i) {
    // Viewpoints outside the compartment (low elevations far away reach below the floor) are drawn again.
    double dist = 0, az = 0, el = 0;
    Eigen::Vector3d p;
    do {
      dist = 1.0 + 2.0 * U(rng);
      az = (-30.0 + 60.0 * U(rng)) / kDeg;
      el = (-30.0 + 60.0 * U(rng)) / kDeg;
      const Eigen::Vector3d dir =
          std::cos(el) * (std::cos(az) * -o.normal + std::sin(az) * o.width_axis) + std::sin(el) * o.height_axis;
      p = c + dist * dir;
    } while (!single.world->compartment_at(p) || p.z() < 0.2 || p.z() > 2.8);
    double pe = NAN, ne = NAN, we = NAN, he = NAN;
    const bool ok = evaluate(looking_at(p, c), seed * 7919 + static_cast<std::uint64_t>(i), pe, ne, we, he);
    if (ok) {
      ++rate_found;
      rpos.push_back(pe);
      rnorm.push_back(ne);
      rsize.push_back(std::max(std::abs(we), std::abs(he)));
      rcentroid.push_back(centroid_err);
    }
    csv << "rate_1-3m_30deg," << i << "," << dist << "," << az * kDeg << "," << el * kDeg << "," << ok << "," << pe << ","
        << ne << "," << we << "," << he << ",\n";
    if ((i + 1) % 20 == 0) std::cerr << "rate: " << (i + 1) << "/" << frames_rate << " frames, " << rate_found << " detected\n";
  }

  // ---- 3: manhole-free compartments ----
  Sim free = make_sim("builtin:manhole-free");
  int fp_frames_with = 0, fp_total = 0;
  for (int i = 0; i < frames_fp; ++i) {
    const Eigen::Vector3d p(0.5 + 2.0 * U(rng), 0.5 + 2.6 * U(rng), 0.4 + 1.7 * U(rng));
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.translation() = p;
    pose.linear() = (Eigen::AngleAxisd(2 * std::numbers::pi * U(rng), Eigen::Vector3d::UnitZ()) *
                     Eigen::AngleAxisd((-20.0 + 40.0 * U(rng)) / kDeg, Eigen::Vector3d::UnitY()))
                        .toRotationMatrix();
    sc.seed = seed * 104729 + static_cast<std::uint64_t>(i);
    auto f = free.simulator.simulate(g, pose, sc, 0);
    if (!f) die(f.message);
    auto r = detector.detect(f.value());
    if (!r) die(r.message);
    const int n = static_cast<int>(r.value().detections.size());
    fp_total += n;
    fp_frames_with += n > 0;
    csv << "manhole_free," << i << ",,,," << (n > 0) << ",,,,," << n << "\n";
    if ((i + 1) % 100 == 0) std::cerr << "false positives: " << (i + 1) << "/" << frames_fp << " frames, " << fp_total << " so far\n";
  }

  // ---- 4: objects behind the opening ----
  int behind_found = 0, behind_phantoms = 0, behind_frames_with_phantom = 0;
  std::vector<double> bpos;
  for (int i = 0; i < frames_behind; ++i) {
    const int kind = i % 3;
    const double depth = 0.2 + 0.3 * U(rng);
    const double x0 = 4.0 + depth;
    std::string object;
    if (kind == 0) object = "{id: pipe, min: [" + std::to_string(x0) + ", 1.96, 0.0], max: [" + std::to_string(x0 + 0.08) + ", 2.04, 3.0]}";
    else if (kind == 1) object = "{id: pipe, min: [" + std::to_string(x0) + ", 0.0, 1.16], max: [" + std::to_string(x0 + 0.08) + ", 4.0, 1.24]}";
    else object = "{id: girder, min: [" + std::to_string(x0) + ", 0.0, 1.05], max: [" + std::to_string(x0 + 0.2) + ", 4.0, 1.2]}";
    Sim b = make_sim(sim_testing::obstacle_behind_manhole_yaml(object));
    const sim::OpeningTruth* om = &b.opening("m1");
    const Eigen::Vector3d rim = om->rim_center_seen_from("c1");
    const double dist = 1.0 + 2.0 * U(rng), az = (-30.0 + 60.0 * U(rng)) / kDeg, el = (-30.0 + 60.0 * U(rng)) / kDeg;
    const Eigen::Vector3d dir(-std::cos(el) * std::cos(az), -std::cos(el) * std::sin(az), std::sin(el));
    Eigen::Vector3d p = rim + dist * dir;
    p.z() = std::clamp(p.z(), 0.3, 2.7);
    sc.seed = seed * 7919 + static_cast<std::uint64_t>(i);
    auto f = b.simulator.simulate(g, looking_at(p, rim), sc, 0);
    if (!f) die(f.message);
    auto r = detector.detect(f.value());
    if (!r) die(r.message);
    bool found = false;
    int phantoms = 0;
    for (const auto& d : r.value().detections) {
      const double e = (d.position_m - rim).norm();
      const double ang = std::acos(std::min(1.0, std::abs(d.normal.dot(om->normal)))) * kDeg;
      if (e < 0.05 && ang < 5.0 && !found) {
        found = true;
        bpos.push_back(e);
      } else if (e > 0.2 || ang > 10.0) {
        ++phantoms;
      }
    }
    behind_found += found;
    behind_phantoms += phantoms;
    behind_frames_with_phantom += phantoms > 0;
    csv << "object_behind_" << (kind == 0 ? "vertical_pipe" : kind == 1 ? "horizontal_pipe" : "girder") << "," << i << "," << dist << ","
        << az * kDeg << "," << el * kDeg << "," << found << "," << (found ? bpos.back() : std::nan("")) << ",,,," << phantoms << "\n";
    if ((i + 1) % 30 == 0) std::cerr << "objects behind: " << (i + 1) << "/" << frames_behind << " frames, " << behind_found << " found, " << behind_phantoms << " phantoms\n";
  }

  nlohmann::json j;
  j["sensor"] = "os0-64-rmf-owl.json at 1024 columns, range noise sigma 0.015 m";
  j["frontal_1p5m"] = {{"frames", frontal_frames}, {"detected", frontal_found},
                       {"position_error_m", {{"mean", mean(fpos)}, {"p95", percentile(fpos, 0.95)}, {"max", percentile(fpos, 1.0)}}},
                       {"normal_error_deg", {{"mean", mean(fnorm)}, {"p95", percentile(fnorm, 0.95)}, {"max", percentile(fnorm, 1.0)}}},
                       {"width_error_m", {{"mean", mean(fw)}, {"p95", percentile(fw, 0.95)}, {"max", percentile(fw, 1.0)}}},
                       {"height_error_m", {{"mean", mean(fh)}, {"p95", percentile(fh, 0.95)}, {"max", percentile(fh, 1.0)}}}};
  j["frontal_1p5m"]["paper_centroid_position_error_m_mean"] = mean(fcentroid);
  j["frontal_1p5m"]["raw_box_width_error_m_mean"] = mean(fraw_w);
  j["frontal_1p5m"]["raw_box_height_error_m_mean"] = mean(fraw_h);
  j["rate_1_3m_30deg"] = {{"frames", frames_rate}, {"detected", rate_found}, {"paper_centroid_position_error_m_mean", mean(rcentroid)},
                          {"paper_centroid_position_error_m_p95", percentile(rcentroid, 0.95)},
                          {"position_error_m_p95", percentile(rpos, 0.95)},
                          {"rate", static_cast<double>(rate_found) / frames_rate},
                          {"position_error_m_mean", mean(rpos)}, {"normal_error_deg_mean", mean(rnorm)},
                          {"size_error_m_p95", percentile(rsize, 0.95)}};
  j["manhole_free"] = {{"frames", frames_fp}, {"false_positives", fp_total}, {"frames_with_false_positive", fp_frames_with}};
  j["object_behind"] = {{"frames", frames_behind}, {"found", behind_found}, {"phantoms", behind_phantoms},
                        {"frames_with_phantom", behind_frames_with_phantom}, {"position_error_m_mean", mean(bpos)}};
  std::ofstream(out_dir + "/detection_quality.json") << j.dump(2) << "\n";

  std::printf("| measure | target | measured |\n|---|---|---|\n");
  std::printf("| frontal 1.5 m: detected | - | %d / %d |\n", frontal_found, frontal_frames);
  std::printf("| frontal 1.5 m: position error (mean / p95 / max) | <= 2 cm | %.1f / %.1f / %.1f cm |\n", 100 * mean(fpos),
              100 * percentile(fpos, 0.95), 100 * percentile(fpos, 1.0));
  std::printf("| frontal 1.5 m: normal error (mean / p95 / max) | <= 2 deg | %.2f / %.2f / %.2f deg |\n", mean(fnorm),
              percentile(fnorm, 0.95), percentile(fnorm, 1.0));
  std::printf("| frontal 1.5 m: width error (mean / p95 / max) | <= 3 cm | %.1f / %.1f / %.1f cm |\n", 100 * mean(fw),
              100 * percentile(fw, 0.95), 100 * percentile(fw, 1.0));
  std::printf("| frontal 1.5 m: height error (mean / p95 / max) | <= 3 cm | %.1f / %.1f / %.1f cm |\n", 100 * mean(fh),
              100 * percentile(fh, 0.95), 100 * percentile(fh, 1.0));
  std::printf("| detection rate, 1-3 m, az/el within 30 deg | >= 95 %% | %.1f %% (%d / %d) |\n",
              100.0 * rate_found / frames_rate, rate_found, frames_rate);
  std::printf("| 1-3 m, within 30 deg: position error, box centre (mean / p95) | - | %.1f / %.1f cm |\n", 100 * mean(rpos),
              100 * percentile(rpos, 0.95));
  std::printf("| 1-3 m, within 30 deg: position error, paper's inlier centroid (mean / p95) | - | %.1f / %.1f cm |\n",
              100 * mean(rcentroid), 100 * percentile(rcentroid, 0.95));
  std::printf("| frontal 1.5 m: position error, paper's inlier centroid (mean) | - | %.1f cm |\n", 100 * mean(fcentroid));
  std::printf("| frontal 1.5 m: raw rim box width / height error (mean, no edge refinement) | - | %.1f / %.1f cm |\n",
              100 * mean(fraw_w), 100 * mean(fraw_h));
  std::printf("| 1-3 m, within 30 deg: normal error (mean) / size error (p95) | - | %.2f deg / %.1f cm |\n", mean(rnorm),
              100 * percentile(rsize, 0.95));
  std::printf("| false positives, manhole-free compartments | 0 | %d in %d frames |\n", fp_total, frames_fp);
  std::printf("| object behind the opening (pipe / girder 0.2-0.5 m behind), 1-3 m, within 30 deg: found / phantoms | - / 0 | %d / %d in %d frames |\n",
              behind_found, behind_phantoms, frames_behind);
  std::cerr << "written: " << out_dir << "/detection_quality.json, " << out_dir << "/detection_quality.csv\n";
  accuracy_study(g, detector, seed, frames_accuracy, out_dir);
  return 0;
}

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {  // the set-up's failures (sim/testing/ throws): one line, exit 1
    die(e.what());
  }
}
