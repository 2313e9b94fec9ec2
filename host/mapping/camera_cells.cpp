#include "host/mapping/camera_cells.hpp"

#include <algorithm>
#include <cmath>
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
  pixels_.assign(static_cast<std::size_t>(cols_) * static_cast<std::size_t>(rows_), 0);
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
      pixels_[static_cast<std::size_t>(cell)] = static_cast<std::uint16_t>(
          std::min<int>(0xFFFF, pixels_[static_cast<std::size_t>(cell)] + (end - x)));
      x = end;
    }
  }
  reciprocal_q24_.assign(pixels_.size(), 0);
  for (std::size_t c = 0; c < pixels_.size(); ++c) {
    if (pixels_[c] >= min_pixels_) {
      reciprocal_q24_[c] = ((1u << 24) + pixels_[c] - 1u) / pixels_[c];  // rounded up
    }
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
  return o;
}

bool CameraCellProjector::observe(vision::ConstPlaneView mask,
                                  CameraObservation& out) const noexcept {
  if (out.fraction_q8.size() != pixels_.size() || out.obstacle_pixels.size() != pixels_.size()) {
    return false;
  }
  if (mask.data == nullptr || mask.width != width_ || mask.height != height_) {
    out.clear();
    return false;
  }
  std::uint16_t* const obstacle = out.obstacle_pixels.data();
  std::fill(out.obstacle_pixels.begin(), out.obstacle_pixels.end(), std::uint16_t{0});
  for (const Run& run : runs_) {
    const std::uint8_t* p = mask.row(run.y) + run.x0;
    unsigned floor = 0;
    for (unsigned i = 0; i < run.length; ++i) floor += static_cast<unsigned>(p[i] >> 7);
    obstacle[run.cell] = static_cast<std::uint16_t>(obstacle[run.cell] + (run.length - floor));
  }
  // Gittoes & Green III.E: the obstacle share of the cell's pixels, judged later against
  // obstacle_fraction; cells with fewer than min_cell_pixels pixels stay unknown.
  for (std::size_t c = 0; c < pixels_.size(); ++c) {
    const std::uint32_t r = reciprocal_q24_[c];
    const auto f = static_cast<std::uint32_t>((static_cast<std::uint64_t>(obstacle[c]) * r) >> 16);
    out.fraction_q8[c] =
        r == 0 ? CameraObservation::kUnknown : static_cast<std::uint16_t>(std::min(f, 256u));
  }
  return true;
}

}  // namespace ge::mapping
