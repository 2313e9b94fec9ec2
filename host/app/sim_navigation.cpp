#include "host/app/sim_navigation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "hal/sim/scene.hpp"
#include "host/nav/astar.hpp"
#include "host/nav/inflation.hpp"

namespace ge::app {

namespace sim = hal::sim;

namespace {
constexpr double kPi = 3.14159265358979;
}  // namespace

nav::PlannerConfig planner_config(const RobotConfig& c) {
  nav::PlannerConfig p;
  p.robot_length_mm = c.base.length_mm;
  p.robot_width_mm = c.base.width_mm;
  // Obstacles are inflated by half the base's width (its inscribed radius) plus the margin:
  // with the circumscribed radius every stray false-obstacle cell grows a disc wider than
  // the robot and the local map closes up. The reactive layer and the governor keep the
  // footprint's corners off obstacles while it turns.
  p.robot_radius_mm = c.base.width_mm / 2.0;
  p.track_width_mm = c.base.track_width_mm;
  p.max_speed_mm_s = c.motors.limits.max_speed_mm_s;
  p.max_accel_mm_s2 = c.motors.limits.max_accel_mm_s2;
  p.max_decel_mm_s2 = c.motors.limits.max_decel_mm_s2;
  p.slip_left = c.navigation.slip_left;
  p.slip_right = c.navigation.slip_right;
  p.estimate_slip = c.base.kind == BaseKind::kTracked;
  p.goal_tolerance_mm = c.navigation.goal_tolerance_mm;
  p.joystick_scale_mm = c.navigation.joystick_scale_mm;
  p.cell_mm = c.grid.cell_mm;
  const std::size_t side = c.grid.cells_per_side();
  p.max_map_cells = std::max<std::size_t>(side * side, 1);
  p.occupied_percent = static_cast<std::int32_t>(std::lround(c.grid.occupied_probability * 100.0));
  p.inflation_margin_mm = c.navigation.inflation_margin_mm;
  p.replan_period_ms = 1000.0 / std::max<std::uint32_t>(c.navigation.replan_hz, 1);
  p.stale_perception_ms = c.navigation.stale_perception_ms;
  p.latency_ms = c.navigation.latency_ms;
  return p;
}

std::vector<nav::RangerPlacement> ranger_placements(const RobotConfig& c) {
  std::vector<nav::RangerPlacement> out;
  for (const RangerConfig& r : c.rangers.sensors) {
    out.push_back(
        {r.x_mm, r.y_mm, r.yaw_deg * kPi / 180.0, r.max_mm, r.beam_width_deg * kPi / 180.0});
  }
  return out;
}

TrueMap true_map(const sim::SimWorld& world, double cell_mm) {
  const sim::BaseModel& robot = world.base_model();
  double x0 = std::numeric_limits<double>::max(), y0 = x0;
  double x1 = std::numeric_limits<double>::lowest(), y1 = x1;
  auto grow = [&](double x, double y) {
    x0 = std::min(x0, x);
    y0 = std::min(y0, y);
    x1 = std::max(x1, x);
    y1 = std::max(y1, y);
  };
  const sim::World& w = world.world();
  grow(w.start.x_mm, w.start.y_mm);
  for (const sim::Footprint& f : world.scene().footprints()) {
    const sim::FootprintBounds b = sim::bounds(f);
    grow(b.cx - b.half_x, b.cy - b.half_y);
    grow(b.cx + b.half_x, b.cy + b.half_y);
  }
  if (w.goal) grow(w.goal->x_mm, w.goal->y_mm);
  TrueMap m;
  m.cell_mm = cell_mm;
  m.origin_x_mm = std::floor((x0 - cell_mm) / cell_mm) * cell_mm;
  m.origin_y_mm = std::floor((y0 - cell_mm) / cell_mm) * cell_mm;
  m.width = static_cast<std::int32_t>(std::ceil((x1 + cell_mm - m.origin_x_mm) / cell_mm));
  m.height = static_cast<std::int32_t>(std::ceil((y1 + cell_mm - m.origin_y_mm) / cell_mm));
  m.cells.assign(static_cast<std::size_t>(m.width) * static_cast<std::size_t>(m.height), 0);
  for (std::int32_t cy = 0; cy < m.height; ++cy) {
    for (std::int32_t cx = 0; cx < m.width; ++cx) {
      const sim::FloorRect cell =
          sim::make_rect(m.origin_x_mm + (cx + 0.5) * cell_mm, m.origin_y_mm + (cy + 0.5) * cell_mm,
                         0.0, cell_mm, cell_mm);
      for (const sim::Footprint& f : world.scene().footprints()) {
        if (f.z0 >= robot.height_mm) continue;  // passes over the robot (SimWorld::collides)
        if (sim::overlaps(cell, f)) {
          m.cells[static_cast<std::size_t>(cy) * static_cast<std::size_t>(m.width) +
                  static_cast<std::size_t>(cx)] = 100;
          break;
        }
      }
    }
  }
  return m;
}

namespace {

// A* through the inflated true map; the path (cells) or nothing.
std::optional<std::vector<nav::Cell>> true_path(const TrueMap& map, const nav::Pose& start,
                                                double goal_x, double goal_y,
                                                nav::CostGrid& grid_out, nav::Inflator& inflator) {
  if (!inflator.inflate(map.view())) return std::nullopt;
  grid_out = inflator.grid();
  nav::AStarConfig ac;
  ac.max_cells = map.cells.size();
  nav::AStar astar(ac);
  std::vector<nav::Cell> path(map.cells.size());
  const nav::PlanResult r = astar.plan(grid_out, grid_out.cell_of(start.x_mm, start.y_mm),
                                       grid_out.cell_of(goal_x, goal_y), path);
  if (r.status != nav::PlanStatus::kFound || r.goal_outside) return std::nullopt;
  path.resize(r.length);
  return path;
}

nav::InflationConfig inflation_config(const TrueMap& map, const nav::PlannerConfig& config) {
  nav::InflationConfig ic;
  ic.cell_mm = map.cell_mm;
  const double radius = config.robot_radius_mm > 0
                            ? config.robot_radius_mm
                            : std::hypot(config.robot_length_mm, config.robot_width_mm) / 2.0;
  ic.radius_mm = radius + config.inflation_margin_mm;
  ic.occupied_percent = config.occupied_percent;
  ic.max_cells = map.cells.size();
  return ic;
}

bool free_line(const nav::CostGrid& g, double x0, double y0, double x1, double y1) {
  const double len = std::hypot(x1 - x0, y1 - y0);
  const int steps = std::max(1, static_cast<int>(std::ceil(len / (g.cell_mm * 0.25))));
  for (int i = 0; i <= steps; ++i) {
    const double t = static_cast<double>(i) / steps;
    const nav::Cell c = g.cell_of(x0 + t * (x1 - x0), y0 + t * (y1 - y0));
    if (!g.inside(c) || g.at(c) >= nav::kInflated) return false;
  }
  return true;
}

}  // namespace

std::optional<double> shortest_path_mm(const TrueMap& map, const nav::PlannerConfig& config,
                                       const nav::Pose& start, const sim::Goal& goal) {
  nav::Inflator inflator(inflation_config(map, config));
  nav::CostGrid g;
  const auto path = true_path(map, start, goal.x_mm, goal.y_mm, g, inflator);
  if (!path || path->empty()) return std::nullopt;
  // String pulling: from each kept point, jump to the furthest path cell in line of sight.
  std::vector<std::pair<double, double>> pts;
  pts.emplace_back(start.x_mm, start.y_mm);
  for (std::size_t i = 1; i + 1 < path->size(); ++i) {
    pts.emplace_back(g.centre_x_mm((*path)[i].x), g.centre_y_mm((*path)[i].y));
  }
  pts.emplace_back(goal.x_mm, goal.y_mm);
  double length = 0.0;
  std::size_t at = 0;
  while (at + 1 < pts.size()) {
    std::size_t next = at + 1;
    for (std::size_t j = pts.size() - 1; j > at + 1; --j) {
      if (free_line(g, pts[at].first, pts[at].second, pts[j].first, pts[j].second)) {
        next = j;
        break;
      }
    }
    length += std::hypot(pts[next].first - pts[at].first, pts[next].second - pts[at].second);
    at = next;
  }
  return length;
}

std::optional<sim::Goal> choose_goal(const sim::World& world, const TrueMap& map,
                                     const nav::PlannerConfig& config) {
  nav::Inflator inflator(inflation_config(map, config));
  const double yaw = world.start.yaw_deg * kPi / 180.0;
  const nav::Pose start{world.start.x_mm, world.start.y_mm, yaw};
  // Deterministic candidates: far first, straight ahead first, then alternating sides.
  for (const double d : {5000.0, 4500.0, 4000.0, 3500.0, 3000.0}) {
    for (const double side : {0.0, 0.25, -0.25, 0.5, -0.5}) {
      const double a = yaw + side;
      const double gx = start.x_mm + d * std::cos(a), gy = start.y_mm + d * std::sin(a);
      nav::CostGrid g;
      if (true_path(map, start, gx, gy, g, inflator)) return sim::Goal{gx, gy};
    }
  }
  return std::nullopt;
}

}  // namespace ge::app
