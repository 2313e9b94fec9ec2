#pragma once
// A large fixed world-aligned map the robot-centred OccupancyGrid feeds for long runs (issue
// 5: the grid "can feed a larger world map"). Allocated once at start-up; merge() copies the
// local window's evidence into it without allocation, so cells the local grid scrolls out are
// kept here.
//
// Cells hold the local grid's Q8 log-odds (int16, 256 = 1 nat) with its saturation and
// occupied threshold, taken from the grid given at start-up; never-observed cells are
// unknown (OccupancyGrid::kUnknown, exported -1). Each local cell holding evidence (not
// unknown) goes to the world cell covering its centre:
// - world cell_mm == local cell_mm: the newest local value replaces the world cell (the local
//   grid has already accumulated the evidence; adding it again would count it twice);
// - world cell_mm == k * local cell_mm: the world cell takes the maximum log-odds of the local
//   cells merged into it in this call (conservative for the planner: one occupied local cell
//   makes the coarse cell occupied). Only cells touched in this call are replaced.
// With one local cell per world cell the two rules coincide, so one code path does both.
//
// Who calls merge() is not wired here: the grid stage or the app calls it every N frames,
// before recentre() scrolls cells out. Merging after each frame's updates (before the next
// recentre()) loses nothing; every N frames can lose only the last N frames' evidence on
// cells that leave the window in between (at the window's edges, at most N frames of travel
// from them).

#include <cstdint>
#include <span>
#include <vector>

#include "host/mapping/grid_types.hpp"
#include "host/mapping/occupancy_grid.hpp"

namespace ge::mapping {

struct WorldMapConfig {
  // World position of cell (0,0)'s lower-left corner.
  double origin_x_mm = -10000, origin_y_mm = -10000;
  std::int32_t width_cells = 400, height_cells = 400;  // 400 x 50 mm = 20 m x 20 m, 320 KB
  std::int32_t cell_mm = 50;  // the local grid's cell_mm or an integer multiple of it
};

class WorldMap {
 public:
  static constexpr std::int16_t kUnknown = OccupancyGrid::kUnknown;

  // Start-up: allocates width x height cells, all unknown. Throws std::invalid_argument for
  // a side below 1 or above 32768 cells, more than 2^26 cells in all, a cell_mm below 1 or
  // not a multiple of local's, or an origin / extent that is not finite or beyond 1000 km.
  WorldMap(const WorldMapConfig& config, const OccupancyGrid& local);

  // Copies local's evidence in (rules above). Local cells whose centre falls outside the map
  // are counted in dropped(). A grid whose cell_mm is not the start-up grid's is not merged
  // (rejected_merges() counts it). No allocation.
  void merge(const OccupancyGrid& local) noexcept;

  // ROS OccupancyGrid convention as OccupancyGrid::export_occupancy: -1 unknown, 0..100;
  // row-major, row 0 at the lowest world y; out.size() >= width*height (else nothing is
  // written and info.width = 0).
  void export_occupancy(std::span<std::int8_t> out, GridInfo& info) const noexcept;
  [[nodiscard]] GridInfo info() const noexcept;
  // At or above the local grid's occupied threshold (false outside the map or unknown).
  [[nodiscard]] bool occupied_at(double x_mm, double y_mm) const noexcept;
  // The raw cell (kUnknown outside the map too).
  [[nodiscard]] std::int16_t log_odds_q8_at(double x_mm, double y_mm) const noexcept;

  void clear() noexcept;  // every cell unknown; the counters stay

  // Local evidence cells that fell outside the map, summed over all merges.
  [[nodiscard]] std::uint64_t dropped() const noexcept { return dropped_; }
  [[nodiscard]] std::uint64_t rejected_merges() const noexcept { return rejected_merges_; }
  [[nodiscard]] const WorldMapConfig& config() const noexcept { return config_; }
  [[nodiscard]] std::int16_t max_log_odds_q8() const noexcept { return max_q8_; }
  [[nodiscard]] std::int16_t occupied_threshold_q8() const noexcept { return occupied_q8_; }

 private:
  [[nodiscard]] bool cell_of(double x_mm, double y_mm, std::int32_t& col,
                             std::int32_t& row) const noexcept;

  WorldMapConfig config_;
  std::int32_t local_cell_mm_;
  std::int16_t max_q8_, occupied_q8_;
  std::uint64_t dropped_ = 0, rejected_merges_ = 0;
  std::vector<std::int16_t> cells_;         // width x height, row 0 at the lowest y
  std::vector<std::int8_t> percent_table_;  // index l + max_q8 -> 0..100
};

}  // namespace ge::mapping
