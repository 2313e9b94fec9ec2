#include "host/vision/region_fill.hpp"

#include <algorithm>
#include <cstdlib>
#include <cstring>

#include "host/vision/simd_dispatch.hpp"

namespace ge::vision {

RegionFiller::RegionFiller(int width, int height)
    : width_(width),
      height_(height),
      // Each pixel row can push at most one span per run of pixels, so w*h/2 + h bounds it;
      // a row has at most (w + 1) / 2 runs.
      stack_(static_cast<std::size_t>(width) * static_cast<std::size_t>(height) / 2 +
             static_cast<std::size_t>(height) + 16),
      runs_(static_cast<std::size_t>((width + 1) / 2) * static_cast<std::size_t>(height) + 1),
      row_start_(static_cast<std::size_t>(height) + 1),
      parent_(runs_.size()),
      seeded_(runs_.size()),
      match_(static_cast<std::size_t>(width) * static_cast<std::size_t>(height)),
      row_ready_(static_cast<std::size_t>(height)) {}

std::uint32_t RegionFiller::find(std::uint32_t i) noexcept {
  while (parent_[i] != i) {
    parent_[i] = parent_[parent_[i]];  // path halving
    i = parent_[i];
  }
  return i;
}

namespace {

// First index >= x in [x, w) whose byte is (set ? non-zero : zero). Uniform stretches are
// skipped 64 bytes at a time (an OR and an AND over them, which the compiler turns into a
// few vector instructions), then 8 at a time; the masks' runs are long, so most of a row
// goes by in a handful of steps. A byte other than 0 or 255 only takes the slower steps.
template <bool kSet>
int scan_for(const std::uint8_t* row, int x, int w) noexcept {
  // One reduction per block: the OR when looking for a set byte, the AND for a clear one.
  while (x + 64 <= w) {
    std::uint8_t acc = kSet ? 0 : 255;
    for (int k = 0; k < 64; ++k)
      acc = static_cast<std::uint8_t>(kSet ? acc | row[x + k] : acc & row[x + k]);
    if (kSet ? acc != 0 : acc != 255) break;
    x += 64;
  }
  while (x + 8 <= w) {
    std::uint64_t word;
    std::memcpy(&word, row + x, 8);
    if (kSet ? word != 0 : word != ~std::uint64_t{0}) break;
    x += 8;
  }
  while (x < w && (row[x] != 0) != kSet) ++x;
  return x;
}

int scan(const std::uint8_t* row, int x, int w, bool set) noexcept {
  return set ? scan_for<true>(row, x, w) : scan_for<false>(row, x, w);
}

// 255 where the pixel is not visited and its Y, U and V are each within the tolerance of
// the seed's, else 0: one row at a time, in a loop the compiler vectorises.
GE_VECTOR_CLONES void match_row(const std::uint8_t* __restrict yr,
                                const std::uint8_t* __restrict ur,
                                const std::uint8_t* __restrict vr,
                                const std::uint8_t* __restrict visited, int w, std::uint8_t ys,
                                std::uint8_t us, std::uint8_t vs, ColourTolerance tol,
                                std::uint8_t* __restrict out) noexcept {
  // Branch-free (bitwise &, not &&) so that the loop vectorises.
  for (int x = 0; x < w; ++x) {
    const int in = (visited[x] == 0) & (abs_diff(yr[x], ys) <= tol.luma) &
                   (abs_diff(ur[x], us) <= tol.chroma) & (abs_diff(vr[x], vs) <= tol.chroma);
    out[x] = static_cast<std::uint8_t>(-in);
  }
}

}  // namespace

// Span fill: take a span, extend it left and right along the row while the pixels are
// inside, mark it, and queue the runs of inside pixels directly above and below it.
// row_of(y) gives row y's inside flags (non-zero: inside), which mark() clears, so every
// test is a byte look-up and the runs are found with the word-wide scans.
template <typename RowOf, typename Mark>
std::uint32_t RegionFiller::fill(int sx, int sy, int w, int h, RowOf&& row_of, Mark&& mark,
                                 std::uint32_t max_pixels) noexcept {
  if (row_of(sy)[sx] == 0) return 0;
  std::size_t top = 0;
  std::uint32_t added = 0;
  stack_[top++] = Span{static_cast<std::int16_t>(sx), static_cast<std::int16_t>(sx),
                       static_cast<std::int16_t>(sy)};
  while (top > 0) {
    const Span s = stack_[--top];
    int x0 = s.x0;
    const int x1 = s.x1;
    const int y = s.y;
    std::uint8_t* const m = row_of(y);
    // The queued run start may have been taken by another span meanwhile: find the first
    // pixel still inside within the run.
    if (m[x0] == 0) {
      x0 = scan(m, x0, x1 + 1, true);
      if (x0 > x1) continue;
    }
    const int l = start_of_set_run(m, x0);
    const int r = scan(m, x0, w, false) - 1;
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
      const std::uint8_t* const mn = row_of(ny);
      int x = l;
      while (x <= r) {
        x = scan(mn, x, r + 1, true);
        if (x > r) break;
        const int run0 = x;
        x = scan(mn, x, r + 1, false);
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
  const int w = y.width;
  const int h = y.height;
  if (seed.x < 0 || seed.y < 0 || seed.x >= w || seed.y >= h) return 0;
  if (w > width_ || h > height_) {
    overflowed_ = true;
    return 0;
  }
  const std::uint8_t ys = y.row(seed.y)[seed.x];
  const std::uint8_t us = u.row(seed.y)[seed.x];
  const std::uint8_t vs = v.row(seed.y)[seed.x];
  // Each row's inside flags are computed when the fill first reaches it (visited is as the
  // earlier calls left it: this call marks a row only after reading it).
  std::fill_n(row_ready_.begin(), h, std::uint8_t{0});
  auto row_of = [&](int row) {
    std::uint8_t* m = match_.data() + static_cast<std::ptrdiff_t>(row) * w;
    if (row_ready_[static_cast<std::size_t>(row)] == 0) {
      match_row(y.row(row), u.row(row), v.row(row), visited.row(row), w, ys, us, vs, tol, m);
      row_ready_[static_cast<std::size_t>(row)] = 1;
    }
    return m;
  };
  auto mark = [&](int x0, int x1, int row) {
    std::fill(match_.data() + static_cast<std::ptrdiff_t>(row) * w + x0,
              match_.data() + static_cast<std::ptrdiff_t>(row) * w + x1 + 1, std::uint8_t{0});
    std::fill(visited.row(row) + x0, visited.row(row) + x1 + 1, std::uint8_t{1});
    std::fill(out.row(row) + x0, out.row(row) + x1 + 1, std::uint8_t{255});
  };
  return fill(seed.x, seed.y, w, h, row_of, mark, max_pixels);
}

std::uint32_t RegionFiller::keep_connected(const ConstPlaneView& mask, const ConstPlaneView& seeds,
                                           std::uint8_t min_seed, const PlaneView& out,
                                           std::pair<int, int> seed_rows) noexcept {
  overflowed_ = false;
  const int w = mask.width;
  const int h = mask.height;
  if (w > width_ || h > height_) {
    for (int y = 0; y < out.height; ++y) std::fill_n(out.row(y), out.width, std::uint8_t{0});
    overflowed_ = true;
    return 0;
  }
  // 1. Runs of each row, and whether a seed lies in them. The mask is 0/255 from the
  //    classifier; any non-zero byte counts as set.
  std::uint32_t n = 0;
  for (int y = 0; y < h; ++y) {
    row_start_[static_cast<std::size_t>(y)] = n;
    const std::uint8_t* m = mask.row(y);
    const std::uint8_t* sd = seeds.row(y);
    const bool seed_row = y >= seed_rows.first && y < seed_rows.second;
    int x = 0;
    while (x < w) {
      x = scan(m, x, w, true);
      if (x >= w) break;
      const int x1 = scan(m, x, w, false);
      runs_[n] = Run{static_cast<std::int16_t>(x), static_cast<std::int16_t>(x1 - 1)};
      parent_[n] = n;
      std::uint8_t best = 0;
      if (seed_row)
        for (int k = x; k < x1; ++k) best = std::max(best, sd[k]);
      seeded_[n] = seed_row && best >= min_seed ? 1 : 0;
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
  // 3. Write out the seeded components: each output byte once, the gaps and the runs of
  //    unseeded components as 0, the seeded runs as 255.
  std::uint32_t kept = 0;
  for (int y = 0; y < h; ++y) {
    std::uint8_t* o = out.row(y);
    int x = 0;
    for (std::uint32_t i = row_start_[static_cast<std::size_t>(y)];
         i < row_start_[static_cast<std::size_t>(y + 1)]; ++i) {
      if (!seeded_[find(i)]) continue;
      const int x0 = runs_[i].x0;
      const int x1 = runs_[i].x1 + 1;
      std::fill(o + x, o + x0, std::uint8_t{0});
      std::fill(o + x0, o + x1, std::uint8_t{255});
      kept += static_cast<std::uint32_t>(x1 - x0);
      x = x1;
    }
    std::fill(o + x, o + w, std::uint8_t{0});
  }
  return kept;
}

}  // namespace ge::vision
