#include "host/vision/region_fill.hpp"

#include <algorithm>
#include <cstdlib>

namespace ge::vision {

RegionFiller::RegionFiller(int width, int height)
    // Each pixel row can push at most one span per run of pixels, so w*h/2 + h bounds it.
    : stack_(static_cast<std::size_t>(width) * static_cast<std::size_t>(height) / 2 +
             static_cast<std::size_t>(height) + 16) {}

// Span fill: take a span, extend it left and right along the row while inside() holds, mark
// it, and queue the runs of inside() pixels directly above and below it.
template <typename Inside, typename Mark>
std::uint32_t RegionFiller::fill(int sx, int sy, int w, int h, Inside&& inside, Mark&& mark,
                                 std::uint32_t max_pixels) noexcept {
  if (!inside(sx, sy)) return 0;
  std::size_t top = 0;
  std::uint32_t added = 0;
  stack_[top++] = Span{static_cast<std::int16_t>(sx), static_cast<std::int16_t>(sx),
                       static_cast<std::int16_t>(sy)};
  while (top > 0) {
    const Span s = stack_[--top];
    int x0 = s.x0;
    int x1 = s.x1;
    const int y = s.y;
    if (!inside(x0, y)) {
      // The queued run start may have been taken by another span meanwhile: find the first
      // pixel still inside within the run.
      while (x0 <= x1 && !inside(x0, y)) ++x0;
      if (x0 > x1) continue;
    }
    int l = x0;
    while (l > 0 && inside(l - 1, y)) --l;
    int r = x0;
    while (r + 1 < w && inside(r + 1, y)) ++r;
    const std::uint32_t n = static_cast<std::uint32_t>(r - l + 1);
    if (added + n > max_pixels) return added;
    mark(l, r, y);
    added += n;
    // The rest of the original run beyond r is queued again (it may be a separate piece).
    if (x1 > r + 1) {
      if (top == stack_.size()) {
        overflowed_ = true;
        return added;
      }
      stack_[top++] = Span{static_cast<std::int16_t>(r + 2), static_cast<std::int16_t>(x1),
                           static_cast<std::int16_t>(y)};
    }
    for (int ny : {y - 1, y + 1}) {
      if (ny < 0 || ny >= h) continue;
      int x = l;
      while (x <= r) {
        while (x <= r && !inside(x, ny)) ++x;
        if (x > r) break;
        const int run0 = x;
        while (x <= r && inside(x, ny)) ++x;
        if (top == stack_.size()) {
          overflowed_ = true;
          return added;
        }
        stack_[top++] = Span{static_cast<std::int16_t>(run0), static_cast<std::int16_t>(x - 1),
                             static_cast<std::int16_t>(ny)};
      }
    }
  }
  return added;
}

std::uint32_t RegionFiller::grow_similar(const ConstPlaneView& y, const ConstPlaneView& u,
                                         const ConstPlaneView& v, ImagePoint seed,
                                         ColourTolerance tol, std::uint32_t max_pixels,
                                         const PlaneView& visited, const PlaneView& out) noexcept {
  overflowed_ = false;
  if (seed.x < 0 || seed.y < 0 || seed.x >= y.width || seed.y >= y.height) return 0;
  const int ys = y.row(seed.y)[seed.x];
  const int us = u.row(seed.y)[seed.x];
  const int vs = v.row(seed.y)[seed.x];
  auto inside = [&](int x, int row) {
    if (visited.row(row)[x] != 0) return false;
    return std::abs(y.row(row)[x] - ys) <= tol.luma && std::abs(u.row(row)[x] - us) <= tol.chroma &&
           std::abs(v.row(row)[x] - vs) <= tol.chroma;
  };
  auto mark = [&](int x0, int x1, int row) {
    std::fill(visited.row(row) + x0, visited.row(row) + x1 + 1, std::uint8_t{1});
    std::fill(out.row(row) + x0, out.row(row) + x1 + 1, std::uint8_t{255});
  };
  return fill(seed.x, seed.y, y.width, y.height, inside, mark, max_pixels);
}

std::uint32_t RegionFiller::keep_connected(const ConstPlaneView& mask, const ConstPlaneView& seeds,
                                           std::uint8_t min_seed, const PlaneView& out) noexcept {
  overflowed_ = false;
  for (int row = 0; row < out.height; ++row) std::fill_n(out.row(row), out.width, std::uint8_t{0});
  auto inside = [&](int x, int row) { return mask.row(row)[x] != 0 && out.row(row)[x] == 0; };
  auto mark = [&](int x0, int x1, int row) {
    std::fill(out.row(row) + x0, out.row(row) + x1 + 1, std::uint8_t{255});
  };
  std::uint32_t kept = 0;
  const auto unlimited =
      static_cast<std::uint32_t>(mask.width) * static_cast<std::uint32_t>(mask.height);
  for (int row = 0; row < mask.height; ++row) {
    const std::uint8_t* sr = seeds.row(row);
    for (int x = 0; x < mask.width; ++x) {
      if (sr[x] >= min_seed && inside(x, row)) {
        kept += fill(x, row, mask.width, mask.height, inside, mark, unlimited);
      }
    }
  }
  return kept;
}

}  // namespace ge::vision
