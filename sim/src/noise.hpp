// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// pixel_random split in its per-frame and per-pixel parts, so that the simulator hashes (seed, frame)
// once per frame: pixel_random(s, f, i) == pixel_random_keyed(frame_key(s, f), i).

#include <manhole/sim/sensor_config.hpp>

#include <cstdint>

namespace manhole::sim::detail {

[[nodiscard]] std::uint64_t frame_key(std::uint64_t seed, std::uint64_t frame_index) noexcept;
[[nodiscard]] PixelRandom pixel_random_keyed(std::uint64_t frame_key, std::uint64_t pixel_index) noexcept;
// Further independent uniforms in [0, 1) of the same pixel: stream 1, 2, ... (stream 0 is PixelRandom::uniform).
[[nodiscard]] double pixel_uniform_keyed(std::uint64_t frame_key, std::uint64_t pixel_index, std::uint64_t stream) noexcept;

}  // namespace manhole::sim::detail
