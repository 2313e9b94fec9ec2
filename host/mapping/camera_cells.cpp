#include "host/mapping/camera_cells.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

#include "host/mapping/floor_backprojection.hpp"

namespace ge::mapping {

bool CameraObservation::seen_at(std::int32_t x_mm, std::int32_t y_mm) const noexcept {
  if (cell_mm <= 0) return false;
  const std::int32_t dx = x_mm - x0_mm, dy = y_mm - y0_mm;
  if (dx < 0 || dy < 0) return false;
  return at(dx / cell_mm, dy / cell_mm) != kUnknown;
}

void CameraObservation::clear() noexcept {
  std::fill(fraction_q8.begin(), fraction_q8.end(), kUnknown);
  std::fill(obstacle_pixels.begin(), obstacle_pixels.end(), std::uint16_t{0});
  std::fill(visible_pixels.begin(), visible_pixels.end(), std::uint16_t{0});
  std::fill(first_visible_row.begin(), first_visible_row.end(), std::uint16_t{0});
}

namespace {

std::int32_t floor_div(double v, std::int32_t d) {
  return static_cast<std::int32_t>(std::floor(v / d));
}

}  // namespace

CameraCellProjector::CameraCellProjector(const vision::CameraGeometry& g, int width, int height,
                                         const GridConfig& config)
    : width_(width),
      height_(height),
      cell_mm_(config.cell_mm),
      min_pixels_(std::max<std::int32_t>(1, config.min_cell_pixels)) {
  if (width <= 0 || height <= 0 || width > 4096 || height > 4096) {
    throw std::invalid_argument("camera cells: working resolution " + std::to_string(width) +
                                " x " + std::to_string(height) + " is outside 1..4096");
  }
  if (config.cell_mm <= 0 || config.trusted_range_mm <= 0) {
    throw std::invalid_argument("camera cells: grid cell_mm (" + std::to_string(config.cell_mm) +
                                ") and trusted_range_mm (" +
                                std::to_string(config.trusted_range_mm) + ") must be positive");
  }
  if (config.occlusion_band_mm < 0) {
    throw std::invalid_argument("camera cells: grid occlusion_band_mm (" +
                                std::to_string(config.occlusion_band_mm) +
                                ") must be zero or positive");
  }
  // Pass 1: the cell of every pixel centre (OpenCV convention: pixel (x, y) is centred at
  // (x, y)), or none; and the bounding box of the cells used.
  const double range2 = static_cast<double>(config.trusted_range_mm) * config.trusted_range_mm;
  const double half = 0.5 * config.cell_mm;
  constexpr std::int32_t kNone = std::numeric_limits<std::int32_t>::min();
  std::vector<std::int32_t> cx(static_cast<std::size_t>(width) * static_cast<std::size_t>(height),
                               kNone);
  std::vector<std::int32_t> cy(cx.size(), kNone);
  std::int32_t min_c = std::numeric_limits<std::int32_t>::max(), max_c = kNone;
  std::int32_t min_r = min_c, max_r = kNone;
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const std::optional<FloorPointF> p = pixel_to_floor(g, x, y);
      if (!p) continue;
      const std::int32_t c = floor_div(p->x_mm, config.cell_mm);
      const std::int32_t r = floor_div(p->y_mm, config.cell_mm);
      // The trusted range is judged at the cell centre, so a cell is in or out as a whole.
      const double mx = c * static_cast<double>(config.cell_mm) + half;
      const double my = r * static_cast<double>(config.cell_mm) + half;
      if (mx * mx + my * my > range2) continue;
      const std::size_t i = static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
                            static_cast<std::size_t>(x);
      cx[i] = c;
      cy[i] = r;
      min_c = std::min(min_c, c);
      max_c = std::max(max_c, c);
      min_r = std::min(min_r, r);
      max_r = std::max(max_r, r);
    }
  }
  if (max_c == kNone) {
    throw std::invalid_argument(
        "camera cells: no pixel sees the floor within the trusted range (" +
        std::to_string(config.trusted_range_mm) +
        " mm): check camera.mount (height_mm, pitch_deg) and the intrinsics");
  }
  cols_ = max_c - min_c + 1;
  rows_ = max_r - min_r + 1;
  if (static_cast<std::int64_t>(cols_) * rows_ >= 0xFFFF) {
    throw std::invalid_argument("camera cells: " + std::to_string(cols_) + " x " +
                                std::to_string(rows_) +
                                " cells in view exceed 65534: use a larger grid.cell_mm or a "
                                "shorter grid.trusted_range_mm");
  }
  x0_mm_ = min_c * config.cell_mm;
  y0_mm_ = min_r * config.cell_mm;
  std::vector<std::int32_t> count(static_cast<std::size_t>(cols_) * static_cast<std::size_t>(rows_),
                                  0);
  run_y_min_ = height;
  run_y_max_ = -1;
  // Pass 2: runs of one cell along each row.
  for (int y = 0; y < height; ++y) {
    int x = 0;
    while (x < width) {
      const std::size_t i = static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
                            static_cast<std::size_t>(x);
      if (cx[i] == kNone) {
        ++x;
        continue;
      }
      const std::int32_t cell = (cy[i] - min_r) * cols_ + (cx[i] - min_c);
      int end = x + 1;
      while (end < width && cx[i + static_cast<std::size_t>(end - x)] == cx[i] &&
             cy[i + static_cast<std::size_t>(end - x)] == cy[i]) {
        ++end;
      }
      runs_.push_back(Run{static_cast<std::uint16_t>(y), static_cast<std::uint16_t>(x),
                          static_cast<std::uint16_t>(end - x), static_cast<std::uint16_t>(cell)});
      count[static_cast<std::size_t>(cell)] += end - x;
      run_y_min_ = std::min(run_y_min_, y);
      run_y_max_ = std::max(run_y_max_, y);
      x = end;
    }
  }
  std::int32_t max_pixels = 0;
  for (std::int32_t n : count) max_pixels = std::max(max_pixels, n);
  if (max_pixels > 0xFFFF) {
    throw std::invalid_argument("camera cells: a cell holds " + std::to_string(max_pixels) +
                                " pixels, more than 65535: use a smaller grid.cell_mm or a "
                                "lower working resolution");
  }
  pixels_.assign(count.size(), 0);
  for (std::size_t c = 0; c < count.size(); ++c) {
    pixels_[c] = static_cast<std::uint16_t>(count[c]);
  }
  // The per-frame denominator is the cell's visible pixel count, 0..max_pixels.
  reciprocal_q24_.assign(static_cast<std::size_t>(max_pixels) + 1, 0);
  for (std::int32_t n = min_pixels_; n <= max_pixels; ++n) {
    const auto un = static_cast<std::uint32_t>(n);
    reciprocal_q24_[static_cast<std::size_t>(n)] = ((1u << 24) + un - 1u) / un;  // rounded up
  }
  // Occlusion band per base row: the forward floor distance (camera level frame) of each row
  // at the principal point's column, which for a camera without roll is the same across the
  // row; the band reaches up while a row's distance is within occlusion_band_mm of the base's.
  const int u = std::clamp(static_cast<int>(std::lround(g.cx)), 0, width - 1);
  const double cyaw = std::cos(g.yaw_rad), syaw = std::sin(g.yaw_rad);
  std::vector<double> forward_mm(static_cast<std::size_t>(height), 0.0);
  std::vector<bool> on_floor(static_cast<std::size_t>(height), false);
  for (int y = 0; y < height; ++y) {
    const std::optional<FloorPointF> p = pixel_to_floor(g, u, y);
    if (!p) continue;
    on_floor[static_cast<std::size_t>(y)] = true;
    forward_mm[static_cast<std::size_t>(y)] = cyaw * (p->x_mm - g.x_mm) + syaw * (p->y_mm - g.y_mm);
  }
  band_top_.assign(static_cast<std::size_t>(height), 0);
  for (int y = 0; y < height; ++y) {
    int top = y;
    if (on_floor[static_cast<std::size_t>(y)]) {
      const double reach = forward_mm[static_cast<std::size_t>(y)] + config.occlusion_band_mm;
      while (top > 0 && on_floor[static_cast<std::size_t>(top - 1)] &&
             forward_mm[static_cast<std::size_t>(top - 1)] <= reach) {
        --top;
      }
    }
    band_top_[static_cast<std::size_t>(y)] = static_cast<std::uint16_t>(top);
  }
}

CameraObservation CameraCellProjector::make_observation() const {
  CameraObservation o;
  o.cols = cols_;
  o.rows = rows_;
  o.cell_mm = cell_mm_;
  o.x0_mm = x0_mm_;
  o.y0_mm = y0_mm_;
  o.fraction_q8.assign(pixels_.size(), CameraObservation::kUnknown);
  o.obstacle_pixels.assign(pixels_.size(), 0);
  o.visible_pixels.assign(pixels_.size(), 0);
  o.first_visible_row.assign(static_cast<std::size_t>(width_), 0);
  o.occlusion_scratch.assign(static_cast<std::size_t>(width_) + static_cast<std::size_t>(height_),
                             0);
  return o;
}

bool CameraCellProjector::observe(vision::ConstPlaneView mask,
                                  CameraObservation& out) const noexcept {
  if (out.fraction_q8.size() != pixels_.size() || out.obstacle_pixels.size() != pixels_.size() ||
      out.visible_pixels.size() != pixels_.size() ||
      out.first_visible_row.size() != static_cast<std::size_t>(width_) ||
      out.occlusion_scratch.size() !=
          static_cast<std::size_t>(width_) + static_cast<std::size_t>(height_)) {
    return false;
  }
  if (mask.data == nullptr || mask.width != width_ || mask.height != height_) {
    out.clear();
    return false;
  }
  // Occlusion, pass 1: each column's base is the lowest obstacle pixel with an obstacle pixel
  // just above it. Rows are scanned bottom-up 32 columns at a time, skipping blocks where
  // every column is floor in one of the two rows or has its base already; the scan ends
  // when every column has one. Only bases on rows that hold runs matter.
  const auto width = static_cast<std::size_t>(width_);
  std::uint16_t* const limit = out.first_visible_row.data();
  std::uint8_t* const pending = out.occlusion_scratch.data();  // 0x80: column has no base yet
  std::uint8_t* const limit_at_row = pending + width;          // 1: some column's limit
  std::fill(limit, limit + width, std::uint16_t{0});
  std::fill(pending, pending + width, std::uint8_t{0x80});
  std::fill(limit_at_row, limit_at_row + height_, std::uint8_t{0});
  std::size_t left = width;
  std::uint16_t deepest = 0;  // rows at or below it are seen in every column
  for (int base = run_y_max_; base >= std::max(1, run_y_min_) && left > 0; --base) {
    const std::uint8_t* const above = mask.row(base - 1);
    const std::uint8_t* const at = mask.row(base);
    const std::uint16_t top = band_top_[static_cast<std::size_t>(base)];
    const auto take = [&](std::size_t x) noexcept {
      if ((pending[x] & ~(above[x] | at[x])) != 0) {
        limit[x] = top;
        pending[x] = 0;
        limit_at_row[top] = 1;
        deepest = std::max(deepest, top);
        --left;
      }
    };
    std::size_t x = 0;
    for (; x + 32 <= width; x += 32) {
      std::uint64_t wa[4], wb[4], wp[4], any = 0;
      std::memcpy(wa, above + x, 32);
      std::memcpy(wb, at + x, 32);
      std::memcpy(wp, pending + x, 32);
      for (int k = 0; k < 4; ++k) any |= wp[k] & ~(wa[k] | wb[k]);
      if (any == 0) continue;
      for (std::size_t k = x; k < x + 32; ++k) take(k);
    }
    for (; x < width; ++x) take(x);
  }
  // Pass 2: the runs, each pixel clipped against its column's first visible row. Rows above
  // the deepest limit use a 0/1 visibility byte per column, rebuilt only on rows where some
  // column's limit lies, so the run loop stays a byte sum as in an unoccluded row.
  std::uint16_t* const obstacle = out.obstacle_pixels.data();
  std::uint16_t* const visible = out.visible_pixels.data();
  std::fill(out.obstacle_pixels.begin(), out.obstacle_pixels.end(), std::uint16_t{0});
  std::fill(out.visible_pixels.begin(), out.visible_pixels.end(), std::uint16_t{0});
  std::uint8_t* const seen_row = pending;  // pass 1 is done with it
  int seen_row_y = -1;
  for (const Run& run : runs_) {
    const std::uint8_t* const p = mask.row(run.y) + run.x0;
    unsigned seen = 0, floor = 0;
    if (run.y >= deepest) {
      seen = run.length;
      for (unsigned i = 0; i < run.length; ++i) floor += static_cast<unsigned>(p[i] >> 7);
    } else {
      if (run.y != seen_row_y) {
        bool changed = seen_row_y < 0;
        for (int r = seen_row_y + 1; r <= run.y && !changed; ++r) changed = limit_at_row[r] != 0;
        if (changed) {
          for (std::size_t x = 0; x < width; ++x) {
            seen_row[x] = limit[x] <= run.y ? std::uint8_t{1} : std::uint8_t{0};
          }
        }
        seen_row_y = run.y;
      }
      const std::uint8_t* const v = seen_row + run.x0;
      for (unsigned i = 0; i < run.length; ++i) {
        seen += v[i];
        floor += static_cast<unsigned>(v[i] & (p[i] >> 7));
      }
    }
    obstacle[run.cell] = static_cast<std::uint16_t>(obstacle[run.cell] + (seen - floor));
    visible[run.cell] = static_cast<std::uint16_t>(visible[run.cell] + seen);
  }
  // Gittoes & Green III.E: the obstacle share of the cell's visible pixels, judged later
  // against obstacle_fraction; cells with fewer than min_cell_pixels visible pixels stay
  // unknown.
  for (std::size_t c = 0; c < pixels_.size(); ++c) {
    const std::uint32_t r = reciprocal_q24_[visible[c]];
    const auto f = static_cast<std::uint32_t>((static_cast<std::uint64_t>(obstacle[c]) * r) >> 16);
    out.fraction_q8[c] =
        r == 0 ? CameraObservation::kUnknown : static_cast<std::uint16_t>(std::min(f, 256u));
  }
  return true;
}

}  // namespace ge::mapping
