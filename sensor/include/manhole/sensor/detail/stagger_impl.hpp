// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Template bodies of stagger/destagger (any pixel type). Wrong sizes give an empty vector.
// The direction was checked against ouster-sdk (ouster_client/include/ouster/impl/lidar_scan_impl.h,
// destagger): offset = (shift + w) % w; out.row(u).segment(offset, w - offset) = in.row(u).segment(0, ...),
// i.e. out(r, (c + shift) mod w) = in(r, c); stagger is the same with -shift.

#include <cstddef>
#include <vector>

namespace manhole::sensor {

namespace detail {
inline std::size_t wrap(long long c, int cols) {
  const long long w = cols;
  return static_cast<std::size_t>(((c % w) + w) % w);
}
template <class T>
std::vector<T> roll_rows(const std::vector<T>& in, int rows, int cols, const std::vector<int>& shift, int sign) {
  if (rows <= 0 || cols <= 0 || in.size() != static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols) ||
      shift.size() != static_cast<std::size_t>(rows)) {
    return {};
  }
  std::vector<T> out(in.size());
  for (int r = 0; r < rows; ++r) {
    const std::size_t base = static_cast<std::size_t>(r) * static_cast<std::size_t>(cols);
    const long long s = sign * static_cast<long long>(shift[static_cast<std::size_t>(r)]);
    for (int c = 0; c < cols; ++c) out[base + wrap(c + s, cols)] = in[base + static_cast<std::size_t>(c)];
  }
  return out;
}
}  // namespace detail

template <class T>
std::vector<T> destagger(const std::vector<T>& staggered, int rows, int cols, const std::vector<int>& shift) {
  return detail::roll_rows(staggered, rows, cols, shift, +1);
}
template <class T>
std::vector<T> stagger(const std::vector<T>& destaggered, int rows, int cols, const std::vector<int>& shift) {
  return detail::roll_rows(destaggered, rows, cols, shift, -1);
}

}  // namespace manhole::sensor
