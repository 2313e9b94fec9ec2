#include "host/vision/negative_model.hpp"

#include <algorithm>

#include "host/vision/simd_dispatch.hpp"

namespace ge::vision {

namespace {

constexpr std::int64_t floor_div(std::int64_t a, std::int64_t b) noexcept {
  const std::int64_t q = a / b;
  return q * b > a ? q - 1 : q;
}

// Q16 shares of a histogram's bins, floor(count * 65536 / total) up to a unit (one
// reciprocal, no correction steps: the veto compares products of shares, a unit is noise).
// Most bins of a negative sample are empty and skipped.
template <std::size_t N>
void shares_q16(const std::array<std::uint32_t, N>& counts, std::uint64_t total,
                std::array<std::uint32_t, N>& out) noexcept {
  const std::uint64_t inv = (std::uint64_t{1} << 47) / std::max<std::uint64_t>(total, 1);
  for (std::size_t i = 0; i < N; ++i) {
    // count <= total, so (count << 16) * inv <= 2^63.
    const std::uint64_t c = counts[i];
    out[i] =
        c == 0
            ? 0U
            : static_cast<std::uint32_t>(std::min<std::uint64_t>(((c << 16) * inv) >> 47, 65535));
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
  // As clear_above_band(): the line's row at column x is floor(num(x) / (16 dx)) with
  // num(x) = ay dx + (16 x - ax) dy, the line oriented left to right, a vertical line level.
  std::int64_t dx = band.line.b.x_q4 - band.line.a.x_q4;
  std::int64_t dy = band.line.b.y_q4 - band.line.a.y_q4;
  if (dx < 0) {
    dx = -dx;
    dy = -dy;
  }
  if (dx == 0) {
    dx = 1;
    dy = 0;
  }
  const std::int64_t num = static_cast<std::int64_t>(band.line.a.y_q4) * dx +
                           (16 * static_cast<std::int64_t>(x) - band.line.a.x_q4) * dy;
  const std::int64_t q = floor_div(num, 16 * dx);
  return static_cast<int>(std::clamp<std::int64_t>(q - margin_px, 0, height));
}

void accumulate_above_band(const CodePlaneView& codes, const ObstacleBand& band,
                           std::int32_t margin_px, FloorHistogram& hist, int step) noexcept {
  const int st = std::max(step, 1);
  const int x0 = std::max(0, band.x0_q4 >> 4);
  const int x1 = std::min(codes.width - 1, -((-band.x1_q4) >> 4));
  // On the step grid of the image (columns and rows multiples of st).
  const int first = ((x0 + st - 1) / st) * st;
  if (first > x1) return;
  // The line's row from column to column as in clear_above_band(): quotient and remainder
  // of num(x) / den stepped by st columns (no division per column); band_row_limit() is the
  // reference.
  std::int64_t dx = band.line.b.x_q4 - band.line.a.x_q4;
  std::int64_t dy = band.line.b.y_q4 - band.line.a.y_q4;
  if (dx < 0) {
    dx = -dx;
    dy = -dy;
  }
  if (dx == 0) {
    dx = 1;
    dy = 0;
  }
  const std::int64_t den = 16 * dx;
  const std::int64_t num0 = static_cast<std::int64_t>(band.line.a.y_q4) * dx +
                            (16 * static_cast<std::int64_t>(first) - band.line.a.x_q4) * dy;
  std::int64_t q = floor_div(num0, den);
  std::int64_t rem = num0 - q * den;
  const std::int64_t step_num = 16 * dy * st;
  const std::int64_t step_q = floor_div(step_num, den);
  const std::int64_t step_r = step_num - step_q * den;
  std::uint64_t added = 0;
  for (int x = first; x <= x1; x += st) {
    const int rows = static_cast<int>(std::clamp<std::int64_t>(q - margin_px, 0, codes.height));
    for (int y = 0; y < rows; y += st) {
      const std::uint16_t code = codes.row(y)[x];
      hist.chroma[static_cast<std::size_t>(code_chroma_bin(code))] += 255;
      hist.luma[static_cast<std::size_t>(code_luma_bin(code))] += 255;
      ++added;
    }
    q += step_q;
    rem += step_r;
    if (rem >= den) {
      rem -= den;
      ++q;
    }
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
