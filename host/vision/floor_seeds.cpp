#include "host/vision/floor_seeds.hpp"

#include <algorithm>
#include <cmath>

namespace ge::vision {

void clear_plane(const PlaneView& p, std::uint8_t value) noexcept {
  // A plane without row padding (the segmenter's) in one fill: a call per row cost more than
  // the stores of a 320-pixel row.
  if (p.stride == p.width && p.height > 0) {
    std::fill_n(p.data, static_cast<std::ptrdiff_t>(p.width) * p.height, value);
    return;
  }
  for (int y = 0; y < p.height; ++y) std::fill_n(p.row(y), p.width, value);
}

int safe_region_rows(int height, const SafeRegion& region) noexcept {
  return static_cast<int>((static_cast<std::uint32_t>(height) * region.height_q8 + 128) >> 8);
}

void seed_safe_region(const PlaneView& weight, const SafeRegion& r) noexcept {
  const int w = weight.width;
  const int h = weight.height;
  const int rows = safe_region_rows(h, r);
  for (int i = 0; i < rows; ++i) {
    const int y = h - 1 - i;
    // Width grows linearly from the top of the region to the bottom edge.
    const std::uint32_t frac_q8 =
        r.top_width_q8 + (rows > 1
                              ? ((r.bottom_width_q8 - std::min(r.bottom_width_q8, r.top_width_q8)) *
                                 static_cast<std::uint32_t>(rows - 1 - i)) /
                                    static_cast<std::uint32_t>(rows - 1)
                              : 0);
    const int half = static_cast<int>((static_cast<std::uint32_t>(w) * frac_q8) >> 9);
    const int x0 = std::max(0, w / 2 - half);
    const int x1 = std::min(w, w / 2 + half);
    std::uint8_t* row = weight.row(y);
    std::fill(row + x0, row + x1, std::uint8_t{255});
  }
}

const std::array<std::uint8_t, 256>& tanh_q8_table() noexcept {
  // Built once at first use (start-up): std::tanh is not used per pixel.
  static const std::array<std::uint8_t, 256> table = [] {
    std::array<std::uint8_t, 256> t{};
    for (int i = 0; i < 256; ++i) {
      t[static_cast<std::size_t>(i)] =
          static_cast<std::uint8_t>(std::lround(255.0 * std::tanh(static_cast<double>(i) / 32.0)));
    }
    return t;
  }();
  return table;
}

void seed_below_line(const PlaneView& weight, const BaseLine& line, std::int32_t scale_px,
                     std::uint32_t gain_q8) noexcept {
  std::array<std::uint8_t, 256> table = tanh_q8_table();
  if (gain_q8 < 256) {
    for (auto& t : table) t = static_cast<std::uint8_t>((t * gain_q8) >> 8);
  }
  // Signed distance below the line, t = ((x - ax) * dy - (y - ay) * dx) / |d| with d = b - a
  // oriented left to right, so that image rows below the line (larger y) are positive.
  std::int64_t dx = line.b.x_q4 - line.a.x_q4;
  std::int64_t dy = line.b.y_q4 - line.a.y_q4;
  if (dx < 0) {
    dx = -dx;
    dy = -dy;
  }
  const double len = std::sqrt(static_cast<double>(dx * dx + dy * dy));
  if (len < 1.0 || scale_px <= 0) return;
  // Per pixel: t_idx = 32 * distance_px / scale_px, an affine function of (x, y) evaluated
  // incrementally in Q16 so the per-pixel work is an add and a table look-up. The line's
  // direction (dx, dy) is in Q4 units, but only its ratio to len matters.
  const double k = 32.0 / (len * static_cast<double>(scale_px));
  const double ax = static_cast<double>(line.a.x_q4) / 16.0;
  const double ay = static_cast<double>(line.a.y_q4) / 16.0;
  const auto step_x_q16 =
      static_cast<std::int64_t>(std::llround(-static_cast<double>(dy) * k * 65536.0));
  const auto step_y_q16 =
      static_cast<std::int64_t>(std::llround(static_cast<double>(dx) * k * 65536.0));
  const auto origin_q16 = static_cast<std::int64_t>(
      std::llround(-(ay * static_cast<double>(dx) - ax * static_cast<double>(dy)) * k * 65536.0));
  for (int y = 0; y < weight.height; ++y) {
    std::int64_t t_q16 = origin_q16 + step_y_q16 * y;
    std::uint8_t* row = weight.row(y);
    for (int x = 0; x < weight.width; ++x, t_q16 += step_x_q16) {
      if (t_q16 <= 0) continue;
      const std::int64_t idx = std::min<std::int64_t>((t_q16 + 0x8000) >> 16, 255);
      const std::uint8_t cval = table[static_cast<std::size_t>(idx)];
      if (cval > row[x]) row[x] = cval;
    }
  }
}

namespace {

// floor(a / b) for b > 0.
constexpr std::int64_t floor_div(std::int64_t a, std::int64_t b) noexcept {
  const std::int64_t q = a / b;
  return q * b > a ? q - 1 : q;
}

}  // namespace

BandLineRows::BandLineRows(const BaseLine& line, int x, int stride) noexcept {
  std::int64_t dx = line.b.x_q4 - line.a.x_q4;
  std::int64_t dy = line.b.y_q4 - line.a.y_q4;
  if (dx < 0) {
    dx = -dx;
    dy = -dy;
  }
  if (dx == 0) {
    dx = 1;
    dy = 0;
  }
  den_ = 16 * dx;
  num_ = static_cast<std::int64_t>(line.a.y_q4) * dx +
         (16 * static_cast<std::int64_t>(x) - line.a.x_q4) * dy;
  q_ = floor_div(num_, den_);
  rem_ = num_ - q_ * den_;   // in [0, den)
  step_ = 16 * dy * stride;  // num(x + stride) - num(x)
  step_q_ = floor_div(step_, den_);
  step_r_ = step_ - step_q_ * den_;  // in [0, den)
}

std::int64_t BandLineRows::row_after(std::int64_t k) const noexcept {
  return floor_div(num_ + k * step_, den_);
}

BandColumns band_columns(const ObstacleBand& band, int width) noexcept {
  return {std::max(0, band.x0_q4 >> 4), std::min(width - 1, -((-band.x1_q4) >> 4))};
}

int band_whole_rows(const ObstacleBand& band, int width, int height,
                    std::int32_t margin_px) noexcept {
  const auto [x0, x1] = band_columns(band, width);
  if (x0 > x1) return 0;
  const BandLineRows line(band.line, x0);
  return static_cast<int>(std::clamp<std::int64_t>(
      std::min(line.row(), line.row_after(x1 - x0)) - margin_px, 0, std::max(height, 0)));
}

void clear_above_band(const PlaneView& mask, const ObstacleBand& band,
                      std::int32_t margin_px) noexcept {
  const auto [x0, x1] = band_columns(band, mask.width);
  if (x0 > x1) return;
  BandLineRows line(band.line, x0);
  // The rows above the line at both ends (the line is straight: above it everywhere
  // between) are cleared row by row, the column loop does the rest: a horizon band over
  // every column is mostly whole rows.
  const int top = band_whole_rows(band, mask.width, mask.height, margin_px);
  for (int y = 0; y < top; ++y) std::fill_n(mask.row(y) + x0, x1 - x0 + 1, std::uint8_t{0});
  for (int x = x0; x <= x1; ++x, line.next()) {
    const int rows =
        static_cast<int>(std::clamp<std::int64_t>(line.row() - margin_px, 0, mask.height));
    for (int y = top; y < rows; ++y) mask.row(y)[x] = 0;
  }
}

bool mask_explains_band(const ConstPlaneView& mask, const ObstacleBand& band,
                        std::int32_t margin_px, std::int32_t rows_above, std::int32_t rows_below,
                        std::int32_t min_columns) noexcept {
  const auto [x0, x1] = band_columns(band, mask.width);
  if (x0 > x1 || mask.height <= 0) return false;
  BandLineRows line(band.line, x0);
  std::int32_t columns = 0;
  for (int x = x0; x <= x1; ++x, line.next()) {
    const std::int64_t at = line.row();
    // The window's rows clipped to the image (empty when it lies wholly outside).
    const int lo = static_cast<int>(std::max<std::int64_t>(at - margin_px - rows_above, 0));
    const int hi = static_cast<int>(std::min<std::int64_t>(at + rows_below, mask.height - 1));
    for (int y = lo; y <= hi; ++y) {
      if (mask.row(y)[x] == 0) {
        if (++columns >= min_columns) return true;
        break;
      }
    }
  }
  return false;
}

void seed_points(const PlaneView& weight, std::span<const ImagePoint> points,
                 std::int32_t radius_px) noexcept {
  const std::int32_t r2 = radius_px * radius_px;
  for (const ImagePoint& p : points) {
    const int y0 = std::max(0, p.y - radius_px);
    const int y1 = std::min(weight.height - 1, p.y + radius_px);
    for (int y = y0; y <= y1; ++y) {
      const int dy = y - p.y;
      const int x0 = std::max(0, p.x - radius_px);
      const int x1 = std::min(weight.width - 1, p.x + radius_px);
      std::uint8_t* row = weight.row(y);
      for (int x = x0; x <= x1; ++x) {
        const int dx = x - p.x;
        if (dx * dx + dy * dy <= r2) row[x] = 255;
      }
    }
  }
}

}  // namespace ge::vision
