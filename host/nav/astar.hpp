#pragma once
// A* on the inflated grid (Maier et al. VI.C: "the map is used for planning collision-free
// motions by applying A*"). 8-connected, integer step costs (1000 straight, 1414 diagonal,
// times the entered cell's weight), octile heuristic (admissible and consistent for these
// costs, so the first time the goal is popped its cost is optimal). Everything is
// preallocated for max_cells: an indexed binary heap over a fixed array (decrease-key, no
// duplicates), cost, parent and state arrays.
//
// Moves: into kFree (weight 1), kUnknown (unknown_weight), kCaution (caution_weight, at
// least the unknown weight: near an obstacle, seen or not); into kInflated only from a
// kInflated cell (escape_weight): a robot that stands inside an inflated zone (pushed there
// by tracking error or a newly seen obstacle) may leave it, but a path never enters one;
// never into kOccupied. A diagonal move needs both cells beside it enterable (no corner
// cutting). A goal outside the grid is reached through a virtual node: leaving the grid from
// a border cell costs the octile distance from that cell to the goal (an exact lower bound
// of the rest, so A* stays optimal for "cost inside + octile outside").
//
// Nearest reachable cell (plan(..., nearest_on_failure = true)): when the goal cannot be
// reached (no path, or its cell inflated or occupied), the search has closed every cell
// reachable from the start; the one with the smallest heuristic (octile distance to the
// goal; of equals the cheaper, then the lower id) that the robot may stand in (not
// kInflated; the start as the last resort) ends a partial path (kPartial). This is the
// standard fallback of grid planners (ROS navfn / Nav2 "tolerance": the reachable point
// nearest the goal). path_to() then gives the optimal path to any other cell that search
// closed (the planner keeps an earlier partial target with it, planner.cpp).

#include <cstdint>
#include <span>
#include <vector>

#include "host/nav/inflation.hpp"

namespace ge::nav {

struct AStarConfig {
  std::size_t max_cells = 200 * 200;
  std::uint32_t unknown_weight = 2;  // inflation.hpp says why unknown is traversable
  std::uint32_t escape_weight = 8;   // leaving an inflated zone
  std::uint32_t caution_weight = 4;  // entering a kCaution cell (near an obstacle)
};

enum class PlanStatus : std::uint8_t {
  kFound,
  kNoPath,        // the goal's cell cannot be reached (or is itself inflated or occupied)
  kStartBlocked,  // the start cell is occupied or outside the grid
  kTooLarge,      // the grid has more cells than max_cells
  kPartial,       // nearest_on_failure: the goal cannot be reached; the path ends at the
                  // reachable cell nearest it (PlanResult::end)
};

struct PlanResult {
  PlanStatus status = PlanStatus::kNoPath;
  std::uint32_t cost = 0;     // in 1/1000 cell steps (weights included)
  std::size_t length = 0;     // cells written to the path (start first, last inside the grid)
  bool goal_outside = false;  // the goal lies outside; the path ends on the border
  std::size_t expanded = 0;   // nodes closed (for benchmarks)
  Cell end{};                 // the path's last cell (kFound, kPartial)
  std::uint32_t end_h = 0;    // octile distance from end to the goal (0 when kFound inside)
};

class AStar {
 public:
  static constexpr std::uint32_t kStraight = 1000;
  static constexpr std::uint32_t kDiagonal = 1414;

  // Start-up: allocates; throws std::invalid_argument on a bad config.
  explicit AStar(const AStarConfig& config);

  // Plans from start to goal (cells of grid; goal may be outside). path_out receives the
  // cells, start first; it must hold max_cells. No allocation. nearest_on_failure: a goal
  // that cannot be reached gives kPartial (the path to the reachable cell nearest it)
  // instead of kNoPath.
  [[nodiscard]] PlanResult plan(const CostGrid& grid, Cell start, Cell goal,
                                std::span<Cell> path_out, bool nearest_on_failure = false) noexcept;
  // After a plan() that closed cell c (on the last grid): the optimal path to c (start
  // first) into path_out and its length; 0 when that search did not close c, or c is
  // kInflated (not a cell to stand in) or outside that grid. No allocation.
  [[nodiscard]] std::size_t path_to(Cell c, std::span<Cell> path_out) const noexcept;

  [[nodiscard]] static std::uint32_t octile(Cell a, Cell b) noexcept;
  // Weight of entering `to` from `from`; 0 = not allowed.
  [[nodiscard]] static std::uint32_t step_weight(std::uint8_t from, std::uint8_t to,
                                                 const AStarConfig& config) noexcept;
  [[nodiscard]] const AStarConfig& config() const noexcept { return config_; }

 private:
  void heap_push_or_decrease(std::uint32_t node) noexcept;
  std::uint32_t heap_pop() noexcept;
  void sift_up(std::size_t i) noexcept;
  void sift_down(std::size_t i) noexcept;
  [[nodiscard]] bool heap_less(std::uint32_t a, std::uint32_t b) const noexcept;
  [[nodiscard]] std::size_t write_path(std::int32_t last, std::span<Cell> path_out) const noexcept;

  AStarConfig config_;
  std::vector<std::uint32_t> g_;         // cost from the start; node max_cells = virtual goal
  std::vector<std::uint32_t> f_;         // g + h
  std::vector<std::int32_t> parent_;     // -1 none
  std::vector<std::uint8_t> state_;      // 0 unseen, 1 open, 2 closed
  std::vector<std::uint32_t> heap_;      // node ids
  std::vector<std::uint32_t> heap_pos_;  // node -> index in heap_
  std::size_t heap_size_ = 0;
  const CostGrid* last_grid_ = nullptr;  // the grid of the last search (path_to)
};

}  // namespace ge::nav
