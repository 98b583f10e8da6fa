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
  const double ppm = 100.0;  // pixels per metre
  const int width = static_cast<int>(std::ceil((hi.x() - lo.x()) * ppm));
  const int plot_h = static_cast<int>(std::ceil((hi.y() - lo.y()) * ppm));
  const int header = 34, legend = 30 + 18 * static_cast<int>(run.report.manholes.size());
  cv::Mat img(header + plot_h + legend, std::max(width, 940), CV_8UC3, cv::Scalar(255, 255, 255));
  auto px = [&](double x, double y) {
    return cv::Point(static_cast<int>(std::lround((x - lo.x()) * ppm)), header + static_cast<int>(std::lround((hi.y() - y) * ppm)));
  };
  // The map, seen from above: occupied dark, free light, unknown left white. Voxels within 0.3 m of a
  // floor or a ceiling are left out (they would cover everything), so walls and obstacles show.
  std::vector<double> plates;
  for (const auto& c : world.scenario().compartments) {
    plates.push_back(c.min_m.z());
    plates.push_back(c.max_m.z());
  }
  const auto grid = map.snapshot(Eigen::AlignedBox3d(lo, hi));
  for (int y = 0; y < grid.dims().y(); ++y)
    for (int x = 0; x < grid.dims().x(); ++x) {
      bool occ = false, fr = false;
      for (int z = 0; z < grid.dims().z() && !occ; ++z) {
        const double wz = (grid.first().z() + z + 0.5) * res;
        if (std::any_of(plates.begin(), plates.end(), [wz](double p) { return std::abs(wz - p) < 0.3; })) continue;
        const auto s = grid.state_at(grid.first() + Eigen::Vector3i(x, y, z));
        occ = s == planning::VoxelState::occupied;
        fr = fr || s == planning::VoxelState::free;
      }
      if (!occ && !fr) continue;
      const double wx = (grid.first().x() + x) * res, wy = (grid.first().y() + y) * res;
      cv::rectangle(img, px(wx, wy + res), px(wx + res, wy) - cv::Point(1, 1), occ ? cv::Scalar(110, 110, 110) : cv::Scalar(238, 238, 238),
                    cv::FILLED);
    }
  // The truth: compartment walls and ids (a compartment on top of another is labelled below it).
  std::map<std::pair<long, long>, int> stacked;
  for (const auto& c : world.scenario().compartments) {
    cv::rectangle(img, px(c.min_m.x(), c.max_m.y()), px(c.max_m.x(), c.min_m.y()), cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    const int k = stacked[{std::lround(c.min_m.x() * 100), std::lround(c.min_m.y() * 100)}]++;
    char label[64];
    std::snprintf(label, sizeof label, "%s (z %.1f-%.1f)", c.id.c_str(), c.min_m.z(), c.max_m.z());
    cv::putText(img, label, px(c.min_m.x(), c.max_m.y()) + cv::Point(6, 18 + 18 * k), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1,
                cv::LINE_AA);
  }
  for (const auto& o : world.openings()) {
    if (o.blind) continue;
    const Eigen::Vector3d w = 0.5 * o.width_m * o.width_axis, h = 0.5 * o.height_m * o.height_axis;
    if (std::abs(o.normal.z()) > 0.7) {  // a deck manhole: its outline
      std::vector<cv::Point> poly;
      for (const Eigen::Vector3d& q : std::vector<Eigen::Vector3d>{o.center_m + w + h, o.center_m - w + h, o.center_m - w - h, o.center_m + w - h})
        poly.push_back(px(q.x(), q.y()));
      cv::polylines(img, poly, true, cv::Scalar(0, 200, 255), 3, cv::LINE_AA);
    } else {  // in a wall: the gap in the plate
      const Eigen::Vector3d a = o.center_m + w, b = o.center_m - w;
      cv::line(img, px(a.x(), a.y()), px(b.x(), b.y()), cv::Scalar(0, 200, 255), 6, cv::LINE_AA);
    }
  }
  // The true path, coloured by phase.
  const auto& t = run.trajectory;
  for (std::size_t i = 1; i < t.size(); ++i) {
    auto it = phase_colours().find(t[i].phase);
    const cv::Scalar colour = it == phase_colours().end() ? cv::Scalar(0, 0, 0) : it->second;
    cv::line(img, px(t[i - 1].position_m.x(), t[i - 1].position_m.y()), px(t[i].position_m.x(), t[i].position_m.y()), colour, 2, cv::LINE_AA);
  }
  // Verification hovers in place: a ring where each began.
  for (std::size_t i = 0; i < t.size(); ++i)
    if (t[i].phase == "verify" && (i == 0 || t[i - 1].phase != "verify"))
      cv::circle(img, px(t[i].position_m.x(), t[i].position_m.y()), 9, phase_colours().at("verify"), 2, cv::LINE_AA);
  if (!t.empty()) {
    cv::circle(img, px(t.front().position_m.x(), t.front().position_m.y()), 6, cv::Scalar(0, 0, 0), 2, cv::LINE_AA);
    cv::putText(img, "start", px(t.front().position_m.x(), t.front().position_m.y()) + cv::Point(-20, 22), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  // The manholes as estimated, numbered; their status below the plot.
  int row = header + plot_h + 22;
  int k = 0;
  for (const auto& m : run.report.manholes) {
    ++k;
    const auto& c = m.manhole.opening.center_m;
    const cv::Scalar colour = status_colour(m.manhole.status);
    cv::circle(img, px(c.x(), c.y()), 7, colour, cv::FILLED, cv::LINE_AA);
    cv::putText(img, std::to_string(k), px(c.x(), c.y()) + cv::Point(9, -9), cv::FONT_HERSHEY_SIMPLEX, 0.6, colour, 2, cv::LINE_AA);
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
