// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/detection/tracker.hpp>

#include <manhole/geometry/guarded.hpp>
#include <manhole/geometry/pose.hpp>

#include <flann/algorithms/dist.h>
#include <flann/algorithms/kdtree_single_index.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <deque>
#include <limits>
#include <numbers>
#include <sstream>
#include <utility>

namespace manhole::detection {
namespace {

constexpr double kDegPerRad = 180.0 / std::numbers::pi;
constexpr std::size_t kMaxSetsLimit = 1'000'000;  // validate(): beyond this a rebuild costs seconds

std::string vec_str(const Eigen::Vector3d& v) {
  std::ostringstream os;
  os << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return os.str();
}

/// A FLANN result set that keeps every point within the radius, unsorted, in a reusable buffer.
class RadiusCandidates final : public flann::ResultSet<double> {
 public:
  void reset(double radius_sq) {
    radius_sq_ = radius_sq;
    indices.clear();
  }
  bool full() const override { return true; }
  void addPoint(double dist_sq, size_t index) override {
    if (dist_sq <= radius_sq_) indices.push_back(index);
  }
  double worstDist() const override { return radius_sq_; }

  std::vector<std::size_t> indices;

 private:
  double radius_sq_ = 0.0;
};

}  // namespace

std::string TrackerConfig::validate() const {
  std::ostringstream msg;
  if (!std::isfinite(lambda_th_m) || !(lambda_th_m > 0.0)) {
    msg << "lambda_th_m = " << lambda_th_m << ": must be finite and > 0";
  } else if (!std::isfinite(theta_th_deg) || !(theta_th_deg > 0.0) || theta_th_deg > 90.0) {
    msg << "theta_th_deg = " << theta_th_deg << ": must be in (0, 90] (angles are compared modulo the flip)";
  } else if (n_min < 1) {
    msg << "n_min = " << n_min << ": must be >= 1";
  } else if (max_sets < 1 || max_sets > kMaxSetsLimit) {
    msg << "max_sets = " << max_sets << ": must be in 1.." << kMaxSetsLimit;
  } else if (!std::isfinite(rebuild_drift_m) || !(rebuild_drift_m > 0.0)) {
    msg << "rebuild_drift_m = " << rebuild_drift_m << ": must be finite and > 0";
  }
  return msg.str();
}

struct Tracker::State {
  using KdTree = flann::KDTreeSingleIndex<flann::L2<double>>;

  /// Running moments of one set (Welford updates: no cancellation however many members).
  struct Moments {
    double m2_position = 0.0;                                // Σ ‖p_i − μ‖² [m²]
    Eigen::Vector3d mean_flipped = Eigen::Vector3d::Zero();  // f̄: arithmetic mean of the flipped unit normals
    double m2_normal = 0.0;                                  // Σ ‖f_i − f̄‖²
    Eigen::Vector3d width_sum = Eigen::Vector3d::Zero();     // Σ of the flipped width axes
  };

  std::vector<Moments> moments;  // parallel to Tracker::sets_
  // q_S: where the tree has each set. FLANN keeps pointers to these rows (it does not copy the
  // dataset), so rows never move while the tree lives: the sets of the last full build in one
  // contiguous block (`built_m`, never resized until the next build), later ones in a deque
  // (push_back does not move existing elements).
  static_assert(sizeof(std::array<double, 3>) == 3 * sizeof(double), "rows of built_m must be contiguous");
  std::vector<std::array<double, 3>> built_m;
  std::deque<std::array<double, 3>> appended_m;
  std::unique_ptr<KdTree> tree;
  double max_drift_m = 0.0;  // δ ≥ max_S ‖μ_S − q_S‖
  std::size_t rebuilds = 0;
  RadiusCandidates candidates;
  bool stale = false;  // the tree is gone (memory ran out while it changed): rebuild before the next query

  /// After an exception inside add(): the sets and their moments stay parallel (a set without its
  /// moments goes), and the tree, which FLANN may have left half-changed, is dropped until the next add.
  void recover(std::vector<TrackedManhole>& sets) noexcept {
    const std::size_t n = std::min(sets.size(), moments.size());
    sets.erase(sets.begin() + static_cast<std::ptrdiff_t>(n), sets.end());
    moments.erase(moments.begin() + static_cast<std::ptrdiff_t>(n), moments.end());
    tree.reset();
    appended_m.clear();
    built_m.clear();
    max_drift_m = 0.0;
    stale = true;
  }

  static flann::KDTreeSingleIndexParams tree_params() { return {/*leaf_max_size=*/10, /*reorder=*/true}; }

  /// Runs a FLANN build on `tree`. FLANN 1.9's buildIndex frees the old nodes without clearing its root
  /// pointer, so an index whose build threw (memory ran out) cannot be destroyed: its destructor walks
  /// the freed nodes (AddressSanitizer: heap-use-after-free). Such an index is kept, reachable and never
  /// freed (a few hundred bytes per failed build; past 64 in a process they are only released), and the
  /// exception goes on to add(), which rebuilds on the next call.
  template <class F>
  void build(F&& f) {
    try {
      f();
    } catch (...) {
      static std::array<std::atomic<KdTree*>, 64> kept{};
      static std::atomic<std::size_t> n_kept{0};
      KdTree* broken = tree.release();
      if (const std::size_t i = n_kept.fetch_add(1); i < kept.size()) kept[i].store(broken);
      throw;
    }
  }

  /// q_S of set i [m].
  Eigen::Vector3d indexed_m(std::size_t i) const {
    const auto& q = i < built_m.size() ? built_m[i] : appended_m[i - built_m.size()];
    return {q[0], q[1], q[2]};
  }

  /// Sets q_S = μ_S for every set and builds a new tree over them (δ = 0); O(S log S).
  void rebuild(const std::vector<TrackedManhole>& sets) {
    tree.reset();  // before its rows go
    appended_m.clear();
    built_m.clear();
    max_drift_m = 0.0;
    if (sets.empty()) return;
    built_m.reserve(sets.size());
    for (const auto& s : sets) built_m.push_back({s.position_m.x(), s.position_m.y(), s.position_m.z()});
    tree = std::make_unique<KdTree>(tree_params());
    build([&] { tree->buildIndex(flann::Matrix<double>(built_m.front().data(), built_m.size(), 3)); });
  }

  /// Adds one set at `position_m` (its drift is 0). FLANN 1.9's KDTreeSingleIndex::addPoints
  /// rebuilds its tree over the stored rows, O(S log S) too; new sets are rare.
  void append(const Eigen::Vector3d& position_m) {
    appended_m.push_back({position_m.x(), position_m.y(), position_m.z()});
    flann::Matrix<double> row(appended_m.back().data(), 1, 3);
    if (!tree) {
      tree = std::make_unique<KdTree>(tree_params());
      build([&] { tree->buildIndex(row); });
    } else {
      build([&] { tree->addPoints(row); });
    }
  }

  /// Indices of every set whose q_S is within `radius_m` of `p` (a superset: the radius is padded).
  const std::vector<std::size_t>& query(const Eigen::Vector3d& p, double radius_m) {
    // The padding covers rounding in FLANN's squared distances and tree bounds (relative 1e-16 of the
    // coordinates) by many orders of magnitude; extra candidates only cost a verification.
    const double pad_m = 1e-9 * (1.0 + radius_m + p.cwiseAbs().maxCoeff());
    const double r = radius_m + pad_m;
    candidates.reset(r * r);
    if (tree) {
      const std::array<double, 3> q{p.x(), p.y(), p.z()};
      tree->findNeighbors(candidates, q.data(), flann::SearchParams(/*checks=*/-1, /*eps=*/0.0f, /*sorted=*/false));
    }
    std::sort(candidates.indices.begin(), candidates.indices.end());  // id order: ties go to the lowest id
    return candidates.indices;
  }
};

Tracker::Tracker() : Tracker(TrackerConfig{}) {}
Tracker::Tracker(TrackerConfig config) : config_(std::move(config)), state_(std::make_unique<State>()) {}
Tracker::~Tracker() = default;

Tracker::Tracker(const Tracker& other)
    : config_(other.config_),
      sets_(other.sets_),
      first_id_(other.first_id_),
      next_id_(other.next_id_),
      state_(std::make_unique<State>()) {
  if (other.state_) {
    state_->moments = other.state_->moments;
    state_->rebuilds = other.state_->rebuilds;
  }
  state_->rebuild(sets_);  // its own tree over its own rows; association does not depend on the tree
}

Tracker& Tracker::operator=(const Tracker& other) {
  if (this != &other) {
    Tracker copy(other);
    *this = std::move(copy);
  }
  return *this;
}

Tracker::Tracker(Tracker&& other) noexcept
    : config_(std::move(other.config_)),
      sets_(std::move(other.sets_)),
      first_id_(other.first_id_),
      next_id_(other.next_id_),
      state_(std::move(other.state_)) {
  other.sets_.clear();
  other.first_id_ = other.next_id_;  // moved-from: empty, and its next set gets an id find() resolves
}

Tracker& Tracker::operator=(Tracker&& other) noexcept {
  if (this != &other) {
    config_ = std::move(other.config_);
    sets_ = std::move(other.sets_);
    first_id_ = other.first_id_;
    next_id_ = other.next_id_;
    state_ = std::move(other.state_);
    other.sets_.clear();
    other.first_id_ = other.next_id_;
  }
  return *this;
}

Result<Tracker> Tracker::create(TrackerConfig config) {
  if (std::string why = config.validate(); !why.empty()) {
    return fail<Tracker>(Status::invalid_config, "tracker: " + why);
  }
  return Result<Tracker>::success(Tracker(std::move(config)));
}

Tracker::State& Tracker::state() {
  if (!state_) state_ = std::make_unique<State>();  // moved-from: sets_ is empty, so this is consistent
  return *state_;
}

// Out of memory (in FLANN, a vector, a message) is internal_error, and the sets are as before the call:
// what can throw comes before a set changes, or is undone (a new set), or only drops the index (a
// rebuild), which the next call builds again.
Result<AddResult> Tracker::add(const Detection& d) {
  auto r = geometry::guarded<AddResult>(Status::internal_error, "tracker: add", [&]() -> Result<AddResult> {
    if (state_ && state_->stale) {
      state_->rebuild(sets_);
      state_->stale = false;
    }
    if (!d.position_m.allFinite()) {
      return fail<AddResult>(Status::invalid_frame, "tracker: detection position_m " + vec_str(d.position_m) + " is not finite");
    }
    if (!d.normal.allFinite()) {
      return fail<AddResult>(Status::invalid_frame, "tracker: detection normal " + vec_str(d.normal) + " is not finite");
    }
    // Scale first so that tiny (or huge) but valid normals neither underflow nor overflow the norm.
    const double max_abs = d.normal.cwiseAbs().maxCoeff();
    if (!(max_abs > 0.0)) {
      return fail<AddResult>(Status::invalid_frame, "tracker: detection normal " + vec_str(d.normal) + " has zero length");
    }
    const Eigen::Vector3d scaled = d.normal / max_abs;
    const Eigen::Vector3d n = scaled / scaled.norm();
    if (!std::isfinite(d.width_m) || d.width_m < 0.0 || !std::isfinite(d.height_m) || d.height_m < 0.0) {
      std::ostringstream os;
      os << "tracker: detection width_m = " << d.width_m << ", height_m = " << d.height_m << ": must be finite and >= 0";
      return fail<AddResult>(Status::invalid_frame, os.str());
    }

    // The detection's width axis: its frame's y axis in the plate's plane (TrackedManhole::width_axis).
    Eigen::Vector3d width_axis = geometry::orientation_from_normal(n).value().toRotationMatrix().col(1);
    if (d.orientation.coeffs().allFinite() && d.orientation.norm() > 1e-9) {
      const Eigen::Vector3d y = d.orientation.normalized().toRotationMatrix().col(1);
      const Eigen::Vector3d in_plane = y - y.dot(n) * n;
      if (in_plane.allFinite() && in_plane.norm() > 0.5) width_axis = in_plane.normalized();
    }

    State& st = state();
    const double theta_th_rad = config_.theta_th_deg / kDegPerRad;
    AddResult out;
    std::size_t best = sets_.size();  // none
    double best_distance_m = 0.0, best_angle_rad = 0.0;
    double rejected_distance_m = std::numeric_limits<double>::infinity();
    const auto& candidates = st.query(d.position_m, config_.lambda_th_m + st.max_drift_m);
    out.candidates = candidates.size();
    for (const std::size_t i : candidates) {
      const TrackedManhole& s = sets_[i];
      const double distance_m = (d.position_m - s.position_m).norm();
      const double angle_rad = geometry::angle_mod_flip_rad(n, s.normal);
      // n·ν = 0 exactly: the flip into ±90° of ν is undefined, so such a normal never joins (it is 90°
      // off anyway; the test keeps flips exact whatever the rounding of θ_th in radians).
      if (distance_m <= config_.lambda_th_m && angle_rad < theta_th_rad && n.dot(s.normal) != 0.0) {
        if (best == sets_.size() || distance_m < best_distance_m) {  // candidates ascend: ties keep the lower id
          best = i;
          best_distance_m = distance_m;
          best_angle_rad = angle_rad;
        }
      } else if (distance_m < rejected_distance_m) {
        rejected_distance_m = distance_m;
        out.nearest_rejected_id = s.id;
        out.nearest_rejected_distance_m = distance_m;
        out.nearest_rejected_angle_deg = angle_rad * kDegPerRad;
      }
    }

    if (best == sets_.size()) {
      if (sets_.size() >= config_.max_sets) {
        std::ostringstream os;
        os << "tracker: max_sets = " << config_.max_sets << " sets exist and the detection at " << vec_str(d.position_m)
           << " matches none of them";
        return fail<AddResult>(Status::capacity_exceeded, os.str());
      }
      TrackedManhole s;
      s.id = next_id_++;
      s.count = 1;
      s.position_m = d.position_m;
      s.normal = n;
      s.orientation = geometry::orientation_from_normal(n).value();  // n is finite and unit
      s.width_axis = width_axis;
      s.width_m = d.width_m;
      s.height_m = d.height_m;
      s.first_seen_ns = s.last_seen_ns = d.timestamp_ns;
      s.confirmed = config_.n_min <= 1;
      s.timestamps_ns.push_back(d.timestamp_ns);
      State::Moments m;
      m.mean_flipped = n;
      m.width_sum = width_axis;
      sets_.push_back(std::move(s));
      try {
        st.moments.push_back(m);
        st.append(d.position_m);
      } catch (...) {
        sets_.pop_back();  // add() drops the moments and the index that no longer match
        throw;
      }
      out.id = sets_.back().id;
      out.created = true;
      out.confirmed_now = sets_.back().confirmed;
      out.count = 1;
      return Result<AddResult>::success(out);
    }

    TrackedManhole& s = sets_[best];
    State::Moments& m = st.moments[best];
    // The one allocation of this path, before anything changes; amortised O(1) for timestamps in order.
    s.timestamps_ns.insert(std::upper_bound(s.timestamps_ns.begin(), s.timestamps_ns.end(), d.timestamp_ns),
                           d.timestamp_ns);
    const Eigen::Vector3d f = geometry::flip_into_half_space(n, s.normal);
    ++s.count;
    const double c = static_cast<double>(s.count);

    const Eigen::Vector3d dp = d.position_m - s.position_m;
    s.position_m += dp / c;
    m.m2_position += dp.dot(d.position_m - s.position_m);
    const Eigen::Vector3d df = f - m.mean_flipped;
    m.mean_flipped += df / c;
    m.m2_normal += df.dot(f - m.mean_flipped);
    // |f̄| ≥ 1/count: each f is within θ_th < 90° of the previous mean, so ‖Σ f_i‖ grows with every member.
    s.normal = m.mean_flipped.normalized();
    s.orientation = geometry::orientation_from_normal(s.normal).value();
    m.width_sum += width_axis.dot(s.width_axis) < 0.0 ? Eigen::Vector3d(-width_axis) : width_axis;
    if (const Eigen::Vector3d w = m.width_sum - m.width_sum.dot(s.normal) * s.normal; w.norm() > 1e-9 * c) s.width_axis = w.normalized();
    s.width_m += (d.width_m - s.width_m) / c;
    s.height_m += (d.height_m - s.height_m) / c;

    s.rms_distance_m = std::sqrt(std::max(0.0, m.m2_position) / c);
    // Σ‖f_i − ν‖² = M2 + c·(1 − |f̄|)², and c·(1 − |f̄|²) = M2 for unit f_i, so 1 − |f̄| = M2 / (c·(1 + |f̄|)):
    // no cancellation even when the normals agree to 1e-8 rad.
    const double m2n = std::max(0.0, m.m2_normal);
    const double one_plus = 1.0 + m.mean_flipped.norm();
    const double chord_sq_sum = m2n + m2n * m2n / (c * one_plus * one_plus);
    s.rms_angle_deg = 2.0 * std::asin(std::min(1.0, 0.5 * std::sqrt(chord_sq_sum / c))) * kDegPerRad;

    s.first_seen_ns = s.timestamps_ns.front();
    s.last_seen_ns = s.timestamps_ns.back();
    const bool was_confirmed = s.confirmed;
    s.confirmed = s.count >= config_.n_min;

    out.id = s.id;
    out.confirmed_now = s.confirmed && !was_confirmed;
    out.count = s.count;
    out.distance_m = best_distance_m;
    out.angle_deg = best_angle_rad * kDegPerRad;

    st.max_drift_m = std::max(st.max_drift_m, (s.position_m - st.indexed_m(best)).norm());
    if (st.max_drift_m > config_.rebuild_drift_m) {
      try {
        st.rebuild(sets_);
        ++st.rebuilds;
      } catch (...) {
        st.recover(sets_);  // the member stays: only the index is gone, and the next call builds it
      }
    }
    return Result<AddResult>::success(out);
  });
  if (r.status == Status::internal_error && state_) state_->recover(sets_);
  return r;
}

Result<std::vector<Result<AddResult>>> Tracker::add_all(std::span<const Detection> detections) {
  using R = Result<std::vector<Result<AddResult>>>;
  return geometry::guarded<std::vector<Result<AddResult>>>(Status::internal_error, "tracker: add_all", [&]() -> R {
    std::vector<Result<AddResult>> out;
    out.reserve(detections.size());  // the only allocation that can throw: before anything is added
    for (const Detection& d : detections) out.push_back(add(d));  // add() never throws; a move
    return R::success(std::move(out));
  });
}

Result<std::vector<TrackedManhole>> Tracker::confirmed() const {
  using R = Result<std::vector<TrackedManhole>>;
  return geometry::guarded<std::vector<TrackedManhole>>(Status::internal_error, "tracker: confirmed", [&]() -> R {
    std::vector<TrackedManhole> out;
    for (const auto& s : sets_) {
      if (s.confirmed) out.push_back(s);
    }
    return R::success(std::move(out));
  });
}

const TrackedManhole* Tracker::find(std::uint64_t id) const noexcept {
  if (id < first_id_ || id - first_id_ >= sets_.size()) return nullptr;
  return &sets_[static_cast<std::size_t>(id - first_id_)];
}

Result<std::size_t> Tracker::count_in_window(std::uint64_t id, std::int64_t t0_ns, std::int64_t t_v_ns) const {
  const TrackedManhole* s = find(id);
  if (s == nullptr) {
    return fail<std::size_t>(Status::not_found, "tracker: no set with id " + std::to_string(id));
  }
  if (t_v_ns < 0) return Result<std::size_t>::success(0);
  constexpr std::int64_t kMax = std::numeric_limits<std::int64_t>::max();
  const std::int64_t t1_ns = t0_ns > kMax - t_v_ns ? kMax : t0_ns + t_v_ns;
  const auto begin = std::lower_bound(s->timestamps_ns.begin(), s->timestamps_ns.end(), t0_ns);
  const auto end = std::upper_bound(begin, s->timestamps_ns.end(), t1_ns);
  return Result<std::size_t>::success(static_cast<std::size_t>(end - begin));
}

void Tracker::clear() noexcept {
  sets_.clear();
  first_id_ = next_id_;
  if (state_) {
    state_->moments.clear();
    state_->rebuild(sets_);  // empty: drops the tree
  }
}

std::size_t Tracker::index_rebuilds() const noexcept { return state_ ? state_->rebuilds : 0; }

}  // namespace manhole::detection
