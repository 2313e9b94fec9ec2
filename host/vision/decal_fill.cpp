#include "host/vision/decal_fill.hpp"

#include <algorithm>
#include <cstddef>
#include <cstdlib>
#include <cstring>

#include "host/vision/simd_dispatch.hpp"

namespace ge::vision {

namespace {

// 255 where the pixel is a member candidate (DecalFiller::fill()), else 0: branch-free
// (bitwise &, not &&) so that the loop vectorises.
GE_VECTOR_CLONES void match_row(const std::uint8_t* __restrict yr,
                                const std::uint8_t* __restrict ur,
                                const std::uint8_t* __restrict vr,
                                const std::uint8_t* __restrict mask,
                                const std::uint8_t* __restrict label, int w, std::uint8_t ys,
                                std::uint8_t us, std::uint8_t vs, ColourTolerance tol,
                                std::uint8_t first, std::uint8_t* __restrict out) noexcept {
  for (int x = 0; x < w; ++x) {
    const int in = (mask[x] == 0) & (label[x] < first) & (abs_diff(yr[x], ys) <= tol.luma) &
                   (abs_diff(ur[x], us) <= tol.chroma) & (abs_diff(vr[x], vs) <= tol.chroma);
    out[x] = static_cast<std::uint8_t>(-in);
  }
}

// Of count pixels: those not labelled id (n) and those of them that are floor (f), in a loop
// the compiler vectorises.
GE_VECTOR_CLONES void border_counts(const std::uint8_t* __restrict label,
                                    const std::uint8_t* __restrict mask, int count, std::uint8_t id,
                                    std::uint32_t& n, std::uint32_t& f) noexcept {
  std::uint32_t nn = 0;
  std::uint32_t ff = 0;
  for (int x = 0; x < count; ++x) {
    const std::uint32_t other = label[x] != id ? 1U : 0U;
    nn += other;
    ff += other & (mask[x] != 0 ? 1U : 0U);
  }
  n = nn;
  f = ff;
}

// Scans of a row of match flags (0 or 255), eight flags a word where they are uniform.
// The first x in [x, end) whose flag is set, else end.
int next_set(const std::uint8_t* m, int x, int end) noexcept {
  while (x + 8 <= end) {
    std::uint64_t word;
    std::memcpy(&word, m + x, 8);
    if (word != 0) break;
    x += 8;
  }
  while (x < end && m[x] == 0) ++x;
  return x;
}
// The first x in [x, end) whose flag is clear, else end.
int next_clear(const std::uint8_t* m, int x, int end) noexcept {
  while (x + 8 <= end) {
    std::uint64_t word;
    std::memcpy(&word, m + x, 8);
    if (word != ~std::uint64_t{0}) break;
    x += 8;
  }
  while (x < end && m[x] != 0) ++x;
  return x;
}

}  // namespace

DecalFiller::DecalFiller(int width, int height)
    : width_(width),
      height_(height),
      label_(static_cast<std::size_t>(width) * static_cast<std::size_t>(height)),
      // A row holds at most (w + 1) / 2 runs; each run is pushed at most once per
      // neighbouring row, so w * h / 2 + h bounds the stack and the region alike.
      stack_(static_cast<std::size_t>(width) * static_cast<std::size_t>(height) / 2 +
             static_cast<std::size_t>(height) + 16),
      region_(stack_.size()),
      match_(label_.size()),
      row_ready_(static_cast<std::size_t>(height)),
      col_top_(static_cast<std::size_t>(width)),
      col_bottom_(static_cast<std::size_t>(width)) {}

void DecalFiller::begin_frame() noexcept {
  frame_first_ = next_;
}

DecalResult DecalFiller::fill(const ConstPlaneView& y, const ConstPlaneView& u,
                              const ConstPlaneView& v, ImagePoint seed, const DecalRule& rule,
                              const PlaneView& mask) noexcept {
  if (seed.x < 0 || seed.y < 0 || seed.x >= width_ || seed.y >= height_) return {};
  if (mask.row(seed.y)[seed.x] != 0) return {};
  // A seed inside a candidate judged earlier this frame: already decided.
  if (label_row(seed.y)[seed.x] >= frame_first_) return {};
  const DecalColour c{y.row(seed.y)[seed.x], u.row(seed.y)[seed.x], v.row(seed.y)[seed.x]};
  return grow(y, u, v, seed, c, rule, mask);
}

DecalResult DecalFiller::refill(const ConstPlaneView& y, const ConstPlaneView& u,
                                const ConstPlaneView& v, ImagePoint point, DecalColour colour,
                                int probe_rows, const DecalRule& rule,
                                const PlaneView& mask) noexcept {
  if (point.x < 0 || point.x >= width_) return {};
  for (int k = 0; k <= 2 * probe_rows; ++k) {
    // k = 0, 1, 2, 3, 4, ...: rows +0, +1, -1, +2, -2, ...
    const int row = point.y + ((k & 1) != 0 ? (k + 1) / 2 : -(k / 2));
    if (row < 0 || row >= height_) continue;
    const int x = point.x;
    const bool member = mask.row(row)[x] == 0 && label_row(row)[x] < frame_first_ &&
                        abs_diff(y.row(row)[x], colour.y) <= rule.tol.luma &&
                        abs_diff(u.row(row)[x], colour.u) <= rule.tol.chroma &&
                        abs_diff(v.row(row)[x], colour.v) <= rule.tol.chroma;
    if (member) return grow(y, u, v, ImagePoint{x, row}, colour, rule, mask);
  }
  return {};
}

DecalResult DecalFiller::grow(const ConstPlaneView& y, const ConstPlaneView& u,
                              const ConstPlaneView& v, ImagePoint seed, DecalColour colour,
                              const DecalRule& rule, const PlaneView& mask) noexcept {
  DecalResult res;
  const int w = width_;
  const int h = height_;
  if (next_ == 255) {
    // Ids are used up: forget every label (accepted candidates are in the mask already; a
    // rejected one seeded again is judged again, with the same outcome).
    std::fill(label_.begin(), label_.end(), std::uint8_t{0});
    frame_first_ = 1;
    next_ = 1;
  }
  const std::uint8_t id = next_++;
  const std::uint8_t first = frame_first_;
  const std::uint8_t ys = colour.y;
  const std::uint8_t us = colour.u;
  const std::uint8_t vs = colour.v;
  // A member candidate is not floor in the mask, not in a candidate judged this frame, and
  // within tol of the seed's colour. The test is made for a whole row when the fill first
  // reaches it (a loop the compiler vectorises) and looked up per pixel after that; the
  // mask does not change during the fill, and labelling a span clears its pixels here.
  std::fill_n(row_ready_.begin(), h, std::uint8_t{0});
  auto match_row_of = [&](int row) {
    std::uint8_t* const m = match_.data() + static_cast<std::ptrdiff_t>(row) * w;
    if (row_ready_[static_cast<std::size_t>(row)] == 0) {
      match_row(y.row(row), u.row(row), v.row(row), mask.row(row), label_row(row), w, ys, us, vs,
                rule.tol, first, m);
      row_ready_[static_cast<std::size_t>(row)] = 1;
    }
    return m;
  };

  // Span fill, as RegionFiller: extend a span along its row, label it, queue the runs of
  // member pixels above and below. Every labelled span is recorded for the test.
  std::size_t top = 0;
  std::size_t spans = 0;
  std::uint32_t added = 0;
  int top_row = seed.y;
  stack_[top++] = Span{static_cast<std::int16_t>(seed.x), static_cast<std::int16_t>(seed.x),
                       static_cast<std::int16_t>(seed.y)};
  while (top > 0) {
    const Span s = stack_[--top];
    int x0 = s.x0;
    const int x1 = s.x1;
    const int row = s.y;
    std::uint8_t* const m = match_row_of(row);
    x0 = next_set(m, x0, x1 + 1);
    if (x0 > x1) continue;
    const int l = start_of_set_run(m, x0);
    const int r = next_clear(m, x0, w) - 1;
    added += static_cast<std::uint32_t>(r - l + 1);
    std::fill(label_row(row) + l, label_row(row) + r + 1, id);
    std::fill(m + l, m + r + 1, std::uint8_t{0});
    if (added > rule.max_pixels || spans == region_.size() || top + 3 > stack_.size()) {
      // Not a decal (or, impossibly with the bounds above, out of room): judged, dropped.
      res.pixels = added;
      res.too_large = true;
      return res;
    }
    top_row = std::min(top_row, row);
    region_[spans++] = Span{static_cast<std::int16_t>(l), static_cast<std::int16_t>(r),
                            static_cast<std::int16_t>(row)};
    if (x1 > r + 1) {
      stack_[top++] = Span{static_cast<std::int16_t>(r + 2), static_cast<std::int16_t>(x1),
                           static_cast<std::int16_t>(row)};
    }
    for (const int ny : {row - 1, row + 1}) {
      if (ny < 0 || ny >= h) continue;
      const std::uint8_t* const mn = match_row_of(ny);
      int x = l;
      while (x <= r) {
        x = next_set(mn, x, r + 1);
        if (x > r) break;
        const int run0 = x;
        x = next_clear(mn, x, r + 1);
        if (top == stack_.size()) {
          res.pixels = added;
          res.too_large = true;
          return res;
        }
        stack_[top++] = Span{static_cast<std::int16_t>(run0), static_cast<std::int16_t>(x - 1),
                             static_cast<std::int16_t>(ny)};
      }
    }
  }
  res.pixels = added;
  if (top_row < rule.min_row) {
    // Reaches above the rows the rule allows (DecalRule::min_row): judged, refused.
    res.too_high = true;
    return res;
  }
  if (rule.band_depth_q8 > 0) {
    // Thin in every column (DecalRule::band_depth_q8): the extent per column over the spans.
    for (std::size_t k = 0; k < spans; ++k) {
      const Span s = region_[k];
      std::fill(col_top_.begin() + s.x0, col_top_.begin() + s.x1 + 1, std::int16_t{INT16_MAX});
      std::fill(col_bottom_.begin() + s.x0, col_bottom_.begin() + s.x1 + 1, std::int16_t{-1});
    }
    for (std::size_t k = 0; k < spans; ++k) {
      const Span s = region_[k];
      for (int x = s.x0; x <= s.x1; ++x) {
        col_top_[static_cast<std::size_t>(x)] =
            std::min(col_top_[static_cast<std::size_t>(x)], s.y);
        col_bottom_[static_cast<std::size_t>(x)] =
            std::max(col_bottom_[static_cast<std::size_t>(x)], s.y);
      }
    }
    for (std::size_t k = 0; k < spans; ++k) {
      const Span s = region_[k];
      for (int x = s.x0; x <= s.x1; ++x) {
        const std::int64_t t = col_top_[static_cast<std::size_t>(x)];
        const std::int64_t rows = col_bottom_[static_cast<std::size_t>(x)] - t + 1;
        if (rows * 256 > static_cast<std::int64_t>(rule.band_depth_q8) *
                             (t - std::int64_t{rule.band_horizon_row})) {
          res.too_thick = true;
          return res;
        }
      }
    }
  }

  // The border: left and right of each span (never members: a span is a maximal run), and
  // the non-member pixels above and below it.
  std::uint32_t border = 0, border_floor = 0, above = 0, above_floor = 0;
  for (std::size_t k = 0; k < spans; ++k) {
    const Span s = region_[k];
    const std::uint8_t* m = mask.row(s.y);
    if (s.x0 > 0) {
      ++border;
      border_floor += m[s.x0 - 1] != 0 ? 1U : 0U;
    }
    if (s.x1 + 1 < w) {
      ++border;
      border_floor += m[s.x1 + 1] != 0 ? 1U : 0U;
    }
    for (const int ny : {s.y - 1, s.y + 1}) {
      if (ny < 0 || ny >= h) continue;
      const std::uint8_t* lr = label_row(ny);
      const std::uint8_t* mr = mask.row(ny);
      std::uint32_t n = 0, f = 0;
      border_counts(lr + s.x0, mr + s.x0, s.x1 - s.x0 + 1, id, n, f);
      border += n;
      border_floor += f;
      if (ny < s.y) {
        above += n;
        above_floor += f;
      }
    }
  }
  res.border = border;
  res.border_floor = border_floor;
  res.top = above;
  res.top_floor = above_floor;
  // The foot test (decal_fill.hpp): the candidate's rows in the seed's column, below and
  // above the seed, against foot_q8 of the rows from the horizon to its bottom there.
  bool foot = true;
  if (rule.foot_q8 > 0 && rule.horizon_row != DecalRule::kNoHorizon) {
    int lo = seed.y, hi = seed.y;
    for (std::size_t k = 0; k < spans; ++k) {
      const Span s = region_[k];
      if (s.x0 <= seed.x && seed.x <= s.x1) {
        lo = std::min<int>(lo, s.y);
        hi = std::max<int>(hi, s.y);
      }
    }
    const std::int64_t below = hi - seed.y, above_rows = seed.y - lo;
    const std::int64_t span = std::max<std::int64_t>(0, std::int64_t{hi} - rule.horizon_row);
    foot = below * 256 <= static_cast<std::int64_t>(rule.foot_q8) * span && above_rows > below;
  }
  res.foot = foot;
  const std::uint32_t min_all = foot ? rule.min_enclosed_q8 : rule.open_enclosed_q8;
  const std::uint32_t min_top = foot ? rule.min_top_enclosed_q8 : rule.open_top_enclosed_q8;
  // Both shares in Q8, by cross-multiplication (no division). Nothing counted (the region
  // fills the view's edge): no evidence of floor around it, so not a decal.
  const bool enclosed = border > 0 && border_floor * 256 >= min_all * border;
  const bool top_enclosed = above == 0 || above_floor * 256 >= min_top * above;
  if (!enclosed || !top_enclosed) return res;
  // Accepted: into the mask, and the kept point for refill() (decal_fill.hpp) found on the
  // way, the centroid's coordinates rounded down (sums of x over a span in closed form).
  std::uint64_t sum_x = 0, sum_y = 0;
  for (std::size_t k = 0; k < spans; ++k) {
    const Span s = region_[k];
    std::fill(mask.row(s.y) + s.x0, mask.row(s.y) + s.x1 + 1, std::uint8_t{255});
    const auto len = static_cast<std::uint64_t>(s.x1 - s.x0 + 1);
    sum_x += static_cast<std::uint64_t>(s.x0 + s.x1) * len / 2;
    sum_y += static_cast<std::uint64_t>(s.y) * len;
  }
  const auto cx = static_cast<int>(sum_x / added);
  const auto cy = static_cast<int>(sum_y / added);
  std::int64_t best = -1;
  for (std::size_t k = 0; k < spans; ++k) {
    const Span s = region_[k];
    const int px = std::clamp(cx, static_cast<int>(s.x0), static_cast<int>(s.x1));
    const std::int64_t dx = px - cx, dy = s.y - cy;
    const std::int64_t d = dx * dx + dy * dy;
    if (best < 0 || d < best ||
        (d == best && (s.y < res.kept.y || (s.y == res.kept.y && px < res.kept.x)))) {
      best = d;
      res.kept = ImagePoint{px, s.y};
    }
  }
  res.colour = colour;
  res.accepted = true;
  return res;
}

}  // namespace ge::vision
