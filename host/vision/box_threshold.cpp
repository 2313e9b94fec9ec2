#include "host/vision/box_threshold.hpp"

#include <algorithm>
#include <cstddef>

#include "host/vision/simd_dispatch.hpp"

namespace ge::vision {

namespace {

constexpr int kMaxSide = 2 * kBoxMaxRadius + 1;

// The row of src at window position pos (clamped into the image: the replicated border).
GE_INLINE const std::uint8_t* clamped_row(const ConstPlaneView& src, int pos) noexcept {
  return src.row(std::clamp(pos, 0, src.height - 1));
}

// The value of a row whose bytes are all equal, else -1. Scores come from a table look-up of
// coarse colour bins, so a wall or the sky often gives rows of one score (0 or 255); such
// rows are found in blocks the compiler vectorises, leaving at the first block that differs.
GE_INLINE int uniform_value(const std::uint8_t* __restrict s, int n) noexcept {
  constexpr int kBlock = 256;  // one OR-reduction per block: rare exits cost little
  const std::uint8_t v = s[0];
  int x = 0;
  for (; x + kBlock <= n; x += kBlock) {
    std::uint8_t d = 0;
    for (int k = 0; k < kBlock; ++k) d = static_cast<std::uint8_t>(d | (s[x + k] ^ v));
    if (d != 0) return -1;
  }
  std::uint8_t d = 0;
  for (; x < n; ++x) d = static_cast<std::uint8_t>(d | (s[x] ^ v));
  return d != 0 ? -1 : v;
}

// Column sums of the window centred on row into c[0 .. n), from scratch.
GE_INLINE void column_sums(const ConstPlaneView& src, int row, int r,
                           std::uint16_t* __restrict c) noexcept {
  const int n = src.width;
  const std::uint8_t* __restrict first = clamped_row(src, row - r);
  for (int x = 0; x < n; ++x) c[x] = first[x];
  for (int pos = row - r + 1; pos <= row + r; ++pos) {
    const std::uint8_t* __restrict s = clamped_row(src, pos);
    for (int x = 0; x < n; ++x) c[x] = static_cast<std::uint16_t>(c[x] + s[x]);
  }
}

// The window moved down a row: the entering row added, the leaving one subtracted, one pass
// (uint16 arithmetic wraps, and the true sums fit, so the result is exact). Returns the
// entering row's uniform_value(), found in the same pass (one OR-reduction per row).
GE_INLINE int roll_column_sums(const std::uint8_t* __restrict enter,
                               const std::uint8_t* __restrict leave, int n,
                               std::uint16_t* __restrict c) noexcept {
  const std::uint8_t v = enter[0];
  std::uint8_t d = 0;
  for (int x = 0; x < n; ++x) {
    c[x] = static_cast<std::uint16_t>(c[x] + enter[x] - leave[x]);
    d = static_cast<std::uint8_t>(d | (enter[x] ^ v));
  }
  return d != 0 ? -1 : v;
}

// The horizontal window of side column sums centred on each x and the threshold. c[-r .. 0)
// and c[n .. n + r) are pads of any value: the whole row goes in a fixed window the compiler
// unrolls and vectorises (a width that is a multiple of the vector leaves no scalar tail),
// then the r columns at each edge, where the window is clamped, are redone one at a time.
// (Pads written with the edge sums before the vector loads would stall those loads: a store
// forwarded into a wider load, on every row.)
// own is the window's centre row of src, whose values must reach min_own too.
template <int Side>
GE_INLINE void window_threshold(const std::uint16_t* __restrict c, int n, std::uint16_t need,
                                const std::uint8_t* __restrict own, std::uint8_t min_own,
                                std::uint8_t* __restrict out) noexcept {
  constexpr int r = Side / 2;
  const std::uint16_t* __restrict w = c - r;
  for (int x = 0; x < n; ++x) {
    std::uint16_t s = 0;
#pragma GCC unroll 9
    for (int k = 0; k < Side; ++k) s = static_cast<std::uint16_t>(s + w[x + k]);
    out[x] = (s >= need) & (own[x] >= min_own) ? 255 : 0;
  }
  auto edge = [&](int x) {
    std::uint16_t s = 0;
    for (int k = -r; k <= r; ++k) {
      s = static_cast<std::uint16_t>(s + c[std::clamp(x + k, 0, n - 1)]);
    }
    out[x] = s >= need && own[x] >= min_own ? 255 : 0;
  };
  const int lo = std::min(r, n);
  const int hi = std::max(lo, n - r);
  for (int x = 0; x < lo; ++x) edge(x);
  for (int x = hi; x < n; ++x) edge(x);
}

}  // namespace

// One pass per row: the column sums of the window roll down the image (the entering row
// added, the leaving row subtracted), then the horizontal window and the threshold. A window
// whose rows are each of one value has a known sum (side x the sum of the row values) and
// its output row is a fill; the column sums are rebuilt when the next mixed window comes.
// The own-score test (min_own) reads the centre row in the same loop, so the scores are read
// once (it was a second pass over scores and mask in the segmenter).
GE_VECTOR_CLONES void box_mean_threshold(const ConstPlaneView& src, int radius, std::uint8_t t,
                                         const PlaneView& dst, std::span<std::uint16_t> scratch,
                                         std::uint8_t min_own) noexcept {
  const int r = std::clamp(radius, 0, kBoxMaxRadius);
  const int n = src.width;
  const int h = src.height;
  if (n <= 0 || h <= 0 || scratch.size() < box_threshold_scratch(n)) return;
  const int side = 2 * r + 1;
  const int need = static_cast<int>(t) * side * side;
  std::uint16_t* c = scratch.data() + r;
  // The pads the vector window reads at the edges: any value, set once so none is unset.
  std::fill_n(scratch.data(), r, std::uint16_t{0});
  std::fill_n(c + n, r, std::uint16_t{0});

  // Uniform value (or -1) of the row at each window position, a ring indexed by pos mod side.
  int uniform[kMaxSide];
  for (int pos = -r; pos <= r; ++pos) {
    uniform[(pos + kMaxSide) % side] = uniform_value(clamped_row(src, pos), n);
  }
  bool sums_valid = false;
  for (int row = 0; row < h; ++row) {
    if (row > 0) {
      const int enter = row + r;
      const int leave = row - r - 1;
      const int e = std::min(enter, h - 1);
      // Past the bottom the entering row repeats the last one, already measured.
      const int slot = (enter + kMaxSide) % side;
      const int last = (enter - 1 + kMaxSide) % side;
      const std::uint8_t* in = clamped_row(src, e);
      const std::uint8_t* out_row = clamped_row(src, leave);
      if (sums_valid && in != out_row) {
        uniform[slot] = roll_column_sums(in, out_row, n, c);
      } else {
        uniform[slot] = enter > h - 1 && side > 1 ? uniform[last] : uniform_value(in, n);
      }
    }
    std::uint8_t* out = dst.row(row);
    int total = 0;
    bool flat = true;
    for (int k = 0; k < side; ++k) {
      if (uniform[k] < 0) {
        flat = false;
        break;
      }
      total += uniform[k];
    }
    if (flat) {
      const bool own = uniform[(row + kMaxSide) % side] >= min_own;  // the centre row's value
      std::fill_n(out, n, static_cast<std::uint8_t>(total * side >= need && own ? 255 : 0));
      sums_valid = false;
      continue;
    }
    if (!sums_valid) {
      column_sums(src, row, r, c);
      sums_valid = true;
    }
    const auto need16 = static_cast<std::uint16_t>(need);
    const std::uint8_t* own = src.row(row);
    switch (r) {
      case 0: window_threshold<1>(c, n, need16, own, min_own, out); break;
      case 1: window_threshold<3>(c, n, need16, own, min_own, out); break;
      case 2: window_threshold<5>(c, n, need16, own, min_own, out); break;
      case 3: window_threshold<7>(c, n, need16, own, min_own, out); break;
      default: window_threshold<9>(c, n, need16, own, min_own, out); break;
    }
  }
}

}  // namespace ge::vision
