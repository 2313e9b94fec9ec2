#include "host/vision/negative_model.hpp"

#include <algorithm>

#include "host/vision/simd_dispatch.hpp"

namespace ge::vision {

namespace {

// Q16 shares of a histogram's bins, floor(count * 65536 / total) up to a unit (one
// reciprocal, no correction steps: the veto compares products of shares, a unit is noise).
// Most bins of a negative sample are empty and skipped.
template <std::size_t N>
void shares_q16(const std::array<std::uint32_t, N>& counts, std::uint64_t total,
                std::array<std::uint32_t, N>& out) noexcept {
  const std::uint64_t inv = (std::uint64_t{1} << 47) / std::max<std::uint64_t>(total, 1);
  // Chunks of bins without counts (most of them: a sample shows a few colours) are zeros,
  // found by a vectorised OR.
  constexpr std::size_t kChunk = 128;
  for (std::size_t i0 = 0; i0 < N; i0 += kChunk) {
    const std::size_t i1 = std::min(N, i0 + kChunk);
    std::uint32_t any = 0;
    for (std::size_t i = i0; i < i1; ++i) any |= counts[i];
    if (any == 0) {
      std::fill(out.begin() + static_cast<std::ptrdiff_t>(i0),
                out.begin() + static_cast<std::ptrdiff_t>(i1), 0U);
      continue;
    }
    for (std::size_t i = i0; i < i1; ++i) {
      // count <= total, so (count << 16) * inv <= 2^63.
      const std::uint64_t c = counts[i];
      out[i] =
          c == 0
              ? 0U
              : static_cast<std::uint32_t>(std::min<std::uint64_t>(((c << 16) * inv) >> 47, 65535));
    }
  }
}

// One luma bin's row of the code table: a code is vetoed when nl * nc[j] >> shift reaches
// fl * fc[j] (both products of Q16 shares below 2^16: Q32 below 2^32).
GE_VECTOR_CLONES std::uint32_t veto_row(const std::uint32_t* __restrict nc,
                                        const std::uint32_t* __restrict fc, std::uint32_t nl,
                                        std::uint32_t fl, int shift, std::uint32_t min_joint,
                                        std::uint8_t* __restrict scores) noexcept {
  std::uint32_t vetoed = 0;
  for (std::size_t j = 0; j < kChromaBins; ++j) {
    const std::uint32_t n = nl * nc[j];
    const std::uint32_t f = fl * (fc[j] < 65535U ? fc[j] : 65535U);
    const bool veto = n >= min_joint && (n >> shift) >= f;
    vetoed += veto && scores[j] != 0 ? 1U : 0U;
    scores[j] = veto ? std::uint8_t{0} : scores[j];
  }
  return vetoed;
}

}  // namespace

int band_row_limit(const ObstacleBand& band, int x, std::int32_t margin_px, int height) noexcept {
  // As clear_above_band() (floor_seeds.hpp: BandLineRows).
  return static_cast<int>(
      std::clamp<std::int64_t>(BandLineRows(band.line, x).row() - margin_px, 0, height));
}

void accumulate_above_band(const CodePlaneView& codes, const ObstacleBand& band,
                           std::int32_t margin_px, FloorHistogram& hist, int step) noexcept {
  const int st = std::max(step, 1);
  const auto [x0, x1] = band_columns(band, codes.width);
  // On the step grid of the image (columns and rows multiples of st).
  const int first = ((x0 + st - 1) / st) * st;
  if (first > x1) return;
  std::uint64_t added = 0;
  BandLineRows line(band.line, first, st);
  for (int x = first; x <= x1; x += st) {
    const int rows =
        static_cast<int>(std::clamp<std::int64_t>(line.row() - margin_px, 0, codes.height));
    for (int y = 0; y < rows; y += st) {
      const std::uint16_t code = codes.row(y)[x];
      hist.chroma[static_cast<std::size_t>(code_chroma_bin(code))] += 255;
      hist.luma[static_cast<std::size_t>(code_luma_bin(code))] += 255;
      ++added;
    }
    line.next();
  }
  hist.total += 255 * added;
}

std::uint32_t veto_codes(FloorModel& model, const FloorHistogram& negative,
                         const NegativeRule& rule) noexcept {
  if (!model.valid() || negative.total < rule.min_total || negative.total == 0) return 0;
  std::array<std::uint32_t, kChromaBins> nc;
  std::array<std::uint32_t, kLumaBins> nl;
  shares_q16(negative.chroma, negative.total, nc);
  shares_q16(negative.luma, negative.total, nl);
  const std::uint32_t* fc = model.chroma_q16().data();
  std::uint32_t vetoed = 0;
  for (std::size_t l = 0; l < kLumaBins; ++l) {
    // A luma bin the negative sample never shows vetoes nothing (most of them).
    if (static_cast<std::uint64_t>(nl[l]) * 65535 < rule.min_joint_q32) continue;
    const std::uint32_t fl = std::min(model.luma_q16()[l], 65535U);
    vetoed += veto_row(nc.data(), fc, nl[l], fl, rule.ratio_shift, rule.min_joint_q32,
                       model.code_score_.data() + (l << kCodeChromaBits));
  }
  return vetoed;
}

}  // namespace ge::vision
