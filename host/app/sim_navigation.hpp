#pragma once
// groundeye sim's navigation: the planner's configuration from the robot file, and the
// ground truth its figures are measured against (issue 8): the true occupancy of a
// simulated world and the shortest collision-free path through it, and goals for random
// trials. Start-up and report code: allocates, may throw.

#include <cstdint>
#include <optional>
#include <vector>

#include "hal/sim/sim_world.hpp"
#include "hal/sim/world.hpp"
#include "host/app/robot_config.hpp"
#include "host/nav/nav_types.hpp"
#include "host/nav/planner.hpp"

namespace ge::app {

// The planner's configuration: base and limits, the grid's cell size, navigation settings.
[[nodiscard]] nav::PlannerConfig planner_config(const RobotConfig& config);
// The robot file's rangers as the planner sees them (robot frame).
[[nodiscard]] std::vector<nav::RangerPlacement> ranger_placements(const RobotConfig& config);

// The world's static obstacles that the robot cannot pass over (parts higher than the robot
// pass over it), rasterised: a cell is blocked (100) when its square overlaps a footprint,
// free (0) otherwise. Moving obstacles (the ball) are taken at their t = 0 position.
struct TrueMap {
  std::vector<std::int8_t> cells;
  std::int32_t width = 0, height = 0;
  double cell_mm = 50.0;
  double origin_x_mm = 0.0, origin_y_mm = 0.0;  // lower-left corner of cell (0, 0)

  [[nodiscard]] nav::LocalMap view() const noexcept {
    return nav::LocalMap{cells, width, height, cell_mm, origin_x_mm, origin_y_mm};
  }
};
[[nodiscard]] TrueMap true_map(const hal::sim::SimWorld& world, double cell_mm);

// The length of the shortest path from start to goal through the true map for a robot the
// size the planner inflates obstacles by (A* on the 8-connected grid, then shortened by
// line of sight through free cells, so diagonal staircases do not count against the robot).
// Nothing when the goal cannot be reached.
[[nodiscard]] std::optional<double> shortest_path_mm(const TrueMap& map,
                                                     const nav::PlannerConfig& config,
                                                     const nav::Pose& start,
                                                     const hal::sim::Goal& goal);

// A goal for a random trial: 3 to 5 m ahead of the robot's start (the direction the
// world's obstacles were placed in), inside the room, reachable in the true map. Nothing
// when no candidate is reachable.
[[nodiscard]] std::optional<hal::sim::Goal> choose_goal(const hal::sim::World& world,
                                                        const TrueMap& map,
                                                        const nav::PlannerConfig& config);

}  // namespace ge::app
