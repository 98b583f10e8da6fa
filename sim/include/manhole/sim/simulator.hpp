// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// Simulating a frame: every pixel's ray (sensor/ geometry) is moved into the world by the sensor pose,
/// cast against the world (and the robot's occluders), and the measurement model is applied.

#include <manhole/sensor/frame.hpp>
#include <manhole/sensor/sensor_geometry.hpp>
#include <manhole/sim/export.hpp>
#include <manhole/sim/occlusion.hpp>
#include <manhole/sim/ray_caster.hpp>
#include <manhole/sim/sensor_config.hpp>
#include <manhole/sim/status.hpp>
#include <manhole/sim/world.hpp>

#include <Eigen/Geometry>

#include <cstdint>
#include <memory>
#include <vector>

namespace manhole::sim {

/// How the simulator computes (not what it simulates: results never depend on these).
struct MANHOLE_SIM_EXPORT SimulatorConfig {
  Backend backend = Backend::automatic;  ///< Ray-casting index.
  int threads = 0;                       ///< Worker threads per frame (rows split in blocks); 0 = all cores.
};

/// Per-pixel details of one simulated frame, for tests and ground truth.
struct MANHOLE_SIM_EXPORT SimulatedPixels {
  std::vector<double> true_range_m;       ///< Noise-free range of the first hit [m]; ∞ = nothing hit.
  std::vector<std::uint32_t> surface;     ///< Hit surface (world mesh index; occluder hits are
                                          ///< world().mesh().surfaces.size() + occluder surface); max = none.
};

/// A world with its spatial index and the robot's occlusion. Immutable; simulate() is const and may
/// be called from several threads.
class MANHOLE_SIM_EXPORT Simulator {
 public:
  /// Builds the indices. invalid_argument for an invalid frame model or config, unsupported for a
  /// missing backend.
  [[nodiscard]] static Result<Simulator> create(std::shared_ptr<const World> world, RobotOcclusion occlusion = {},
                                                SimulatorConfig config = {});

  /// One frame with the sensor at `pose` (x_world = pose · x_sensor): for pixel i with ray (o, d),
  /// the world ray is (pose · o, R · d); its first hit at true range r (from o, along d), or the
  /// nearer occluder hit, becomes a return unless r < min_range_m, r > max_range_m, the pixel is
  /// masked, or it drops out; the range is r + σ·n (n from pixel_random(seed, frame_index, i)); a
  /// noisy range ≤ 0 is no return. The frame is sensor::frame_from_ranges(geometry, ranges, pose,
  /// frame_index · frame_period_ns). Errors: invalid_argument for a null or invalid geometry, a
  /// non-rigid or non-finite pose, a config that does not validate; size_mismatch for a mask of
  /// another size.
  [[nodiscard]] Result<sensor::Frame> simulate(const std::shared_ptr<const sensor::SensorGeometry>& geometry,
                                               const Eigen::Isometry3d& pose, const SensorConfig& config,
                                               std::uint64_t frame_index = 0,
                                               SimulatedPixels* pixels = nullptr) const;

  [[nodiscard]] const World& world() const noexcept { return *world_; }
  [[nodiscard]] const RayCaster& world_caster() const noexcept { return world_caster_; }
  [[nodiscard]] Backend backend() const noexcept { return world_caster_.backend(); }
  [[nodiscard]] int threads() const noexcept { return threads_; }

 private:
  Simulator(std::shared_ptr<const World> world, RayCaster world_caster, RayCaster occluder_caster,
            OcclusionMask mask, int threads);
  std::shared_ptr<const World> world_;
  RayCaster world_caster_;
  RayCaster occluder_caster_;
  OcclusionMask mask_;
  int threads_ = 1;
};

}  // namespace manhole::sim
