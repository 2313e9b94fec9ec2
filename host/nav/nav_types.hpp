#pragma once
// Value types shared by the planner kernels: the robot pose, the local map view (the ROS
// OccupancyGrid convention, as host/mapping exports it) and where the rangers sit.

#include <cmath>
#include <cstdint>
#include <numbers>
#include <span>

namespace ge::nav {

inline constexpr double kPi = std::numbers::pi;

// The same angle in [-pi, pi].
[[nodiscard]] inline double wrap_angle(double a) noexcept {
  return std::remainder(a, 2 * kPi);
}

// World frame, millimetres; yaw counter-clockwise from +x, radians.
struct Pose {
  double x_mm = 0, y_mm = 0, yaw_rad = 0;
};

// A view, not owning. ROS nav_msgs/OccupancyGrid: -1 unknown, 0..100 percent occupied,
// row-major; row 0 is the lowest world y, column 0 the lowest x.
struct LocalMap {
  std::span<const std::int8_t> cells;
  std::int32_t width = 0, height = 0;  // cells
  double cell_mm = 50;
  double origin_x_mm = 0, origin_y_mm = 0;  // world position of cell (0,0)'s lower-left corner
};

// A ranger on the robot, robot frame (x forward, y left, yaw CCW). Same fields as
// pipeline::RangerPlacement (host/pipeline/seed_lane.hpp); nav does not depend on pipeline.
struct RangerPlacement {
  double x_mm = 0, y_mm = 0, yaw_rad = 0;
  std::uint32_t max_mm = 4500;
  double beam_width_rad = 0.26;  // full cone angle
};

// Cell index helpers. Cells are addressed (col, row) = (cx, cy).
struct Cell {
  std::int32_t x = 0, y = 0;
  bool operator==(const Cell&) const = default;
};

}  // namespace ge::nav
