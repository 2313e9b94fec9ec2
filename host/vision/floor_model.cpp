#include "host/vision/floor_model.hpp"

#include <algorithm>
#include <cstring>

#include "host/vision/simd_dispatch.hpp"

namespace ge::vision {

namespace {

// The colourless flag per (luma level, chroma cell), indexed by cell_index(): built at
// compile time so the per-pixel chroma bin is one look-up. 1 = colourless.
struct ColourlessTable {
  std::array<std::uint8_t, kCells> flag{};
  constexpr ColourlessTable() {
    for (int yq = 0; yq < 32; ++yq)
      for (int j = 0; j < 1024; ++j)
        flag[static_cast<std::size_t>((yq << 10) | j)] = colourless_cell(yq, j) ? 1 : 0;
  }
};
constexpr ColourlessTable kColourless{};

// Histogram copies: consecutive samples of a uniform floor fall in the same bin, and one
// table would make every add wait for the previous one's store. Samples rotate over the
// copies, which are summed at the end (integer sums: the result does not depend on it).
constexpr int kCopies = 4;

// Samples per block when looking for the non-zero weights.
constexpr int kBlock = 64;

}  // namespace

GE_VECTOR_CLONES void accumulate_floor_histogram(const ConstPlaneView& y, const ConstPlaneView& u,
                                                 const ConstPlaneView& v,
                                                 const ConstPlaneView& seed_weight,
                                                 FloorHistogram& hist, int step) noexcept {
  std::uint32_t chroma[kCopies][kChromaBins];
  std::uint32_t luma[kCopies][kLumaBins];
  std::memset(chroma, 0, sizeof chroma);
  std::memset(luma, 0, sizeof luma);
  const int width = y.width;
  const int height = y.height;
  const std::size_t st = static_cast<std::size_t>(std::max(step, 1));
  // Indices of this block's non-zero samples, gathered without branches; whole blocks of
  // zero weight (most of a seed plane) are skipped by a vectorised OR.
  std::uint16_t idx[kBlock];
  std::uint32_t rot = 0;
  for (int row = 0; row < height; row += static_cast<int>(st)) {
    const std::uint8_t* yr = y.row(row);
    const std::uint8_t* ur = u.row(row);
    const std::uint8_t* vr = v.row(row);
    const std::uint8_t* wr = seed_weight.row(row);
    const std::size_t w = static_cast<std::size_t>(width);
    for (std::size_t x0 = 0; x0 < w; x0 += kBlock * st) {
      const std::size_t x_end = std::min(w, x0 + kBlock * st);
      std::uint8_t any = 0;
      for (std::size_t x = x0; x < x_end; ++x) any |= wr[x];
      if (any == 0) continue;
      std::size_t n = 0;
      for (std::size_t x = x0; x < x_end; x += st) {
        idx[n] = static_cast<std::uint16_t>(x);
        n += wr[x] != 0 ? 1 : 0;
      }
      for (std::size_t k = 0; k < n; ++k) {
        const std::size_t x = idx[k];
        const std::uint32_t wt = wr[x];
        const int cell = cell_index(yr[x], ur[x], vr[x]);
        const int bin =
            kColourless.flag[static_cast<std::size_t>(cell)] != 0 ? kColourlessBin : cell & 1023;
        const std::size_t c = rot++ & (kCopies - 1);
        chroma[c][static_cast<std::size_t>(bin)] += wt;
        luma[c][static_cast<std::size_t>(cell >> 10)] += wt;
      }
    }
  }
  std::uint64_t total = 0;
  for (int c = 0; c < kCopies; ++c) {
    for (std::size_t i = 0; i < kChromaBins; ++i) hist.chroma[i] += chroma[c][i];
    for (std::size_t i = 0; i < kLumaBins; ++i) {
      hist.luma[i] += luma[c][i];
      total += luma[c][i];  // every sample adds its weight to exactly one luma bin
    }
  }
  hist.total += total;
}

namespace {

// Normalises counts to a Q16 distribution (sums to 65536 up to rounding): floor(counts *
// 65536 / total), by one reciprocal instead of a division per bin.
template <std::size_t N>
void normalise_q16(const std::array<std::uint32_t, N>& counts, std::uint64_t total,
                   std::array<std::uint32_t, N>& out) noexcept {
  const std::uint64_t d = std::max<std::uint64_t>(total, 1);
  // counts <= total, so n * inv <= 2^63; for counts < 2^31 the estimate is off by less than
  // 1, one correction step (reciprocal_div).
  const std::uint64_t inv = (std::uint64_t{1} << 47) / d;
  for (std::size_t i = 0; i < N; ++i) {
    out[i] = reciprocal_div(static_cast<std::uint64_t>(counts[i]) << 16, d, inv, 47);
  }
}

// Scores from a distribution: value relative to the densest bin, in Q8, rounded.
template <std::size_t N>
void scores_q8(const std::array<std::uint32_t, N>& smoothed,
               std::array<std::uint8_t, N>& out) noexcept {
  const std::uint32_t peak = *std::max_element(smoothed.begin(), smoothed.end());
  if (peak == 0) {
    out.fill(0);
    return;
  }
  // n = s * 255 + peak / 2 <= 256 peak; with inv = 2^40 / peak, n * inv <= 2^48 and the
  // estimate is low by less than n / 2^40 < 1 (peak < 2^32).
  const std::uint64_t inv = (std::uint64_t{1} << 40) / peak;
  for (std::size_t i = 0; i < N; ++i) {
    const std::uint64_t n = static_cast<std::uint64_t>(smoothed[i]) * 255 + peak / 2;
    out[i] = static_cast<std::uint8_t>(reciprocal_div(n, peak, inv, 40));
  }
}

// The per-pixel table: min(chroma score of the cell's bin, luma score of its luma level).
GE_VECTOR_CLONES void build_cell_scores(const std::uint8_t* __restrict chroma_score,
                                        const std::uint8_t* __restrict luma_score,
                                        std::uint8_t* __restrict out) noexcept {
  const std::uint8_t colourless_score = chroma_score[kColourlessBin];
  for (std::size_t yq = 0; yq < 32; ++yq) {
    const std::uint8_t sl = luma_score[yq];
    const std::uint8_t* flags = kColourless.flag.data() + (yq << 10);
    std::uint8_t* o = out + (yq << 10);
    for (std::size_t j = 0; j < 1024; ++j) {
      const std::uint8_t c = chroma_score[j];
      const std::uint8_t sc = flags[j] != 0 ? colourless_score : c;
      o[j] = sc < sl ? sc : sl;
    }
  }
}

}  // namespace

bool FloorModel::update(const FloorHistogram& current, const FloorHistogram* previous,
                        const FloorModelParams& params) noexcept {
  const bool have_current = current.total >= params.min_seed_weight;
  const bool have_previous = previous != nullptr && previous->total >= params.min_seed_weight;
  if (!have_current && !have_previous) {
    valid_ = false;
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
  valid_ = true;
  rebuild_scores();
  return true;
}

void FloorModel::rebuild_scores() noexcept {
  // Smoothing lets a colour next to a seen one count as floor: camera noise and slow light
  // changes move a floor's colour by a bin or so. Chroma: 3 x 3 box in the (U, V) grid, the
  // colourless bin on its own, the centre counted 9 times (twice the average neighbour).
  // Luma: [1 2 1] / 4 (kept in the same scale: x4 / 4). The box is separable: a zero-padded
  // copy summed along V, then along U (integer sums, the same as the direct 3 x 3).
  constexpr int kPad = kChromaLevels + 2;
  std::array<std::uint32_t, kPad * kPad> padded{};
  for (int uq = 0; uq < kChromaLevels; ++uq) {
    std::copy_n(chroma_q16_.begin() + uq * kChromaLevels, kChromaLevels,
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
      cs[i] = rows[i] + rows[i + kChromaLevels] + rows[i + 2 * kChromaLevels] + 8 * chroma_q16_[i];
    }
  }
  cs[kColourlessBin] = 17 * chroma_q16_[kColourlessBin];  // same scale as a full 3 x 3 + 8
  std::array<std::uint32_t, kLumaBins> ls{};
  for (int i = 0; i < kLumaBins; ++i) {
    const std::uint32_t l = i > 0 ? luma_q16_[static_cast<std::size_t>(i - 1)] : 0;
    const std::uint32_t r = i + 1 < kLumaBins ? luma_q16_[static_cast<std::size_t>(i + 1)] : 0;
    ls[static_cast<std::size_t>(i)] = l + 2 * luma_q16_[static_cast<std::size_t>(i)] + r;
  }
  scores_q8(cs, chroma_score_);
  scores_q8(ls, luma_score_);
  // The per-pixel table: one look-up per pixel instead of two plus the colourless test.
  build_cell_scores(chroma_score_.data(), luma_score_.data(), cell_score_.data());
}

namespace {

// The threshold of a row's scores; restrict lets it vectorise.
GE_INLINE void threshold_row(const std::uint8_t* __restrict scores, std::uint8_t* __restrict mask,
                             int n, std::uint8_t t) noexcept {
  for (int i = 0; i < n; ++i) mask[i] = scores[i] >= t ? 255 : 0;
}

}  // namespace

GE_VECTOR_CLONES void classify_floor(const ConstPlaneView& y, const ConstPlaneView& u,
                                     const ConstPlaneView& v, const FloorModel& model,
                                     const FloorModelParams& params, const PlaneView& mask,
                                     const PlaneView& confidence) noexcept {
  const int width = y.width;
  const int height = y.height;
  if (!model.valid()) {
    for (int row = 0; row < height; ++row) {
      std::fill_n(mask.row(row), width, std::uint8_t{0});
      std::fill_n(confidence.row(row), width, std::uint8_t{0});
    }
    return;
  }
  const std::uint8_t t = params.score_threshold;
  const std::uint8_t* table = model.cell_scores();
  // Cell indices (vectorised), then the table look-up straight into the confidence row (a
  // gather, scalar), then the threshold (vectorised). Rows wider than the buffer go in chunks.
  constexpr int kChunk = 512;
  std::uint16_t cells[kChunk];
  for (int row = 0; row < height; ++row) {
    const std::uint8_t* yr = y.row(row);
    const std::uint8_t* ur = u.row(row);
    const std::uint8_t* vr = v.row(row);
    std::uint8_t* mr = mask.row(row);
    std::uint8_t* cr = confidence.row(row);
    for (int x0 = 0; x0 < width; x0 += kChunk) {
      const int n = std::min(kChunk, width - x0);
      for (int i = 0; i < n; ++i) {
        cells[i] = static_cast<std::uint16_t>(((yr[x0 + i] >> kLumaShift) << 10) |
                                              ((ur[x0 + i] >> kChromaShift) << 5) |
                                              (vr[x0 + i] >> kChromaShift));
      }
      std::uint8_t* out = cr + x0;
#pragma GCC unroll 4
      for (int i = 0; i < n; ++i) out[i] = table[cells[i]];
    }
    threshold_row(cr, mr, width, t);
  }
}

}  // namespace ge::vision
