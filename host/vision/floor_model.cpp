#include "host/vision/floor_model.hpp"

#include <algorithm>

namespace ge::vision {

namespace {

// Chroma magnitude per chroma cell, and the colourless flag per (luma level, chroma cell):
// tables built at compile time so the per-pixel bin is two look-ups.
struct ColourlessTable {
  std::array<std::array<bool, 1024>, 32> flag{};
  constexpr ColourlessTable() {
    for (int yq = 0; yq < 32; ++yq)
      for (int j = 0; j < 1024; ++j) flag[yq][j] = colourless_cell(yq, j);
  }
};
constexpr ColourlessTable kColourless{};

inline int fast_chroma_bin(int y, int u, int v) noexcept {
  const int j = ((u >> kChromaShift) << 5) | (v >> kChromaShift);
  return kColourless.flag[static_cast<std::size_t>(y >> kLumaShift)][static_cast<std::size_t>(j)]
             ? kColourlessBin
             : j;
}

}  // namespace

void accumulate_floor_histogram(const ConstPlaneView& y, const ConstPlaneView& u,
                                const ConstPlaneView& v, const ConstPlaneView& seed_weight,
                                FloorHistogram& hist, int step) noexcept {
  std::uint64_t total = 0;
  for (int row = 0; row < y.height; row += step) {
    const std::uint8_t* yr = y.row(row);
    const std::uint8_t* ur = u.row(row);
    const std::uint8_t* vr = v.row(row);
    const std::uint8_t* wr = seed_weight.row(row);
    for (int x = 0; x < y.width; x += step) {
      const std::uint32_t w = wr[x];
      if (w == 0) continue;
      hist.chroma[static_cast<std::size_t>(fast_chroma_bin(yr[x], ur[x], vr[x]))] += w;
      hist.luma[static_cast<std::size_t>(luma_bin(yr[x]))] += w;
      total += w;
    }
  }
  hist.total += total;
}

namespace {

// Normalises counts to a Q16 distribution (sums to 65536 up to rounding).
template <std::size_t N>
void normalise_q16(const std::array<std::uint32_t, N>& counts, std::uint64_t total,
                   std::array<std::uint32_t, N>& out) noexcept {
  for (std::size_t i = 0; i < N; ++i) {
    out[i] = static_cast<std::uint32_t>((static_cast<std::uint64_t>(counts[i]) << 16) / total);
  }
}

// Scores from a distribution: value relative to the densest bin, in Q8.
template <std::size_t N>
void scores_q8(const std::array<std::uint32_t, N>& smoothed,
               std::array<std::uint8_t, N>& out) noexcept {
  const std::uint32_t peak = *std::max_element(smoothed.begin(), smoothed.end());
  for (std::size_t i = 0; i < N; ++i) {
    const std::uint64_t q =
        peak == 0 ? 0 : (static_cast<std::uint64_t>(smoothed[i]) * 255 + peak / 2) / peak;
    out[i] = static_cast<std::uint8_t>(q);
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
  // colourless bin on its own. Luma: [1 2 1] / 4 (kept in the same scale: x4 / 4).
  std::array<std::uint32_t, kChromaBins> cs{};
  for (int uq = 0; uq < kChromaLevels; ++uq) {
    for (int vq = 0; vq < kChromaLevels; ++vq) {
      std::uint32_t s = 0;
      for (int du = -1; du <= 1; ++du) {
        for (int dv = -1; dv <= 1; ++dv) {
          const int a = uq + du;
          const int b = vq + dv;
          if (a < 0 || b < 0 || a >= kChromaLevels || b >= kChromaLevels) continue;
          s += chroma_q16_[static_cast<std::size_t>(a * kChromaLevels + b)];
        }
      }
      // The centre bin counts twice as much as the average neighbour.
      cs[static_cast<std::size_t>(uq * kChromaLevels + vq)] =
          s + 8 * chroma_q16_[static_cast<std::size_t>(uq * kChromaLevels + vq)];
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
  // Cell = (Y >> 3) << 10 | chroma cell j; the inner loop runs over j and vectorises.
  const std::uint8_t colourless_score = chroma_score_[kColourlessBin];
  for (std::size_t yq = 0; yq < 32; ++yq) {
    const std::uint8_t sl = luma_score_[yq];
    const auto& flags = kColourless.flag[yq];
    std::uint8_t* out = cell_score_.data() + (yq << 10);
    for (std::size_t j = 0; j < 1024; ++j) {
      const std::uint8_t sc = flags[j] ? colourless_score : chroma_score_[j];
      out[j] = sc < sl ? sc : sl;
    }
  }
}

void classify_floor(const ConstPlaneView& y, const ConstPlaneView& u, const ConstPlaneView& v,
                    const FloorModel& model, const FloorModelParams& params, const PlaneView& mask,
                    const PlaneView& confidence) noexcept {
  for (int row = 0; row < y.height; ++row) {
    const std::uint8_t* yr = y.row(row);
    const std::uint8_t* ur = u.row(row);
    const std::uint8_t* vr = v.row(row);
    std::uint8_t* mr = mask.row(row);
    std::uint8_t* cr = confidence.row(row);
    if (!model.valid()) {
      std::fill_n(mr, y.width, std::uint8_t{0});
      std::fill_n(cr, y.width, std::uint8_t{0});
      continue;
    }
    const std::uint8_t t = params.score_threshold;
    // Cell indices, then the table look-up (a gather), then the threshold, in separate
    // loops: the first and the last vectorise. Rows wider than the buffer go in chunks.
    constexpr int kChunk = 512;
    std::uint16_t cells[kChunk];
    for (int x0 = 0; x0 < y.width; x0 += kChunk) {
      const int n = std::min(kChunk, y.width - x0);
      for (int i = 0; i < n; ++i) {
        cells[i] = static_cast<std::uint16_t>(((yr[x0 + i] >> kLumaShift) << 10) |
                                              ((ur[x0 + i] >> kChromaShift) << 5) |
                                              (vr[x0 + i] >> kChromaShift));
      }
      for (int i = 0; i < n; ++i) cr[x0 + i] = model.score(cells[i]);
    }
    for (int x = 0; x < y.width; ++x) mr[x] = cr[x] >= t ? 255 : 0;
  }
}

}  // namespace ge::vision
