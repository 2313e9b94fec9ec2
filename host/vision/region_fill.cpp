#include "host/vision/region_fill.hpp"

#include <algorithm>
#include <cstdlib>
#include <cstring>

namespace ge::vision {

RegionFiller::RegionFiller(int width, int height)
    // Each pixel row can push at most one span per run of pixels, so w*h/2 + h bounds it;
    // a row has at most (w + 1) / 2 runs.
    : stack_(static_cast<std::size_t>(width) * static_cast<std::size_t>(height) / 2 +
             static_cast<std::size_t>(height) + 16),
      runs_(static_cast<std::size_t>((width + 1) / 2) * static_cast<std::size_t>(height) + 1),
      row_start_(static_cast<std::size_t>(height) + 1),
      parent_(runs_.size()),
      seeded_(runs_.size()) {}

std::uint32_t RegionFiller::find(std::uint32_t i) noexcept {
  while (parent_[i] != i) {
    parent_[i] = parent_[parent_[i]];  // path halving
    i = parent_[i];
  }
  return i;
}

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

namespace {

// First index >= x in [x, w) whose byte is (set ? non-zero : zero), skipping 8 bytes at a
// time over uniform stretches.
int scan(const std::uint8_t* row, int x, int w, bool set) noexcept {
  while (x + 8 <= w) {
    std::uint64_t word;
    std::memcpy(&word, row + x, 8);
    if (set ? word != 0 : word != ~std::uint64_t{0}) break;
    x += 8;
  }
  while (x < w && (row[x] != 0) != set) ++x;
  return x;
}

}  // namespace

std::uint32_t RegionFiller::keep_connected(const ConstPlaneView& mask, const ConstPlaneView& seeds,
                                           std::uint8_t min_seed, const PlaneView& out) noexcept {
  overflowed_ = false;
  const int w = mask.width;
  const int h = mask.height;
  // 1. Runs of each row, and whether a seed lies in them. The mask is 0/255 from the
  //    classifier; any non-zero byte counts as set.
  std::uint32_t n = 0;
  for (int y = 0; y < h; ++y) {
    row_start_[static_cast<std::size_t>(y)] = n;
    const std::uint8_t* m = mask.row(y);
    const std::uint8_t* sd = seeds.row(y);
    int x = 0;
    while (x < w) {
      x = scan(m, x, w, true);
      if (x >= w) break;
      const int x1 = scan(m, x, w, false);
      runs_[n] = Run{static_cast<std::int16_t>(x), static_cast<std::int16_t>(x1 - 1)};
      parent_[n] = n;
      std::uint8_t best = 0;
      for (int k = x; k < x1; ++k) best = std::max(best, sd[k]);
      seeded_[n] = best >= min_seed ? 1 : 0;
      ++n;
      x = x1;
    }
  }
  row_start_[static_cast<std::size_t>(h)] = n;
  // 2. Join runs of neighbouring rows that share a column (4-connectivity).
  for (int y = 1; y < h; ++y) {
    std::uint32_t a = row_start_[static_cast<std::size_t>(y - 1)];
    const std::uint32_t a_end = row_start_[static_cast<std::size_t>(y)];
    std::uint32_t b = a_end;
    const std::uint32_t b_end = row_start_[static_cast<std::size_t>(y + 1)];
    while (a < a_end && b < b_end) {
      if (runs_[a].x1 >= runs_[b].x0 && runs_[b].x1 >= runs_[a].x0) {
        const std::uint32_t ra = find(a);
        const std::uint32_t rb = find(b);
        if (ra != rb) {
          parent_[rb] = ra;
          seeded_[ra] = static_cast<std::uint8_t>(seeded_[ra] | seeded_[rb]);
        }
      }
      // Advance whichever run ends first; the other may overlap the next one too.
      if (runs_[a].x1 < runs_[b].x1)
        ++a;
      else
        ++b;
    }
  }
  // 3. Write out the seeded components.
  std::uint32_t kept = 0;
  for (int y = 0; y < h; ++y) {
    std::uint8_t* o = out.row(y);
    std::fill_n(o, w, std::uint8_t{0});
    for (std::uint32_t i = row_start_[static_cast<std::size_t>(y)];
         i < row_start_[static_cast<std::size_t>(y + 1)]; ++i) {
      if (!seeded_[find(i)]) continue;
      std::fill(o + runs_[i].x0, o + runs_[i].x1 + 1, std::uint8_t{255});
      kept += static_cast<std::uint32_t>(runs_[i].x1 - runs_[i].x0 + 1);
    }
  }
  return kept;
}

}  // namespace ge::vision
