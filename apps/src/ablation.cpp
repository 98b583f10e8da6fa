// SPDX-License-Identifier: GPL-3.0-or-later
#include "ablation.hpp"
#include "data_files.hpp"
#include "json_text.hpp"

#include <manhole/detection/config_yaml.hpp>
#include <manhole/overlay/overlay.hpp>
#include <manhole/geometry/pose.hpp>
#include <manhole/geometry/rigid_pose.hpp>
#include <manhole/geometry/statistics.hpp>
#include <manhole/io/occlusion_mask.hpp>
#include <manhole/sensor/ouster.hpp>
#include <manhole/sim/occlusion.hpp>
#include <manhole/sim/scenario.hpp>
#include <manhole/sim/simulator.hpp>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iomanip>
#include <iostream>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
#include <sstream>
#include <thread>

namespace manhole::apps {
namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

AblationOutcome failure(int code, std::string message) {
  AblationOutcome o;
  o.exit_code = code;
  o.message = std::move(message);
  return o;
}

/// SplitMix64 of the three counters: the seed of one frame.
std::uint64_t frame_seed(std::uint64_t seed, std::uint64_t cell, std::uint64_t frame) {
  std::uint64_t z = seed * 0x9E3779B97F4A7C15ull ^ (cell + 0x632BE59BD9B4E019ull) * 0xBF58476D1CE4E5B9ull ^
                    (frame + 1) * 0x94D049BB133111EBull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

std::vector<double> steps(double lo, double hi, double step) {
  std::vector<double> v;
  if (!(step > 0.0) || !(hi >= lo)) return v;
  const int n = static_cast<int>(std::floor((hi - lo) / step + 1e-9)) + 1;
  for (int i = 0; i < n && i < 100000; ++i) v.push_back(lo + step * i);
  return v;
}

/// Everything loaded once and shared by the workers (read-only): `load` reads the scenario, the world,
/// the sensor and the detector configuration, `make_simulator` then builds the one simulator (the
/// occlusion study needs the sensor's frame size for its mask before it can build it).
struct Loaded {
  std::shared_ptr<const sim::World> world;
  std::optional<sim::Simulator> simulator;  ///< Built by make_simulator.
  std::shared_ptr<const sensor::SensorGeometry> geometry;
  detection::DetectorConfig detector;
  sim::OpeningTruth manhole;
  std::string compartment;      ///< The side the robot is on (the manhole's from-compartment).
  Eigen::Vector3d truth_m;      ///< Rim centre seen from that side [m].
  Eigen::Vector3d toward_robot; ///< Unit: from the manhole into `compartment`.
  std::string sensor_name;
};

std::string load(const AblationSetup& s, Loaded& L, int& code) {
  code = 1;
  if (s.frames < 1 || s.frames > 100000) return "--frames: must be in [1, 100000]";
  if (s.jobs < 0) return "--jobs: must be >= 0";
  auto scenario = sim::load_scenario(s.scenario);
  if (!scenario) {
    code = scenario.status == sim::Status::io_error ? 2 : 1;
    return scenario.message;
  }
  auto world = sim::World::make(std::move(scenario).value());
  if (!world) return world.message;
  L.world = std::make_shared<const sim::World>(std::move(world).value());
  const sim::OpeningTruth* m = nullptr;
  for (const auto& o : L.world->openings())
    if (!o.blind && (s.manhole_id.empty() || o.id == s.manhole_id)) {
      m = &o;
      break;
    }
  if (!m) return s.manhole_id.empty() ? s.scenario + ": has no manhole" : "--manhole: no manhole '" + s.manhole_id + "' in " + s.scenario;
  L.manhole = *m;
  L.compartment = m->from_compartment;
  L.truth_m = m->rim_center_seen_from(L.compartment);
  L.toward_robot = -m->normal;
  const std::string path = s.sensor_path.empty() ? default_sensor_path() : s.sensor_path;
  auto meta = path.empty() ? sensor::nominal_os0_64(s.columns) : sensor::load_ouster_metadata(path);
  if (path.empty()) {
    L.sensor_name = "nominal OS0-64";
  } else {
    if (meta && meta.value().columns_per_frame != s.columns) meta = sensor::with_columns(meta.value(), s.columns);
    L.sensor_name = path;
  }
  if (!meta) {
    code = meta.status == sensor::Status::io_error ? 2 : 1;
    return "--sensor: " + meta.message;
  }
  auto g = sensor::make_geometry(meta.value());
  if (!g) return g.message;
  L.geometry = g.value();
  if (!s.detector_config_path.empty()) {
    auto c = detection::load_detector_config(s.detector_config_path);
    if (!c) {
      code = c.status == detection::Status::io_error ? 2 : 1;
      return "--config: " + c.message;
    }
    L.detector = c.value();
  }
  return {};
}

/// The simulator of L's world with the robot's occlusion; "" or why not.
std::string make_simulator(Loaded& L, sim::RobotOcclusion occlusion) {
  sim::SimulatorConfig sc;
  sc.threads = 1;  // parallel over frames instead
  auto simr = sim::Simulator::create(L.world, std::move(occlusion), sc);
  if (!simr) return simr.message;
  L.simulator.emplace(std::move(simr).value());
  return {};
}

/// Result of one frame.
struct FrameOutcome {
  bool simulated = false;
  bool detected = false;
  double position_error_m = 0.0;
  double normal_error_deg = 0.0;
};

FrameOutcome run_frame(const Loaded& L, const AblationSetup& s, detection::Detector& detector, const Eigen::Isometry3d& pose,
                       std::uint64_t seed, std::uint64_t index, detection::DetectionResult* keep = nullptr,
                       sensor::Frame* keep_frame = nullptr) {
  FrameOutcome out;
  sim::SensorConfig sc;
  sc.seed = seed;
  sc.range_noise_sigma_m = s.noise_sigma_m;
  sc.model = s.sensor_model;  // calibrated: σ(range, incidence), grazing dropouts, mixed pixels (docs/simulator.md)
  auto f = L.simulator->simulate(L.geometry, pose, sc, index);
  if (!f) return out;
  out.simulated = true;
  auto r = detector.detect(f.value());
  if (!r) return out;
  const detection::Detection* best = nullptr;
  for (const auto& d : r.value().detections)
    if (!best || (d.position_m - L.truth_m).norm() < (best->position_m - L.truth_m).norm()) best = &d;
  if (best && (best->position_m - L.truth_m).norm() <= s.match_radius_m) {
    out.detected = true;
    out.position_error_m = (best->position_m - L.truth_m).norm();
    out.normal_error_deg = geometry::angle_mod_flip_rad(best->normal, L.manhole.normal) * kDeg;
  }
  if (keep) *keep = std::move(r).value();
  if (keep_frame) *keep_frame = std::move(f).value();
  return out;
}

/// Runs work(i, detector) for i in [0, n) on `jobs` threads, each with its own detector, with a progress
/// bar on stderr. Work items write only their own slot, so the result does not depend on the order.
void parallel_for(std::size_t n, int jobs, bool progress, const detection::DetectorConfig& config, const char* what,
                  const std::function<void(std::size_t, detection::Detector&)>& work) {
  const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
  const std::size_t threads = std::min<std::size_t>(n == 0 ? 1 : n, jobs > 0 ? static_cast<std::size_t>(jobs) : hw);
  std::atomic<std::size_t> next{0}, done{0}, finished{0};
  std::vector<std::thread> pool;
  for (std::size_t t = 0; t < threads; ++t) {
    pool.emplace_back([&] {
      auto d = detection::Detector::create(config);
      if (d) {
        for (std::size_t i = next++; i < n; i = next++) {
          work(i, d.value());
          ++done;
        }
      }
      ++finished;
    });
  }
  const auto t0 = std::chrono::steady_clock::now();
  auto bar = [&](std::size_t k) {
    if (!progress) return;
    const int width = 40;
    const int fill = n ? static_cast<int>(static_cast<std::size_t>(width) * k / n) : width;
    const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::fprintf(stderr, "\r%s [%s%s] %zu/%zu  %.0f s", what, std::string(static_cast<std::size_t>(fill), '=').c_str(),
                 std::string(static_cast<std::size_t>(width - fill), ' ').c_str(), k, n, sec);
    std::fflush(stderr);
  };
  while (finished.load() < threads) {
    bar(done.load());
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  for (auto& th : pool) th.join();
  bar(done.load());
  if (progress) std::fprintf(stderr, "\n");
}

/// Runs both studies' grids: for every cell i, `place(i, cell)` fills the cell's coordinates and returns
/// the sensor pose, or nullopt where the robot cannot be (the cell then has 0 frames); s.frames seeded
/// frames are simulated there (frame k's seed is frame_seed(s.seed, i, k), so the result does not depend
/// on the job count) and the cell gets frames, detected and the mean errors over the detected frames
/// (NaN when none). `Cell` is ViewingCell or OcclusionPose.
template <class Cell>
void run_cells(const Loaded& L, const AblationSetup& s, const char* what, std::vector<Cell>& cells,
               const std::function<std::optional<Eigen::Isometry3d>(std::size_t, Cell&)>& place) {
  parallel_for(cells.size(), s.jobs, s.progress, L.detector, what, [&](std::size_t i, detection::Detector& det) {
    Cell& c = cells[i];
    c.mean_position_error_m = std::nan("");
    c.mean_normal_error_deg = std::nan("");
    const auto pose = place(i, c);
    if (!pose) return;
    double pe = 0, ne = 0;
    for (int k = 0; k < s.frames; ++k) {
      const auto r = run_frame(L, s, det, *pose, frame_seed(s.seed, i, static_cast<std::uint64_t>(k)), static_cast<std::uint64_t>(k));
      if (!r.simulated) continue;
      ++c.frames;
      if (r.detected) {
        ++c.detected;
        pe += r.position_error_m;
        ne += r.normal_error_deg;
      }
    }
    if (c.detected > 0) {
      c.mean_position_error_m = pe / c.detected;
      c.mean_normal_error_deg = ne / c.detected;
    }
  });
}

/// Frames and detections summed over the cells that `in` selects.
struct Tally {
  int frames = 0;
  int detected = 0;
  /// detected / frames, NaN without frames.
  [[nodiscard]] double fraction() const { return frames ? static_cast<double>(detected) / frames : std::nan(""); }
};
template <class Cell, class Pred>
Tally tally(const std::vector<Cell>& cells, Pred in) {
  Tally t;
  for (const auto& c : cells)
    if (in(c)) {
      t.frames += c.frames;
      t.detected += c.detected;
    }
  return t;
}

/// Both studies' CSV: `header` names the leading columns that `lead(os, cell)` writes (each followed by
/// a comma), then frames,detected[,rate],mean_position_error_m,mean_normal_error_deg (empty when NaN, the
/// rate with std::to_string and empty without frames); 10 significant digits.
template <class Cell, class Lead>
std::string cells_csv(const std::vector<Cell>& cells, const std::string& header, bool with_rate, Lead lead) {
  std::ostringstream csv;
  csv << header << "frames,detected," << (with_rate ? "rate," : "") << "mean_position_error_m,mean_normal_error_deg\n";
  csv << std::setprecision(10);
  for (const auto& c : cells) {
    lead(csv, c);
    csv << c.frames << "," << c.detected << ",";
    if (with_rate) csv << (c.frames ? std::to_string(static_cast<double>(c.detected) / c.frames) : std::string()) << ",";
    if (std::isfinite(c.mean_position_error_m)) csv << c.mean_position_error_m;
    csv << ",";
    if (std::isfinite(c.mean_normal_error_deg)) csv << c.mean_normal_error_deg;
    csv << "\n";
  }
  return csv.str();
}

/// The summary members both studies share (nlohmann::json sorts the keys, so the files do not depend
/// on the order members are set).
nlohmann::json summary_head(const char* study, const AblationSetup& s, const Loaded& L) {
  nlohmann::json j;
  j["study"] = study;
  j["scenario"] = s.scenario;
  j["manhole"] = L.manhole.id;
  j["sensor"] = L.sensor_name;
  j["seed"] = s.seed;
  j["sensor_model"] = sim::to_string(s.sensor_model);
  return j;
}

/// Sensor pose at distance d from the manhole centre, along the viewing direction (azimuth about the height
/// axis, elevation towards it), facing the centre: yawed only (level, as mounted on the robot) or, with
/// `aim`, also pitched so that its x axis points at the centre (as the paper's hand-held study).
Eigen::Isometry3d viewing_pose(const Loaded& L, double az_deg, double el_deg, double d, bool aim) {
  const double az = az_deg / kDeg, el = el_deg / kDeg;
  const Eigen::Vector3d dir = std::cos(el) * (std::cos(az) * L.toward_robot + std::sin(az) * L.manhole.width_axis) +
                              std::sin(el) * L.manhole.height_axis;
  Eigen::Vector3d p = L.truth_m + d * dir;
  // Edge-on (the viewpoint in the wall's plane): 1 cm off the wall, into the robot's compartment.
  if (dir.dot(L.toward_robot) < 0.01) p += 0.01 * L.toward_robot;
  return geometry::looking_at(p, L.truth_m, aim ? geometry::LookPitch::toward_target : geometry::LookPitch::level);
}

cv::Scalar rate_colour(double rate) {
  cv::Mat one(1, 1, CV_8UC1, cv::Scalar(static_cast<int>(std::lround(255.0 * std::clamp(rate, 0.0, 1.0)))));
  cv::Mat bgr;
  cv::applyColorMap(one, bgr, cv::COLORMAP_VIRIDIS);
  const auto c = bgr.at<cv::Vec3b>(0, 0);
  return cv::Scalar(c[0], c[1], c[2]);
}

void text(cv::Mat& img, const std::string& s, cv::Point at, double scale = 0.45, cv::Scalar colour = cv::Scalar(20, 20, 20),
          bool centre = false) {
  int base = 0;
  const auto size = cv::getTextSize(s, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &base);
  if (centre) at.x -= size.width / 2;
  cv::putText(img, s, at, cv::FONT_HERSHEY_SIMPLEX, scale, colour, 1, cv::LINE_AA);
}

std::string fmt(double v, int prec = 0) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(prec) << v;
  return os.str();
}

/// cv::imwrite, checked: false when the file cannot be written (its `false` and its exceptions alike), so
/// a picture that is not on disk is an error and is not listed among the files written.
bool write_png(const std::string& path, const cv::Mat& img) {
  try {
    return cv::imwrite(path, img);
  } catch (const std::exception&) {
    return false;
  }
}

/// The paper's Fig. 4a: detection % over azimuth x elevation, one panel per distance band, colour bar.
/// False when the PNG cannot be written.
bool draw_heatmap(const std::vector<ViewingCell>& cells, const std::vector<double>& az, const std::vector<double>& el,
                  const std::vector<double>& dist, const std::string& path, const std::string& title) {
  const int bands = static_cast<int>(std::min<std::size_t>(3, dist.size()));
  const std::size_t per = (dist.size() + static_cast<std::size_t>(bands) - 1) / static_cast<std::size_t>(std::max(bands, 1));
  const int cw = 46, ch = 34, left = 70, top = 60, gap = 40, bottom = 60;
  const int pw = cw * static_cast<int>(az.size()), ph = ch * static_cast<int>(el.size());
  const int W = left + bands * (pw + gap) + 90, H = top + ph + bottom;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  text(img, title, cv::Point(10, 22), 0.55);
  auto cell_at = [&](std::size_t ia, std::size_t ie, std::size_t id) -> const ViewingCell& {
    return cells[(id * el.size() + ie) * az.size() + ia];
  };
  for (int b = 0; b < bands; ++b) {
    const std::size_t d0 = static_cast<std::size_t>(b) * per, d1 = std::min(dist.size(), d0 + per);
    const int x0 = left + b * (pw + gap);
    text(img, "distance " + fmt(dist[d0], 1) + "-" + fmt(dist[d1 - 1], 1) + " m", cv::Point(x0 + pw / 2, top - 12), 0.45,
         cv::Scalar(20, 20, 20), true);
    for (std::size_t ie = 0; ie < el.size(); ++ie) {
      for (std::size_t ia = 0; ia < az.size(); ++ia) {
        int frames = 0, detected = 0;
        for (std::size_t id = d0; id < d1; ++id) {
          frames += cell_at(ia, ie, id).frames;
          detected += cell_at(ia, ie, id).detected;
        }
        const cv::Rect r(x0 + static_cast<int>(ia) * cw, top + (static_cast<int>(el.size()) - 1 - static_cast<int>(ie)) * ch, cw, ch);
        if (frames == 0) {
          cv::rectangle(img, r, cv::Scalar(200, 200, 200), cv::FILLED);
          text(img, "n/a", cv::Point(r.x + cw / 2, r.y + ch / 2 + 5), 0.35, cv::Scalar(90, 90, 90), true);
        } else {
          const double rate = static_cast<double>(detected) / frames;
          cv::rectangle(img, r, rate_colour(rate), cv::FILLED);
          text(img, fmt(100.0 * rate), cv::Point(r.x + cw / 2, r.y + ch / 2 + 5), 0.4,
               rate > 0.6 ? cv::Scalar(20, 20, 20) : cv::Scalar(255, 255, 255), true);
        }
        cv::rectangle(img, r, cv::Scalar(255, 255, 255), 1);
      }
    }
    for (std::size_t ia = 0; ia < az.size(); ++ia)
      text(img, fmt(az[ia]), cv::Point(x0 + static_cast<int>(ia) * cw + cw / 2, top + ph + 16), 0.38, cv::Scalar(20, 20, 20), true);
    text(img, "azimuth [deg]", cv::Point(x0 + pw / 2, top + ph + 36), 0.45, cv::Scalar(20, 20, 20), true);
    if (b == 0) {
      for (std::size_t ie = 0; ie < el.size(); ++ie)
        text(img, fmt(el[ie]), cv::Point(x0 - 30, top + (static_cast<int>(el.size()) - 1 - static_cast<int>(ie)) * ch + ch / 2 + 5), 0.38);
      cv::Mat rot;
      cv::Mat label(20, 120, CV_8UC3, cv::Scalar(255, 255, 255));
      text(label, "elevation [deg]", cv::Point(2, 15), 0.42);
      cv::rotate(label, rot, cv::ROTATE_90_COUNTERCLOCKWISE);
      const int ly = std::max(0, top + ph / 2 - rot.rows / 2);
      if (ly + rot.rows <= H) rot.copyTo(img(cv::Rect(4, ly, rot.cols, rot.rows)));
    }
  }
  // Colour bar.
  const int bx = W - 70, by = top, bh = ph;
  for (int y = 0; y < bh; ++y)
    cv::line(img, cv::Point(bx, by + y), cv::Point(bx + 16, by + y), rate_colour(1.0 - static_cast<double>(y) / std::max(1, bh - 1)));
  cv::rectangle(img, cv::Rect(bx, by, 17, bh), cv::Scalar(60, 60, 60), 1);
  for (int p : {0, 50, 100}) text(img, std::to_string(p) + "%", cv::Point(bx + 20, by + bh - bh * p / 100 + 5), 0.38);
  text(img, "detected", cv::Point(bx - 4, by - 12), 0.4);
  return write_png(path, img);
}

bool write_text(const std::string& path, const std::string& s) {
  std::ofstream f(path, std::ios::binary);
  f << s;
  return static_cast<bool>(f);
}

/// Creates `out_dir` (an existing one is fine; a failure shows when the first file is written) and
/// writes `csv` to `path`: "" or the failure message.
std::string write_csv(const std::string& out_dir, const std::string& path, const std::string& csv) {
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  return write_text(path, csv) ? std::string() : "cannot write " + path;
}

/// The outcome of a study whose files are all written.
AblationOutcome written(std::vector<std::string> files, std::string summary) {
  AblationOutcome out;
  out.ok = true;
  out.exit_code = 0;
  out.files = std::move(files);
  out.summary = std::move(summary);
  return out;
}

}  // namespace

std::vector<YawSector> merge_yaw_sectors(const std::vector<YawSector>& lost) {
  constexpr double kTouch = 1e-9;  // [deg]: grid sectors meet exactly (y + step/2 == (y + step) - step/2)
  // On one turn: start in [0, 360), end = start + width (beyond 360 when the sector crosses 0°).
  std::vector<std::pair<double, double>> v;
  for (const auto& s : lost) {
    const double width = std::min(s.to_deg - s.from_deg, 360.0);
    if (!(width > 0.0)) continue;
    double from = std::fmod(s.from_deg, 360.0);
    if (from < 0.0) from += 360.0;
    if (from >= 360.0 - kTouch) from = 0.0;
    v.emplace_back(from, from + width);
  }
  std::sort(v.begin(), v.end());
  std::vector<std::pair<double, double>> m;
  for (const auto& iv : v) {
    if (!m.empty() && iv.first <= m.back().second + kTouch) {
      m.back().second = std::max(m.back().second, iv.second);
    } else {
      m.push_back(iv);
    }
  }
  // Across 0°/360°: the last sector reaches (or passes) 360 + the first's start, so they are one. A
  // merged sector can swallow more than one from the front when it passes 360 by a lot.
  while (m.size() > 1 && m.back().second + kTouch >= 360.0 + m.front().first) {
    m.back().second = std::max(m.back().second, 360.0 + m.front().second);
    m.erase(m.begin());
  }
  std::vector<YawSector> out;
  for (const auto& [from, to] : m) {
    const double width = std::min(to - from, 360.0);
    if (width >= 360.0 - kTouch) return {YawSector{0.0, 360.0, 360.0}};  // the whole turn
    double end = to >= 360.0 ? to - 360.0 : to;
    if (end <= 0.0) end = 360.0;
    out.push_back({from, end, width});
  }
  std::sort(out.begin(), out.end(), [](const YawSector& a, const YawSector& b) { return a.from_deg < b.from_deg; });
  return out;
}

AblationOutcome run_viewing_angle_study(const AblationSetup& s, const ViewingAngleOptions& o, const std::string& out_dir,
                                        std::vector<ViewingCell>* cells_out) {
  Loaded L;
  int code = 1;
  if (auto why = load(s, L, code); !why.empty()) return failure(code, why);
  if (auto why = make_simulator(L, {}); !why.empty()) return failure(1, why);
  const auto az = steps(o.azimuth_min_deg, o.azimuth_max_deg, o.azimuth_step_deg);
  const auto el = steps(o.elevation_min_deg, o.elevation_max_deg, o.elevation_step_deg);
  const auto dist = steps(o.distance_min_m, o.distance_max_m, o.distance_step_m);
  if (az.empty() || el.empty() || dist.empty()) return failure(1, "empty grid: check the min, max and step of azimuth, elevation and distance");
  for (double a : az)
    if (std::abs(a) > 90.0) return failure(1, "--azimuth: must lie within [-90, 90] deg");
  for (double e : el)
    if (std::abs(e) > 90.0) return failure(1, "--elevation: must lie within [-90, 90] deg");
  for (double d : dist)
    if (!(d > 0.0)) return failure(1, "--distance: must be > 0");
  const std::size_t n = az.size() * el.size() * dist.size();
  if (n * static_cast<std::size_t>(s.frames) > 50'000'000) return failure(1, "grid too large (more than 5e7 frames)");
  std::vector<ViewingCell> cells(n);
  run_cells<ViewingCell>(L, s, "viewing-angle", cells, [&](std::size_t i, ViewingCell& c) -> std::optional<Eigen::Isometry3d> {
    const std::size_t ia = i % az.size(), ie = (i / az.size()) % el.size(), id = i / (az.size() * el.size());
    c.azimuth_deg = az[ia];
    c.elevation_deg = el[ie];
    c.distance_m = dist[id];
    const auto pose = viewing_pose(L, c.azimuth_deg, c.elevation_deg, c.distance_m, o.aim_sensor);
    if (L.world->compartment_id_at(pose.translation()) != L.compartment) return std::nullopt;  // not a place the robot can be
    return pose;
  });

  const std::string csv_path = out_dir + "/viewing_angle.csv", png_path = out_dir + "/viewing_angle_heatmap.png",
                    json_path = out_dir + "/summary.json";
  const std::string csv = cells_csv(cells, "azimuth_deg,elevation_deg,distance_m,", true, [](std::ostream& os, const ViewingCell& c) {
    os << c.azimuth_deg << "," << c.elevation_deg << "," << c.distance_m << ",";
  });
  if (auto why = write_csv(out_dir, csv_path, csv); !why.empty()) return failure(2, why);
  if (!draw_heatmap(cells, az, el, dist, png_path,
                    "Detection rate, " + L.manhole.id + " (" + fmt(L.manhole.width_m, 1) + " x " + fmt(L.manhole.height_m, 1) +
                        " m), " + std::to_string(s.frames) + " frames per cell, sigma " + fmt(100 * s.noise_sigma_m, 1) + " cm")) {
    return failure(2, "cannot write " + png_path);
  }

  // Summary: the rate inside +-30 deg and <= 3 m; per distance the largest off-axis angle up to which every
  // cell keeps >= 90 %; error statistics over detected frames.
  std::vector<double> pos, nor;
  nlohmann::json per_distance = nlohmann::json::array();
  for (double d : dist) {
    std::vector<std::pair<double, double>> by_angle;  // off-axis angle, rate
    for (const auto& c : cells) {
      if (c.distance_m != d || c.frames == 0) continue;
      by_angle.emplace_back(std::acos(std::clamp(std::cos(c.azimuth_deg / kDeg) * std::cos(c.elevation_deg / kDeg), -1.0, 1.0)) * kDeg,
                            c.rate());
    }
    std::sort(by_angle.begin(), by_angle.end());
    double largest = std::nan("");
    for (const auto& [a, r] : by_angle) {
      if (r < 0.9) break;
      largest = a;
    }
    per_distance.push_back({{"distance_m", d}, {"largest_angle_deg_with_rate_ge_90pct", json_number(largest)}, {"cells", by_angle.size()}});
  }
  const Tally within = tally(cells, [](const ViewingCell& c) {
    return std::abs(c.azimuth_deg) <= 30.0 && std::abs(c.elevation_deg) <= 30.0 && c.distance_m <= 3.0;
  });
  for (const auto& c : cells) {
    if (c.detected > 0) {
      pos.push_back(c.mean_position_error_m);
      nor.push_back(c.mean_normal_error_deg);
    }
  }
  auto stats = [](std::vector<double> v) {
    if (v.empty()) return nlohmann::json(nullptr);
    double m = 0;
    for (double x : v) m += x;
    const double max = *std::max_element(v.begin(), v.end());
    return nlohmann::json{{"mean_of_cells", m / static_cast<double>(v.size())},
                          {"median_of_cells", geometry::median(v)}, {"max_of_cells", max}};
  };
  nlohmann::json j = summary_head("viewing-angle", s, L);
  j["columns"] = s.columns;
  j["frames_per_cell"] = s.frames;
  j["noise_sigma_m"] = s.noise_sigma_m;
  j["cells"] = n;
  j["sensor_aimed_at_manhole"] = o.aim_sensor;
  j["rate_within_30deg_and_3m"] = within.frames ? json_number(within.fraction()) : nlohmann::json(nullptr);
  j["frames_within_30deg_and_3m"] = within.frames;
  j["per_distance"] = per_distance;
  j["position_error_m"] = stats(pos);
  j["normal_error_deg"] = stats(nor);
  if (!write_text(json_path, json_text(j))) return failure(2, "cannot write " + json_path);
  auto out = written({csv_path, png_path, json_path},
                     "viewing-angle: " + std::to_string(n) + " cells x " + std::to_string(s.frames) +
                         " frames, rate within 30 deg and 3 m " +
                         (within.frames ? fmt(100.0 * within.detected / within.frames, 1) + " %" : std::string("n/a")));
  if (cells_out) *cells_out = std::move(cells);
  return out;
}

AblationOutcome run_occlusion_study(const AblationSetup& s, const OcclusionOptions& o, const std::string& out_dir,
                                    std::vector<OcclusionPose>* poses_out) {
  sim::RobotOcclusion occ;
  if (o.cage_struts < 0) return failure(1, "--cage: must be >= 0");
  if (o.cage_struts > 0) {
    occ.frame_model = sim::cage_frame_model(o.cage_struts, o.cage_radius_m, o.cage_strut_radius_m);
    if (auto why = occ.frame_model.validate(); !why.empty()) return failure(1, "--cage: " + why);
  }
  Loaded L;
  int code = 1;
  if (auto why = load(s, L, code); !why.empty()) return failure(code, why);  // the world, once
  if (!o.mask_path.empty()) {
    // The mask needs the sensor's frame size, known once the sensor is loaded.
    auto mask = io::load_occlusion_mask(o.mask_path, L.geometry->rows, L.geometry->cols);
    if (!mask) return failure(mask.status == io::Status::io_error ? 2 : 1, "--mask: " + mask.message);
    L.detector.occlusion_mask = mask.value().occluded;
    occ.mask = std::move(mask).value();
  }
  if (auto why = make_simulator(L, std::move(occ)); !why.empty()) return failure(1, why);
  const auto dist = steps(o.distance_min_m, o.distance_max_m, o.distance_step_m);
  const auto lat = steps(-o.lateral_max_m, o.lateral_max_m, o.lateral_step_m);
  const auto yaw = steps(0.0, 360.0 - 0.5 * o.yaw_step_deg, o.yaw_step_deg);
  if (dist.empty() || lat.empty() || yaw.empty()) return failure(1, "empty grid: check distances, lateral offsets and the yaw step");
  const std::size_t n = dist.size() * lat.size() * yaw.size();
  if (n * static_cast<std::size_t>(s.frames) > 50'000'000) return failure(1, "grid too large (more than 5e7 frames)");
  std::vector<OcclusionPose> poses(n);
  const Eigen::Vector3d face = -L.toward_robot;  // the robot faces the manhole at yaw 0
  const double face_yaw = std::atan2(face.y(), face.x());
  auto pose_of = [&](const OcclusionPose& p) {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.translation() = p.position_m;
    pose.linear() = Eigen::AngleAxisd(face_yaw + p.yaw_deg / kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    return pose;
  };
  run_cells<OcclusionPose>(L, s, "occlusion", poses, [&](std::size_t i, OcclusionPose& p) -> std::optional<Eigen::Isometry3d> {
    const std::size_t iy = i % yaw.size(), il = (i / yaw.size()) % lat.size(), id = i / (yaw.size() * lat.size());
    p.distance_m = dist[id];
    p.lateral_m = lat[il];
    p.yaw_deg = yaw[iy];
    p.position_m = L.truth_m + p.distance_m * L.toward_robot + p.lateral_m * L.manhole.width_axis;
    if (L.world->compartment_id_at(p.position_m) != L.compartment) return std::nullopt;
    return pose_of(p);
  });

  const std::string csv_path = out_dir + "/occlusion.csv", png_path = out_dir + "/occlusion_topdown.png",
                    json_path = out_dir + "/summary.json";
  const std::string csv = cells_csv(poses, "x,y,z,yaw_deg,distance_m,lateral_m,", false, [](std::ostream& os, const OcclusionPose& p) {
    os << p.position_m.x() << "," << p.position_m.y() << "," << p.position_m.z() << "," << p.yaw_deg << "," << p.distance_m << ","
       << p.lateral_m << ",";
  });
  if (auto why = write_csv(out_dir, csv_path, csv); !why.empty()) return failure(2, why);

  // Summary: fraction of poses detected per distance, yaw sectors lost, the recommended alignment distance.
  nlohmann::json per_distance = nlohmann::json::array();
  double best_fraction = -1.0, best_distance = std::nan("");
  for (double d : dist) {
    const Tally t = tally(poses, [d](const OcclusionPose& p) { return p.distance_m == d; });
    const double fr = t.fraction();
    per_distance.push_back({{"distance_m", d}, {"frames", t.frames}, {"fraction_detected", json_number(fr)}});
    if (t.frames && fr > best_fraction + 1e-12) {
      best_fraction = fr;
      best_distance = d;
    }
  }
  nlohmann::json per_yaw = nlohmann::json::array();
  std::vector<YawSector> lost;
  for (double y : yaw) {
    const Tally t = tally(poses, [y](const OcclusionPose& p) { return p.yaw_deg == y; });
    const double fr = t.fraction();
    per_yaw.push_back({{"yaw_deg", y}, {"fraction_detected", json_number(fr)}});
    if (t.frames && fr < 0.5) lost.push_back({y - 0.5 * o.yaw_step_deg, y + 0.5 * o.yaw_step_deg, o.yaw_step_deg});
  }
  nlohmann::json merged = nlohmann::json::array();
  for (const auto& sct : merge_yaw_sectors(lost)) {
    merged.push_back({{"from_deg", sct.from_deg}, {"to_deg", sct.to_deg}, {"width_deg", sct.width_deg}});
  }
  nlohmann::json j = summary_head("occlusion", s, L);
  j["cage"] = {{"struts", o.cage_struts}, {"radius_m", o.cage_radius_m}, {"strut_radius_m", o.cage_strut_radius_m}};
  j["mask"] = o.mask_path;
  j["frames_per_pose"] = s.frames;
  j["poses"] = n;
  j["per_distance"] = per_distance;
  j["per_yaw"] = per_yaw;
  j["yaw_sectors_lost"] = merged;
  j["yaw_sector_rule"] = "a yaw is lost when fewer than 50 % of its frames (all positions) detect the manhole";
  j["recommended_alignment_distance_m"] = json_number(best_distance);
  j["recommended_alignment_distance_fraction"] = json_number(best_fraction);

  // Top-down picture (the paper's Fig. 5): the manhole at the top, an arrow at every detected pose along the
  // robot's heading, a grey dot where it was not.
  const double scale = 160.0;  // px per m
  const double span_lat = 2.0 * o.lateral_max_m + 1.0, span_d = dist.back() + 0.6;
  const int W = static_cast<int>(span_lat * scale) + 120, H = static_cast<int>(span_d * scale) + 110;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  auto px = [&](double lateral, double distance) {
    return cv::Point(static_cast<int>(60 + (lateral + 0.5 * span_lat) * scale), static_cast<int>(60 + distance * scale));
  };
  const double hw = 0.5 * L.manhole.width_m;
  cv::line(img, px(-0.5 * span_lat, 0), px(-hw, 0), cv::Scalar(60, 60, 60), 4);
  cv::line(img, px(hw, 0), px(0.5 * span_lat, 0), cv::Scalar(60, 60, 60), 4);
  text(img, "manhole " + L.manhole.id + " (" + fmt(L.manhole.width_m, 1) + " m wide): top-down, the robot's heading where detected",
       cv::Point(10, 24), 0.5);
  for (const auto& p : poses) {
    if (p.frames == 0) continue;
    const cv::Point c = px(p.lateral_m, p.distance_m);
    // Heading in the picture: yaw 0 faces the manhole (up); positive yaw turns left (counter-clockwise
    // seen from above), which is towards -lateral when the width axis points right... use the world.
    const double a = face_yaw + p.yaw_deg / kDeg;
    const Eigen::Vector3d h(std::cos(a), std::sin(a), 0.0);
    const double along = h.dot(L.toward_robot), across = h.dot(L.manhole.width_axis);
    const double frac = static_cast<double>(p.detected) / p.frames;
    if (frac >= 0.5) {
      const cv::Point tip(c.x + static_cast<int>(std::lround(across * 0.16 * scale)), c.y + static_cast<int>(std::lround(along * 0.16 * scale)));
      cv::arrowedLine(img, c, tip, cv::Scalar(40, 160, 40), 1, cv::LINE_AA, 0, 0.3);
    } else {
      const cv::Point tip(c.x + static_cast<int>(std::lround(across * 0.08 * scale)), c.y + static_cast<int>(std::lround(along * 0.08 * scale)));
      cv::line(img, c, tip, cv::Scalar(120, 120, 230), 1, cv::LINE_AA);
    }
  }
  for (double d : dist) text(img, fmt(d, 1) + " m", cv::Point(6, px(0, d).y + 4), 0.38);
  text(img, "green arrow: detected (>= 50 % of frames); red tick: not", cv::Point(10, H - 16), 0.42);
  if (!write_png(png_path, img)) return failure(2, "cannot write " + png_path);
  std::vector<std::string> files{csv_path, png_path, json_path};

  // A few range images with their contours (the paper's Fig. 6): facing the manhole at the recommended
  // distance, turned 45 and 90 degrees.
  if (std::isfinite(best_distance)) {
    auto det = detection::Detector::create(L.detector);
    for (double y : {0.0, 45.0, 90.0}) {
      if (!det) break;
      OcclusionPose p;
      p.distance_m = best_distance;
      p.yaw_deg = y;
      p.position_m = L.truth_m + best_distance * L.toward_robot;
      detection::DetectionResult r;
      sensor::Frame f;
      run_frame(L, s, det.value(), pose_of(p), frame_seed(s.seed, n + static_cast<std::size_t>(y), 0), 0, &r, &f);
      if (f.size() == 0) continue;
      const std::string path = out_dir + "/occlusion_range_yaw" + std::to_string(static_cast<int>(y)) + ".png";
      auto png = overlay::encode_overlay_png(f, r, L.detector);
      if (!png) return failure(2, path + ": " + png.message);
      if (!write_text(path, png.value())) return failure(2, "cannot write " + path);
      files.push_back(path);
      j["range_images"].push_back({{"file", path}, {"distance_m", best_distance}, {"yaw_deg", y}, {"detections", r.detections.size()}});
    }
  }
  if (!write_text(json_path, json_text(j))) return failure(2, "cannot write " + json_path);
  auto out = written(std::move(files), "occlusion: " + std::to_string(n) + " poses x " + std::to_string(s.frames) +
                                           " frames, recommended alignment distance " +
                                           (std::isfinite(best_distance)
                                                ? fmt(best_distance, 1) + " m (" + fmt(100.0 * best_fraction, 1) + " % detected)"
                                                : std::string("n/a")));
  if (poses_out) *poses_out = std::move(poses);
  return out;
}

}  // namespace manhole::apps
