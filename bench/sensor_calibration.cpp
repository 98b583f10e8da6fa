// SPDX-License-Identifier: GPL-3.0-or-later
// Measures the Ouster sensor's measurement errors on the real recordings (issue 12 §3): the numbers behind
// sim::SensorModel::calibrated (docs/simulator.md, "The calibrated sensor model"). Not a test, not timed.
//
//   build/test/bench/sensor_calibration [--out DIR] [--data DIR] [--seed 1]
//
// For each recording (the hall: OS0-32, floor and walls; the street: OS0-128, road and façades):
// 1. segments: sequential seeded RANSAC planes on the frame's points (inliers within 6 cm), each kept as its
//    largest 4-connected pixel component, refitted (TLS) on it; up to 10 planes of >= 1500 pixels;
// 2. noise: for every segment pixel, a local plane (TLS) through its segment neighbours in a 5 x 9 window
//    (the pixel itself left out) and the residual along the pixel's ray to it; σ = 1.4826 · MAD per bin of
//    range and incidence (the angle between the ray and the segment's normal), with the range quantum's
//    variance q²/12 subtracted (q = 1 mm hall, 8 mm street);
// 3. missing returns: a pixel without a return whose row has pixels of one segment within 6 columns on
//    both sides (the nearest valid pixels there are of that segment) and whose ray meets that segment's
//    plane at a range between those neighbours' (±25 %): a missing return on that plane; the fraction =
//    missing / (missing + segment pixels) per incidence and range bin ("strict": the nearest valid pixels
//    within 6 rows above and below must be of the segment too);
// 4. mixed pixels: rows (and columns) split into runs at range steps > max(0.15 m, 6 α r) (α the angle
//    between the two pixels' rays, r the nearer range: 80° incidence still continues a run); a depth edge is a boundary between two runs of >= 3 pixels with at most 2 pixels between; a
//    pixel between them whose range lies strictly between the two facing ends is a mixed pixel (position
//    t = (r - r_near) / (r_far - r_near); it must be 10 % of the jump and 5 cm + 0.5 % r from both ends). Per direction: edges, the fraction with a mixed pixel, pixels per
//    edge, the t histogram and the fraction per jump size.
// Writes DIR/sensor_calibration.json and DIR/noise.csv, DIR/dropout.csv, DIR/mixed.csv; progress on stderr.

#include <manhole/geometry/plane.hpp>
#include <manhole/geometry/statistics.hpp>
#include <manhole/io/ouster_pcap.hpp>
#include <manhole/sensor/frame.hpp>
#include <manhole/sensor/ouster.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <numbers>
#include <string>
#include <vector>

using namespace manhole;

namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

[[noreturn]] void die(const std::string& why) {
  std::cerr << "sensor_calibration: " << why << "\n";
  std::exit(1);
}

// 1.4826 x the median absolute deviation from the median (geometry::median: the project's one median).
double robust_sigma(std::vector<double> v) {
  if (v.size() < 2) return 0.0;
  const double med = geometry::median(v);
  for (auto& x : v) x = std::abs(x - med);
  return 1.4826 * geometry::median(v);
}

// Bin edges.
const std::vector<double> kRangeEdges = {0.0, 2.0, 4.0, 7.0, 10.0, 15.0, 25.0, 50.0};
const std::vector<double> kIncEdges = {0, 10, 20, 30, 40, 50, 60, 70, 75, 80, 85, 90};

int bin_of(const std::vector<double>& edges, double v) {
  for (std::size_t k = 0; k + 1 < edges.size(); ++k)
    if (v >= edges[k] && v < edges[k + 1]) return static_cast<int>(k);
  return -1;
}

struct Segment {
  geometry::Plane plane;
  std::vector<std::size_t> pixels;
};

struct Recording {
  std::string name;
  std::string pcap, meta;
  double quantum_m = 0.001;
};

/// Noise samples of one recording: (range, incidence deg, residual).
struct NoiseSample {
  double range_m, incidence_deg, residual_m;
  long recording = 0;  ///< Index in the recording list.
};
struct DropSample {
  double range_m, incidence_deg;
  bool missing;
  bool strict = true;  ///< A missing return enclosed by the segment in its column too.
};
struct MixedStats {
  long edges = 0, edges_mixed = 0, mixed_pixels = 0, gap_edges = 0, other_between = 0;
  std::array<long, 10> t_hist{};
  // jump bins: 0.2-0.5, 0.5-1, 1-2, 2-5, 5+
  std::array<long, 5> jump_edges{}, jump_mixed{};
  std::vector<double> spacing_rad;  ///< Angular spacing of the pixel pairs across edges.
};

int jump_bin(double j) {
  if (j < 0.5) return 0;
  if (j < 1.0) return 1;
  if (j < 2.0) return 2;
  if (j < 5.0) return 3;
  return 4;
}

std::vector<Segment> segment_planes(const sensor::Frame& f, std::uint64_t seed) {
  const int H = f.rows, W = f.cols;
  std::vector<std::uint8_t> taken(f.size(), 0);
  std::vector<Segment> out;
  for (int round = 0; round < 14 && out.size() < 10; ++round) {
    std::vector<Eigen::Vector3d> pts;
    std::vector<std::size_t> idx;
    for (std::size_t i = 0; i < f.size(); ++i)
      if (f.valid[i] && !taken[i] && f.range_m[i] > 0.5f) {
        pts.push_back(f.xyz[i].cast<double>());
        idx.push_back(i);
      }
    if (pts.size() < 1500) break;
    geometry::RansacConfig rc;
    rc.inlier_distance_m = 0.06;
    rc.seed = seed + static_cast<std::uint64_t>(round);
    rc.max_iterations = 3000;
    auto r = geometry::fit_plane_ransac(pts, rc);
    if (!r) break;
    // Inlier image, then its largest 4-connected component.
    std::vector<std::uint8_t> in(f.size(), 0);
    for (std::size_t k : r.value().inliers) in[idx[k]] = 1;
    std::vector<int> comp(f.size(), -1);
    std::vector<std::size_t> best, cur, stack;
    int label = 0;
    for (std::size_t s = 0; s < f.size(); ++s) {
      if (!in[s] || comp[s] >= 0) continue;
      cur.clear();
      stack = {s};
      comp[s] = label;
      while (!stack.empty()) {
        const std::size_t p = stack.back();
        stack.pop_back();
        cur.push_back(p);
        const int row = static_cast<int>(p / static_cast<std::size_t>(W)), col = static_cast<int>(p % static_cast<std::size_t>(W));
        const int nb[4][2] = {{row - 1, col}, {row + 1, col}, {row, (col + W - 1) % W}, {row, (col + 1) % W}};
        for (const auto& q : nb) {
          if (q[0] < 0 || q[0] >= H) continue;
          const std::size_t qi = f.index(q[0], q[1]);
          if (in[qi] && comp[qi] < 0) {
            comp[qi] = label;
            stack.push_back(qi);
          }
        }
      }
      if (cur.size() > best.size()) best = cur;
      ++label;
    }
    // The RANSAC inliers are taken whatever happens (so the next round finds another plane).
    for (std::size_t k : r.value().inliers) taken[idx[k]] = 1;
    if (best.size() < 1500) continue;
    std::vector<Eigen::Vector3d> bp;
    for (std::size_t p : best) bp.push_back(f.xyz[p].cast<double>());
    auto fit = geometry::fit_plane(bp);
    if (!fit) continue;
    out.push_back({fit.value().plane, best});
    std::cerr << "  plane " << out.size() << ": " << best.size() << " px, normal " << fit.value().plane.normal.transpose()
              << ", rms " << fit.value().rms_m << " m\n";
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  std::string out_dir = "build/sensor-calibration";
  std::string data = std::string(MANHOLE_BENCH_SHARED_DIR) + "/data/ouster-samples";
  std::uint64_t seed = 1;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    if (k == "--out") out_dir = argv[i + 1];
    else if (k == "--data") data = argv[i + 1];
    else if (k == "--seed") seed = std::strtoull(argv[i + 1], nullptr, 10);
    else die("unknown option " + k);
  }
  std::filesystem::create_directories(out_dir);
  const std::vector<Recording> recs = {
      {"hall", data + "/os0-32-hall-1024x10.pcap", data + "/os0-32-hall-1024x10.json", 0.001},
      {"street", data + "/os0-128-street-1024x10.pcap", data + "/os0-128-street-1024x10.json", 0.008}};

  nlohmann::json J;
  J["method"] = "bench/sensor_calibration.cpp (see its header and docs/simulator.md)";
  std::ofstream noise_csv(out_dir + "/noise.csv"), drop_csv(out_dir + "/dropout.csv"), mixed_csv(out_dir + "/mixed.csv");
  noise_csv << "recording,range_lo_m,range_hi_m,incidence_lo_deg,incidence_hi_deg,samples,sigma_m\n";
  drop_csv << "recording,range_lo_m,range_hi_m,incidence_lo_deg,incidence_hi_deg,pixels,missing,fraction,missing_strict\n";
  mixed_csv << "recording,direction,jump_lo_m,jump_hi_m,edges,edges_with_mixed\n";
  std::vector<NoiseSample> all_noise;
  std::vector<DropSample> all_drop;
  long all_edges = 0, all_edges_mixed = 0;

  for (const auto& rec : recs) {
    std::cerr << rec.name << ": reading " << rec.pcap << "\n";
    auto meta = sensor::load_ouster_metadata(rec.meta);
    if (!meta) die(meta.message);
    auto scans = io::read_ouster_pcap(rec.pcap, meta.value());
    if (!scans) die(scans.message);
    if (scans.value().empty()) die(rec.pcap + ": no frame");
    const sensor::Frame& f = scans.value().front().frame;
    const int H = f.rows, W = f.cols;
    const auto& rays = f.geometry->rays;
    std::size_t n_valid = 0;
    for (auto v : f.valid) n_valid += v;
    std::cerr << rec.name << ": " << H << " x " << W << ", " << n_valid << " returns\n";
    auto segs = segment_planes(f, seed);
    std::vector<int> seg_of(f.size(), -1);
    for (std::size_t s = 0; s < segs.size(); ++s)
      for (std::size_t p : segs[s].pixels) seg_of[p] = static_cast<int>(s);

    // (a) noise: local planes from the segment neighbours, residual along the ray.
    std::vector<NoiseSample> noise;
    for (std::size_t s = 0; s < segs.size(); ++s) {
      const Eigen::Vector3d n = segs[s].plane.normal;
      std::vector<Eigen::Vector3d> nb;
      for (std::size_t p : segs[s].pixels) {
        const int row = static_cast<int>(p / static_cast<std::size_t>(W)), col = static_cast<int>(p % static_cast<std::size_t>(W));
        nb.clear();
        for (int dr = -2; dr <= 2; ++dr)
          for (int dc = -4; dc <= 4; ++dc) {
            if (dr == 0 && dc == 0) continue;
            const int r2 = row + dr, c2 = (col + dc + W) % W;
            if (r2 < 0 || r2 >= H) continue;
            const std::size_t q = f.index(r2, c2);
            if (seg_of[q] == static_cast<int>(s)) nb.push_back(f.xyz[q].cast<double>());
          }
        if (nb.size() < 16) continue;
        auto lp = geometry::fit_plane(nb);
        if (!lp) continue;
        const auto& ray = rays[p];
        const double nd = lp.value().plane.normal.dot(ray.direction);
        if (std::abs(nd) < 0.02) continue;
        const double expected = -(lp.value().plane.normal.dot(ray.origin) + lp.value().plane.offset) / nd;
        const double inc = std::acos(std::min(1.0, std::abs(n.dot(ray.direction)))) * kDeg;
        noise.push_back({f.range_m[p], inc, f.range_m[p] - expected, &rec - recs.data()});
      }
    }
    // (b) missing returns.
    std::vector<DropSample> drop;
    for (std::size_t p = 0; p < f.size(); ++p) {
      const int s = seg_of[p];
      const auto& ray = rays[p];
      if (s >= 0) {
        const double inc = std::acos(std::min(1.0, std::abs(segs[static_cast<std::size_t>(s)].plane.normal.dot(ray.direction)))) * kDeg;
        drop.push_back({f.range_m[p], inc, false, true});
        continue;
      }
      if (f.valid[p]) continue;
      const int row = static_cast<int>(p / static_cast<std::size_t>(W)), col = static_cast<int>(p % static_cast<std::size_t>(W));
      // The nearest valid pixels left and right (within 6 columns) must be of one segment ("row"); "strict"
      // asks the same of the nearest above and below (within 6 rows).
      int hit[4] = {-1, -1, -1, -1};
      double rmin = 1e9, rmax = 0.0;
      const int dirs[4][2] = {{0, -1}, {0, 1}, {-1, 0}, {1, 0}};
      for (int d = 0; d < 4; ++d) {
        for (int k = 1; k <= 6; ++k) {
          const int r2 = row + dirs[d][0] * k, c2 = (col + dirs[d][1] * k + W) % W;
          if (r2 < 0 || r2 >= H) break;
          const std::size_t q = f.index(r2, c2);
          if (!f.valid[q]) continue;
          hit[d] = seg_of[q];
          if (d < 2 && hit[d] >= 0) {
            rmin = std::min(rmin, static_cast<double>(f.range_m[q]));
            rmax = std::max(rmax, static_cast<double>(f.range_m[q]));
          }
          break;
        }
      }
      if (hit[0] < 0 || hit[0] != hit[1]) continue;
      const bool strict = hit[2] == hit[0] && hit[3] == hit[0];
      const auto& pl = segs[static_cast<std::size_t>(hit[0])].plane;
      const double nd = pl.normal.dot(ray.direction);
      if (std::abs(nd) < 1e-3) continue;
      const double expected = -(pl.normal.dot(ray.origin) + pl.offset) / nd;
      if (!(expected > 0.75 * rmin && expected < 1.25 * rmax)) continue;
      drop.push_back({expected, std::acos(std::min(1.0, std::abs(nd))) * kDeg, true, strict});
    }
    // (c) mixed pixels, along rows (horizontal) and columns (vertical).
    MixedStats mixed[2];
    for (int dir = 0; dir < 2; ++dir) {
      const int lines = dir == 0 ? H : W, len = dir == 0 ? W : H;
      for (int line = 0; line < lines; ++line) {
        const auto at = [&](int k) { return dir == 0 ? f.index(line, k) : f.index(k, line); };
        // A step between two valid pixels: more than max(0.15 m, 6 α r) (α: their rays' angle; a surface
        // seen at up to 80° incidence changes range by about α r tan(80°) = 5.7 α r from pixel to pixel).
        const auto step_of = [&](std::size_t p, std::size_t q) {
          const double alpha = std::acos(std::clamp(rays[p].direction.dot(rays[q].direction), -1.0, 1.0));
          return std::max(0.15, 6.0 * alpha * std::min(f.range_m[p], f.range_m[q]));
        };
        const auto is_step = [&](std::size_t p, std::size_t q) { return std::abs(f.range_m[p] - f.range_m[q]) > step_of(p, q); };
        // Runs of consecutive valid pixels without a step.
        struct Run {
          int first, last;
        };
        std::vector<Run> runs;
        std::vector<int> invalid_before;  // invalid pixels between the previous run and this one
        int k = 0, gap = 0;
        while (k < len) {
          if (!f.valid[at(k)]) {
            ++gap;
            ++k;
            continue;
          }
          Run run{k, k};
          while (run.last + 1 < len && f.valid[at(run.last + 1)]) {
            if (is_step(at(run.last), at(run.last + 1))) break;
            ++run.last;
          }
          invalid_before.push_back(gap);
          runs.push_back(run);
          gap = 0;
          k = run.last + 1;
        }
        const auto long_run = [&](std::size_t r) { return runs[r].last - runs[r].first >= 2; };
        for (std::size_t a = 0; a < runs.size(); ++a) {
          if (!long_run(a)) continue;
          // The next long run after a, with at most 2 pixels (valid or not) between.
          std::size_t b = a + 1;
          while (b < runs.size() && !long_run(b)) ++b;
          if (b >= runs.size()) break;
          const int between = runs[b].first - runs[a].last - 1;
          if (between > 2) continue;
          const double ra = f.range_m[at(runs[a].last)], rb = f.range_m[at(runs[b].first)];
          const double jump = std::abs(ra - rb);
          if (jump <= step_of(at(runs[a].last), at(runs[b].first))) continue;  // a gap in one surface
          MixedStats& m = mixed[dir];
          const double rn = std::min(ra, rb), rf = std::max(ra, rb);
          int n_mixed = 0;
          bool other = false;
          for (int c = runs[a].last + 1; c < runs[b].first; ++c) {
            if (!f.valid[at(c)]) continue;
            const double r = f.range_m[at(c)];
            const double margin = std::max(0.05 + 0.005 * rn, 0.1 * (rf - rn));  // 3 σ, and 10 % of the jump
            if (r > rn + margin && r < rf - margin) {
              ++n_mixed;
              const double t = (r - rn) / (rf - rn);
              m.t_hist[static_cast<std::size_t>(std::clamp(static_cast<int>(t * 10.0), 0, 9))] += 1;
            } else {
              other = true;
            }
          }
          ++m.edges;
          const auto jb = static_cast<std::size_t>(jump_bin(jump));
          ++m.jump_edges[jb];
          if (n_mixed > 0) {
            ++m.edges_mixed;
            ++m.jump_mixed[jb];
          }
          m.mixed_pixels += n_mixed;
          if (between > 0 && n_mixed == 0 && !other) ++m.gap_edges;
          if (other && n_mixed == 0) ++m.other_between;
          m.spacing_rad.push_back(std::acos(std::clamp(rays[at(runs[a].last)].direction.dot(rays[at(runs[b].first)].direction), -1.0, 1.0)) /
                                  static_cast<double>(between + 1));
        }
      }
    }

    // Tables.
    nlohmann::json R;
    R["rows"] = H;
    R["cols"] = W;
    R["returns"] = n_valid;
    R["range_quantum_m"] = rec.quantum_m;
    nlohmann::json planes = nlohmann::json::array();
    for (const auto& s : segs)
      planes.push_back({{"pixels", s.pixels.size()}, {"normal", {s.plane.normal.x(), s.plane.normal.y(), s.plane.normal.z()}}, {"offset_m", s.plane.offset}});
    R["planes"] = planes;
    const double q2 = rec.quantum_m * rec.quantum_m / 12.0;
    nlohmann::json nt = nlohmann::json::array();
    for (std::size_t ri = 0; ri + 1 < kRangeEdges.size(); ++ri)
      for (std::size_t ii = 0; ii + 1 < kIncEdges.size(); ++ii) {
        std::vector<double> v;
        for (const auto& x : noise)
          if (bin_of(kRangeEdges, x.range_m) == static_cast<int>(ri) && bin_of(kIncEdges, x.incidence_deg) == static_cast<int>(ii))
            v.push_back(x.residual_m);
        if (v.size() < 30) continue;
        const double s = robust_sigma(v);
        const double sc = std::sqrt(std::max(0.0, s * s - q2));
        noise_csv << rec.name << "," << kRangeEdges[ri] << "," << kRangeEdges[ri + 1] << "," << kIncEdges[ii] << "," << kIncEdges[ii + 1]
                  << "," << v.size() << "," << sc << "\n";
        nt.push_back({{"range_m", {kRangeEdges[ri], kRangeEdges[ri + 1]}}, {"incidence_deg", {kIncEdges[ii], kIncEdges[ii + 1]}},
                      {"samples", v.size()}, {"sigma_m", sc}});
      }
    R["noise"] = nt;
    nlohmann::json dt = nlohmann::json::array();
    for (std::size_t ri = 0; ri + 1 < kRangeEdges.size(); ++ri)
      for (std::size_t ii = 0; ii + 1 < kIncEdges.size(); ++ii) {
        long n = 0, miss = 0, miss_strict = 0;
        for (const auto& x : drop)
          if (bin_of(kRangeEdges, x.range_m) == static_cast<int>(ri) && bin_of(kIncEdges, x.incidence_deg) == static_cast<int>(ii)) {
            ++n;
            miss += x.missing;
            miss_strict += x.missing && x.strict;
          }
        if (n < 30) continue;
        const double fr = static_cast<double>(miss) / static_cast<double>(n);
        drop_csv << rec.name << "," << kRangeEdges[ri] << "," << kRangeEdges[ri + 1] << "," << kIncEdges[ii] << "," << kIncEdges[ii + 1] << ","
                 << n << "," << miss << "," << fr << "," << miss_strict << "\n";
        dt.push_back({{"range_m", {kRangeEdges[ri], kRangeEdges[ri + 1]}}, {"incidence_deg", {kIncEdges[ii], kIncEdges[ii + 1]}},
                      {"pixels", n}, {"missing", miss}, {"fraction", fr}});
      }
    R["dropout"] = dt;
    // Per incidence only (all ranges).
    nlohmann::json di = nlohmann::json::array(), ni = nlohmann::json::array();
    for (std::size_t ii = 0; ii + 1 < kIncEdges.size(); ++ii) {
      long n = 0, miss = 0, miss_strict = 0;
      for (const auto& x : drop)
        if (bin_of(kIncEdges, x.incidence_deg) == static_cast<int>(ii)) {
          ++n;
          miss += x.missing;
          miss_strict += x.missing && x.strict;
        }
      if (n >= 30)
        di.push_back({{"incidence_deg", {kIncEdges[ii], kIncEdges[ii + 1]}}, {"pixels", n}, {"fraction", static_cast<double>(miss) / static_cast<double>(n)},
                      {"fraction_strict", static_cast<double>(miss_strict) / static_cast<double>(n - miss + miss_strict)}});
      std::vector<double> v;
      for (const auto& x : noise)
        if (bin_of(kIncEdges, x.incidence_deg) == static_cast<int>(ii)) v.push_back(x.residual_m);
      if (v.size() >= 30) {
        const double s = robust_sigma(v);
        ni.push_back({{"incidence_deg", {kIncEdges[ii], kIncEdges[ii + 1]}}, {"samples", v.size()}, {"sigma_m", std::sqrt(std::max(0.0, s * s - q2))}});
      }
    }
    R["dropout_by_incidence"] = di;
    R["noise_by_incidence"] = ni;
    nlohmann::json nr = nlohmann::json::array();
    for (std::size_t ri = 0; ri + 1 < kRangeEdges.size(); ++ri) {
      std::vector<double> v;
      for (const auto& x : noise)
        if (bin_of(kRangeEdges, x.range_m) == static_cast<int>(ri) && x.incidence_deg < 40.0) v.push_back(x.residual_m);
      if (v.size() >= 30) {
        const double s = robust_sigma(v);
        nr.push_back({{"range_m", {kRangeEdges[ri], kRangeEdges[ri + 1]}}, {"samples", v.size()}, {"sigma_m", std::sqrt(std::max(0.0, s * s - q2))}});
      }
    }
    R["noise_by_range_below_40deg"] = nr;
    const char* dname[2] = {"horizontal", "vertical"};
    const double jlo[5] = {0.2, 0.5, 1.0, 2.0, 5.0}, jhi[5] = {0.5, 1.0, 2.0, 5.0, 1e9};
    for (int dir = 0; dir < 2; ++dir) {
      const MixedStats& m = mixed[dir];
      nlohmann::json M;
      M["edges"] = m.edges;
      M["edges_with_mixed"] = m.edges_mixed;
      M["fraction_with_mixed"] = m.edges > 0 ? static_cast<double>(m.edges_mixed) / static_cast<double>(m.edges) : 0.0;
      M["mixed_pixels"] = m.mixed_pixels;
      M["mixed_pixels_per_mixed_edge"] = m.edges_mixed > 0 ? static_cast<double>(m.mixed_pixels) / static_cast<double>(m.edges_mixed) : 0.0;
      M["edges_with_only_missing_between"] = m.gap_edges;
      M["edges_with_other_between"] = m.other_between;
      M["t_histogram"] = m.t_hist;
      std::vector<double> sp = m.spacing_rad;
      M["median_pixel_spacing_deg"] = sp.empty() ? 0.0 : geometry::median(sp) * kDeg;
      nlohmann::json jt = nlohmann::json::array();
      for (std::size_t b = 0; b < 5; ++b) {
        jt.push_back({{"jump_m", {jlo[b], jhi[b] > 1e8 ? -1.0 : jhi[b]}}, {"edges", m.jump_edges[b]},
                      {"fraction_with_mixed", m.jump_edges[b] ? static_cast<double>(m.jump_mixed[b]) / static_cast<double>(m.jump_edges[b]) : 0.0}});
        mixed_csv << rec.name << "," << dname[dir] << "," << jlo[b] << "," << (jhi[b] > 1e8 ? -1.0 : jhi[b]) << "," << m.jump_edges[b] << ","
                  << m.jump_mixed[b] << "\n";
      }
      M["by_jump"] = jt;
      R["mixed"][dname[dir]] = M;
      all_edges += m.edges;
      all_edges_mixed += m.edges_mixed;
      std::cerr << rec.name << " " << dname[dir] << ": " << m.edges << " edges, " << m.edges_mixed << " with mixed pixels\n";
    }
    J["recordings"][rec.name] = R;
    std::cerr << rec.name << ": " << noise.size() << " noise samples, " << drop.size() << " dropout samples\n";
    for (auto& x : noise) all_noise.push_back(x);
    for (auto& x : drop) all_drop.push_back(x);
  }
  // Fits over both recordings (the defaults of sim::SensorModel::calibrated).
  // Noise: σ(r, θ) = sqrt(σ0² + (k_r r)²) · (1 + k_θ (1/cos θ - 1)), least squares in log σ over the
  // (range, incidence) bins weighted by their sample counts (grid search).
  {
    struct Bin {
      double r, th, sigma, w;
    };
    std::vector<Bin> bins;
    for (const auto& rec : recs) {
      const double q2 = rec.quantum_m * rec.quantum_m / 12.0;
      for (std::size_t ri = 0; ri + 1 < kRangeEdges.size(); ++ri)
        for (std::size_t ii = 0; ii + 1 < kIncEdges.size(); ++ii) {
          std::vector<double> v, rr, tt;
          for (const auto& x : all_noise)
            if (bin_of(kRangeEdges, x.range_m) == static_cast<int>(ri) && bin_of(kIncEdges, x.incidence_deg) == static_cast<int>(ii) &&
                x.recording == &rec - recs.data()) {
              v.push_back(x.residual_m);
              rr.push_back(x.range_m);
              tt.push_back(x.incidence_deg);
            }
          if (v.size() < 30) continue;
          const double sg = robust_sigma(v);
          bins.push_back({geometry::median(rr), geometry::median(tt), std::sqrt(std::max(1e-8, sg * sg - q2)),
                          std::sqrt(static_cast<double>(v.size()))});
        }
    }
    double best = 1e300, b0 = 0, br = 0, bt = 0;
    for (double s0 = 0.002; s0 <= 0.020 + 1e-9; s0 += 0.0005)
      for (double kr = 0.0; kr <= 0.003 + 1e-9; kr += 0.0001)
        for (double kt = 0.0; kt <= 3.0 + 1e-9; kt += 0.02) {
          double e = 0.0;
          for (const auto& b : bins) {
            const double c = std::max(std::cos(b.th / kDeg), std::cos(85.0 / kDeg));
            const double m = std::sqrt(s0 * s0 + kr * kr * b.r * b.r) * (1.0 + kt * (1.0 / c - 1.0));
            const double d = std::log(m / b.sigma);
            e += b.w * d * d;
          }
          if (e < best) {
            best = e;
            b0 = s0;
            br = kr;
            bt = kt;
          }
        }
    J["fit"]["noise"] = {{"form", "sigma = sqrt(s0^2 + (k_r r)^2) * (1 + k_theta (1/cos(theta) - 1)), cos capped at cos 85 deg"},
                         {"sigma0_m", b0}, {"k_range", br}, {"k_incidence", bt}, {"bins", bins.size()},
                         {"rms_log_error", std::sqrt(best / [&] { double w = 0; for (auto& b : bins) w += b.w; return w; }())}};
    std::cerr << "noise fit: sigma0 " << b0 << " m, k_r " << br << ", k_theta " << bt << "\n";
  }
  // Missing returns: p(θ) = p0 + (1 - p0) / (1 + exp(-(θ - θ50) / s)), binned maximum likelihood (grid).
  {
    double best = -1e300, bp0 = 0, bth = 0, bs = 0;
    std::vector<std::array<double, 3>> bins;  // incidence, pixels, missing (1-degree bins)
    for (int d = 0; d < 90; ++d) {
      double n = 0, m = 0;
      for (const auto& x : all_drop)
        if (x.incidence_deg >= d && x.incidence_deg < d + 1) {
          n += 1;
          m += x.missing;
        }
      if (n > 0) bins.push_back({d + 0.5, n, m});
    }
    for (double p0 = 0.0; p0 <= 0.05 + 1e-9; p0 += 0.001)
      for (double th = 70.0; th <= 95.0 + 1e-9; th += 0.25)
        for (double sl = 0.5; sl <= 10.0 + 1e-9; sl += 0.25) {
          double ll = 0.0;
          for (const auto& b : bins) {
            const double p = std::clamp(p0 + (1.0 - p0) / (1.0 + std::exp(-(b[0] - th) / sl)), 1e-9, 1.0 - 1e-9);
            ll += b[2] * std::log(p) + (b[1] - b[2]) * std::log(1.0 - p);
          }
          if (ll > best) {
            best = ll;
            bp0 = p0;
            bth = th;
            bs = sl;
          }
        }
    J["fit"]["dropout"] = {{"form", "p = p0 + (1 - p0) / (1 + exp(-(theta - theta50) / s))"}, {"p0", bp0}, {"theta50_deg", bth}, {"s_deg", bs}};
    std::cerr << "dropout fit: p0 " << bp0 << ", theta50 " << bth << " deg, s " << bs << " deg\n";
  }
  // Mixed pixels: an edge between pixel centres a pitch α apart, at a uniform position; a ray's return is
  // mixed when the edge is within w α of it, so P(an edge has a mixed pixel) = 1 - (1 - w)².
  {
    const double fr = all_edges > 0 ? static_cast<double>(all_edges_mixed) / static_cast<double>(all_edges) : 0.0;
    const double w = 1.0 - std::sqrt(1.0 - fr);
    J["fit"]["mixed"] = {{"form", "P(edge has a mixed pixel) = 1 - (1 - w)^2, w = footprint reach as a fraction of the pixel pitch"},
                         {"edges", all_edges}, {"edges_with_mixed", all_edges_mixed}, {"fraction", fr}, {"w", w}};
    std::cerr << "mixed fit: " << all_edges_mixed << " of " << all_edges << " edges, w " << w << "\n";
  }
  std::ofstream(out_dir + "/sensor_calibration.json") << J.dump(2) << "\n";
  std::cout << out_dir << "/sensor_calibration.json\n";
  return 0;
}
