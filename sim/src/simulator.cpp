// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/sim/simulator.hpp>

#include <manhole/geometry/pose.hpp>
#include <manhole/geometry/rigid_pose.hpp>

#include "noise.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <span>
#include <sstream>
#include <thread>
#include <utility>

namespace manhole::sim {
namespace {

/// SensorModel::calibrated, after the cast: `hit_m` (true range, ∞ = no hit or masked) and `cos_inc`
/// (|cos| of the incidence) per pixel. Dropouts, mixed pixels at depth edges and σ(range, incidence), each
/// pixel from its own counter-based stream, so the result does not depend on threads or order.
void apply_calibrated(const sensor::SensorGeometry& g, const SensorConfig& config, std::uint64_t key,
                      const std::vector<double>& hit_m, const std::vector<double>& cos_inc, std::vector<float>& range) {
  const CalibratedSensor& c = config.calibrated;
  const int rows = g.rows, cols = g.cols;
  for (int row = 0; row < rows; ++row)
    for (int col = 0; col < cols; ++col) {
      const std::size_t i = g.index(row, col);
      const double r = hit_m[i];
      if (!(r < std::numeric_limits<double>::infinity()) || r < config.min_range_m || r > config.max_range_m) continue;
      const PixelRandom rnd = detail::pixel_random_keyed(key, i);
      if (rnd.uniform < c.dropout(r, cos_inc[i])) continue;
      double base = r;
      if (c.mixed_footprint_fraction > 0.0) {
        // The neighbour across the largest depth edge, if any.
        const int nb[4][2] = {{row, col - 1}, {row, col + 1}, {row - 1, col}, {row + 1, col}};
        double best_step = 0.0, other = r;
        for (const auto& q : nb) {
          int qc = q[1];
          if (q[0] < 0 || q[0] >= rows) continue;
          if (qc < 0 || qc >= cols) {
            if (!g.wraps_horizontally) continue;
            qc = (qc + cols) % cols;
          }
          const std::size_t j = g.index(q[0], qc);
          const double rj = hit_m[j];
          if (!(rj < std::numeric_limits<double>::infinity())) continue;
          const double step = std::abs(rj - r);
          if (step <= c.edge_min_step_m || step <= best_step) continue;
          const double alpha = std::acos(std::clamp(g.rays[i].direction.dot(g.rays[j].direction), -1.0, 1.0));
          if (step <= c.edge_step_per_pitch * alpha * std::min(r, rj)) continue;
          best_step = step;
          other = rj;
        }
        if (best_step > 0.0) {
          const double w = c.mixed_footprint_fraction;
          const double u = detail::pixel_uniform_keyed(key, i, 1);
          if (u < w) base = r + (w - u) / (2.0 * w) * (other - r);
        }
      }
      const double measured = base + c.sigma_m(r, cos_inc[i]) * rnd.normal;
      if (measured > 0.0) range[i] = static_cast<float>(measured);
    }
}

}  // namespace

Simulator::Simulator(std::shared_ptr<const World> world, RayCaster world_caster, RayCaster occluder_caster,
                     OcclusionMask mask, int threads)
    : world_(std::move(world)),
      world_caster_(std::move(world_caster)),
      occluder_caster_(std::move(occluder_caster)),
      mask_(std::move(mask)),
      threads_(threads) {}

Result<Simulator> Simulator::create(std::shared_ptr<const World> world, RobotOcclusion occlusion,
                                    SimulatorConfig config) {
  if (!world) return fail<Simulator>(Status::invalid_argument, "simulator: no world");
  if (config.threads < 0)
    return fail<Simulator>(Status::invalid_argument,
                                   "simulator: threads must be >= 0, not " + std::to_string(config.threads));
  if (auto why = occlusion.frame_model.validate(); !why.empty())
    return fail<Simulator>(Status::invalid_argument, "simulator: frame model: " + why);
  if (!occlusion.mask.empty() &&
      occlusion.mask.occluded.size() != static_cast<std::size_t>(occlusion.mask.rows) * static_cast<std::size_t>(occlusion.mask.cols))
    return fail<Simulator>(Status::size_mismatch, "simulator: occlusion mask entries do not match rows x cols");
  auto world_caster = RayCaster::create(world->mesh(), config.backend);
  if (!world_caster) return fail<Simulator>(world_caster.status, world_caster.message);
  auto occluder_caster = RayCaster::create(occlusion.frame_model.triangulate(), world_caster.value().backend());
  if (!occluder_caster) return fail<Simulator>(occluder_caster.status, occluder_caster.message);
  int threads = config.threads;
  if (threads == 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  return succeed(Simulator(std::move(world), std::move(world_caster).value(), std::move(occluder_caster).value(),
                              std::move(occlusion.mask), threads));
}

Result<sensor::Frame> Simulator::simulate(const std::shared_ptr<const sensor::SensorGeometry>& geometry,
                                          const Eigen::Isometry3d& pose, const SensorConfig& config,
                                          std::uint64_t frame_index, SimulatedPixels* pixels) const {
  if (!geometry) return fail<sensor::Frame>(Status::invalid_argument, "simulate: no sensor geometry");
  // The sizes here (the loop below indexes by them); the rays themselves are checked by frame_from_ranges.
  if (geometry->rows <= 0 || geometry->cols <= 0 ||
      geometry->rays.size() != static_cast<std::size_t>(geometry->rows) * static_cast<std::size_t>(geometry->cols))
    return fail<sensor::Frame>(Status::invalid_argument,
                                       "simulate: sensor geometry \"" + geometry->name + "\": rays do not match rows x cols");
  if (auto why = config.validate(); !why.empty())
    return fail<sensor::Frame>(Status::invalid_argument, "simulate: sensor config: " + why);
  if (geometry::check_rigid_pose(pose) != geometry::PoseProblem::none)  // the one rule set (rigid_pose.hpp)
    return fail<sensor::Frame>(Status::invalid_argument, "simulate: the sensor pose is not a finite rigid transform");
  if (!mask_.empty() && (mask_.rows != geometry->rows || mask_.cols != geometry->cols)) {
    std::ostringstream os;
    os << "simulate: the occlusion mask is " << mask_.rows << " x " << mask_.cols << " but the frame is "
       << geometry->rows << " x " << geometry->cols;
    return fail<sensor::Frame>(Status::size_mismatch, os.str());
  }

  const std::size_t n = geometry->rays.size();
  std::vector<float> range(n, 0.0f);
  std::vector<double> true_range;
  std::vector<std::uint32_t> surface;
  if (pixels) {
    true_range.assign(n, std::numeric_limits<double>::infinity());
    surface.assign(n, std::numeric_limits<std::uint32_t>::max());
  }
  const Eigen::Matrix3d rotation = pose.linear();
  const bool has_occluders = !occluder_caster_.mesh().triangles.empty();
  const auto occluder_surface_base = static_cast<std::uint32_t>(world_->mesh().surfaces.size());
  const double max_range = config.max_range_m;
  const std::uint64_t key = detail::frame_key(config.seed, frame_index);
  // The calibrated model needs every pixel's hit (mixed pixels look at the neighbours): a second pass.
  const bool calibrated = config.model == SensorModel::calibrated;
  std::vector<double> cal_hit, cal_cos;
  if (calibrated) {
    cal_hit.assign(n, std::numeric_limits<double>::infinity());
    cal_cos.assign(n, 1.0);
  }

  const auto work = [&](std::size_t first, std::size_t last) {
    // In chunks: the world rays of a chunk are cast together (Embree: packets of coherent rays).
    constexpr std::size_t chunk = 256;
    std::vector<Eigen::Vector3d> origins(chunk), directions(chunk);
    std::vector<RayHit> hits(chunk);
    for (std::size_t begin = first; begin < last; begin += chunk) {
      const std::size_t n_chunk = std::min(chunk, last - begin);
      for (std::size_t k = 0; k < n_chunk; ++k) {
        const sensor::Ray& ray = geometry->rays[begin + k];
        origins[k] = pose * ray.origin;
        directions[k] = rotation * ray.direction;
      }
      world_caster_.cast(std::span<const Eigen::Vector3d>(origins.data(), n_chunk),
                         std::span<const Eigen::Vector3d>(directions.data(), n_chunk), max_range,
                         std::span<RayHit>(hits.data(), n_chunk));
      for (std::size_t k = 0; k < n_chunk; ++k) {
        const std::size_t i = begin + k;
        if (!mask_.empty() && mask_.occluded[i]) {
          if (pixels) surface[i] = std::numeric_limits<std::uint32_t>::max();
          continue;
        }
        RayHit hit = hits[k];
        bool occluder_hit = false;
        if (has_occluders) {
          // The robot's parts are fixed in the sensor frame: cast the sensor-frame ray against them.
          const sensor::Ray& ray = geometry->rays[i];
          RayHit occ = occluder_caster_.cast(ray.origin, ray.direction, std::min(max_range, hit.distance_m));
          if (occ.hit() && occ.distance_m < hit.distance_m) {
            occ.surface += occluder_surface_base;
            hit = occ;
            occluder_hit = true;
          }
        }
        if (pixels) {
          true_range[i] = hit.distance_m;
          surface[i] = hit.surface;
        }
        if (calibrated) {
          if (!hit.hit()) continue;
          cal_hit[i] = hit.distance_m;
          // Incidence from the hit triangle's normal (occluders: in the sensor frame, as their ray).
          const TriangleMesh& mesh = occluder_hit ? occluder_caster_.mesh() : world_caster_.mesh();
          if (hit.triangle < mesh.triangles.size()) {
            const auto& t = mesh.triangles[hit.triangle];
            const Eigen::Vector3d normal =
                (mesh.vertices[t[1]] - mesh.vertices[t[0]]).cross(mesh.vertices[t[2]] - mesh.vertices[t[0]]);
            const Eigen::Vector3d& d = occluder_hit ? geometry->rays[i].direction : directions[k];
            const double len = normal.norm();
            if (len > 0.0) cal_cos[i] = std::abs(normal.dot(d)) / len;
          }
          continue;
        }
        if (!hit.hit() || hit.distance_m < config.min_range_m || hit.distance_m > max_range) continue;
        double measured = hit.distance_m;
        if (config.range_noise_sigma_m > 0.0 || config.dropout_probability > 0.0) {
          const PixelRandom rnd = detail::pixel_random_keyed(key, i);
          if (rnd.uniform < config.dropout_probability) continue;
          measured += config.range_noise_sigma_m * rnd.normal;
        }
        if (measured > 0.0) range[i] = static_cast<float>(measured);
      }
    }
  };

  // Rows in contiguous blocks, one per thread; the per-pixel random stream makes the result the same
  // for any split.
  const int rows = geometry->rows;
  const int workers = std::clamp(threads_, 1, std::max(rows, 1));
  const std::size_t cols = static_cast<std::size_t>(geometry->cols);
  const auto block = [&](int k) {
    return static_cast<std::size_t>(static_cast<long long>(rows) * k / workers) * cols;
  };
  // A thread that cannot be started (std::system_error: no address space for its stack, a thread limit)
  // or a pool that cannot be allocated must not end the process: the blocks without a thread are
  // computed on the calling thread, so the frame is the same, only slower. An exception inside a block
  // (bad_alloc in a ray caster) is carried back and becomes a status, never std::terminate.
  std::vector<std::thread> pool;
  std::vector<std::exception_ptr> errors(static_cast<std::size_t>(workers));
  const auto run_block = [&](int k) noexcept {
    try {
      work(block(k), block(k + 1));
    } catch (...) {
      errors[static_cast<std::size_t>(k)] = std::current_exception();
    }
  };
  int started = 1;  // blocks 1 .. started - 1 run on pool threads
  try {
    pool.reserve(static_cast<std::size_t>(workers - 1));
    for (; started < workers; ++started) pool.emplace_back(run_block, started);
  } catch (const std::exception&) {
    // started is the first block without a thread.
  }
  run_block(0);
  for (int k = started; k < workers; ++k) run_block(k);
  for (auto& th : pool) th.join();
  for (const auto& e : errors) {
    if (!e) continue;
    try {
      std::rethrow_exception(e);
    } catch (const std::exception& x) {
      return fail<sensor::Frame>(Status::internal_error, std::string("simulate: ray casting failed: ") + x.what());
    } catch (...) {
      return fail<sensor::Frame>(Status::internal_error, "simulate: ray casting failed");
    }
  }

  if (calibrated) apply_calibrated(*geometry, config, key, cal_hit, cal_cos, range);
  if (pixels) {
    pixels->true_range_m = std::move(true_range);
    pixels->surface = std::move(surface);
  }
  const auto timestamp = static_cast<std::int64_t>(frame_index) * config.frame_period_ns;
  auto frame = sensor::frame_from_ranges(geometry, std::move(range), pose, timestamp);
  if (!frame) return fail<sensor::Frame>(Status::invalid_argument, "simulate: " + frame.message);
  return succeed(std::move(frame).value());
}

}  // namespace manhole::sim
