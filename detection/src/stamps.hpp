// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Pixel stamps: a pixel belongs to the current rim (or support set) when its stamp equals the current
// generation, so the sets need no clearing between contours. Internal to the detector.
#include <algorithm>
#include <cstdint>
#include <limits>
#include <vector>

namespace manhole::detection::detail {

/// The generation for the next set. When the counter would wrap, the stamps are cleared first, so a
/// stale stamp never equals a new generation, however many contours a frame brings. (Before, the
/// counter was reset only at the start of a frame above 0xFFFF0000: a frame with more than 32 k
/// contours could then wrap to generations that stamps of earlier frames still held.)
inline std::uint32_t next_generation(std::vector<std::uint32_t>& stamp, std::uint32_t& generation) noexcept {
  if (generation == std::numeric_limits<std::uint32_t>::max()) {
    std::fill(stamp.begin(), stamp.end(), 0u);
    generation = 0;
  }
  return ++generation;
}

}  // namespace manhole::detection::detail
