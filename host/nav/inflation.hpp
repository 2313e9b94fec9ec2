#pragma once
// Inflation of the local map by the robot's radius plus a margin, so the planner can treat
// the robot as a point (Maier et al. VI.C plan on the occupancy grid; the configuration
// space of a disc robot is the map grown by the disc). The disc is a precomputed list of
// cell offsets; per call the work is one pass over the map plus one disc stamp per
// occupied cell, with no allocation.
//
// Cost classes per cell (CostGrid::cells):
//   kFree      known free (percent < occupied threshold)
//   kUnknown   -1 in the map. Traversable at a higher cost: the local map only knows what
//              the camera and rangers have seen, so the goal and most routes to it start
//              out unknown; forbidding unknown would leave no path at all, while costing
//              it like free would prefer unseen routes over seen ones. The reactive layer,
//              the rangers and the speed governor guard what is found there, and the fixed
//              replan rate re-routes as the map fills in.
//   kCaution   free or unknown, but within the caution radius of an occupied cell: where the
//              robot may drive but not turn on the spot (a tracked base turning in place
//              sweeps its circumscribed circle, wider than the inscribed radius the lethal
//              zone is grown by), so paths pay more to pass here and keep their distance
//              where there is room (the decaying cost band of ROS's costmap inflation)
//   kInflated  within the inflation radius of an occupied cell: lethal for the planner,
//              except to leave it when the robot already stands in it (astar.hpp)
//   kOccupied  percent >= occupied threshold

#include <cstdint>
#include <span>
#include <vector>

#include "host/nav/nav_types.hpp"

namespace ge::nav {

enum CellCost : std::uint8_t {
  kFree = 0,
  kUnknown = 1,
  kCaution = 2,
  kInflated = 254,
  kOccupied = 255
};

// The inflated grid with the geometry of the map it came from.
struct CostGrid {
  std::span<const std::uint8_t> cells;
  std::int32_t width = 0, height = 0;
  double cell_mm = 50;
  double origin_x_mm = 0, origin_y_mm = 0;

  [[nodiscard]] bool inside(Cell c) const noexcept {
    return c.x >= 0 && c.y >= 0 && c.x < width && c.y < height;
  }
  [[nodiscard]] std::uint8_t at(Cell c) const noexcept {
    return cells[static_cast<std::size_t>(c.y) * static_cast<std::size_t>(width) +
                 static_cast<std::size_t>(c.x)];
  }
  // The cell holding world point (x, y); may be outside the grid.
  [[nodiscard]] Cell cell_of(double x_mm, double y_mm) const noexcept;
  [[nodiscard]] double centre_x_mm(std::int32_t cx) const noexcept {
    return origin_x_mm + (cx + 0.5) * cell_mm;
  }
  [[nodiscard]] double centre_y_mm(std::int32_t cy) const noexcept {
    return origin_y_mm + (cy + 0.5) * cell_mm;
  }
};

struct InflationConfig {
  double cell_mm = 50;
  double radius_mm = 300;  // robot radius + margin: cells whose centre is this close to an
                           // occupied cell's centre are inflated
  std::int32_t occupied_percent = 90;  // percent >= this is occupied
  std::size_t max_cells = 200 * 200;   // capacity (width * height of the largest map)
  double caution_radius_mm = 0;        // cells this close (and not inflated) are kCaution; <=
                                       // radius_mm: none
};

class Inflator {
 public:
  // Start-up: allocates; throws std::invalid_argument on a bad config.
  explicit Inflator(const InflationConfig& config);

  // Fills the grid from map. False (and an empty grid) when the map's cell size differs
  // from the config's or it has more cells than max_cells, or the span is too short.
  [[nodiscard]] bool inflate(const LocalMap& map) noexcept;

  [[nodiscard]] const CostGrid& grid() const noexcept { return grid_; }
  [[nodiscard]] std::span<const Cell> disc() const noexcept { return disc_; }
  [[nodiscard]] const InflationConfig& config() const noexcept { return config_; }

 private:
  InflationConfig config_;
  std::vector<Cell> disc_;  // offsets (dx, dy) with |(dx, dy)| * cell <= caution radius
  std::vector<std::uint8_t> disc_class_;  // per offset: kInflated or kCaution
  std::vector<std::uint8_t> cells_;
  CostGrid grid_;
};

}  // namespace ge::nav
