// SPDX-License-Identifier: GPL-3.0-or-later
#include "mission_picture.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

namespace manhole::apps {

namespace {

// BGR.
const std::map<std::string, cv::Scalar>& phase_colours() {
  static const std::map<std::string, cv::Scalar> c = {{"explore", {200, 120, 0}},  {"align", {0, 140, 255}}, {"verify", {200, 0, 200}},
                                                      {"traverse", {0, 170, 0}},   {"land", {0, 0, 220}},
                                                      {"home", {120, 60, 0}}};
  return c;
}
cv::Scalar status_colour(mission::ManholeStatus s) {
  switch (s) {
    case mission::ManholeStatus::traversed: return {0, 150, 0};
    case mission::ManholeStatus::false_manhole: return {0, 0, 200};
    case mission::ManholeStatus::blocked: return {0, 0, 200};
    case mission::ManholeStatus::unreachable: return {0, 110, 200};
    case mission::ManholeStatus::unverified: return {200, 110, 0};
    case mission::ManholeStatus::off_catalogue: return {200, 0, 200};
    case mission::ManholeStatus::duplicate: return {128, 128, 128};
    case mission::ManholeStatus::candidate: return {120, 120, 120};
  }
  return {0, 0, 0};
}

}  // namespace

std::string write_mission_picture(const std::string& path, const sim::World& world, const closedloop::MissionOutput& run,
                                  const std::string& title) {
  const auto& map = run.mission.map();
  const double res = map.resolution_m();
  Eigen::AlignedBox3d env;
  for (const auto& c : world.scenario().compartments) env.extend(Eigen::AlignedBox3d(c.min_m, c.max_m));
  const Eigen::Vector3d lo = env.min() - Eigen::Vector3d::Constant(0.4), hi = env.max() + Eigen::Vector3d::Constant(0.4);
  // One panel per level (compartments sharing a floor height), side by side, so that a stack of side
  // tanks stays readable from above: each panel shows its level's compartments, the map's voxels and
  // the path between that floor and the level's highest ceiling, and the manholes in it (a deck
  // manhole on both levels it joins). A one-level tank is one panel, as before.
  std::vector<std::pair<double, double>> levels;  // [floor, top] per level, by floor
  for (const auto& c : world.scenario().compartments) {
    auto it = std::find_if(levels.begin(), levels.end(), [&](const auto& l) { return std::abs(l.first - c.min_m.z()) < 0.05; });
    if (it == levels.end()) levels.push_back({c.min_m.z(), c.max_m.z()});
    else it->second = std::max(it->second, c.max_m.z());
  }
  std::sort(levels.begin(), levels.end());
  const int panels = static_cast<int>(levels.size());
  const double span_x = hi.x() - lo.x(), gap_m = 0.6;
  const double ppm = std::min(100.0, 3200.0 / (panels * span_x + (panels - 1) * gap_m));  // pixels per metre, at most 3200 px wide
  const int panel_w = static_cast<int>(std::ceil(span_x * ppm)), gap = static_cast<int>(std::lround(gap_m * ppm));
  const int width = panels * panel_w + (panels - 1) * gap;
  const int plot_h = static_cast<int>(std::ceil((hi.y() - lo.y()) * ppm));
  const int header = panels > 1 ? 56 : 34, legend = 30 + 18 * static_cast<int>(run.report.manholes.size());
  cv::Mat img(header + plot_h + legend, std::max(width, 940), CV_8UC3, cv::Scalar(255, 255, 255));
  const double font = std::clamp(ppm / 100.0, 0.35, 1.0);
  auto in_level = [&](int l, double z) { return z >= levels[static_cast<std::size_t>(l)].first - 0.05 && z <= levels[static_cast<std::size_t>(l)].second + 0.05; };
  auto level_of = [&](double z) {
    for (int l = panels - 1; l >= 0; --l)
      if (z >= levels[static_cast<std::size_t>(l)].first - 1e-6) return l;
    return 0;
  };
  auto pxl = [&](int l, double x, double y) {
    return cv::Point(l * (panel_w + gap) + static_cast<int>(std::lround((x - lo.x()) * ppm)),
                     header + static_cast<int>(std::lround((hi.y() - y) * ppm)));
  };
  std::vector<double> plates;
  for (const auto& c : world.scenario().compartments) {
    plates.push_back(c.min_m.z());
    plates.push_back(c.max_m.z());
  }
  const auto grid = map.snapshot(Eigen::AlignedBox3d(lo, hi));
  for (int l = 0; l < panels; ++l) {
    if (panels > 1) {
      char label[64];
      std::snprintf(label, sizeof label, "level %d: z %.1f-%.1f m", l + 1, levels[static_cast<std::size_t>(l)].first,
                    levels[static_cast<std::size_t>(l)].second);
      cv::putText(img, label, cv::Point(l * (panel_w + gap) + 4, header - 8), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    }
    // The map, seen from above: occupied dark, free light, unknown left white. Voxels within 0.3 m of a
    // floor or a ceiling are left out (they would cover everything), so walls and obstacles show.
    for (int y = 0; y < grid.dims().y(); ++y)
      for (int x = 0; x < grid.dims().x(); ++x) {
        bool occ = false, fr = false;
        for (int z = 0; z < grid.dims().z() && !occ; ++z) {
          const double wz = (grid.first().z() + z + 0.5) * res;
          if (level_of(wz) != l) continue;
          if (std::any_of(plates.begin(), plates.end(), [wz](double p) { return std::abs(wz - p) < 0.3; })) continue;
          const auto st = grid.state_at(grid.first() + Eigen::Vector3i(x, y, z));
          occ = st == planning::VoxelState::occupied;
          fr = fr || st == planning::VoxelState::free;
        }
        if (!occ && !fr) continue;
        const double wx = (grid.first().x() + x) * res, wy = (grid.first().y() + y) * res;
        cv::rectangle(img, pxl(l, wx, wy + res), pxl(l, wx + res, wy) - cv::Point(1, 1),
                      occ ? cv::Scalar(110, 110, 110) : cv::Scalar(238, 238, 238), cv::FILLED);
      }
  }
  // The truth: compartment walls and ids (a compartment on top of another on one level is labelled below it).
  std::map<std::tuple<int, long, long>, int> stacked;
  for (const auto& c : world.scenario().compartments) {
    const int l = level_of(c.min_m.z() + 1e-3);
    cv::rectangle(img, pxl(l, c.min_m.x(), c.max_m.y()), pxl(l, c.max_m.x(), c.min_m.y()), cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    const int k = stacked[{l, std::lround(c.min_m.x() * 100), std::lround(c.min_m.y() * 100)}]++;
    char label[64];
    if (panels > 1) std::snprintf(label, sizeof label, "%s", c.id.c_str());
    else std::snprintf(label, sizeof label, "%s (z %.1f-%.1f)", c.id.c_str(), c.min_m.z(), c.max_m.z());
    cv::putText(img, label, pxl(l, c.min_m.x(), c.max_m.y()) + cv::Point(4, static_cast<int>(18 * font) + 18 * k), cv::FONT_HERSHEY_SIMPLEX,
                0.5 * font, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  for (const auto& o : world.openings()) {
    if (o.blind) continue;
    const Eigen::Vector3d w = 0.5 * o.width_m * o.width_axis, h = 0.5 * o.height_m * o.height_axis;
    for (int l = 0; l < panels; ++l) {
      if (!in_level(l, o.center_m.z())) continue;
      if (std::abs(o.normal.z()) > 0.7) {  // a deck manhole: its outline
        std::vector<cv::Point> poly;
        for (const Eigen::Vector3d& q : std::vector<Eigen::Vector3d>{o.center_m + w + h, o.center_m - w + h, o.center_m - w - h, o.center_m + w - h})
          poly.push_back(pxl(l, q.x(), q.y()));
        cv::polylines(img, poly, true, cv::Scalar(0, 200, 255), 3, cv::LINE_AA);
      } else {  // in a wall: the gap in the plate
        const Eigen::Vector3d a = o.center_m + w, b = o.center_m - w;
        cv::line(img, pxl(l, a.x(), a.y()), pxl(l, b.x(), b.y()), cv::Scalar(0, 200, 255), 6, cv::LINE_AA);
      }
    }
  }
  // The true path, coloured by phase, on the level it is on (a vertical pass between levels is a ring
  // on each).
  const auto& t = run.trajectory;
  for (std::size_t i = 1; i < t.size(); ++i) {
    auto it = phase_colours().find(t[i].phase);
    const cv::Scalar colour = it == phase_colours().end() ? cv::Scalar(0, 0, 0) : it->second;
    const int la = level_of(t[i - 1].position_m.z()), lb = level_of(t[i].position_m.z());
    if (la == lb) {
      cv::line(img, pxl(la, t[i - 1].position_m.x(), t[i - 1].position_m.y()), pxl(lb, t[i].position_m.x(), t[i].position_m.y()), colour, 2,
               cv::LINE_AA);
    } else {
      cv::circle(img, pxl(la, t[i].position_m.x(), t[i].position_m.y()), 5, colour, 2, cv::LINE_AA);
      cv::circle(img, pxl(lb, t[i].position_m.x(), t[i].position_m.y()), 5, colour, 2, cv::LINE_AA);
    }
  }
  // Verification hovers in place: a ring where each began.
  for (std::size_t i = 0; i < t.size(); ++i)
    if (t[i].phase == "verify" && (i == 0 || t[i - 1].phase != "verify"))
      cv::circle(img, pxl(level_of(t[i].position_m.z()), t[i].position_m.x(), t[i].position_m.y()), 9, phase_colours().at("verify"), 2,
                 cv::LINE_AA);
  if (!t.empty()) {
    const auto& p0 = t.front().position_m;
    const int l = level_of(p0.z());
    cv::circle(img, pxl(l, p0.x(), p0.y()), 6, cv::Scalar(0, 0, 0), 2, cv::LINE_AA);
    cv::putText(img, "start", pxl(l, p0.x(), p0.y()) + cv::Point(-20, 22), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  // The manholes as estimated, numbered (on each level they touch); their status below the plot.
  int row = header + plot_h + 22;
  int k = 0;
  for (const auto& m : run.report.manholes) {
    ++k;
    const auto& c = m.manhole.opening.center_m;
    const cv::Scalar colour = status_colour(m.manhole.status);
    for (int l = 0; l < panels; ++l) {
      if (!in_level(l, c.z())) continue;
      cv::circle(img, pxl(l, c.x(), c.y()), 7, colour, cv::FILLED, cv::LINE_AA);
      cv::putText(img, std::to_string(k), pxl(l, c.x(), c.y()) + cv::Point(9, -9), cv::FONT_HERSHEY_SIMPLEX, 0.6, colour, 2, cv::LINE_AA);
    }
    char line[200];
    std::snprintf(line, sizeof line, "%d: %s %s  error %.1f cm  clearance %.3f m%s", k, m.truth_id.empty() ? "(no truth)" : m.truth_id.c_str(),
                  std::string(mission::to_string(m.manhole.status)).c_str(), m.error_cm, m.manhole.clearance_m,
                  m.manhole.view_on_axis ? "" : "  viewed from the side");
    cv::putText(img, line, cv::Point(10, row), cv::FONT_HERSHEY_SIMPLEX, 0.5, colour, 1, cv::LINE_AA);
    row += 18;
  }
  // Title and the phase legend.
  cv::putText(img, title, cv::Point(10, 22), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  int x = 10;
  const int ly = header + plot_h + 4;
  for (const char* p : {"explore", "align", "verify", "traverse", "home", "land"}) {
    cv::line(img, cv::Point(x, ly), cv::Point(x + 24, ly), phase_colours().at(p), 3, cv::LINE_AA);
    cv::putText(img, p, cv::Point(x + 30, ly + 5), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    x += 110;
  }
  cv::line(img, cv::Point(x, ly), cv::Point(x + 24, ly), cv::Scalar(0, 200, 255), 5, cv::LINE_AA);
  cv::putText(img, "true manholes", cv::Point(x + 30, ly + 5), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  try {
    if (!cv::imwrite(path, img)) return "cannot write " + path;
  } catch (const cv::Exception& e) {
    return "cannot write " + path + ": " + e.what();
  }
  return {};
}

}  // namespace manhole::apps
