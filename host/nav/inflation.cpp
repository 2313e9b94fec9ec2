#include "host/nav/inflation.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ge::nav {

Cell CostGrid::cell_of(double x_mm, double y_mm) const noexcept {
  return {static_cast<std::int32_t>(std::floor((x_mm - origin_x_mm) / cell_mm)),
          static_cast<std::int32_t>(std::floor((y_mm - origin_y_mm) / cell_mm))};
}

Inflator::Inflator(const InflationConfig& config) : config_(config) {
  if (!(config.cell_mm > 0)) {
    throw std::invalid_argument("nav inflation: cell_mm must be > 0 (got " +
                                std::to_string(config.cell_mm) + "); set the map cell size");
  }
  if (!(config.radius_mm >= 0) || config.radius_mm > 100 * config.cell_mm) {
    throw std::invalid_argument("nav inflation: radius_mm must be in [0, 100 cells] (got " +
                                std::to_string(config.radius_mm) +
                                "); check the robot radius and inflation margin");
  }
  if (config.occupied_percent < 1 || config.occupied_percent > 100) {
    throw std::invalid_argument("nav inflation: occupied_percent must be in 1..100 (got " +
                                std::to_string(config.occupied_percent) + ")");
  }
  if (config.max_cells == 0) {
    throw std::invalid_argument("nav inflation: max_cells must be > 0");
  }
  if (!(config.caution_radius_mm >= 0) || config.caution_radius_mm > 100 * config.cell_mm) {
    throw std::invalid_argument("nav inflation: caution_radius_mm must be in [0, 100 cells] (got " +
                                std::to_string(config.caution_radius_mm) + ")");
  }
  const double outer = std::max(config.radius_mm, config.caution_radius_mm);
  const auto r = static_cast<std::int32_t>(std::ceil(outer / config.cell_mm));
  const double r2 = (config.radius_mm / config.cell_mm) * (config.radius_mm / config.cell_mm);
  const double o2 = (outer / config.cell_mm) * (outer / config.cell_mm);
  for (std::int32_t dy = -r; dy <= r; ++dy) {
    for (std::int32_t dx = -r; dx <= r; ++dx) {
      const auto d2 = static_cast<double>(dx * dx + dy * dy);
      if (d2 > o2 + 1e-9) continue;
      disc_.push_back({dx, dy});
      disc_class_.push_back(d2 <= r2 + 1e-9 ? kInflated : kCaution);
    }
  }
  cells_.assign(config.max_cells, kUnknown);
  grid_.cell_mm = config.cell_mm;
}

bool Inflator::inflate(const LocalMap& map) noexcept {
  grid_.width = grid_.height = 0;
  grid_.cells = {};
  if (map.width <= 0 || map.height <= 0) return false;
  const std::size_t w = static_cast<std::size_t>(map.width);
  const std::size_t n = w * static_cast<std::size_t>(map.height);
  if (n > cells_.size() || map.cells.size() < n) return false;
  if (std::fabs(map.cell_mm - config_.cell_mm) > 1e-6 * config_.cell_mm) return false;
  for (std::size_t i = 0; i < n; ++i) {
    const std::int8_t p = map.cells[i];
    cells_[i] = p < 0 ? kUnknown : (p >= config_.occupied_percent ? kOccupied : kFree);
  }
  // Stamp the disc around every occupied cell on the border of its obstacle (kOccupied
  // itself stays). Interior cells add nothing: for any cell p, its nearest occupied cell q
  // has a 4-neighbour that is not occupied, or the neighbour of q one step toward p would
  // be occupied and nearer.
  const Cell* disc = disc_.data();
  const std::uint8_t* disc_class = disc_class_.data();
  const std::size_t disc_n = disc_.size();
  auto occupied = [&](std::int32_t x, std::int32_t y) {
    return cells_[static_cast<std::size_t>(y) * w + static_cast<std::size_t>(x)] == kOccupied;
  };
  for (std::int32_t y = 0; y < map.height; ++y) {
    for (std::int32_t x = 0; x < map.width; ++x) {
      if (!occupied(x, y)) continue;
      const bool interior = (x == 0 || occupied(x - 1, y)) && (y == 0 || occupied(x, y - 1)) &&
                            (x + 1 == map.width || occupied(x + 1, y)) &&
                            (y + 1 == map.height || occupied(x, y + 1));
      if (interior) continue;
      for (std::size_t k = 0; k < disc_n; ++k) {
        const std::int32_t cx = x + disc[k].x, cy = y + disc[k].y;
        if (cx < 0 || cy < 0 || cx >= map.width || cy >= map.height) continue;
        std::uint8_t& c = cells_[static_cast<std::size_t>(cy) * w + static_cast<std::size_t>(cx)];
        if (c == kOccupied || c == kInflated) continue;
        c = disc_class[k];  // kInflated, or kCaution over kFree, kUnknown or kCaution
      }
    }
  }
  grid_.cells = {cells_.data(), n};
  grid_.width = map.width;
  grid_.height = map.height;
  grid_.origin_x_mm = map.origin_x_mm;
  grid_.origin_y_mm = map.origin_y_mm;
  return true;
}

}  // namespace ge::nav
