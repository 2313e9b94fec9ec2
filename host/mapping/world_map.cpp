#include "host/mapping/world_map.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ge::mapping {

namespace {

constexpr std::int32_t kMaxSideCells = 32768;
constexpr std::int64_t kMaxCells = std::int64_t{1} << 26;  // 128 MB of int16

[[noreturn]] void reject(const std::string& what) {
  throw std::invalid_argument("world map: " + what);
}

}  // namespace

WorldMap::WorldMap(const WorldMapConfig& config, const OccupancyGrid& local)
    : config_(config),
      local_cell_mm_(local.config().cell_mm),
      max_q8_(local.max_log_odds_q8()),
      occupied_q8_(local.occupied_threshold_q8()) {
  if (config.width_cells < 1 || config.width_cells > kMaxSideCells) {
    reject("width_cells = " + std::to_string(config.width_cells) + " must be 1 to " +
           std::to_string(kMaxSideCells));
  }
  if (config.height_cells < 1 || config.height_cells > kMaxSideCells) {
    reject("height_cells = " + std::to_string(config.height_cells) + " must be 1 to " +
           std::to_string(kMaxSideCells));
  }
  const std::int64_t cells = std::int64_t{config.width_cells} * config.height_cells;
  if (cells > kMaxCells) {
    reject("width_cells x height_cells = " + std::to_string(cells) + " exceeds " +
           std::to_string(kMaxCells) + " cells: use a larger cell_mm or a smaller area");
  }
  if (config.cell_mm < 1) {
    reject("cell_mm = " + std::to_string(config.cell_mm) + " must be at least 1");
  }
  if (config.cell_mm % local_cell_mm_ != 0) {
    reject("cell_mm = " + std::to_string(config.cell_mm) +
           " must equal the local grid's cell_mm = " + std::to_string(local_cell_mm_) +
           " or be an integer multiple of it");
  }
  const double x1 = config.origin_x_mm + static_cast<double>(config.width_cells) * config.cell_mm;
  const double y1 = config.origin_y_mm + static_cast<double>(config.height_cells) * config.cell_mm;
  if (!std::isfinite(config.origin_x_mm) || std::fabs(config.origin_x_mm) >= kMaxCoordinateMm ||
      std::fabs(x1) >= kMaxCoordinateMm) {
    reject("origin_x_mm = " + std::to_string(config.origin_x_mm) +
           " (with width_cells x cell_mm) must keep the map within 1000 km of the world origin");
  }
  if (!std::isfinite(config.origin_y_mm) || std::fabs(config.origin_y_mm) >= kMaxCoordinateMm ||
      std::fabs(y1) >= kMaxCoordinateMm) {
    reject("origin_y_mm = " + std::to_string(config.origin_y_mm) +
           " (with height_cells x cell_mm) must keep the map within 1000 km of the world origin");
  }
  cells_.assign(static_cast<std::size_t>(cells), kUnknown);
  // The same table as OccupancyGrid's, so both export the same percentages.
  percent_table_.resize(static_cast<std::size_t>(2 * max_q8_ + 1));
  for (std::int32_t l = -max_q8_; l <= max_q8_; ++l) {
    const double p = 1.0 / (1.0 + std::exp(-l / 256.0));
    percent_table_[static_cast<std::size_t>(l + max_q8_)] =
        static_cast<std::int8_t>(std::lround(p * 100.0));
  }
}

void WorldMap::clear() noexcept {
  std::fill(cells_.begin(), cells_.end(), kUnknown);
}

void WorldMap::merge(const OccupancyGrid& local) noexcept {
  const GridInfo li = local.info();
  if (li.cell_mm != local_cell_mm_) {
    ++rejected_merges_;
    return;
  }
  const std::int32_t n = local.size();
  const double lc = li.cell_mm, wc = config_.cell_mm;
  // World column (row) of local column i's (row j's) centre. Bounded (local origin within
  // int32 mm, world origin within 1e9 mm, wc >= 1), so the casts are defined.
  const auto centre_x = [&](std::int32_t i) { return li.origin_x_mm + (i + 0.5) * lc; };
  const auto centre_y = [&](std::int32_t j) { return li.origin_y_mm + (j + 0.5) * lc; };
  const auto world_col = [&](std::int32_t i) {
    return static_cast<std::int64_t>(std::floor((centre_x(i) - config_.origin_x_mm) / wc));
  };
  const auto world_row = [&](std::int32_t j) {
    return static_cast<std::int64_t>(std::floor((centre_y(j) - config_.origin_y_mm) / wc));
  };
  // The mapping is monotone in both axes, so the local cells of one world cell form one
  // block of consecutive columns and rows: each world cell is visited once per call, which
  // is what makes "maximum among the cells merged in this call" need no scratch marks.
  for (std::int32_t j0 = 0; j0 < n;) {
    const std::int64_t wr = world_row(j0);
    std::int32_t j1 = j0 + 1;
    while (j1 < n && world_row(j1) == wr) ++j1;
    const bool row_inside = wr >= 0 && wr < config_.height_cells;
    for (std::int32_t i0 = 0; i0 < n;) {
      const std::int64_t wcol = world_col(i0);
      std::int32_t i1 = i0 + 1;
      while (i1 < n && world_col(i1) == wcol) ++i1;
      std::int32_t best = -max_q8_;
      std::uint32_t evidence = 0;
      for (std::int32_t j = j0; j < j1; ++j) {
        const double y = centre_y(j);
        for (std::int32_t i = i0; i < i1; ++i) {
          const std::int16_t l = local.log_odds_q8_at(centre_x(i), y);
          if (l == OccupancyGrid::kUnknown) continue;
          ++evidence;
          best = std::max<std::int32_t>(best, l);
        }
      }
      if (evidence > 0) {
        if (row_inside && wcol >= 0 && wcol < config_.width_cells) {
          cells_[static_cast<std::size_t>(wr * config_.width_cells + wcol)] =
              static_cast<std::int16_t>(std::min<std::int32_t>(best, max_q8_));
        } else {
          dropped_ += evidence;
        }
      }
      i0 = i1;
    }
    j0 = j1;
  }
}

GridInfo WorldMap::info() const noexcept {
  GridInfo i;
  i.width = config_.width_cells;
  i.height = config_.height_cells;
  i.cell_mm = config_.cell_mm;
  i.origin_x_mm = config_.origin_x_mm;
  i.origin_y_mm = config_.origin_y_mm;
  return i;
}

void WorldMap::export_occupancy(std::span<std::int8_t> out, GridInfo& info_out) const noexcept {
  info_out = info();
  if (out.size() < cells_.size()) {
    info_out.width = info_out.height = 0;
    return;
  }
  std::int8_t* o = out.data();
  for (const std::int16_t l : cells_) {
    *o++ = l == kUnknown ? std::int8_t{-1} : percent_table_[static_cast<std::size_t>(l + max_q8_)];
  }
}

bool WorldMap::cell_of(double x_mm, double y_mm, std::int32_t& col,
                       std::int32_t& row) const noexcept {
  if (!std::isfinite(x_mm) || !std::isfinite(y_mm)) return false;
  const double fx = std::floor((x_mm - config_.origin_x_mm) / config_.cell_mm);
  const double fy = std::floor((y_mm - config_.origin_y_mm) / config_.cell_mm);
  if (fx < 0 || fx >= config_.width_cells || fy < 0 || fy >= config_.height_cells) return false;
  col = static_cast<std::int32_t>(fx);
  row = static_cast<std::int32_t>(fy);
  return true;
}

std::int16_t WorldMap::log_odds_q8_at(double x_mm, double y_mm) const noexcept {
  std::int32_t col = 0, row = 0;
  if (!cell_of(x_mm, y_mm, col, row)) return kUnknown;
  return cells_[static_cast<std::size_t>(row) * static_cast<std::size_t>(config_.width_cells) +
                static_cast<std::size_t>(col)];
}

bool WorldMap::occupied_at(double x_mm, double y_mm) const noexcept {
  const std::int16_t l = log_odds_q8_at(x_mm, y_mm);
  return l != kUnknown && l >= occupied_q8_;
}

}  // namespace ge::mapping
