// Closed loop: the Planner drives the simulated base (hal/sim SimWorld physics, HMMR eq. 11
// with slip, acceleration limits; no camera) in random worlds (hal/sim/random_world.hpp).
// The map is the true world rasterised at 50 mm (a cell is occupied when it overlaps an
// obstacle footprint the robot cannot pass over), handed to the planner 50 ms old every
// cycle. Criteria (issue 8): goal reached, zero collisions, driven path length <= 1.3x the
// shortest collision-free path on the same inflated map (the A* path pulled taut by line
// of sight, so shorter than A*'s 8-connected length).

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include "hal/sim/random_world.hpp"
#include "hal/sim/sim_imu.hpp"
#include "hal/sim/sim_world.hpp"
#include "host/nav/planner.hpp"
#include "tests/support/alloc_guard.hpp"

namespace ge::nav {
namespace {

constexpr double kCellMm = 50;
constexpr std::int32_t kW = 180, kH = 140;  // 9 m x 7 m: the largest random room and its walls
constexpr double kOriginX = -4500, kOriginY = -3500;

std::vector<std::int8_t> rasterise(const hal::sim::SimWorld& sim) {
  std::vector<std::int8_t> cells(static_cast<std::size_t>(kW * kH), 0);
  for (std::int32_t y = 0; y < kH; ++y) {
    for (std::int32_t x = 0; x < kW; ++x) {
      const hal::sim::FloorRect r = hal::sim::make_rect(
          kOriginX + (x + 0.5) * kCellMm, kOriginY + (y + 0.5) * kCellMm, 0, kCellMm, kCellMm);
      for (const hal::sim::Footprint& f : sim.scene().footprints()) {
        if (f.z0 < sim.base_model().height_mm && hal::sim::overlaps(r, f)) {
          cells[static_cast<std::size_t>(y * kW + x)] = 100;
          break;
        }
      }
    }
  }
  return cells;
}

bool visible(const CostGrid& g, double x0, double y0, double x1, double y1) {
  const double len = std::hypot(x1 - x0, y1 - y0);
  const int n = static_cast<int>(std::ceil(len / (kCellMm / 4)));
  for (int i = 0; i <= n; ++i) {
    const double t = n == 0 ? 0 : static_cast<double>(i) / n;
    const Cell c = g.cell_of(x0 + t * (x1 - x0), y0 + t * (y1 - y0));
    if (!g.inside(c) || g.at(c) >= kInflated) return false;
  }
  return true;
}

// The A* path pulled taut: from each point, jump to the furthest visible one.
double taut_length(const CostGrid& g, std::span<const Cell> path, Pose start, Pose goal) {
  std::vector<Pose> pts{start};
  for (std::size_t i = 1; i + 1 < path.size(); ++i) {
    pts.push_back({g.centre_x_mm(path[i].x), g.centre_y_mm(path[i].y), 0});
  }
  pts.push_back(goal);
  double len = 0;
  std::size_t i = 0;
  while (i + 1 < pts.size()) {
    std::size_t j = i + 1;
    for (std::size_t k = pts.size() - 1; k > i + 1; --k) {
      if (visible(g, pts[i].x_mm, pts[i].y_mm, pts[k].x_mm, pts[k].y_mm)) {
        j = k;
        break;
      }
    }
    len += std::hypot(pts[j].x_mm - pts[i].x_mm, pts[j].y_mm - pts[i].y_mm);
    i = j;
  }
  return len;
}

PlannerConfig robot_config() {
  PlannerConfig c;  // the defaults describe hal/sim's default BaseModel
  c.max_map_cells = static_cast<std::size_t>(kW * kH);
  c.max_speed_mm_s = 400;  // below the base's 500, so steering keeps authority
  c.max_decel_mm_s2 = 1500;
  c.latency_ms = 60;
  return c;
}

struct Trial {
  bool reached = false;
  std::uint64_t collisions = 0;
  double driven_mm = 0, shortest_mm = 0, time_s = 0;
  std::uint64_t allocations = 0;
  double slip_error = 0;  // largest |estimated - true| slip at the end
};

Trial run_trial(std::uint32_t trial) {
  const hal::sim::BaseModel base;
  const hal::sim::World world = hal::sim::random_world(8, trial, base);
  core::ManualClock clock(1 * core::kNanosPerSecond);
  hal::sim::SimWorld sim(world, base, clock);
  hal::sim::SimImu imu(sim);
  const std::vector<std::int8_t> cells = rasterise(sim);
  const LocalMap map{cells, kW, kH, kCellMm, kOriginX, kOriginY};
  const PlannerConfig config = robot_config();

  // A goal 2.5..4 m ahead of the start (where the obstacles are), reachable on the map.
  Inflator inf(
      {kCellMm,
       std::hypot(config.robot_length_mm, config.robot_width_mm) / 2 + config.inflation_margin_mm,
       config.occupied_percent, config.max_map_cells});
  EXPECT_TRUE(inf.inflate(map));
  AStar astar({config.max_map_cells, config.unknown_weight, 8});
  std::vector<Cell> path(config.max_map_cells);
  const Pose start{sim.base().x_mm, sim.base().y_mm, sim.base().yaw_rad};
  std::mt19937 rng(trial);
  std::uniform_real_distribution<double> ang(-1.0, 1.0), dist(2500, 4000);
  Trial t;
  Pose goal;
  bool have_goal = false;
  for (int k = 0; k < 500 && !have_goal; ++k) {
    const double a = start.yaw_rad + ang(rng), d = dist(rng);
    goal = {start.x_mm + d * std::cos(a), start.y_mm + d * std::sin(a), 0};
    const Cell gc = inf.grid().cell_of(goal.x_mm, goal.y_mm);
    if (!inf.grid().inside(gc) || inf.grid().at(gc) != kFree) continue;
    const PlanResult r =
        astar.plan(inf.grid(), inf.grid().cell_of(start.x_mm, start.y_mm), gc, path);
    if (r.status != PlanStatus::kFound) continue;
    t.shortest_mm = taut_length(inf.grid(), {path.data(), r.length}, start, goal);
    have_goal = true;
  }
  EXPECT_TRUE(have_goal) << "trial " << trial << ": no reachable goal found";
  if (!have_goal) return t;

  Planner planner(config);
  constexpr core::Nanos kPeriod = 50 * core::kNanosPerMilli;
  Pose last = start;
  for (int k = 0; k < 1200; ++k) {  // 60 s
    PlannerInput in;
    in.map = &map;
    in.now_ns = clock.now_ns();
    in.map_stamp_ns = in.now_ns - kPeriod;
    in.pose = {sim.base().x_mm, sim.base().y_mm, sim.base().yaw_rad};
    in.goal = goal;
    const auto s = imu.read();
    if (s.ok()) in.imu_yaw_rate_rad_s = s.value().gyro_mrad_s[2] / 1000.0;
    in.measured_tracks = TrackSpeeds{sim.base().track_mm_s[0], sim.base().track_mm_s[1]};
    PlannerOutput out;
    {
      test::AllocationScope scope;
      out = planner.step(in);
      t.allocations += scope.counts().allocations;
    }
    if (out.goal_reached) {
      t.reached = true;
      break;
    }
    EXPECT_TRUE(out.stop == StopReason::kNone)
        << "trial " << trial << " t=" << sim.time_s() << " stop: " << to_string(out.stop);
    sim.command_tracks(out.command.left_mm_s, out.command.right_mm_s);
    sim.step(kPeriod);
    t.driven_mm += std::hypot(sim.base().x_mm - last.x_mm, sim.base().y_mm - last.y_mm);
    last = {sim.base().x_mm, sim.base().y_mm, 0};
  }
  t.collisions = sim.collision_count();
  t.slip_error = std::max(std::fabs(planner.slip().slip_left() - world.base.slip_left),
                          std::fabs(planner.slip().slip_right() - world.base.slip_right));
  t.time_s = sim.time_s();
  return t;
}

TEST(ClosedLoop, ReachesGoalsInRandomWorldsWithoutCollisionsOnNearShortestPaths) {
  // Six worlds keep the test quick; GE_NAV_TRIALS=N runs more (for measuring, not in CI).
  const char* env = std::getenv("GE_NAV_TRIALS");
  const std::uint32_t trials = env != nullptr ? static_cast<std::uint32_t>(std::atoi(env)) : 6;
  for (std::uint32_t trial = 0; trial < trials; ++trial) {
    const Trial t = run_trial(trial);
    std::printf(
        "trial %u: reached %d collisions %llu driven %.0f mm shortest %.0f mm "
        "ratio %.3f time %.1f s slip error %.3f\n",
        trial, t.reached ? 1 : 0, static_cast<unsigned long long>(t.collisions), t.driven_mm,
        t.shortest_mm, t.driven_mm / std::max(t.shortest_mm, 1.0), t.time_s, t.slip_error);
    EXPECT_TRUE(t.reached) << "trial " << trial;
    EXPECT_EQ(t.collisions, 0u) << "trial " << trial;
    EXPECT_LE(t.driven_mm, 1.3 * t.shortest_mm) << "trial " << trial;
    EXPECT_LT(t.slip_error, 0.02) << "trial " << trial << ": slip estimate";
    EXPECT_EQ(t.allocations, 0u) << "trial " << trial << ": Planner::step allocated";
  }
}

// Semi-autonomous (HMMR eq. 8): a scripted joystick pushes forward, then forward-left, then
// lets go. The robot follows the moving goal around obstacles without touching any, and
// stops once released.
TEST(ClosedLoop, ScriptedJoystickDrivesAroundObstaclesAndStopsOnRelease) {
  const hal::sim::BaseModel base;
  const hal::sim::World world = hal::sim::random_world(8, 1, base);
  core::ManualClock clock(1 * core::kNanosPerSecond);
  hal::sim::SimWorld sim(world, base, clock);
  const std::vector<std::int8_t> cells = rasterise(sim);
  const LocalMap map{cells, kW, kH, kCellMm, kOriginX, kOriginY};
  PlannerConfig config = robot_config();
  config.joystick_scale_mm = 1200;
  Planner planner(config);
  const Pose start{sim.base().x_mm, sim.base().y_mm, sim.base().yaw_rad};
  constexpr core::Nanos kPeriod = 50 * core::kNanosPerMilli;
  int moving_after_release = 0;
  for (int k = 0; k < 240; ++k) {  // 12 s: 5 s forward, 4 s forward-left, 3 s released
    PlannerInput in;
    in.map = &map;
    in.now_ns = clock.now_ns();
    in.map_stamp_ns = in.now_ns - kPeriod;
    in.pose = {sim.base().x_mm, sim.base().y_mm, sim.base().yaw_rad};
    in.mode = ControlMode::kJoystick;
    in.joystick = k < 100
                      ? std::array<double, 2>{1.0, 0.0}
                      : (k < 180 ? std::array<double, 2>{0.7, 0.7} : std::array<double, 2>{0, 0});
    in.measured_tracks = TrackSpeeds{sim.base().track_mm_s[0], sim.base().track_mm_s[1]};
    const PlannerOutput out = planner.step(in);
    if (k < 180) {
      // Driving, or parked where the stick points into an obstacle (the goal slid back).
      EXPECT_TRUE(out.stop == StopReason::kNone || out.stop == StopReason::kGoalReached)
          << "k " << k << ": " << to_string(out.stop);
    }
    if (k >= 180) {
      EXPECT_EQ(out.stop, StopReason::kJoystickReleased);
      if (k >= 190 && std::fabs(sim.base().forward_mm_s) > 1.0) ++moving_after_release;
    }
    sim.command_tracks(out.command.left_mm_s, out.command.right_mm_s);
    sim.step(kPeriod);
  }
  EXPECT_EQ(sim.collision_count(), 0u);
  EXPECT_EQ(moving_after_release, 0);
  EXPECT_GT(std::hypot(sim.base().x_mm - start.x_mm, sim.base().y_mm - start.y_mm), 1000.0);
}

}  // namespace
}  // namespace ge::nav
