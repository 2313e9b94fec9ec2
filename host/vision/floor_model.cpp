#include "host/vision/floor_model.hpp"

#include <algorithm>
#include <bit>
#include <cstring>

#include "host/vision/simd_dispatch.hpp"

namespace ge::vision {

namespace {

// Histogram copies (HistogramCopies, floor_model.hpp), summed at the end (integer sums: the
// result does not depend on it).
constexpr int kCopies = kHistogramCopies;

// Samples per block when looking for the non-zero weights.
constexpr int kWeightBlock = 16;

constexpr std::size_t kChromaMask = (std::size_t{1} << kCodeChromaBits) - 1;

// colour_code() in byte arithmetic. With the thresholds of floor_model.hpp a cell is
// colourless when it is dark (Y < kDarkBelow: centre luma <= kColourlessMaxLuma) or when its
// chroma centre is the nearest to grey (U >> 3 and V >> 3 both 15 or 16: centre chroma 4)
// and it is bright enough that 30 * 4 < centre luma (Y >= kGreyFrom); any other chroma cell
// has centre chroma >= 12 and 30 * 12 > 255. Checked over every cell at compile time.
constexpr int kDarkBelow = 24;
constexpr int kGreyFrom = 120;
constexpr int kGreyLo = 15 << kChromaShift;  // U, V in [120, 136): cells 15 and 16
constexpr bool byte_rule_is_colourless_cell() {
  for (int yq = 0; yq < 32; ++yq)
    for (int uq = 0; uq < 32; ++uq)
      for (int vq = 0; vq < 32; ++vq) {
        const int y = yq << kLumaShift;
        const bool grey = uq >= 15 && uq <= 16 && vq >= 15 && vq <= 16;
        const bool fast = y < kDarkBelow || (grey && y >= kGreyFrom);
        if (fast != colourless_cell(yq, (uq << 5) | vq)) return false;
      }
  return true;
}
static_assert(byte_rule_is_colourless_cell(), "recheck kDarkBelow, kGreyFrom for new thresholds");

// Code bits: 15..11 luma bin (Y & 0xF8 in the high byte), 10 colourless, 9..5 U >> 3, 4..0
// V >> 3; uint8 lanes the compiler vectorises, no table look-up.
GE_INLINE void code_row(const std::uint8_t* __restrict yr, const std::uint8_t* __restrict ur,
                        const std::uint8_t* __restrict vr, std::uint16_t* __restrict out,
                        int n) noexcept {
  for (int i = 0; i < n; ++i) {
    const std::uint8_t yv = yr[i];
    const std::uint8_t uv = ur[i];
    const std::uint8_t vv = vr[i];
    // Both offsets below 16: their OR is (one compare instead of two).
    const bool grey = static_cast<std::uint8_t>((uv - kGreyLo) | (vv - kGreyLo)) < 16;
    const bool colourless = yv < kDarkBelow || (grey && yv >= kGreyFrom);
    const std::uint8_t hi = static_cast<std::uint8_t>((yv & 0xF8) | (colourless ? 4 : uv >> 6));
    const std::uint8_t lo =
        colourless ? std::uint8_t{0} : static_cast<std::uint8_t>(((uv << 2) & 0xE0) | (vv >> 3));
    out[i] = static_cast<std::uint16_t>((hi << 8) | lo);
  }
}

// The samples of a histogram pass: every step-th pixel of every step-th row whose weight is
// not zero, as (row, x) to code_at(row, x). Indices of a block's non-zero samples are
// gathered without branches; whole blocks of zero weight (most of a seed plane) are skipped
// by a vectorised OR.
// copies: all zero on entry, left all zero.
template <typename CodeAt>
GE_INLINE void accumulate_impl(int width, int height, const ConstPlaneView& seed_weight,
                               FloorHistogram& hist, int step, HistogramCopies& copies,
                               CodeAt code_at) noexcept {
  auto& chroma = copies.chroma;
  auto& luma = copies.luma;
  const std::size_t st = static_cast<std::size_t>(std::max(step, 1));
  std::uint16_t idx[kWeightBlock];
  // Samples go to the copies in turn, four at a time with the copy fixed per slot (its
  // address a constant offset, no rotating index), the remainder to copy 0.
  static_assert(kCopies == 4);
  auto add = [&](int c, int row, std::size_t x, std::uint32_t wt) {
    const std::size_t code = code_at(row, x);
    chroma[c][code & kChromaMask] += wt;
    luma[c][code >> kCodeChromaBits] += wt;
  };
  const std::size_t w = static_cast<std::size_t>(width);
  for (int row = 0; row < height; row += static_cast<int>(st)) {
    const std::uint8_t* wr = seed_weight.row(row);
    // A row without weight (most rows of a seed plane) in one vectorised OR.
    std::uint8_t row_any = 0;
    for (std::size_t x = 0; x < w; ++x) row_any |= wr[x];
    if (row_any == 0) continue;
    for (std::size_t x0 = 0; x0 < w; x0 += kWeightBlock * st) {
      const std::size_t x_end = std::min(w, x0 + kWeightBlock * st);
      std::uint8_t any = 0;
      std::uint8_t all = 255;
      for (std::size_t x = x0; x < x_end; ++x) {
        any |= wr[x];
        all = std::min(all, wr[x]);
      }
      if (any == 0) continue;
      if (all != 0) {  // every sample weighs: no gathering (the inside of a final floor)
        std::size_t x = x0;
        for (; x + 3 * st < x_end; x += 4 * st) {
          add(0, row, x, wr[x]);
          add(1, row, x + st, wr[x + st]);
          add(2, row, x + 2 * st, wr[x + 2 * st]);
          add(3, row, x + 3 * st, wr[x + 3 * st]);
        }
        for (; x < x_end; x += st) add(0, row, x, wr[x]);
        continue;
      }
      std::size_t n = 0;
      for (std::size_t x = x0; x < x_end; x += st) {
        idx[n] = static_cast<std::uint16_t>(x - x0);
        n += wr[x] != 0 ? 1 : 0;
      }
      std::size_t k = 0;
      for (; k + 4 <= n; k += 4) {
        for (int c = 0; c < 4; ++c) {
          const std::size_t x = x0 + idx[k + static_cast<std::size_t>(c)];
          add(c, row, x, wr[x]);
        }
      }
      for (; k < n; ++k) add(0, row, x0 + idx[k], wr[x0 + idx[k]]);
    }
  }
  // Summed and cleared in one pass (the copies are left zero for the next call).
  std::uint64_t total = 0;
  for (int c = 0; c < kCopies; ++c) {
    std::uint32_t* __restrict cc = chroma[c];
    std::uint32_t* __restrict lc = luma[c];
    for (std::size_t i = 0; i < kChromaBins; ++i) {
      hist.chroma[i] += cc[i];
      cc[i] = 0;
    }
    for (std::size_t i = 0; i < kLumaBins; ++i) {
      hist.luma[i] += lc[i];
      total += lc[i];  // every sample adds its weight to exactly one luma bin
      lc[i] = 0;
    }
  }
  hist.total += total;
}

}  // namespace

GE_VECTOR_CLONES void colour_codes(const ConstPlaneView& y, const ConstPlaneView& u,
                                   const ConstPlaneView& v, const CodePlaneView& codes) noexcept {
  for (int row = 0; row < y.height; ++row) {
    code_row(y.row(row), u.row(row), v.row(row), codes.row(row), y.width);
  }
}

void accumulate_floor_histogram(const ConstPlaneView& y, const ConstPlaneView& u,
                                const ConstPlaneView& v, const ConstPlaneView& seed_weight,
                                FloorHistogram& hist, int step) noexcept {
  HistogramCopies copies{};
  accumulate_impl(
      y.width, y.height, seed_weight, hist, step, copies,
      [y, u, v](int row, std::size_t x) noexcept {
        return static_cast<std::size_t>(colour_code(y.row(row)[x], u.row(row)[x], v.row(row)[x]));
      });
}

GE_VECTOR_CLONES void accumulate_floor_histogram(const CodePlaneView& codes,
                                                 const ConstPlaneView& seed_weight,
                                                 FloorHistogram& hist, int step,
                                                 HistogramCopies& copies) noexcept {
  accumulate_impl(
      codes.width, codes.height, seed_weight, hist, step, copies,
      // By value: the histogram stores cannot alias it, so the row address stays in registers.
      [cv = codes](int row, std::size_t x) noexcept {
        return static_cast<std::size_t>(cv.row(row)[x]);
      });
}

void accumulate_floor_histogram(const CodePlaneView& codes, const ConstPlaneView& seed_weight,
                                FloorHistogram& hist, int step) noexcept {
  HistogramCopies copies{};
  accumulate_floor_histogram(codes, seed_weight, hist, step, copies);
}

void accumulate_point_histogram(const CodePlaneView& codes, std::span<const ImagePoint> points,
                                std::int32_t radius_px, int min_support,
                                FloorHistogram& hist) noexcept {
  const std::int32_t r2 = radius_px * radius_px;
  const std::size_t n = std::min(points.size(), kMaxSupportPoints);
  // Calls f(code) for every pixel of point p's disc inside the image.
  auto for_disc = [&](const ImagePoint& p, auto&& f) noexcept {
    const int y0 = std::max(0, p.y - radius_px);
    const int y1 = std::min(codes.height - 1, p.y + radius_px);
    const int x0 = std::max(0, p.x - radius_px);
    const int x1 = std::min(codes.width - 1, p.x + radius_px);
    for (int y = y0; y <= y1; ++y) {
      const int dy = y - p.y;
      const std::uint16_t* row = codes.row(y);
      for (int x = x0; x <= x1; ++x) {
        const int dx = x - p.x;
        if (dx * dx + dy * dy <= r2) f(row[x]);
      }
    }
  };
  // Each point's most common chroma bin: the disc's bins counted in a short list (a disc of
  // radius 3 holds 29 pixels, and a floor shows a few colours in it).
  constexpr int kMaxDistinct = 64;
  std::array<std::uint8_t, kChromaBins> support{};
  for (std::size_t k = 0; k < n && min_support > 0; ++k) {
    std::array<std::uint16_t, kMaxDistinct> bins{};
    std::array<std::uint16_t, kMaxDistinct> counts{};
    int distinct = 0;
    for_disc(points[k], [&](std::uint16_t code) noexcept {
      const auto b = static_cast<std::uint16_t>(code_chroma_bin(code));
      for (int i = 0; i < distinct; ++i) {
        if (bins[static_cast<std::size_t>(i)] == b) {
          ++counts[static_cast<std::size_t>(i)];
          return;
        }
      }
      if (distinct < kMaxDistinct) {
        bins[static_cast<std::size_t>(distinct)] = b;
        counts[static_cast<std::size_t>(distinct++)] = 1;
      }
    });
    if (distinct == 0) continue;
    int best = 0;
    for (int i = 1; i < distinct; ++i) {
      const auto ci = counts[static_cast<std::size_t>(i)];
      const auto cb = counts[static_cast<std::size_t>(best)];
      if (ci > cb ||
          (ci == cb && bins[static_cast<std::size_t>(i)] < bins[static_cast<std::size_t>(best)]))
        best = i;
    }
    const int mode = bins[static_cast<std::size_t>(best)];
    auto add = [&support](int b) noexcept {
      auto& s = support[static_cast<std::size_t>(b)];
      s = static_cast<std::uint8_t>(s < 255 ? s + 1 : 255);
    };
    if (mode == kColourlessBin) {
      add(mode);
      continue;
    }
    const int uq = mode >> 5, vq = mode & 31;
    for (int du = -1; du <= 1; ++du)
      for (int dv = -1; dv <= 1; ++dv)
        if (uq + du >= 0 && uq + du < kChromaLevels && vq + dv >= 0 && vq + dv < kChromaLevels)
          add((uq + du) * kChromaLevels + vq + dv);
  }
  for (std::size_t k = 0; k < n; ++k) {
    for_disc(points[k], [&](std::uint16_t code) noexcept {
      const auto c = static_cast<std::size_t>(code_chroma_bin(code));
      if (min_support > 0 && support[c] < min_support) return;
      hist.chroma[c] += 255;
      hist.luma[static_cast<std::size_t>(code_luma_bin(code))] += 255;
      hist.total += 255;
    });
  }
}

namespace {

// reciprocal_div() over an array with its correction steps unrolled and branch-free, so
// that the loop vectorises: an estimate low by less than kSteps, then kSteps corrections,
// each adding 1 while (q + 1) d <= n (the while loop's steps, the rest add 0).
template <int kSteps>
GE_INLINE void reciprocal_div_n(const std::uint64_t* __restrict n, std::size_t count,
                                std::uint64_t d, std::uint64_t inv, int shift,
                                std::uint32_t* __restrict out) noexcept {
  for (std::size_t i = 0; i < count; ++i) {
    std::uint64_t q = (n[i] * inv) >> shift;
#pragma GCC unroll 4
    for (int k = 0; k < kSteps; ++k) q += (q + 1) * d <= n[i] ? 1 : 0;
    out[i] = static_cast<std::uint32_t>(q);
  }
}

// Normalises counts to a Q16 distribution (sums to 65536 up to rounding): floor(counts *
// 65536 / total), by one reciprocal instead of a division per bin.
// counts <= total, so n * inv <= 2^63, and the estimate is low by less than
// 1 + n / 2^47 <= 3 (counts < 2^32): three correction steps (reciprocal_div).
GE_VECTOR_CLONES void normalise_q16_n(const std::uint32_t* __restrict counts, std::size_t count,
                                      std::uint64_t total, std::uint32_t* __restrict out) noexcept {
  const std::uint64_t d = std::max<std::uint64_t>(total, 1);
  const std::uint64_t inv = (std::uint64_t{1} << 47) / d;
  constexpr std::size_t kChunk = 128;
  std::uint64_t n[kChunk];
  for (std::size_t i0 = 0; i0 < count; i0 += kChunk) {
    const std::size_t m = std::min(kChunk, count - i0);
    // Most chroma bins are empty (a floor shows a few colours): a chunk without counts is
    // zeros (floor(0 / d) = 0), found by a vectorised OR instead of the divisions.
    std::uint32_t any = 0;
    for (std::size_t i = 0; i < m; ++i) any |= counts[i0 + i];
    if (any == 0) {
      std::fill_n(out + i0, m, std::uint32_t{0});
      continue;
    }
    for (std::size_t i = 0; i < m; ++i) n[i] = static_cast<std::uint64_t>(counts[i0 + i]) << 16;
    reciprocal_div_n<3>(n, m, d, inv, 47, out + i0);
  }
}

template <std::size_t N>
void normalise_q16(const std::array<std::uint32_t, N>& counts, std::uint64_t total,
                   std::array<std::uint32_t, N>& out) noexcept {
  normalise_q16_n(counts.data(), N, total, out.data());
}

GE_VECTOR_CLONES void scores_q8_n(const std::uint32_t* __restrict smoothed, std::size_t count,
                                  std::uint32_t peak, std::uint64_t inv,
                                  std::uint8_t* __restrict out) noexcept {
  constexpr std::size_t kChunk = 128;
  std::uint64_t n[kChunk];
  std::uint32_t q[kChunk];
  for (std::size_t i0 = 0; i0 < count; i0 += kChunk) {
    const std::size_t m = std::min(kChunk, count - i0);
    // An empty chunk scores 0: floor((peak / 2) / peak) = 0 (as normalise_q16_n).
    std::uint32_t any = 0;
    for (std::size_t i = 0; i < m; ++i) any |= smoothed[i0 + i];
    if (any == 0) {
      std::fill_n(out + i0, m, std::uint8_t{0});
      continue;
    }
    for (std::size_t i = 0; i < m; ++i)
      n[i] = static_cast<std::uint64_t>(smoothed[i0 + i]) * 255 + peak / 2;
    reciprocal_div_n<2>(n, m, peak, inv, 40, q);
    for (std::size_t i = 0; i < m; ++i) out[i0 + i] = static_cast<std::uint8_t>(q[i]);
  }
}

// Scores from a distribution: value relative to the densest bin, in Q8, rounded.
template <std::size_t N>
void scores_q8(const std::array<std::uint32_t, N>& smoothed,
               std::array<std::uint8_t, N>& out) noexcept {
  // The densest bin's value, by a max reduction the compiler vectorises (max_element keeps
  // the position too, one element at a time).
  std::uint32_t peak = 0;
  for (std::size_t i = 0; i < N; ++i) peak = std::max(peak, smoothed[i]);
  if (peak == 0) {
    out.fill(0);
    return;
  }
  // n = s * 255 + peak / 2 <= 256 peak; with inv = 2^40 / peak, n * inv <= 2^48 and the
  // estimate is low by less than 1 + n / 2^40 < 2 (peak < 2^32): two correction steps.
  const std::uint64_t inv = (std::uint64_t{1} << 40) / peak;
  scores_q8_n(smoothed.data(), N, peak, inv, out.data());
}

// The per-pixel table: min(chroma score of the code's chroma bin, luma score of its luma
// bin, or the widened luma score where the chroma bin is sure: FloorModelParams). Codes whose
// chroma part is a colourless cell's (U, V) never occur (colour_code() gives those the colourless
// bin), nor do parts above the colourless bin: their entries are unused.
GE_VECTOR_CLONES void build_code_scores(const std::uint8_t* __restrict chroma_score,
                                        const std::uint8_t* __restrict luma_score,
                                        const std::uint8_t* __restrict luma_wide,
                                        const std::uint8_t* __restrict sure,
                                        std::uint8_t* __restrict out) noexcept {
  for (std::size_t yq = 0; yq < kLumaBins; ++yq) {
    const std::uint8_t sl = luma_score[yq];
    const std::uint8_t sw = luma_wide[yq];
    std::uint8_t* o = out + (yq << kCodeChromaBits);
    for (std::size_t j = 0; j < kChromaBins; ++j) {
      const std::uint8_t sc = chroma_score[j];
      // sure[j] is 0 or 255: the widened score where the chroma is sure, branch-free.
      const auto l = static_cast<std::uint8_t>((sw & sure[j]) | (sl & ~sure[j]));
      o[j] = sc < l ? sc : l;
    }
  }
}

}  // namespace

void update_seed_memory(SeedMemory& memory, const FloorHistogram& current, int shift) noexcept {
  std::array<std::uint32_t, kChromaBins> chroma;
  std::array<std::uint32_t, kLumaBins> luma;
  normalise_q16(current.chroma, current.total, chroma);
  normalise_q16(current.luma, current.total, luma);
  if (!memory.valid) {
    memory.chroma = chroma;
    memory.luma = luma;
    memory.valid = true;
    return;
  }
  // M + (F - M) / 2^shift in integers, rounded: ((2^shift - 1) M + F + 2^(shift-1)) >> shift.
  const std::uint32_t keep = (1U << shift) - 1;
  const std::uint32_t half = shift > 0 ? 1U << (shift - 1) : 0;
  for (std::size_t i = 0; i < chroma.size(); ++i)
    memory.chroma[i] = (keep * memory.chroma[i] + chroma[i] + half) >> shift;
  for (std::size_t i = 0; i < luma.size(); ++i)
    memory.luma[i] = (keep * memory.luma[i] + luma[i] + half) >> shift;
}

bool FloorModel::update(const FloorHistogram& current, const FloorHistogram* previous,
                        const FloorModelParams& params, const SeedMemory* memory,
                        const FloorHistogram* points) noexcept {
  const bool have_current = current.total >= params.min_seed_weight;
  const bool have_previous = previous != nullptr && previous->total >= params.min_seed_weight;
  if (!have_current && !have_previous) {
    valid_ = false;
    point_mode_ = false;
    return false;
  }
  const FloorHistogram& first = have_current ? current : *previous;
  normalise_q16(first.chroma, first.total, chroma_q16_);
  normalise_q16(first.luma, first.total, luma_q16_);
  if (have_current && have_previous) {
    std::array<std::uint32_t, kChromaBins> chroma_p;
    std::array<std::uint32_t, kLumaBins> luma_p;
    normalise_q16(previous->chroma, previous->total, chroma_p);
    normalise_q16(previous->luma, previous->total, luma_p);
    // alpha in Q8: (a F_c + (256 - a) F_p) / 256, rounded.
    const std::uint32_t a = params.alpha_q8;
    const std::uint32_t b = 256 - a;
    for (std::size_t i = 0; i < chroma_q16_.size(); ++i) {
      chroma_q16_[i] = (a * chroma_q16_[i] + b * chroma_p[i] + 128) >> 8;
    }
    for (std::size_t i = 0; i < luma_q16_.size(); ++i) {
      luma_q16_[i] = (a * luma_q16_[i] + b * luma_p[i] + 128) >> 8;
    }
  }
  if (have_current && memory != nullptr && memory->valid) {
    const std::uint32_t g = std::min<std::uint32_t>(params.memory_gain_q8, 256);
    for (std::size_t i = 0; i < chroma_q16_.size(); ++i)
      chroma_q16_[i] = std::max(chroma_q16_[i], (g * memory->chroma[i] + 128) >> 8);
    for (std::size_t i = 0; i < luma_q16_.size(); ++i)
      luma_q16_[i] = std::max(luma_q16_[i], (g * memory->luma[i] + 128) >> 8);
  }
  valid_ = true;
  rebuild_scores(params, points);
  return true;
}

namespace {

// One mode's scores (FloorModel::rebuild_scores()): its smoothed chroma and luma scores, the
// widened luma scores and the chroma bins sure enough to take them (FloorModelParams).
struct ModeScores {
  std::array<std::uint8_t, kChromaBins> chroma{};
  std::array<std::uint8_t, kLumaBins> luma{};
  std::array<std::uint8_t, kLumaBins> wide{};
  std::array<std::uint8_t, kChromaBins> sure{};
};

// The luma half of a mode's scores: [1 2 1] smoothing, scores, the widened scores.
void luma_mode_scores(const std::array<std::uint32_t, kLumaBins>& luma_q16,
                      const FloorModelParams& params, ModeScores& out) noexcept {
  std::array<std::uint32_t, kLumaBins> ls{};
  for (int i = 0; i < kLumaBins; ++i) {
    const std::uint32_t l = i > 0 ? luma_q16[static_cast<std::size_t>(i - 1)] : 0;
    const std::uint32_t r = i + 1 < kLumaBins ? luma_q16[static_cast<std::size_t>(i + 1)] : 0;
    ls[static_cast<std::size_t>(i)] = l + 2 * luma_q16[static_cast<std::size_t>(i)] + r;
  }
  scores_q8(ls, out.luma);
  const int bins = std::max(params.luma_widen_bins, 0);
  for (int i = 0; i < kLumaBins; ++i) {
    std::uint8_t best = 0;
    for (int k = std::max(0, i - bins); k <= std::min(kLumaBins - 1, i + bins); ++k)
      best = std::max(best, out.luma[static_cast<std::size_t>(k)]);
    out.wide[static_cast<std::size_t>(i)] = best;
  }
}

void mode_scores(const std::array<std::uint32_t, kChromaBins>& chroma_q16,
                 const std::array<std::uint32_t, kLumaBins>& luma_q16,
                 const FloorModelParams& params, ModeScores& out) noexcept {
  // Smoothing lets a colour next to a seen one count as floor: camera noise and slow light
  // changes move a floor's colour by a bin or so. Chroma: 3 x 3 box in the (U, V) grid, the
  // colourless bin on its own, the centre counted 9 times (twice the average neighbour).
  // Luma: [1 2 1] / 4 (kept in the same scale: x4 / 4). The box is separable: a zero-padded
  // copy summed along V, then along U (integer sums, the same as the direct 3 x 3).
  constexpr int kPad = kChromaLevels + 2;
  std::array<std::uint32_t, kPad * kPad> padded{};
  for (int uq = 0; uq < kChromaLevels; ++uq) {
    std::copy_n(chroma_q16.begin() + uq * kChromaLevels, kChromaLevels,
                padded.begin() + (uq + 1) * kPad + 1);
  }
  std::array<std::uint32_t, kPad * kChromaLevels> rows{};  // sums along V, rows 0..kPad-1
  for (int a = 0; a < kPad; ++a) {
    for (int vq = 0; vq < kChromaLevels; ++vq) {
      const std::size_t p = static_cast<std::size_t>(a * kPad + vq);
      rows[static_cast<std::size_t>(a * kChromaLevels + vq)] =
          padded[p] + padded[p + 1] + padded[p + 2];
    }
  }
  std::array<std::uint32_t, kChromaBins> cs{};
  for (int uq = 0; uq < kChromaLevels; ++uq) {
    for (int vq = 0; vq < kChromaLevels; ++vq) {
      const std::size_t i = static_cast<std::size_t>(uq * kChromaLevels + vq);
      cs[i] = rows[i] + rows[i + kChromaLevels] + rows[i + 2 * kChromaLevels] + 8 * chroma_q16[i];
    }
  }
  cs[kColourlessBin] = 17 * chroma_q16[kColourlessBin];  // same scale as a full 3 x 3 + 8
  scores_q8(cs, out.chroma);
  luma_mode_scores(luma_q16, params, out);
  const int bins = std::max(params.luma_widen_bins, 0);
  for (int j = 0; j < kColourlessBin; ++j)
    out.sure[static_cast<std::size_t>(j)] =
        bins > 0 && out.chroma[static_cast<std::size_t>(j)] >= params.luma_widen_gate ? 255 : 0;
  out.sure[kColourlessBin] = 0;
}

// The points' mode's chroma scores, the same as mode_scores() gives from
// normalise_q16(counts) (exact: the same floor divisions, by reciprocal_div()), but computed
// only around the few bins the points' discs hold. Writes out.chroma and out.sure; returns
// the number of bins listed in touched (those that may score above 0; a bin may repeat).
std::size_t sparse_chroma_scores(const std::array<std::uint32_t, kChromaBins>& counts,
                                 std::uint64_t total, const FloorModelParams& params,
                                 ModeScores& out,
                                 std::array<std::uint16_t, 9 * kChromaBins>& touched) noexcept {
  const std::uint64_t d = std::max<std::uint64_t>(total, 1);
  const std::uint64_t inv16 = (std::uint64_t{1} << 47) / d;  // as normalise_q16_n
  std::array<std::uint32_t, kChromaBins> cs{};
  std::size_t n = 0;
  for (std::size_t b = 0; b < kChromaBins; ++b) {
    if (counts[b] == 0) continue;
    const std::uint32_t q = reciprocal_div(std::uint64_t{counts[b]} << 16, d, inv16, 47);
    if (b == kColourlessBin) {
      cs[b] += 17 * q;  // the colourless bin on its own (mode_scores())
      touched[n++] = static_cast<std::uint16_t>(b);
      continue;
    }
    const int uq = static_cast<int>(b) >> 5, vq = static_cast<int>(b) & 31;
    for (int du = -1; du <= 1; ++du)
      for (int dv = -1; dv <= 1; ++dv) {
        const int a = uq + du, c = vq + dv;
        if (a < 0 || a >= kChromaLevels || c < 0 || c >= kChromaLevels) continue;
        const auto i = static_cast<std::size_t>(a * kChromaLevels + c);
        cs[i] += q;
        touched[n++] = static_cast<std::uint16_t>(i);
      }
    cs[b] += 8 * q;
  }
  out.chroma.fill(0);
  out.sure.fill(0);
  std::uint32_t peak = 0;
  for (std::size_t k = 0; k < n; ++k) peak = std::max(peak, cs[touched[k]]);
  if (peak == 0) return 0;
  // As scores_q8(): round(255 s / peak).
  const std::uint64_t inv8 = (std::uint64_t{1} << 40) / peak;
  const bool widen = params.luma_widen_bins > 0;
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = touched[k];
    const auto sc = static_cast<std::uint8_t>(
        reciprocal_div(std::uint64_t{cs[i]} * 255 + peak / 2, peak, inv8, 40));
    out.chroma[i] = sc;
    out.sure[i] = widen && i != kColourlessBin && sc >= params.luma_widen_gate ? 255 : 0;
  }
  return n;
}

}  // namespace

void FloorModel::rebuild_scores(const FloorModelParams& params,
                                const FloorHistogram* points) noexcept {
  ModeScores main;
  mode_scores(chroma_q16_, luma_q16_, params, main);
  chroma_score_ = main.chroma;
  luma_score_ = main.luma;
  // The per-pixel table: one look-up per pixel instead of two plus the colourless test.
  build_code_scores(main.chroma.data(), main.luma.data(), main.wide.data(), main.sure.data(),
                    code_score_.data());
  point_mode_ = points != nullptr && points->total >= params.point_min_weight;
  if (!point_mode_) {
    point_chroma_score_.fill(0);
    point_luma_score_.fill(0);
    return;
  }
  std::array<std::uint32_t, kLumaBins> luma_p;
  normalise_q16(points->luma, points->total, luma_p);
  ModeScores pm;
  luma_mode_scores(luma_p, params, pm);
  std::array<std::uint16_t, 9 * kChromaBins> touched;
  const std::size_t n = sparse_chroma_scores(points->chroma, points->total, params, pm, touched);
  point_chroma_score_ = pm.chroma;
  point_luma_score_ = pm.luma;
  // The points' mode raises the codes of the few chroma bins it scores at all (their
  // colours and the smoothing's neighbours): a column of the table per such bin (a bin
  // listed twice raises its column twice, to the same values).
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t j = touched[k];
    const std::uint8_t sc = pm.chroma[j];
    if (sc == 0) continue;
    for (std::size_t yq = 0; yq < kLumaBins; ++yq) {
      const std::uint8_t l = pm.sure[j] != 0 ? pm.wide[yq] : pm.luma[yq];
      const std::uint8_t s2 = sc < l ? sc : l;
      std::uint8_t& o = code_score_[(yq << kCodeChromaBits) | j];
      o = o > s2 ? o : s2;
    }
  }
}

namespace {

// The threshold of a row's scores; restrict lets it vectorise.
GE_INLINE void threshold_row(const std::uint8_t* __restrict scores, std::uint8_t* __restrict mask,
                             int n, std::uint8_t t) noexcept {
  for (int i = 0; i < n; ++i) mask[i] = scores[i] >= t ? 255 : 0;
}

}  // namespace

namespace {

void clear_outputs(int width, int height, const PlaneView& mask,
                   const PlaneView& confidence) noexcept {
  for (int row = 0; row < height; ++row) {
    std::fill_n(mask.row(row), width, std::uint8_t{0});
    std::fill_n(confidence.row(row), width, std::uint8_t{0});
  }
}

// The table look-up of a run of codes straight into the confidence row: a gather, scalar.
// Eight looked-up bytes are packed into one 64-bit store (little-endian byte order, both
// targets'): a byte store per pixel was the bottleneck, the loads are not.
static_assert(std::endian::native == std::endian::little, "look_up_row packs little-endian");
// Eight equal codes (a wall, a uniformly lit patch: codes are coarse bins) take one look-up:
// two 64-bit loads of the codes and a compare, a little against the eight look-ups saved.
// A whole row of one code (a wall, a floor's far end in one light) is one look-up and a
// fill: the row is compared with its first code in blocks the compiler vectorises, leaving
// at the first block that differs.
GE_INLINE bool one_code_row(const std::uint16_t* __restrict codes, int n) noexcept {
  constexpr int kRowBlock = 64;
  const std::uint16_t c = codes[0];
  int x = 0;
  for (; x + kRowBlock <= n; x += kRowBlock) {
    std::uint16_t d = 0;
    for (int k = 0; k < kRowBlock; ++k) d = static_cast<std::uint16_t>(d | (codes[x + k] ^ c));
    if (d != 0) return false;
  }
  std::uint16_t d = 0;
  for (; x < n; ++x) d = static_cast<std::uint16_t>(d | (codes[x] ^ c));
  return d == 0;
}

GE_INLINE void look_up_row(const std::uint8_t* __restrict table,
                           const std::uint16_t* __restrict codes, std::uint8_t* __restrict out,
                           int n) noexcept {
  if (n > 0 && one_code_row(codes, n)) {
    std::fill_n(out, n, table[codes[0]]);
    return;
  }
  int i = 0;
  for (; i + 8 <= n; i += 8) {
    std::uint64_t a;
    std::uint64_t b;
    std::memcpy(&a, codes + i, sizeof a);
    std::memcpy(&b, codes + i + 4, sizeof b);
    std::uint64_t w = 0;
    if (a == b && a == std::rotl(a, 16)) {
      w = std::uint64_t{table[a & 0xFFFF]} * 0x0101010101010101ULL;
    } else {
#pragma GCC unroll 8
      for (int k = 0; k < 8; ++k) w |= std::uint64_t{table[codes[i + k]]} << (8 * k);
    }
    std::memcpy(out + i, &w, sizeof w);
  }
  for (; i < n; ++i) out[i] = table[codes[i]];
}

}  // namespace

GE_VECTOR_CLONES void classify_floor(const ConstPlaneView& y, const ConstPlaneView& u,
                                     const ConstPlaneView& v, const FloorModel& model,
                                     const FloorModelParams& params, const PlaneView& mask,
                                     const PlaneView& confidence) noexcept {
  const int width = y.width;
  const int height = y.height;
  if (!model.valid()) {
    clear_outputs(width, height, mask, confidence);
    return;
  }
  const std::uint8_t t = params.score_threshold;
  const std::uint8_t* table = model.code_scores();
  // Codes (vectorised), then the look-up, then the threshold (vectorised). Rows wider than
  // the buffer go in chunks.
  constexpr int kChunk = 512;
  std::uint16_t codes[kChunk];
  for (int row = 0; row < height; ++row) {
    const std::uint8_t* yr = y.row(row);
    const std::uint8_t* ur = u.row(row);
    const std::uint8_t* vr = v.row(row);
    std::uint8_t* cr = confidence.row(row);
    for (int x0 = 0; x0 < width; x0 += kChunk) {
      const int n = std::min(kChunk, width - x0);
      code_row(yr + x0, ur + x0, vr + x0, codes, n);
      look_up_row(table, codes, cr + x0, n);
    }
    threshold_row(cr, mask.row(row), width, t);
  }
}

GE_VECTOR_CLONES void classify_floor(const CodePlaneView& codes, const FloorModel& model,
                                     const FloorModelParams& params, const PlaneView& mask,
                                     const PlaneView& confidence) noexcept {
  const int width = codes.width;
  const int height = codes.height;
  if (!model.valid()) {
    clear_outputs(width, height, mask, confidence);
    return;
  }
  const std::uint8_t t = params.score_threshold;
  const std::uint8_t* table = model.code_scores();
  for (int row = 0; row < height; ++row) {
    std::uint8_t* cr = confidence.row(row);
    look_up_row(table, codes.row(row), cr, width);
    threshold_row(cr, mask.row(row), width, t);
  }
}

GE_VECTOR_CLONES void floor_scores(const CodePlaneView& codes, const FloorModel& model,
                                   const PlaneView& confidence) noexcept {
  const int width = codes.width;
  const int height = codes.height;
  if (!model.valid()) {
    for (int row = 0; row < height; ++row) std::fill_n(confidence.row(row), width, std::uint8_t{0});
    return;
  }
  const std::uint8_t* table = model.code_scores();
  for (int row = 0; row < height; ++row)
    look_up_row(table, codes.row(row), confidence.row(row), width);
}

}  // namespace ge::vision
