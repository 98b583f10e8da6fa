// SPDX-License-Identifier: GPL-3.0-or-later
#include "prepare.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>

namespace manhole::detection::detail {
namespace {

std::string describe_first_problem(const sensor::Frame& f) {
  const std::size_t n = f.size();
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t vld = f.valid[i];
    if (vld == 0) continue;
    std::ostringstream os;
    if (vld != 1) {
      os << "frame: valid[" << i << "] is neither 0 nor 1";
      return os.str();
    }
    const float r = f.range_m[i];
    const auto& p = f.xyz[i];
    if (!(r > 0.0f) || !std::isfinite(r) || !std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.z())) {
      os << "frame: pixel (" << i / static_cast<std::size_t>(f.cols) << ", " << i % static_cast<std::size_t>(f.cols)
         << ") is valid but its range or point is not finite and positive";
      return os.str();
    }
  }
  return "frame: a pixel is not well formed";  // not reached: the fast pass found one
}

// One row. A plain loop with a branch per pixel measured faster here than a branch-free one that GCC
// vectorises at -O3 (0.33 against 0.52 ms in one run of a 64 x 1024 frame on a loaded machine): the
// table lookup is a gather either way, and the vector version pays for de-interleaving the points.
// `Masked` picks the mask test at compile time.
template <bool Masked>
void prepare_row(std::size_t base, int W, const std::uint8_t* valid, const float* ranges, const Eigen::Vector3f* points,
                 const std::uint8_t* mask, const std::uint8_t* lut, float lut_scale, float last, std::uint8_t* row,
                 std::uint8_t* usable, std::uint32_t& bad, int& count) noexcept {
  for (int col = 0; col < W; ++col) {
    const std::size_t i = base + static_cast<std::size_t>(col);
    const std::uint8_t vld = valid[i];
    std::uint8_t v = 255;
    std::uint8_t use = 0;
    if (vld != 0) {
      const float range = ranges[i];
      const Eigen::Vector3f& p = points[i];
      // One test for all four values: a NaN or inf in any makes the sum non-finite.
      if (vld != 1 || !(range > 0.0f) || !std::isfinite(range + p.x() + p.y() + p.z())) {
        bad = 1;
        return;
      }
      if (!Masked || mask[i] == 0) {
        use = 1;
        const float q = range * lut_scale;
        v = q >= last ? lut[static_cast<std::size_t>(last)] : lut[static_cast<std::size_t>(q)];
      }
    }
    usable[i] = use;
    count += use;
    row[col] = v;
  }
}

}  // namespace

Prepared prepare_pixels(const sensor::Frame& f, const std::uint8_t* mask, const std::uint8_t* lut, std::size_t lut_size,
                        float lut_scale, int pad, std::uint8_t* image, std::size_t image_step,
                        std::uint8_t* usable) noexcept {
  Prepared out;
  const int H = f.rows;
  const int W = f.cols;
  const Eigen::Vector3f* const xyz = f.xyz.data();
  const float last = static_cast<float>(lut_size - 1);
  std::uint32_t bad = 0;
  int count = 0;
  for (int r = 0; r < H; ++r) {
    std::uint8_t* const row = image + static_cast<std::size_t>(r) * image_step;
    const std::size_t base = static_cast<std::size_t>(r) * static_cast<std::size_t>(W);
    if (mask != nullptr)
      prepare_row<true>(base, W, f.valid.data(), f.range_m.data(), xyz, mask, lut, lut_scale, last, row, usable, bad, count);
    else
      prepare_row<false>(base, W, f.valid.data(), f.range_m.data(), xyz, mask, lut, lut_scale, last, row, usable, bad, count);
    if (bad != 0) break;
    if (pad > 0) std::memcpy(row + W, row, static_cast<std::size_t>(pad));
  }
  if (bad != 0) {
    try {
      out.problem = describe_first_problem(f);
    } catch (...) {
      out.problem = "frame: a pixel is not well formed (and no memory to say which)";
    }
    return out;
  }
  out.usable = count;
  return out;
}

int fill_isolated_holes(int rows, int cols, bool wraps, int pad, int min_neighbours, const std::uint8_t* usable,
                        std::uint8_t* filled, std::uint8_t* image, std::size_t image_step) noexcept {
  const auto W = static_cast<std::size_t>(cols);
  // Only the entries of pixels without a usable return are written (FrameView::hole reads no other):
  // the first and last rows are never filled, and a row whose every pixel returns is skipped whole.
  if (rows > 0) {
    std::memset(filled, 0, W);
    std::memset(filled + (static_cast<std::size_t>(rows) - 1) * W, 0, W);
  }
  int count = 0;
  for (int r = 1; r + 1 < rows; ++r) {
    const std::size_t base = static_cast<std::size_t>(r) * W;
    const std::uint8_t* const u = usable + base;
    if (std::memchr(u, 0, W) == nullptr) continue;  // the common row: every pixel has a return
    const std::uint8_t* const rows3[3] = {image + (static_cast<std::size_t>(r) - 1) * image_step,
                                          image + static_cast<std::size_t>(r) * image_step,
                                          image + (static_cast<std::size_t>(r) + 1) * image_step};
    const std::uint8_t* const use3[3] = {u - W, u, u + W};
    for (int c = 0; c < cols; ++c) {
      if (u[c] != 0) continue;
      filled[base + static_cast<std::size_t>(c)] = 0;
      int left = c - 1, right = c + 1;
      if (wraps) {
        if (left < 0) left = cols - 1;
        if (right >= cols) right = 0;
      } else if (left < 0 || right >= cols) {
        continue;
      }
      const int xs[3] = {left, c, right};
      std::uint8_t v[8];
      int k = 0;
      for (int dy = 0; dy < 3; ++dy)
        for (int dx = 0; dx < 3; ++dx) {
          if (dy == 1 && dx == 1) continue;
          if (use3[dy][xs[dx]] != 0) v[k++] = rows3[dy][xs[dx]];
        }
      if (k < min_neighbours) continue;
      for (int a = 1; a < k; ++a)  // at most 8 values: an insertion sort (std::sort trips -Warray-bounds)
        for (int b = a; b > 0 && v[b - 1] > v[b]; --b) std::swap(v[b - 1], v[b]);
      // The original values only: a filled neighbour has no return and is not among them, so the order
      // of the pass does not matter.
      std::uint8_t* const out = image + static_cast<std::size_t>(r) * image_step;
      out[c] = v[k / 2];
      if (c < pad) out[cols + c] = v[k / 2];
      filled[base + static_cast<std::size_t>(c)] = 1;
      ++count;
    }
  }
  return count;
}

}  // namespace manhole::detection::detail
