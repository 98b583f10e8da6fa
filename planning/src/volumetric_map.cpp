// SPDX-License-Identifier: GPL-3.0-or-later
// OctoMap lives only here.
#include <manhole/geometry/guarded.hpp>
#include <manhole/planning/volumetric_map.hpp>

#include "voxel_queries.hpp"

#include <Eigen/Eigenvalues>
#include <octomap/OcTree.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <tsl/robin_map.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <unordered_map>

namespace manhole::planning {

std::string_view to_string(VoxelState state) noexcept {
  switch (state) {
    case VoxelState::unknown: return "unknown";
    case VoxelState::free: return "free";
    case VoxelState::occupied: return "occupied";
  }
  return "unknown";
}

std::string_view to_string(Insertion insertion) noexcept {
  switch (insertion) {
    case Insertion::batched: return "batched";
    case Insertion::point_cloud: return "point_cloud";
    case Insertion::point_cloud_discrete: return "point_cloud_discrete";
  }
  return "unknown";
}

namespace {

std::string bad(const char* member, double value, const char* why) {
  std::ostringstream s;
  s << member << " = " << value << ": " << why;
  return s.str();
}

}  // namespace

std::string MapConfig::validate() const {
  if (!std::isfinite(resolution_m) || resolution_m < 0.05 || resolution_m > 1.0)
    return bad("resolution_m", resolution_m, "must be in [0.05, 1] m");
  if (!std::isfinite(max_range_m) || max_range_m <= 0.0) return bad("max_range_m", max_range_m, "must be finite and > 0");
  if (!std::isfinite(min_range_m) || min_range_m < 0.0 || min_range_m >= max_range_m)
    return bad("min_range_m", min_range_m, "must be finite, >= 0 and < max_range_m");
  if (!bounds_min_m.allFinite() || !bounds_max_m.allFinite()) return "bounds_min_m / bounds_max_m: must be finite";
  for (int a = 0; a < 3; ++a)
    if (!(bounds_max_m[a] - bounds_min_m[a] >= resolution_m))
      return "bounds_max_m - bounds_min_m: every side must be at least one voxel";
  // OctoMap's 16-bit keys reach ±32768 voxels from the origin.
  if ((bounds_min_m.array().abs() > 30000.0 * resolution_m).any() ||
      (bounds_max_m.array().abs() > 30000.0 * resolution_m).any())
    return "bounds_min_m / bounds_max_m: beyond OctoMap's key range (30000 voxels from the origin)";
  auto prob = [](double p) { return std::isfinite(p) && p > 0.0 && p < 1.0; };
  if (!prob(probability_hit) || probability_hit <= 0.5) return bad("probability_hit", probability_hit, "must be in (0.5, 1)");
  if (!prob(probability_miss) || probability_miss >= 0.5) return bad("probability_miss", probability_miss, "must be in (0, 0.5)");
  if (!prob(clamping_min)) return bad("clamping_min", clamping_min, "must be in (0, 1)");
  if (!prob(clamping_max) || clamping_max <= clamping_min) return bad("clamping_max", clamping_max, "must be in (clamping_min, 1)");
  if (!prob(occupied_threshold) || occupied_threshold <= clamping_min || occupied_threshold >= clamping_max)
    return bad("occupied_threshold", occupied_threshold, "must be in (clamping_min, clamping_max)");
  if (insertion != Insertion::batched && insertion != Insertion::point_cloud && insertion != Insertion::point_cloud_discrete)
    return "insertion: unknown value";
  if (!std::isfinite(surface_max_sigma_m) || surface_max_sigma_m <= 0.0 || surface_max_sigma_m > 0.1)
    return bad("surface_max_sigma_m", surface_max_sigma_m, "must be in (0, 0.1] m");
  if (!std::isfinite(surface_min_spread_m) || surface_min_spread_m <= 0.0 || surface_min_spread_m > 1.0)
    return bad("surface_min_spread_m", surface_min_spread_m, "must be in (0, 1] m");
  if (!std::isfinite(surface_margin_m) || surface_margin_m < 0.0 || surface_margin_m > 1.0)
    return bad("surface_margin_m", surface_margin_m, "must be in [0, 1] m");
  if (surface_min_returns < 3 || surface_min_returns > 1000000)
    return bad("surface_min_returns", surface_min_returns, "must be in [3, 1000000] (three points make a plane)");
  return {};
}

namespace {

// The 4 x 4 grid over a voxel's face seen along axis a (Moments::cover, passed, cover_pos/neg): its
// columns run along face_col_axis(a), its rows along face_row_axis(a), cells of res/4 from the cube's
// low corner; the cell's bit is 16 a + 4 row + column.
constexpr int face_col_axis(int a) noexcept { return a == 0 ? 1 : 0; }
constexpr int face_row_axis(int a) noexcept { return a == 2 ? 1 : 2; }
constexpr std::uint64_t face_bit(int a, int col, int row) noexcept { return std::uint64_t{1} << (16 * a + 4 * row + col); }

// The returns that fell in one voxel, relative to its centre (precision: a tank is thousands of voxels
// from the origin, a surface's σ a few millimetres), and the surface they give.
struct Moments {
  double count = 0.0;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();          // Σ d, d = hit − voxel centre
  Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();        // Σ d dᵀ
  Eigen::Vector3d towards = Eigen::Vector3d::Zero();      // Σ (origin − hit) / |origin − hit|
  Eigen::Vector3d low = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());   // min d per axis
  Eigen::Vector3d high = Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity()); // max d per axis
  // Where the returns fell across the voxel: per axis a, a 4 x 4 grid over the cube's face seen along a
  // (face_bit()); the grid along the normal's dominant axis must be full.
  std::uint64_t cover = 0;
  // The same grids, the cells where a ray crossed the returns' mean plane (along that axis) inside this
  // voxel on its way to a return farther on: seen empty there at the surface's depth, as a return would
  // have shown it (a plate's edge halfway across the voxel: the rays past the edge). Batched insertion
  // only (integrate_points' trace), and only while the voxel has no surface.
  std::uint64_t passed = 0;
  // The same grids split by the side the ray came from along that axis (origin − hit: + or −): the
  // returns seen from the + side and from the − side. A thin plate seen whole from both is a slab.
  std::uint64_t cover_pos = 0, cover_neg = 0;
  std::uint64_t key = 0;                                  // the voxel (pack())
  std::uint32_t stamp = 0;                                // the integrate() call that last touched it
  bool planar = false;
  // Planar only with the `passed` cells: its surface ends inside the voxel (a plate's edge), or its
  // returns are the noise tail in front of a surface that rays cross. The carving rule treats it as a
  // voxel without a surface (a ray through its returns' box frees it), and a surface it can borrow
  // (below) comes first.
  bool by_passes = false;
  // Its returns lie on one plane (σ along it ≤ surface_max_sigma_m) but spread too narrowly across it
  // for a normal of their own: a surface's last centimetres inside the voxel (Impl::lend_plane_across).
  bool narrow = false;
  // Planar by its own returns when this integrate() call first touched it (add() resets `planar` until
  // the refit): such a voxel's returns cover its face and need no passes.
  bool was_own_planar = false;
  // The normal's dominant axis of the last fit when its only failure was the cover of that axis's grid
  // (−1 otherwise): the grid the passes fill.
  std::int8_t missing_axis = -1;
  // Not planar itself, but the noise tail of a surface voxel it lies in front of: `surface` is that
  // voxel's normal with the plane in front of this voxel's own returns (borrow_surface()). Used by the
  // queries only; the carving rule sees a voxel without a surface.
  bool borrowed = false;
  VoxelSurface surface;
};

// The majority of the rays must meet the plane at least this steeply, |n · Σu| / count ≥ 0.1 (84° from
// the normal): grazing returns, or a plate seen from both sides about equally, give no side.
constexpr double kMinOrientation = 0.1;
// The returns spread across the plane at least this many times their σ along the normal.
constexpr double kMinSpreadRatio = 2.0;

std::uint64_t pack(const Eigen::Vector3i& i) noexcept {
  // Map indices lie within ±30000 (validate()), so 21 bits per axis hold them.
  constexpr std::int64_t off = 1 << 20;
  return (static_cast<std::uint64_t>(i.x() + off) & 0x1FFFFF) | ((static_cast<std::uint64_t>(i.y() + off) & 0x1FFFFF) << 21) |
         ((static_cast<std::uint64_t>(i.z() + off) & 0x1FFFFF) << 42);
}

Eigen::Vector3i unpack(std::uint64_t k) noexcept {
  constexpr std::int64_t off = 1 << 20;
  return {static_cast<int>(static_cast<std::int64_t>(k & 0x1FFFFF) - off),
          static_cast<int>(static_cast<std::int64_t>((k >> 21) & 0x1FFFFF) - off),
          static_cast<int>(static_cast<std::int64_t>((k >> 42) & 0x1FFFFF) - off)};
}

struct MixHash {
  std::size_t operator()(std::uint64_t x) const noexcept {  // SplitMix64's finaliser: the index bits spread
    x ^= x >> 30;
    x *= 0xBF58476D1CE4E5B9ULL;
    x ^= x >> 27;
    x *= 0x94D049BB133111EBULL;
    x ^= x >> 31;
    return static_cast<std::size_t>(x);
  }
};

// A surface with passed cells ends inside the voxel (a stiffener's end halfway across it): the face
// grid's end columns and rows (along `axis`) whose every cell a ray crossed at the surface's depth and
// no return fell in were seen empty there, as the part in front of a covered face is. There the
// occupied part is clipped across at its returns' extent plus the margin, as the plane is placed δ in
// front of the frontmost return: the edge lies between the last return and the rays past it, and
// range noise and mixed pixels put returns a few centimetres past a real edge, not short of it. The
// cells neither covered nor passed never occur here (the grid is full), and an interior passed cell (a
// hole) stays occupied.
void clip_across(Moments& m, int axis, const Eigen::Vector3d& centre, const MapConfig& c) noexcept {
  const unsigned cover = static_cast<unsigned>((m.cover >> (16 * axis)) & 0xFFFFu);
  const unsigned clear = static_cast<unsigned>((m.passed >> (16 * axis)) & 0xFFFFu) & ~cover;
  auto col_clear = [clear](int col) { return ((clear >> col) & 0x1111u) == 0x1111u; };
  auto row_clear = [clear](int row) { return ((clear >> (4 * row)) & 0xFu) == 0xFu; };
  int c0 = 0, c1 = 3, r0 = 0, r1 = 3;
  while (c0 <= c1 && col_clear(c0)) ++c0;
  while (c1 >= c0 && col_clear(c1)) --c1;
  while (r0 <= r1 && row_clear(r0)) ++r0;
  while (r1 >= r0 && row_clear(r1)) --r1;
  if (c0 > c1 || r0 > r1) return;  // no cell covered: keep the cube (cannot happen with returns)
  const double delta = c.surface_margin_m;
  auto clip = [&](int a, int first, int last) {
    if (first > 0) m.surface.part_min_m[a] = centre[a] + m.low[a] - delta;
    if (last < 3) m.surface.part_max_m[a] = centre[a] + m.high[a] + delta;
  };
  clip(face_col_axis(axis), c0, c1);
  clip(face_row_axis(axis), r0, r1);
}

// The returns' covariance about their mean (relative to the voxel's centre); false when not finite.
bool covariance(const Moments& m, Eigen::Vector3d& mean, Eigen::Matrix3d& cov) noexcept {
  mean = m.sum / m.count;
  cov = m.outer / m.count - mean * mean.transpose();
  cov = 0.5 * (cov + cov.transpose()).eval();
  return mean.allFinite() && cov.allFinite();
}

// The axis along which n has its largest component.
int dominant_axis(const Eigen::Vector3d& n) noexcept {
  int axis = 0;
  for (int a = 1; a < 3; ++a)
    if (std::abs(n[a]) > std::abs(n[axis])) axis = a;
  return axis;
}

// The surface of the returns for the unit normal n (either sign), their σ along it and the normal's
// angular uncertainty `tilt` [rad]: a slab, or the half space behind the plane, or nothing (the side, or
// the face's cover, fails; `missing_axis` then says whether passes may fill the cover).
void place_surface(Moments& m, const Eigen::Vector3d& centre, const MapConfig& c, Eigen::Vector3d n, double sigma, double tilt) noexcept {
  m.planar = false;
  m.by_passes = false;
  m.missing_axis = -1;
  const Eigen::Vector3d mean = m.sum / m.count;
  const double reach = std::sqrt(3.0) * c.resolution_m;
  const int axis = dominant_axis(n);
  // A thin plate seen from both sides (a deck from the compartment below and the one above): where the
  // returns seen from each side cover the whole face, the space in front of either face is seen, and
  // the occupied part is the slab between them, each plane placed as a one-sided surface's below.
  if (((m.cover_pos >> (16 * axis)) & 0xFFFFu) == 0xFFFFu && ((m.cover_neg >> (16 * axis)) & 0xFFFFu) == 0xFFFFu) {
    if (n[axis] < 0.0) n = -n;
    double front = 0.0, rear = 0.0;  // max over the box's corners of ±n · (corner − mean), per axis
    for (int a = 0; a < 3; ++a) {
      front += std::max(n[a] * (m.low[a] - mean[a]), n[a] * (m.high[a] - mean[a]));
      rear += std::max(-n[a] * (m.low[a] - mean[a]), -n[a] * (m.high[a] - mean[a]));
    }
    const double h = n.dot(centre + mean), spread_along = 2.0 * sigma + 2.0 * tilt * reach;
    const double offset = h + std::max(spread_along, front) + c.surface_margin_m;
    const double back = h - std::max(spread_along, rear) - c.surface_margin_m;
    if (!std::isfinite(offset) || !std::isfinite(back)) return;
    m.surface = {n, offset, back};
    m.planar = true;
    return;
  }
  const double side = n.dot(m.towards);
  if (!(std::abs(side) / m.count >= kMinOrientation)) return;
  if (side < 0.0) n = -n;
  // The returns reach every sixteenth of the voxel's face seen along the normal, or a ray crossed the
  // plane there on its way farther (`passed`): an object inside the voxel in front of the surface, which
  // no ray hit, shadows part of the surface behind it from every view that passed it (a box standing
  // 15 cm off a wall, in the wall's voxel, left a hole in the wall's returns there; the property test
  // found it).
  if ((((m.cover | m.passed) >> (16 * axis)) & 0xFFFFu) != 0xFFFFu) {
    m.missing_axis = static_cast<std::int8_t>(axis);
    return;
  }
  const bool by_passes = ((m.cover >> (16 * axis)) & 0xFFFFu) != 0xFFFFu;
  // The plane lies δ in front of the farther of
  //  - the returns' mean plane moved out by twice their σ (a rough or slightly curved surface reaches
  //    that far in front of it) and twice the normal's angular uncertainty (≈ σ / (spread · √count) rad)
  //    over the voxel's diagonal, the farthest a point of the cube lies from the mean: with few or
  //    narrowly spread returns the plane falls back towards the whole cube;
  //  - the frontmost corner of the returns' bounding box along the normal: every return lies behind the
  //    plane, whatever the mixture (a second surface a few centimetres in front of the main one, with a
  //    small share of the returns, moves the mean and σ little). Tight for the axis-aligned plates of a
  //    tank, loose (towards the whole cube) for an oblique one.
  double front = 0.0;  // max over the box's corners of n · (corner − mean), taken per axis
  for (int a = 0; a < 3; ++a) front += std::max(n[a] * (m.low[a] - mean[a]), n[a] * (m.high[a] - mean[a]));
  const double offset = n.dot(centre + mean) + std::max(2.0 * sigma + 2.0 * tilt * reach, front) + c.surface_margin_m;
  if (!std::isfinite(offset)) return;
  m.surface = {n, offset, -std::numeric_limits<double>::infinity()};
  if (by_passes) clip_across(m, axis, centre, c);
  m.planar = true;
  m.by_passes = by_passes;
}

// The surface of a voxel's moments (docs/planning.md "Surface voxels"), decided once when they change.
void fit_surface(Moments& m, const Eigen::Vector3d& centre, const MapConfig& c) noexcept {
  m.planar = false;
  m.by_passes = false;
  m.missing_axis = -1;
  m.narrow = false;
  if (m.count < c.surface_min_returns) return;
  Eigen::Vector3d mean;
  Eigen::Matrix3d cov;
  if (!covariance(m, mean, cov)) return;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(cov);
  if (eig.info() != Eigen::Success) return;
  const Eigen::Vector3d lambda = eig.eigenvalues();  // ascending
  const double sigma = std::sqrt(std::max(lambda[0], 0.0));
  const double spread = std::sqrt(std::max(lambda[1], 0.0));
  if (!(sigma <= c.surface_max_sigma_m)) return;
  // Twice σ across as along the normal at least: else an in-plane direction may pass for the normal.
  // A strip too narrow for that may still be a surface's last centimetres (Impl::lend_plane_across).
  if (!(spread >= c.surface_min_spread_m) || !(spread >= kMinSpreadRatio * sigma)) {
    m.narrow = true;
    return;
  }
  Eigen::Vector3d n = eig.eigenvectors().col(0);
  const double nn = n.norm();
  if (!(nn > 0.5)) return;
  n /= nn;
  place_surface(m, centre, c, n, sigma, sigma / (spread * std::sqrt(m.count)));
}

}  // namespace

struct VolumetricMap::Impl {
  MapConfig config;
  octomap::OcTree tree;
  Eigen::Vector3i lo, hi;  // inclusive voxel index range of the bounds
  std::vector<std::uint8_t> marks;  // integrate_points' per-frame scratch (kept to avoid reallocating)
  static constexpr int key_offset = 32768;  // OctoMap's tree_max_val for 16 levels
  // Surface voxels: the return moments of every voxel a return fell in (written only by integrate*,
  // read by the const queries; a const query writes nothing, so concurrent queries are safe).
  // The map holds an index into `moments` (robin-hood hashing moves its values on insertion: 4 bytes,
  // not the 220 of Moments); `touched` is integrate_points' scratch, the moments changed this call.
  tsl::robin_map<std::uint64_t, std::uint32_t, MixHash> moment_index;
  std::vector<Moments> moments;
  std::vector<std::uint32_t> touched;
  std::uint32_t stamp = 0;

  explicit Impl(const MapConfig& c) : config(c), tree(c.resolution_m) {
    tree.setProbHit(c.probability_hit);
    tree.setProbMiss(c.probability_miss);
    tree.setClampingThresMin(c.clamping_min);
    tree.setClampingThresMax(c.clamping_max);
    tree.setOccupancyThres(c.occupied_threshold);
    lo = voxel_index(c.bounds_min_m, c.resolution_m);
    // The upper face belongs to the voxel below it.
    hi = (c.bounds_max_m / c.resolution_m).array().ceil().cast<int>() - 1;
    octomap::point3d bmin(static_cast<float>(c.bounds_min_m.x()), static_cast<float>(c.bounds_min_m.y()),
                          static_cast<float>(c.bounds_min_m.z()));
    octomap::point3d bmax(static_cast<float>(c.bounds_max_m.x()), static_cast<float>(c.bounds_max_m.y()),
                          static_cast<float>(c.bounds_max_m.z()));
    tree.setBBXMin(bmin);
    tree.setBBXMax(bmax);
  }

  [[nodiscard]] bool in_bounds(const Eigen::Vector3i& i) const noexcept {
    return (i.array() >= lo.array()).all() && (i.array() <= hi.array()).all();
  }
  static octomap::OcTreeKey key(const Eigen::Vector3i& i) noexcept {
    return octomap::OcTreeKey(static_cast<octomap::key_type>(i.x() + key_offset),
                              static_cast<octomap::key_type>(i.y() + key_offset),
                              static_cast<octomap::key_type>(i.z() + key_offset));
  }
  static Eigen::Vector3i index(const octomap::OcTreeKey& k) noexcept {
    return {static_cast<int>(k[0]) - key_offset, static_cast<int>(k[1]) - key_offset, static_cast<int>(k[2]) - key_offset};
  }
  [[nodiscard]] VoxelState lookup(const Eigen::Vector3i& i) const noexcept {
    if (!in_bounds(i)) return VoxelState::unknown;
    const octomap::OcTreeNode* n = tree.search(key(i));
    if (n == nullptr) return VoxelState::unknown;
    return tree.isNodeOccupied(n) ? VoxelState::occupied : VoxelState::free;
  }
  auto lookup_fn() const noexcept {
    return [this](const Eigen::Vector3i& i) { return lookup(i); };
  }
  // The surface of voxel i, if its returns make one (asked only for occupied voxels).
  [[nodiscard]] const VoxelSurface* surface_of(const Eigen::Vector3i& i) const noexcept {
    if (!config.surface_voxels) return nullptr;
    const auto it = moment_index.find(pack(i));
    if (it == moment_index.end()) return nullptr;
    const Moments& mo = moments[it->second];
    return mo.planar || mo.borrowed ? &mo.surface : nullptr;
  }
  auto surface_fn() const noexcept {
    return [this](const Eigen::Vector3i& i) { return surface_of(i); };
  }

  // Accumulates the returns of one call into the voxels' moments; the last voxel is cached (a frame's
  // returns come in scan order, neighbours mostly in one voxel).
  struct Accumulator {
    Impl& m;
    const Eigen::Vector3d origin;
    std::uint64_t last_key = ~std::uint64_t{0};
    Moments* last = nullptr;
    Eigen::Vector3d last_centre = Eigen::Vector3d::Zero();
    double inv_res = 1.0 / m.config.resolution_m;
    void add(const Eigen::Vector3i& i, const Eigen::Vector3d& hit) {
      const std::uint64_t k = pack(i);
      if (k != last_key || last == nullptr) {
        const auto [it, inserted] = m.moment_index.try_emplace(k, static_cast<std::uint32_t>(m.moments.size()));
        if (inserted) {
          try {
            m.moments.emplace_back();
          } catch (...) {
            m.moment_index.erase(it);
            throw;
          }
        }
        const std::uint32_t j = it->second;
        last = &m.moments[j];
        last->key = k;
        last_key = k;
        last_centre = voxel_center(i, m.config.resolution_m);
        if (last->stamp != m.stamp) {
          last->stamp = m.stamp;
          last->was_own_planar = last->planar && !last->by_passes;
          last->planar = false;  // a whole cube until refit_touched(): also if this call fails midway
          last->borrowed = false;
          m.touched.push_back(j);
        }
      }
      const Eigen::Vector3d d = hit - last_centre;
      const Eigen::Vector3d u = origin - hit;
      const double un = u.norm();
      last->count += 1.0;
      last->sum += d;
      last->outer.noalias() += d * d.transpose();
      last->low = last->low.cwiseMin(d);
      last->high = last->high.cwiseMax(d);
      // The cell of each coordinate: d ∈ [−res/2, res/2) → 0..3.
      int cell[3];
      for (int a = 0; a < 3; ++a)  // a truncating cast: a coordinate a rounding below the voxel gives 0 too
        cell[a] = std::min(static_cast<int>(std::max((d[a] * inv_res + 0.5) * 4.0, 0.0)), 3);
      std::uint64_t bits[3];
      for (int a = 0; a < 3; ++a) bits[a] = face_bit(a, cell[face_col_axis(a)], cell[face_row_axis(a)]);
      last->cover |= bits[0] | bits[1] | bits[2];
      for (int a = 0; a < 3; ++a) (u[a] > 0.0 ? last->cover_pos : last->cover_neg) |= bits[a];
      if (un > 0.0) last->towards += u / un;
    }
  };
  Accumulator accumulator(const Eigen::Vector3d& origin) {
    next_stamp();
    touched.clear();
    return Accumulator{*this, origin};
  }
  void next_stamp() noexcept {
    ++stamp;
    if (stamp == 0) {  // wrapped (after 4e9 calls): no moments may look touched
      for (auto& mo : moments) mo.stamp = 0;
      stamp = 1;
    }
  }
  // f(k, a, sgn, moments of k) for each face neighbour k = i + sgn e_a that has moments.
  template <class F>
  void for_each_face_neighbour(const Eigen::Vector3i& i, const F& f) {
    for (int a = 0; a < 3; ++a)
      for (const int sgn : {-1, 1}) {
        Eigen::Vector3i k = i;
        k[a] += sgn;
        const auto it = moment_index.find(pack(k));
        if (it != moment_index.end()) f(k, a, sgn, moments[it->second]);
      }
  }
  // Refits the touched voxels' surfaces, then lends surfaces to the voxels in front of them (the touched
  // voxels and their face neighbours); the number refitted.
  std::size_t refit_touched() noexcept {
    const double res = config.resolution_m;
    for (const std::uint32_t j : touched) fit_surface(moments[j], voxel_center(unpack(moments[j].key), res), config);
    // The narrow strips among them and beside them (a neighbour may have just become their lender).
    for (const std::uint32_t j : touched) {
      const Eigen::Vector3i i = unpack(moments[j].key);
      lend_plane_across(moments[j], i);
      for_each_face_neighbour(i, [&](const Eigen::Vector3i& k, int, int, Moments& nb) {
        if (nb.stamp == stamp || !nb.narrow) return;
        fit_surface(nb, voxel_center(k, res), config);
        lend_plane_across(nb, k);
      });
    }
    for (const std::uint32_t j : touched) {
      const Eigen::Vector3i i = unpack(moments[j].key);
      borrow_surface(moments[j], i, /*fitted=*/true);
      for_each_face_neighbour(i, [&](const Eigen::Vector3i& k, int, int, Moments& nb) {
        if (nb.stamp != stamp) borrow_surface(nb, k);
      });
    }
    return touched.size();
  }
  // A surface's last centimetres inside a voxel (a pipe's end 2.5 cm into it, a deck's last 2 cm beside a
  // hole's rim: generated tanks 47 and 58): its returns lie on one plane but spread too narrowly across
  // it for a normal of their own (Moments::narrow), and the voxel was a whole cube 0.2 m proud of the
  // surface that gathered no passes. Where a planar face neighbour lies beside it in the same surface
  // (across an axis in the neighbour's plane, not along its normal) and the strip lies on that plane
  // (its σ along the neighbour's normal ≤ surface_max_sigma_m, its mean within 2 surface_max_sigma_m of
  // the neighbour's mean plane), the strip takes that normal and is fitted as any voxel is
  // (place_surface): seen from its side, its face covered by returns or by the rays past the surface's
  // end (passes, gathered until the face is full), the plane in front of all its returns, clipped across
  // to them. Until the face is full it stays a whole cube.
  void lend_plane_across(Moments& mo, const Eigen::Vector3i& i) noexcept {
    if (!config.surface_voxels || !mo.narrow || mo.planar || !(mo.count > 0.0)) return;
    const double res = config.resolution_m;
    Eigen::Vector3d mean;
    Eigen::Matrix3d cov;
    if (!covariance(mo, mean, cov)) return;
    const Eigen::Vector3d centre = voxel_center(i, res);
    bool done = false;
    for_each_face_neighbour(i, [&](const Eigen::Vector3i& k, int a, int, const Moments& lender) {
      if (done || !lender.planar || lookup(k) != VoxelState::occupied) return;
      const Eigen::Vector3d n = lender.surface.normal;
      if (dominant_axis(n) == a) return;  // in front of or behind it: borrow_surface's case
      const double sigma = std::sqrt(std::max(n.dot(cov * n), 0.0));
      if (!(sigma <= config.surface_max_sigma_m)) return;
      const double h = n.dot(centre + mean), h_lender = n.dot(voxel_center(k, res) + lender.sum / lender.count);
      if (!(std::abs(h - h_lender) <= 2.0 * config.surface_max_sigma_m)) return;
      // The normal is the lender's, as certain as its own fit: no tilt of the strip's.
      place_surface(mo, centre, config, n, sigma, 0.0);
      done = mo.planar || mo.missing_axis >= 0;
    });
  }
  // Range noise spreads a surface's returns a few centimetres in front of it: where the surface lies just
  // past a voxel face, the voxel in front holds a thin, patchy layer of them, too few for a surface of
  // its own, and was a whole cube 0.2 m proud of the surface (generated tanks 62 and 126). Such a voxel
  // takes the normal of the surface voxel behind it (across the face along that normal's dominant axis)
  // when its own returns are seen from the same side, and is occupied behind the plane δ in front of the
  // farthest-forward corner of its returns' box (at least the lender's plane). As for the lender, the
  // part in front is where the rays to the lender's returns, which cover its face, came through.
  // `fitted`: fit_surface() has just run on it (refit_touched), with the same passed cells.
  void borrow_surface(Moments& mo, const Eigen::Vector3i& i, bool fitted = false) noexcept {
    mo.borrowed = false;
    if (!config.surface_voxels || (mo.planar && !mo.by_passes) || !(mo.count > 0.0)) return;
    const double res = config.resolution_m;
    const Eigen::Vector3d centre = voxel_center(i, res);
    // Its own surface with the passed cells, if it has one (again, if a borrowed one replaced it).
    if (!fitted && !mo.planar && mo.passed != 0) {
      fit_surface(mo, centre, config);
      lend_plane_across(mo, i);
    }
    // The share of the cube's depth along n that is occupied (behind the plane n · x = offset, in front of the back one).
    // (Along n only: a surface of few returns clipped across to them would win by volume with its plane
    // far forward, where the lent one keeps the space in front free.)
    auto occupied_share = [&](const VoxelSurface& s) {
      const double half = 0.5 * res * s.normal.cwiseAbs().sum(), h = s.normal.dot(centre);
      return (std::min(s.offset_m, h + half) - std::max(s.back_offset_m, h - half)) / (2.0 * half);
    };
    // First the planar lenders; then a lender without a surface of its own (none, or a borrowed one)
    // whose returns seen from this voxel's side cover its face towards it (a flat bar on a wall: its
    // front face, underside, top and the wall behind in one voxel, generated tank 71): the rays reached
    // every cell of that face through this voxel, as they reach a planar lender's, so it lends the
    // face's axis, with the face as its plane. A chain of such lenders needs a covered face at each.
    for (int pass = 0; pass < 2; ++pass)
    for (int a = 0; a < 3; ++a)
      for (const int sgn : {-1, 1}) {
        Eigen::Vector3i k = i;
        k[a] += sgn;
        const auto it = moment_index.find(pack(k));
        if (it == moment_index.end()) continue;
        const Moments& lender = moments[it->second];
        if (lookup(k) != VoxelState::occupied) continue;
        VoxelSurface face_of_cube;
        if (pass == 1) {
          // The side the rays came from along a: u = origin − hit, negative for an origin on this voxel's
          // side when the lender lies at +a (cover_neg), positive when at −a (cover_pos).
          const std::uint64_t seen = sgn > 0 ? lender.cover_neg : lender.cover_pos;
          if (lender.planar || ((seen >> (16 * a)) & 0xFFFFu) != 0xFFFFu) continue;
          face_of_cube.normal = Eigen::Vector3d::Zero();
          face_of_cube.normal[a] = -static_cast<double>(sgn);
          face_of_cube.offset_m = face_of_cube.normal.dot(centre) - 0.5 * res;  // the shared face
        } else if (!lender.planar) {
          continue;
        }
        const VoxelSurface& ls = pass == 0 ? lender.surface : face_of_cube;
        // A slab lends either face: its back with the normal reversed.
        for (int face = 0; face < 2; ++face) {
          if (face == 1 && !std::isfinite(ls.back_offset_m)) break;
          const Eigen::Vector3d n = face == 0 ? ls.normal : Eigen::Vector3d(-ls.normal);
          const double lender_offset = face == 0 ? ls.offset_m : -ls.back_offset_m;
          // This voxel lies in front of the lender: across the face the normal points through.
          if (dominant_axis(n) != a || !(n[a] * static_cast<double>(-sgn) > 0.0)) continue;
          if (!(n.dot(mo.towards) / mo.count >= kMinOrientation)) continue;  // seen from the lender's side
          double front = 0.0;
          for (int b = 0; b < 3; ++b) front += std::max(n[b] * mo.low[b], n[b] * mo.high[b]);
          const double offset = std::max(lender_offset, n.dot(centre) + front + config.surface_margin_m);
          if (!std::isfinite(offset)) continue;
          const VoxelSurface lent{n, offset, -std::numeric_limits<double>::infinity()};
          // Where its own returns make a surface with the passes too (a plate's edge beside a wall), the
          // one that leaves less of the cube occupied: a stiffener's underside under the wall it stands
          // on took the wall's normal, and its returns 15 cm out from the wall put the plane at the
          // cube's far face (generated tank 49).
          if (mo.planar && !(occupied_share(lent) < occupied_share(mo.surface))) continue;
          mo.surface = lent;
          mo.borrowed = true;
          mo.planar = false;
          mo.by_passes = false;
          return;
        }
      }
  }
};

VolumetricMap::VolumetricMap() : impl_(std::make_unique<Impl>(MapConfig{})) {}
VolumetricMap::VolumetricMap(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
VolumetricMap::~VolumetricMap() = default;
VolumetricMap::VolumetricMap(VolumetricMap&&) noexcept = default;
VolumetricMap& VolumetricMap::operator=(VolumetricMap&&) noexcept = default;

Result<VolumetricMap> VolumetricMap::create(MapConfig config) {
  return geometry::guarded<VolumetricMap>(Status::internal_error, "map: create", [&]() -> Result<VolumetricMap> {
  if (auto why = config.validate(); !why.empty()) return Result<VolumetricMap>::failure(Status::invalid_config, "map: " + why);
  return Result<VolumetricMap>::success(VolumetricMap(std::make_unique<Impl>(config)));
});
}

const MapConfig& VolumetricMap::config() const noexcept { return impl_->config; }
double VolumetricMap::resolution_m() const noexcept { return impl_->config.resolution_m; }
Eigen::AlignedBox3d VolumetricMap::bounds() const noexcept {
  return {impl_->config.bounds_min_m, impl_->config.bounds_max_m};
}
void VolumetricMap::clear() {
  impl_->tree.clear();
  impl_->moments.clear();
  impl_->moment_index.clear();
}

namespace {

// Liang-Barsky: clips o→e to the box; false when the segment misses it. t0/t1 are the kept parameters.
bool clip_to_box(const Eigen::Vector3d& o, const Eigen::Vector3d& e, const Eigen::Vector3d& bmin,
                 const Eigen::Vector3d& bmax, double& t0, double& t1) {
  t0 = 0.0;
  t1 = 1.0;
  const Eigen::Vector3d d = e - o;
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0.0) {
      if (o[a] < bmin[a] || o[a] > bmax[a]) return false;
      continue;
    }
    double ta = (bmin[a] - o[a]) / d[a];
    double tb = (bmax[a] - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  return true;
}

}  // namespace

Result<IntegrationStats> VolumetricMap::integrate_points(const Eigen::Vector3d& origin, std::span<const Eigen::Vector3d> points) {
  return geometry::guarded<IntegrationStats>(Status::internal_error, "map: integrate", [&]() -> Result<IntegrationStats> {
  using R = Result<IntegrationStats>;
  if (!origin.allFinite()) return R::failure(Status::invalid_argument, "map: the ray origin is not finite");
  Impl& m = *impl_;
  const MapConfig& c = m.config;
  IntegrationStats stats;
  // Slightly inside the bounds so that a clipped end lands in a boundary voxel, not past it.
  const Eigen::Vector3d eps = Eigen::Vector3d::Constant(1e-6 * c.resolution_m);
  const Eigen::Vector3d bmin = c.bounds_min_m + eps, bmax = c.bounds_max_m - eps;

  // The returns' moments (surface voxels): every return integrated as occupied, in every mode.
  std::optional<Impl::Accumulator> acc;
  if (c.surface_voxels) acc.emplace(m.accumulator(origin));

  if (c.insertion != Insertion::batched) {
    octomap::Pointcloud cloud;
    cloud.reserve(points.size());
    for (const auto& p : points) {
      if (!p.allFinite()) continue;
      ++stats.returns;
      const double d = (p - origin).norm();
      if (d < c.min_range_m) {
        ++stats.too_close;
        continue;
      }
      const Eigen::Vector3i i = voxel_index(p, c.resolution_m);
      if (d > c.max_range_m || !m.in_bounds(i)) ++stats.beyond_range;
      else if (acc) acc->add(i, p);
      cloud.push_back(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
    }
    m.tree.useBBXLimit(true);
    const octomap::point3d o(static_cast<float>(origin.x()), static_cast<float>(origin.y()), static_cast<float>(origin.z()));
    m.tree.insertPointCloud(cloud, o, c.max_range_m, /*lazy_eval=*/false, c.insertion == Insertion::point_cloud_discrete);
    m.tree.useBBXLimit(false);
    stats.end_voxels = cloud.size();
    if (acc) stats.surface_updates = m.refit_touched();
    return R::success(stats);
  }

  // batched: a byte per voxel of the frame's reach (origin ± max range, inside the bounds) marks what
  // this frame does to it (1 free, 2 occupied), so end voxels and ray voxels are de-duplicated without
  // sorting or hashing, and occupied wins over free within the frame (as OctoMap's computeUpdate): a
  // grazing ray must not clear the wall voxel another ray ended in.
  const double res = c.resolution_m;
  const int reach = static_cast<int>(std::ceil(c.max_range_m / res)) + 2;
  const Eigen::Vector3i o_idx = voxel_index(origin, res);
  const Eigen::Vector3i glo = (o_idx - Eigen::Vector3i::Constant(reach)).cwiseMax(m.lo);
  const Eigen::Vector3i ghi = (o_idx + Eigen::Vector3i::Constant(reach)).cwiseMin(m.hi);
  if ((glo.array() > ghi.array()).any()) {
    for (const auto& p : points)
      if (p.allFinite()) ++stats.returns, ++stats.beyond_range;
    return R::success(stats);
  }
  const Eigen::Vector3i gdim = ghi - glo + Eigen::Vector3i::Ones();
  m.marks.assign(static_cast<std::size_t>(gdim.x()) * static_cast<std::size_t>(gdim.y()) * static_cast<std::size_t>(gdim.z()), 0);
  auto slot = [&](const Eigen::Vector3i& i) -> std::uint8_t* {
    const Eigen::Vector3i l = i - glo;
    if ((l.array() < 0).any() || (l.array() >= gdim.array()).any()) return nullptr;
    return &m.marks[static_cast<std::size_t>(l.x()) +
                    static_cast<std::size_t>(gdim.x()) * (static_cast<std::size_t>(l.y()) + static_cast<std::size_t>(gdim.y()) * static_cast<std::size_t>(l.z()))];
  };
  // Each end voxel keeps the first return (or clipped end) that fell in it, and its one ray is traced to
  // that point, not to the voxel's centre: a ray to the centre of the voxel a grazing return fell in
  // (the last centimetres of a stiffener's side face, in the plate's voxel layer) can cross plate
  // voxels the stiffener hides from this view, and over many frames they become free (holes in a
  // plate; docs/planning.md). A ray to a real return crosses only space it saw.
  struct End {
    Eigen::Vector3i voxel;
    Eigen::Vector3d point;
  };
  std::vector<End> occupied, free_ends;
  std::vector<Eigen::Vector3i> free_cells;
  for (const auto& p : points) {
    if (!p.allFinite()) continue;
    ++stats.returns;
    const double d = (p - origin).norm();
    if (d < c.min_range_m) {
      ++stats.too_close;
      continue;
    }
    Eigen::Vector3d end = p;
    bool free_only = false;
    if (d > c.max_range_m) {
      end = origin + (p - origin) * (c.max_range_m / d);
      free_only = true;
    }
    double t0 = 0.0, t1 = 1.0;
    if (!clip_to_box(origin, end, bmin, bmax, t0, t1)) {
      ++stats.beyond_range;
      continue;
    }
    if (t1 < 1.0) {
      end = origin + (end - origin) * t1;
      free_only = true;
    }
    if (free_only) ++stats.beyond_range;
    const Eigen::Vector3i i = voxel_index(end, res);
    std::uint8_t* mk = slot(i);
    if (mk == nullptr) continue;
    if (!free_only && acc) acc->add(i, end);
    if (free_only) {
      if (*mk == 0) {
        *mk = 1;
        free_ends.push_back({i, end});
      }
    } else if (*mk != 2) {
      if (*mk == 1) std::erase_if(free_ends, [&i](const End& e) { return e.voxel == i; });  // occupied wins
      *mk = 2;
      occupied.push_back({i, end});
    }
  }
  stats.end_voxels = occupied.size() + free_ends.size();

  // A ray frees a voxel the map holds occupied only where it contradicts the voxel's returns (SAF-001;
  // docs/planning.md "No erosion"). A voxel a plate crosses is partly air, and rays graze the plate
  // through that air on their way to a return farther along, or through an opening beside it: a flat
  // bar's shadow on generated tank 5's plate x = 5.719 m, 0.5 m and more before the rays' ends, turned 12
  // of 60 of its voxels free in 3 s of hovering (Carving.APlateSeenAtGrazingIncidenceKeepsItsVoxels), and
  // an alignment path was seen free through the solid plate. Passing a voxel shows that the ray's chord
  // is empty, not the voxel. So a voxel with a surface stays occupied; one whose returns make no surface
  // is freed only by a ray through the box of its returns (grown by 1 cm): the few returns of a
  // range-noise tail in the layer next to a ceiling (generated tank 3) are crossed by the next rays to
  // the ceiling, and do not stay as a whole-cube obstacle the robot cannot back away from. Without
  // moments (surface_voxels off) a voxel held occupied stays. Marks: 4 = held occupied, decided ray by
  // ray against its returns' box (lo, hi); 5 = held occupied for this frame.
  const octomap::point3d o(static_cast<float>(origin.x()), static_cast<float>(origin.y()), static_cast<float>(origin.z()));
  octomap::KeyRay ray;
  struct Box {
    Eigen::Vector3i voxel;
    Eigen::Vector3d lo, hi;
    std::uint32_t moments;  // index into m.moments
  };
  std::vector<Box> boxes;  // the marks-4 voxels' boxes
  tsl::robin_map<std::uint64_t, std::size_t, MixHash> box_of;
  auto first_pass = [&](const Eigen::Vector3i& i, std::uint8_t* mk) {
    const octomap::OcTreeNode* node = m.tree.search(Impl::key(i));
    if (node == nullptr || !m.tree.isNodeOccupied(node)) {
      *mk = 1;
      free_cells.push_back(i);
      return;
    }
    *mk = 5;
    if (!c.surface_voxels) return;
    const auto it = m.moment_index.find(pack(i));
    if (it == m.moment_index.end()) return;
    const Moments& mo = m.moments[it->second];
    if ((mo.planar && !mo.by_passes) || !(mo.count > 0.0)) return;
    const Eigen::Vector3d centre = voxel_center(i, res);
    box_of.emplace(pack(i), boxes.size());
    boxes.push_back({i, centre + mo.low - Eigen::Vector3d::Constant(0.01), centre + mo.high + Eigen::Vector3d::Constant(0.01),
                     it->second});
    *mk = 4;
  };
  // Whether the segment a → b meets the box (slabs).
  auto meets = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    double t0 = 0.0, t1 = 1.0;
    const Eigen::Vector3d d = b - a;
    for (int k = 0; k < 3; ++k) {
      if (std::abs(d[k]) < 1e-15) {
        if (a[k] < lo[k] || a[k] > hi[k]) return false;
        continue;
      }
      double ta = (lo[k] - a[k]) / d[k], tb = (hi[k] - a[k]) / d[k];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
      if (t0 > t1) return false;
    }
    return true;
  };
  // A ray that crosses a voxel with returns but without a surface (held, marks 4, or one this frame's
  // returns fell in, marks 2 → 6 once its moments are at hand; 7 when it had a surface of its own and
  // needs none) is recorded: after the refit, a voxel whose surface failed only for want of cover
  // (Moments::missing_axis) takes the cells where rays crossed its returns' mean plane
  // (Moments::passed): the rays past a plate's edge. Only the first return of each end voxel is traced;
  // the other returns there run close to it, so each of them marks its crossing of the voxels the
  // traced ray crossed as well.
  struct Crossing {
    Eigen::Vector3d point;  // the traced ray's end
    Eigen::Vector3i end;    // its end voxel
    std::uint32_t box;      // the voxel crossed (boxes)
    bool occupied_end;      // else a free end (past the range or the bounds): that ray alone
  };
  std::vector<Crossing> crossings;
  auto trace = [&](const End& end, bool occupied_end) {
    const octomap::point3d e(static_cast<float>(end.point.x()), static_cast<float>(end.point.y()), static_cast<float>(end.point.z()));
    if (!m.tree.computeRayKeys(o, e, ray)) return;
    for (const auto& k : ray) {
      const Eigen::Vector3i i = Impl::index(k);
      std::uint8_t* mk = slot(i);
      if (mk == nullptr) continue;
      if (*mk == 0) first_pass(i, mk);
      if (*mk == 2 && acc) {  // an end voxel of this frame: its moments, once
        const auto it = m.moment_index.find(pack(i));
        if (it == m.moment_index.end()) continue;
        if (m.moments[it->second].was_own_planar) {
          *mk = 7;
          continue;
        }
        box_of.emplace(pack(i), boxes.size());
        boxes.push_back({i, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), it->second});
        *mk = 6;
      }
      if (*mk != 4 && *mk != 6) continue;
      const std::size_t bi = box_of.at(pack(i));
      if (acc) crossings.push_back({end.point, end.voxel, static_cast<std::uint32_t>(bi), occupied_end});
      if (*mk == 4 && meets(origin, end.point, boxes[bi].lo, boxes[bi].hi)) {
        *mk = 1;
        free_cells.push_back(i);
      }
    }
  };
  free_cells.reserve(occupied.size() * 4);
  for (const auto& e : occupied) trace(e, true);
  for (const auto& e : free_ends) trace(e, false);
  for (const auto& e : free_ends) first_pass(e.voxel, slot(e.voxel));  // marked 1 when collected, so traced past
  for (const auto& i : free_cells) m.tree.updateNode(Impl::key(i), false, /*lazy_eval=*/true);
  for (const auto& e : occupied) m.tree.updateNode(Impl::key(e.voxel), true, /*lazy_eval=*/true);
  m.tree.updateInnerOccupancy();
  stats.free_updates += free_cells.size();
  stats.occupied_updates = occupied.size();
  if (acc) stats.surface_updates = m.refit_touched();

  // The passes: the cell of the grid along the missing axis where the ray origin → p crosses the
  // voxel's returns' mean plane inside the voxel.
  auto mark_passed = [&](const Box& b, const Eigen::Vector3d& p) -> bool {
    Moments& mo = m.moments[b.moments];
    const int a = mo.missing_axis;
    const Eigen::Vector3d d = p - origin;
    if (a < 0 || !(std::abs(d[a]) > 1e-12)) return false;
    const Eigen::Vector3d centre = voxel_center(b.voxel, res);
    const double t = (centre[a] + mo.sum[a] / mo.count - origin[a]) / d[a];
    if (!(t > 0.0 && t < 1.0)) return false;
    const Eigen::Vector3d x = origin + t * d - centre;
    const double fu = (x[face_col_axis(a)] / res + 0.5) * 4.0, fv = (x[face_row_axis(a)] / res + 0.5) * 4.0;
    if (!(fu >= 0.0 && fu < 4.0 && fv >= 0.0 && fv < 4.0)) return false;
    const std::uint64_t bit = face_bit(a, static_cast<int>(fu), static_cast<int>(fv));
    if ((mo.passed & bit) != 0) return false;
    mo.passed |= bit;
    return true;
  };
  if (crossings.empty()) return R::success(stats);
  m.next_stamp();
  m.touched.clear();
  auto refit = [&](std::uint32_t j) {  // refitted below, once
    if (m.moments[j].stamp == m.stamp) return;
    m.moments[j].stamp = m.stamp;
    m.touched.push_back(j);
  };
  constexpr std::uint8_t kBehind = 0x40;  // marks: an end voxel whose traced ray crossed a voxel wanting cover
  tsl::robin_map<std::uint64_t, std::vector<std::uint32_t>, MixHash> behind;  // end voxel → those voxels
  for (const Crossing& x : crossings) {
    const Moments& mo = m.moments[boxes[x.box].moments];
    if (mo.planar || mo.missing_axis < 0) continue;
    if (mark_passed(boxes[x.box], x.point)) refit(boxes[x.box].moments);
    if (!x.occupied_end) continue;
    auto& v = behind[pack(x.end)];
    if (std::find(v.begin(), v.end(), x.box) == v.end()) v.push_back(x.box);
    *slot(x.end) |= kBehind;
  }
  const double min2 = c.min_range_m * c.min_range_m, max2 = c.max_range_m * c.max_range_m;
  for (const auto& p : behind.empty() ? std::span<const Eigen::Vector3d>{} : points) {
    if (!p.allFinite()) continue;
    const Eigen::Vector3i i = voxel_index(p, res);
    const std::uint8_t* mk = slot(i);
    if (mk == nullptr || (*mk & kBehind) == 0) continue;
    const double d2 = (p - origin).squaredNorm();
    if (d2 < min2 || d2 > max2) continue;
    for (const std::uint32_t bi : behind.at(pack(i)))
      if (mark_passed(boxes[bi], p)) refit(boxes[bi].moments);
  }
  if (!m.touched.empty()) stats.surface_updates += m.refit_touched();
  return R::success(stats);
});
}

Result<IntegrationStats> VolumetricMap::integrate(const sensor::Frame& frame) {
  return geometry::guarded<IntegrationStats>(Status::internal_error, "map: integrate", [&]() -> Result<IntegrationStats> {
  using R = Result<IntegrationStats>;
  if (auto ok = sensor::check_frame(frame); !ok) return R::failure(Status::invalid_frame, "map: " + ok.message);
  std::vector<Eigen::Vector3d> world;
  world.reserve(frame.size());
  for (std::size_t i = 0; i < frame.size(); ++i)
    if (frame.valid[i] != 0) world.push_back(frame.pose * frame.xyz[i].cast<double>());
  return integrate_points(frame.pose.translation(), world);
});
}

Result<std::size_t> VolumetricMap::set_free_sphere(const Eigen::Vector3d& c, double r) {
  return geometry::guarded<std::size_t>(Status::internal_error, "map: set_free_sphere", [&]() -> Result<std::size_t> {
  using R = Result<std::size_t>;
  if (!c.allFinite() || !std::isfinite(r) || r < 0.0 || r > 10.0 || c.cwiseAbs().maxCoeff() > 1e6)
    return R::failure(Status::invalid_argument, "map: set_free_sphere needs a finite centre within 1e6 m and a radius in [0, 10] m");
  Impl& m = *impl_;
  const double res = m.config.resolution_m;
  // Only voxels in bounds are marked: the loop covers the sphere's box cut to the bounds (a 1e6 m
  // radius was ~1e20 steps).
  const Eigen::Vector3i lo = voxel_index(c - Eigen::Vector3d::Constant(r), res).cwiseMax(m.lo);
  const Eigen::Vector3i hi = voxel_index(c + Eigen::Vector3d::Constant(r), res).cwiseMin(m.hi);
  const float free_log = octomap::logodds(m.config.clamping_min);
  std::size_t n = 0;
  Eigen::Vector3i i;
  for (i.z() = lo.z(); i.z() <= hi.z(); ++i.z())
    for (i.y() = lo.y(); i.y() <= hi.y(); ++i.y())
      for (i.x() = lo.x(); i.x() <= hi.x(); ++i.x())
        // A voxel a frame has already seen occupied stays occupied: the robot's free sphere is what its
        // sensor cannot see, not a licence to forget a return (SAF-001).
        if (m.in_bounds(i) && detail::distance2_to_voxel(c, i, res) <= r * r && m.lookup(i) != VoxelState::occupied) {
          m.tree.setNodeValue(Impl::key(i), free_log, /*lazy_eval=*/true);
          ++n;
        }
  m.tree.updateInnerOccupancy();
  return R::success(n);
});
}

VoxelState VolumetricMap::state(const Eigen::Vector3d& p) const noexcept {
  if (!p.allFinite()) return VoxelState::unknown;
  return impl_->lookup(voxel_index(p, impl_->config.resolution_m));
}
std::optional<VoxelSurface> VolumetricMap::surface(const Eigen::Vector3d& p) const noexcept {
  if (!p.allFinite()) return std::nullopt;
  const Eigen::Vector3i i = voxel_index(p, impl_->config.resolution_m);
  if (impl_->lookup(i) != VoxelState::occupied) return std::nullopt;
  const VoxelSurface* s = impl_->surface_of(i);
  if (s == nullptr) return std::nullopt;
  return *s;
}
bool VolumetricMap::sphere_free(const Eigen::Vector3d& c, double r) const noexcept {
  return detail::sphere_free(impl_->lookup_fn(), impl_->lo, impl_->hi, c, r, impl_->config.resolution_m, impl_->surface_fn());
}
bool VolumetricMap::box_free(const Eigen::Vector3d& c, const Eigen::Vector3d& h) const noexcept {
  return detail::box_free(impl_->lookup_fn(), impl_->lo, impl_->hi, c, h, impl_->config.resolution_m);
}
bool VolumetricMap::segment_free(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r) const noexcept {
  return detail::segment_free(impl_->lookup_fn(), impl_->lo, impl_->hi, a, b, r, impl_->config.resolution_m,
                              &detail::never_known_clear, impl_->surface_fn());
}
RayCount VolumetricMap::cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double range) const noexcept {
  return detail::cast(impl_->lookup_fn(), impl_->lo, impl_->hi, o, d, range, impl_->config.resolution_m);
}

namespace {

// Visits every leaf meeting the index box [lo, hi] with its index range (pruned leaves cover several voxels).
template <class F>
void for_each_leaf(const octomap::OcTree& tree, const Eigen::Vector3i& lo, const Eigen::Vector3i& hi, double res, F&& f) {
  if ((lo.array() > hi.array()).any()) return;
  const octomap::OcTreeKey kmin(static_cast<octomap::key_type>(lo.x() + 32768), static_cast<octomap::key_type>(lo.y() + 32768),
                                static_cast<octomap::key_type>(lo.z() + 32768));
  const octomap::OcTreeKey kmax(static_cast<octomap::key_type>(hi.x() + 32768), static_cast<octomap::key_type>(hi.y() + 32768),
                                static_cast<octomap::key_type>(hi.z() + 32768));
  for (auto it = tree.begin_leafs_bbx(kmin, kmax), end = tree.end_leafs_bbx(); it != end; ++it) {
    const double size = it.getSize();
    const octomap::point3d c = it.getCoordinate();
    const int n = std::max(1, static_cast<int>(std::lround(size / res)));
    const Eigen::Vector3i first(static_cast<int>(std::lround((c.x() - 0.5 * size) / res)),
                                static_cast<int>(std::lround((c.y() - 0.5 * size) / res)),
                                static_cast<int>(std::lround((c.z() - 0.5 * size) / res)));
    const Eigen::Vector3i a = first.cwiseMax(lo);
    const Eigen::Vector3i b = (first + Eigen::Vector3i::Constant(n - 1)).cwiseMin(hi);
    if ((a.array() > b.array()).any()) continue;
    f(a, b, tree.isNodeOccupied(*it) ? VoxelState::occupied : VoxelState::free);
  }
}

}  // namespace

OccupancyGrid VolumetricMap::snapshot(const Eigen::AlignedBox3d& region) const {
  const Impl& m = *impl_;
  const double res = m.config.resolution_m;
  if (region.isEmpty() || !region.min().allFinite() || !region.max().allFinite()) return {};
  const Eigen::Vector3i lo = voxel_index(region.min(), res).cwiseMax(m.lo);
  const Eigen::Vector3i hi = voxel_index(region.max(), res).cwiseMin(m.hi);
  if ((lo.array() > hi.array()).any()) return {};
  const Eigen::Vector3i dims = hi - lo + Eigen::Vector3i::Ones();
  std::vector<VoxelState> states(static_cast<std::size_t>(dims.x()) * static_cast<std::size_t>(dims.y()) *
                                     static_cast<std::size_t>(dims.z()),
                                 VoxelState::unknown);
  std::vector<std::pair<Eigen::Vector3i, VoxelSurface>> surfaces;
  const bool with_surfaces = m.config.surface_voxels && !m.moments.empty();
  for_each_leaf(m.tree, lo, hi, res, [&](const Eigen::Vector3i& a, const Eigen::Vector3i& b, VoxelState s) {
    for (int z = a.z(); z <= b.z(); ++z)
      for (int y = a.y(); y <= b.y(); ++y)
        for (int x = a.x(); x <= b.x(); ++x) {
          states[static_cast<std::size_t>(x - lo.x()) +
                 static_cast<std::size_t>(dims.x()) *
                     (static_cast<std::size_t>(y - lo.y()) + static_cast<std::size_t>(dims.y()) * static_cast<std::size_t>(z - lo.z()))] = s;
          if (with_surfaces && s == VoxelState::occupied)
            if (const VoxelSurface* f = m.surface_of({x, y, z})) surfaces.emplace_back(Eigen::Vector3i(x, y, z), *f);
        }
  });
  return OccupancyGrid(lo, dims, res, std::move(states), std::move(surfaces));
}

MapStatistics VolumetricMap::statistics() const {
  const Impl& m = *impl_;
  const double res = m.config.resolution_m;
  MapStatistics s;
  for_each_leaf(m.tree, m.lo, m.hi, res, [&](const Eigen::Vector3i& a, const Eigen::Vector3i& b, VoxelState st) {
    const Eigen::Vector3i n = b - a + Eigen::Vector3i::Ones();
    const auto count = static_cast<std::size_t>(n.x()) * static_cast<std::size_t>(n.y()) * static_cast<std::size_t>(n.z());
    (st == VoxelState::occupied ? s.occupied_voxels : s.free_voxels) += count;
  });
  const double v = res * res * res;
  s.free_volume_m3 = static_cast<double>(s.free_voxels) * v;
  s.occupied_volume_m3 = static_cast<double>(s.occupied_voxels) * v;
  s.known_volume_m3 = s.free_volume_m3 + s.occupied_volume_m3;
  s.memory_bytes = m.tree.memoryUsage();
  if (m.config.surface_voxels)
    for (const Moments& mo : m.moments)
      if ((mo.planar || mo.borrowed) && m.lookup(unpack(mo.key)) == VoxelState::occupied) ++(mo.planar ? s.surface_voxels : s.borrowed_surface_voxels);
  return s;
}

std::vector<Eigen::Vector3d> VolumetricMap::occupied_centers() const {
  const Impl& m = *impl_;
  const double res = m.config.resolution_m;
  std::vector<Eigen::Vector3i> idx;
  for_each_leaf(m.tree, m.lo, m.hi, res, [&](const Eigen::Vector3i& a, const Eigen::Vector3i& b, VoxelState st) {
    if (st != VoxelState::occupied) return;
    for (int z = a.z(); z <= b.z(); ++z)
      for (int y = a.y(); y <= b.y(); ++y)
        for (int x = a.x(); x <= b.x(); ++x) idx.emplace_back(x, y, z);
  });
  std::sort(idx.begin(), idx.end(), [](const Eigen::Vector3i& p, const Eigen::Vector3i& q) {
    return std::tie(p.z(), p.y(), p.x()) < std::tie(q.z(), q.y(), q.x());
  });
  std::vector<Eigen::Vector3d> out;
  out.reserve(idx.size());
  for (const auto& i : idx) out.push_back(voxel_center(i, res));
  return out;
}

Result<bool> VolumetricMap::write_bt(const std::string& path) const {
  return geometry::guarded<bool>(Status::internal_error, "map: write_bt", [&]() -> Result<bool> {
  std::ofstream f(path, std::ios::binary);
  if (!f || !impl_->tree.writeBinaryConst(f) || !f.flush())
    return Result<bool>::failure(Status::io_error, "map: cannot write " + path);
  return Result<bool>::success(true);
});
}

Result<bool> VolumetricMap::write_occupied_ply(const std::string& path) const {
  return geometry::guarded<bool>(Status::internal_error, "map: write_occupied_ply", [&]() -> Result<bool> {
  const auto pts = occupied_centers();
  std::ofstream f(path);
  if (!f) return Result<bool>::failure(Status::io_error, "map: cannot write " + path);
  f << "ply\nformat ascii 1.0\ncomment manhole occupied voxel centres, resolution " << resolution_m()
    << " m\nelement vertex " << pts.size() << "\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
  for (const auto& p : pts) f << static_cast<float>(p.x()) << ' ' << static_cast<float>(p.y()) << ' ' << static_cast<float>(p.z()) << '\n';
  if (!f.flush()) return Result<bool>::failure(Status::io_error, "map: error writing " + path);
  return Result<bool>::success(true);
});
}

Result<bool> VolumetricMap::write_top_down_png(const std::string& path, double z_min, double z_max,
                                               std::span<const Eigen::Vector3d> path_xy,
                                               std::span<const Eigen::Vector3d> marks_xy, int scale) const {
  return geometry::guarded<bool>(Status::internal_error, "map: write_top_down_png", [&]() -> Result<bool> {
  if (!std::isfinite(z_min) || !std::isfinite(z_max) || z_max < z_min || scale < 1 || scale > 16)
    return Result<bool>::failure(Status::invalid_argument, "map: top-down PNG needs z_min <= z_max and scale in 1..16");
  const Impl& m = *impl_;
  const double res = m.config.resolution_m;
  Eigen::Vector3d lo = m.config.bounds_min_m, hi = m.config.bounds_max_m;
  lo.z() = std::max(lo.z(), z_min);
  hi.z() = std::min(hi.z(), z_max);
  if (hi.z() < lo.z()) return Result<bool>::failure(Status::invalid_argument, "map: the z slab misses the bounds");
  const OccupancyGrid g = snapshot(Eigen::AlignedBox3d(lo, hi));
  const int nx = g.dims().x(), ny = g.dims().y();
  if (nx * scale > 16384 || ny * scale > 16384)
    return Result<bool>::failure(Status::invalid_argument, "map: top-down PNG larger than 16384 pixels; lower scale");
  cv::Mat img(ny * scale, nx * scale, CV_8UC3, cv::Scalar(128, 128, 128));
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x) {
      bool occ = false, fr = false;
      for (int z = 0; z < g.dims().z(); ++z) {
        const VoxelState s = g.state_at(g.first() + Eigen::Vector3i(x, y, z));
        occ = occ || s == VoxelState::occupied;
        fr = fr || s == VoxelState::free;
      }
      const cv::Scalar colour = occ ? cv::Scalar(40, 40, 40) : (fr ? cv::Scalar(255, 255, 255) : cv::Scalar(128, 128, 128));
      cv::rectangle(img, cv::Rect(x * scale, (ny - 1 - y) * scale, scale, scale), colour, cv::FILLED);
    }
  const double x0 = g.first().x() * res, y0 = g.first().y() * res;
  auto px = [&](const Eigen::Vector3d& p) {
    return cv::Point(static_cast<int>(std::lround((p.x() - x0) / res * scale)),
                     static_cast<int>(std::lround(ny * scale - (p.y() - y0) / res * scale)));
  };
  for (std::size_t i = 1; i < path_xy.size(); ++i)
    if (path_xy[i - 1].allFinite() && path_xy[i].allFinite())
      cv::line(img, px(path_xy[i - 1]), px(path_xy[i]), cv::Scalar(0, 0, 220), std::max(1, scale / 3), cv::LINE_AA);
  for (const auto& p : marks_xy)
    if (p.allFinite()) cv::circle(img, px(p), std::max(2, scale), cv::Scalar(220, 80, 0), cv::FILLED, cv::LINE_AA);
  try {
    if (!cv::imwrite(path, img)) return Result<bool>::failure(Status::io_error, "map: cannot write " + path);
  } catch (const cv::Exception& e) {
    return Result<bool>::failure(Status::io_error, "map: cannot write " + path + ": " + e.what());
  }
  return Result<bool>::success(true);
});
}

}  // namespace manhole::planning
