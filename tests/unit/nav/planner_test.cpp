// The planner facade: every stop condition, the joystick mode, no allocation per cycle.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "host/nav/planner.hpp"
#include "tests/support/alloc_guard.hpp"

namespace ge::nav {
namespace {

constexpr core::Nanos kMs = core::kNanosPerMilli;

// 6 m x 6 m, 50 mm cells, free; origin at (-3000, -3000).
struct Fixture : ::testing::Test {
  std::vector<std::int8_t> cells = std::vector<std::int8_t>(120 * 120, 0);
  LocalMap map{cells, 120, 120, 50, -3000, -3000};
  PlannerConfig config = [] {
    PlannerConfig c;
    c.max_map_cells = 120 * 120;
    return c;
  }();
  Planner planner{config};
  PlannerInput in = [this] {
    PlannerInput i;
    i.map = &map;
    i.map_stamp_ns = 1000 * kMs;
    i.now_ns = 1000 * kMs;
    i.goal = Pose{2000, 0, 0};
    return i;
  }();
  void box(double x0, double y0, double x1, double y1) {
    for (int y = 0; y < 120; ++y) {
      for (int x = 0; x < 120; ++x) {
        const double cx = -3000 + (x + 0.5) * 50, cy = -3000 + (y + 0.5) * 50;
        if (cx >= x0 && cx <= x1 && cy >= y0 && cy <= y1)
          cells[static_cast<std::size_t>(y * 120 + x)] = 100;
      }
    }
  }
  // The free cells whose centres lie in the rectangle become unknown (obstacles stay).
  void unknown(double x0, double y0, double x1, double y1) {
    for (int y = 0; y < 120; ++y) {
      for (int x = 0; x < 120; ++x) {
        const double cx = -3000 + (x + 0.5) * 50, cy = -3000 + (y + 0.5) * 50;
        auto& c = cells[static_cast<std::size_t>(y * 120 + x)];
        if (c == 0 && cx >= x0 && cx <= x1 && cy >= y0 && cy <= y1) c = -1;
      }
    }
  }
};

void expect_stopped(const PlannerOutput& out, StopReason why) {
  EXPECT_EQ(out.stop, why) << "got " << to_string(out.stop) << ", want " << to_string(why);
  EXPECT_EQ(out.command.left_mm_s, 0);
  EXPECT_EQ(out.command.right_mm_s, 0);
}

// From the origin, 20 cycles 50 ms apart with the goal at (2000, 0) moved by 60 mm every
// cycle (a replan each time) allocate nothing.
void expect_replans_for_a_moving_goal_allocate_nothing(Planner& planner, PlannerInput& in,
                                                       const char* what) {
  in.pose = Pose{};
  test::expect_no_allocations(
      [&] {
        for (int k = 0; k < 20; ++k) {
          in.now_ns += 50 * kMs;
          in.map_stamp_ns = in.now_ns;
          in.goal = Pose{2000.0 + 60 * (k % 2), 0, 0};
          (void)planner.step(in);
        }
      },
      what);
}

using PlannerTest = Fixture;

TEST_F(PlannerTest, DrivesTowardAFreeGoal) {
  const PlannerOutput out = planner.step(in);
  EXPECT_EQ(out.stop, StopReason::kNone);
  EXPECT_GT(out.command.left_mm_s, 0);
  EXPECT_GT(out.command.right_mm_s, 0);
  EXPECT_GT(out.path.size(), 30u);
  EXPECT_NEAR(out.path.back().x_mm, 2025, 1e-9);
}

TEST_F(PlannerTest, StopsWhenPoseIsNotFinite) {
  in.pose.yaw_rad = std::numeric_limits<double>::quiet_NaN();
  expect_stopped(planner.step(in), StopReason::kPoseNotFinite);
}

TEST_F(PlannerTest, StopsOnMotorFault) {
  in.motor_fault = true;
  expect_stopped(planner.step(in), StopReason::kMotorFault);
}

TEST_F(PlannerTest, StopsOnSensorFaultFlagOrAFaultyRanger) {
  in.sensor_fault = true;
  expect_stopped(planner.step(in), StopReason::kSensorFault);
  in.sensor_fault = false;
  const std::vector<hal::RangeReading> r{{0, hal::RangeStatus::kFault, in.now_ns}};
  const std::vector<RangerPlacement> p{{}};
  in.ranges = r;
  in.rangers = p;
  expect_stopped(planner.step(in), StopReason::kSensorFault);
}

TEST_F(PlannerTest, StopsWhenPerceptionIsStaleOrAbsent) {
  in.now_ns = in.map_stamp_ns + 501 * kMs;
  expect_stopped(planner.step(in), StopReason::kStalePerception);
  in.now_ns = in.map_stamp_ns + 499 * kMs;
  EXPECT_EQ(planner.step(in).stop, StopReason::kNone);
  in.map = nullptr;
  expect_stopped(planner.step(in), StopReason::kNoMap);
}

TEST_F(PlannerTest, StopsWithoutAGoalAndAtTheGoal) {
  in.goal.reset();
  expect_stopped(planner.step(in), StopReason::kNoGoal);
  in.goal = Pose{100, 50, 0};
  const PlannerOutput out = planner.step(in);
  expect_stopped(out, StopReason::kGoalReached);
  EXPECT_TRUE(out.goal_reached);
}

TEST_F(PlannerTest, NoPathDrivesToTheReachableCellNearestTheGoalAndSaysSo) {
  box(1500, -3000, 1600, 3000);  // a wall across the room
  // The partial plan: to the cell nearest the goal the robot may stand in, before the wall
  // (circumscribed radius 266 + margin 60 from its first cell centre, 1525), on the goal's
  // row; the stop reason says there is no path while the robot drives it.
  const PlannerOutput out = planner.step(in);
  EXPECT_EQ(out.stop, StopReason::kNoPath);
  EXPECT_GT(out.speed_mm_s, 0.0);
  EXPECT_GT(out.command.left_mm_s, 0);
  EXPECT_FALSE(out.goal_reached);
  ASSERT_GE(out.path.size(), 2u);
  EXPECT_NEAR(out.path.back().x_mm, 1175, 1e-9);
  EXPECT_NEAR(out.path.back().y_mm, 25, 1e-9);
  ASSERT_TRUE(out.goal.has_value());
  EXPECT_DOUBLE_EQ(out.goal->x_mm, 2000.0);  // the goal itself is not moved
  // At its end it stands, still saying so; a replan there finds the same cell.
  in.pose = Pose{out.path.back().x_mm - 60, out.path.back().y_mm, 0};
  in.now_ns += 600 * kMs;
  in.map_stamp_ns = in.now_ns;
  expect_stopped(planner.step(in), StopReason::kNoPath);
  // The wall clears (a false obstacle seen again from closer): the goal is driven to.
  std::fill(cells.begin(), cells.end(), std::int8_t{0});
  in.now_ns += 600 * kMs;
  in.map_stamp_ns = in.now_ns;
  const PlannerOutput open = planner.step(in);
  EXPECT_EQ(open.stop, StopReason::kNone);
  EXPECT_NEAR(open.path.back().x_mm, 2025, 1e-9);
}

TEST_F(PlannerTest, AtTheEndOfAPartialPlanItTurnsToFaceTheGoalThenStands) {
  // The camera looks ahead only: arriving facing away from the goal, the robot turns on the
  // spot toward it (to look again at what shuts the way), still saying kNoPath; facing it
  // within 0.25 rad, it stands.
  box(1500, -3000, 1600, 3000);
  in.pose = Pose{1175, 25, kPi / 2};  // the partial plan's end, facing north
  const PlannerOutput turning = planner.step(in);
  EXPECT_EQ(turning.stop, StopReason::kNoPath);
  EXPECT_GT(turning.command.left_mm_s, 0);  // a right turn on the spot (toward the east)
  EXPECT_LT(turning.command.right_mm_s, 0);
  EXPECT_NEAR(turning.heading_rad, std::atan2(-25.0, 825.0), 1e-9);
  in.pose.yaw_rad = 0.2;
  in.now_ns += 50 * kMs;
  expect_stopped(planner.step(in), StopReason::kNoPath);
}

TEST_F(PlannerTest, APartialTargetIsKeptUntilAnotherIsNearerTheGoalByMoreThanTwoCells) {
  // The goal (a cell centre) inside a closed square ring, 4 cells thick, centred on it: no
  // path. The reachable cells nearest it lie 18 cells away on each of the four sides; the
  // near side (cheapest) is the partial target. Thinning the far side by one cell makes its
  // outer edge one cell nearer the goal: the robot keeps its target (the rule: switching
  // for a cell set it turning back and forth as the camera map changed). Thinning it by
  // three cells does switch.
  const auto ring = [&](double far_thickness_cells) {
    std::fill(cells.begin(), cells.end(), std::int8_t{0});
    box(2025 - 575, 25 - 575, 2025 - 400, 25 + 575);  // near side: centres 1475 .. 1625
    box(2025 - 575, 25 + 400, 2025 + 575, 25 + 575);  // top
    box(2025 - 575, 25 - 575, 2025 + 575, 25 - 400);  // bottom
    box(2025 + 400, 25 - 575, 2025 + 400 + 50 * far_thickness_cells - 25, 25 + 575);
  };
  in.goal = Pose{2025, 25, 0};
  ring(4);
  const PlannerOutput first = planner.step(in);
  EXPECT_EQ(first.stop, StopReason::kNoPath);
  ASSERT_GE(first.path.size(), 2u);
  EXPECT_NEAR(first.path.back().x_mm, 1125, 1e-9);  // 1475 - 326, the first free centre
  EXPECT_NEAR(first.path.back().y_mm, 25, 1e-9);
  ring(3);  // the far side's free edge now 17 cells from the goal
  in.now_ns += 600 * kMs;
  in.map_stamp_ns = in.now_ns;
  const PlannerOutput kept = planner.step(in);
  EXPECT_EQ(kept.stop, StopReason::kNoPath);
  ASSERT_GE(kept.path.size(), 2u);
  EXPECT_NEAR(kept.path.back().x_mm, 1125, 1e-9);
  ring(1);  // 15 cells: nearer by three
  in.now_ns += 600 * kMs;
  in.map_stamp_ns = in.now_ns;
  const PlannerOutput switched = planner.step(in);
  EXPECT_EQ(switched.stop, StopReason::kNoPath);
  ASSERT_GE(switched.path.size(), 2u);
  EXPECT_GT(switched.path.back().x_mm, 2700.0);
  // A fresh planner on the thinned map (no earlier target) goes to the far side at once.
  ring(3);
  Planner fresh(config);
  const PlannerOutput direct = fresh.step(in);
  ASSERT_GE(direct.path.size(), 2u);
  EXPECT_GT(direct.path.back().x_mm, 2700.0);
}

// The side (+1 above, -1 below) on which a path passes x = 1000 mm, 0 when it does not.
int side_at_1000(const PlannerOutput& out) {
  for (const Pose& p : out.path)
    if (std::abs(p.x_mm - 1000) < 30) return p.y_mm > 0 ? 1 : -1;
  return 0;
}

TEST_F(PlannerTest, APathIsKeptUntilAnotherIsCheaperByTheSwitchRatio) {
  // A box across the way to the goal, 400 mm wide and 800 mm tall, centred on the line: the
  // ways round it above and below cost the same, and the first plan takes one of them. A
  // strip of unknown cells (twice the cost to cross) across that way, 200 mm wide, makes the
  // other the cheaper by a few cells, under the 25% of path_switch_ratio: the robot keeps
  // its way (a fresh planner takes the other). With the whole of that side unknown the other
  // way is far cheaper: it switches. A wall across the kept way switches at once, and with
  // the ratio 0 the planner takes the cheaper way every replan.
  const auto replan = [&](Planner& p) {
    in.now_ns += 600 * kMs;
    in.map_stamp_ns = in.now_ns;
    return p.step(in);
  };
  box(800, -400, 1200, 400);
  const int side = side_at_1000(planner.step(in));
  ASSERT_NE(side, 0);
  const auto unknown = [&](double x0, double x1) {
    for (int y = 0; y < 120; ++y)
      for (int x = 0; x < 120; ++x) {
        const double cx = -3000 + (x + 0.5) * 50, cy = -3000 + (y + 0.5) * 50;
        auto& c = cells[static_cast<std::size_t>(y * 120 + x)];
        if (c == 0 && cx >= x0 && cx <= x1 && cy * side > 0) c = -1;
      }
  };
  unknown(900, 1100);
  EXPECT_EQ(side_at_1000(replan(planner)), side) << "kept: the other way is a little cheaper";
  EXPECT_EQ(planner.paths_kept(), 1u);
  Planner fresh(config);
  EXPECT_EQ(side_at_1000(fresh.step(in)), -side) << "without a path to keep, the cheaper way";
  PlannerConfig eager_config = config;
  eager_config.path_switch_ratio = 0;
  Planner eager(eager_config);
  std::fill(cells.begin(), cells.end(), std::int8_t{0});
  box(800, -400, 1200, 400);
  EXPECT_EQ(side_at_1000(eager.step(in)), side);
  unknown(900, 1100);
  EXPECT_EQ(side_at_1000(replan(eager)), -side) << "ratio 0: the cheaper way at once";
  unknown(-3000, 3000);
  EXPECT_EQ(side_at_1000(replan(planner)), -side) << "switched: the other way is far cheaper";
  // A wall across the way kept.
  std::fill(cells.begin(), cells.end(), std::int8_t{0});
  box(800, -400, 1200, 400);
  Planner walled(config);
  EXPECT_EQ(side_at_1000(walled.step(in)), side);
  if (side > 0) {
    box(950, 400, 1050, 2900);
  } else {
    box(950, -2900, 1050, -400);
  }
  EXPECT_EQ(side_at_1000(replan(walled)), -side) << "the kept path runs into the wall";
}

// The side (+1 right, -1 left) on which a path passes y = 500 mm, 0 when it does not.
int side_at_y500(const PlannerOutput& out) {
  for (const Pose& p : out.path)
    if (std::abs(p.y_mm - 500) < 30) return p.x_mm > 0 ? 1 : -1;
  return 0;
}

TEST_F(PlannerTest, APathThatTurnedTheRobotRoundIsKeptForTheCommitment) {
  // The goal behind a wall (y = 400 to 600, x = -2000 to 2000) from the robot at the
  // origin facing +x: the ways round its two ends cost the same, and leave the robot in
  // opposite directions. A wall across the way taken switches to the other, turning the
  // robot round; then that wall goes (the camera map clears cells it stopped looking at)
  // and the whole of the new way's side turns unknown, so the first way is far cheaper
  // again. Within path_commit_s the planner keeps the way it turned round for (it turned
  // round and back four to ten times in 30 s on seed 3 trial 7 and seed 1 trial 74 of
  // `scripts/trials`); after it, or with the commitment 0, it takes the cheaper way. A wall
  // across the way it is committed to switches at once.
  in.goal = Pose{0, 1500, 0};
  const auto at = [&](Planner& p, core::Nanos dt_ms) {
    in.now_ns += dt_ms * kMs;
    in.map_stamp_ns = in.now_ns;
    return p.step(in);
  };
  const auto reset = [&] {
    std::fill(cells.begin(), cells.end(), std::int8_t{0});
    box(-2000, 400, 2000, 600);
  };
  const auto wall = [&](int s) { box(s * 2400 - 100, -2900, s * 2400 + 100, 600); };
  const auto unknown_side = [&](int s) {  // the half x * s > 0
    if (s > 0) {
      unknown(0, -3000, 3000, 3000);
    } else {
      unknown(-3000, -3000, 0, 3000);
    }
  };
  const auto forced_switch = [&](Planner& p) {
    reset();
    const int side = side_at_y500(at(p, 0));
    wall(side);
    EXPECT_EQ(side_at_y500(at(p, 600)), -side) << "the kept path runs into the wall";
    reset();
    unknown_side(-side);
    return side;
  };
  const int side = forced_switch(planner);
  ASSERT_NE(side, 0);
  EXPECT_EQ(side_at_y500(at(planner, 600)), -side) << "committed: the way it turned round for";
  EXPECT_EQ(side_at_y500(at(planner, 6000)), -side) << "6.6 s after the switch, still committed";
  EXPECT_EQ(side_at_y500(at(planner, 1500)), side) << "8.1 s after it: the cheaper way";

  PlannerConfig uncommitted_config = config;
  uncommitted_config.path_commit_s = 0;
  Planner uncommitted(uncommitted_config);
  const int first = forced_switch(uncommitted);
  EXPECT_EQ(side_at_y500(at(uncommitted, 600)), first) << "no commitment: the cheaper way";

  Planner walled(config);
  const int s0 = forced_switch(walled);
  wall(-s0);
  EXPECT_EQ(side_at_y500(at(walled, 600)), s0) << "the committed path runs into a wall";
}

TEST_F(PlannerTest, ASwitchThatDoesNotTurnTheRobotRoundCommitsToNothing) {
  // The box of APathIsKeptUntilAnotherIsCheaperByTheSwitchRatio: both ways round it leave
  // the robot forward. A wall across the way taken switches to the other; with the wall
  // gone and the new way's side unknown, the first way is far cheaper, and it is taken at
  // once (seed 3 trial 52 of `scripts/trials`: a detour kept for 4 s led past a low box
  // whose flank the map had lost, and into it).
  const auto at = [&](core::Nanos dt_ms) {
    in.now_ns += dt_ms * kMs;
    in.map_stamp_ns = in.now_ns;
    return planner.step(in);
  };
  box(800, -400, 1200, 400);
  const int side = side_at_1000(at(0));
  ASSERT_NE(side, 0);
  if (side > 0) {
    box(950, 400, 1050, 2900);
  } else {
    box(950, -2900, 1050, -400);
  }
  EXPECT_EQ(side_at_1000(at(600)), -side) << "the kept path runs into the wall";
  std::fill(cells.begin(), cells.end(), std::int8_t{0});
  box(800, -400, 1200, 400);
  if (side > 0) {
    unknown(-3000, -3000, 3000, 0);  // the new way's side, y * side < 0
  } else {
    unknown(-3000, 0, 3000, 3000);
  }
  EXPECT_EQ(side_at_1000(at(600)), side) << "no commitment: the cheaper way at once";
}

TEST_F(PlannerTest, AReachedGoalStaysReachedWithinTheHysteresis) {
  // Reached at 140 mm; coasting to 200 mm (within 150 + 100) it stays reached and stopped
  // (it drove off again before, and came back: "goal reached" for a cycle at a time).
  in.goal = Pose{140, 0, 0};
  expect_stopped(planner.step(in), StopReason::kGoalReached);
  in.pose.x_mm = -60;
  in.now_ns += 50 * kMs;
  const PlannerOutput coasted = planner.step(in);
  expect_stopped(coasted, StopReason::kGoalReached);
  EXPECT_TRUE(coasted.goal_reached);
  // Beyond the tolerance plus the hysteresis it drives again.
  in.pose.x_mm = -120;
  in.now_ns += 50 * kMs;
  EXPECT_EQ(planner.step(in).stop, StopReason::kNone);
  // A new goal (moved by more than a cell) is not reached by the latch of the old one.
  in.pose.x_mm = 0;
  in.now_ns += 50 * kMs;
  expect_stopped(planner.step(in), StopReason::kGoalReached);
  in.goal = Pose{200, 0, 0};
  in.now_ns += 50 * kMs;
  EXPECT_EQ(planner.step(in).stop, StopReason::kNone);
  in.goal.reset();
  EXPECT_EQ(planner.step(in).stop, StopReason::kNoGoal);
}

TEST_F(PlannerTest, AGoalBesideABoxIsApproachedAroundItNotFromBehindIt) {
  // Seed 1 trial 0 of `groundeye sim --trials 100`: the goal 175 mm beyond a box's far
  // edge, in its inflation, with no free cell within the tolerance (the first is 175 mm
  // off). The ray back toward the robot slid the goal back past the whole box, and the
  // robot stood 1.4 m short of it with kGoalBlocked; the partial plan goes around the box
  // to the reachable cell nearest the goal, still saying kGoalBlocked.
  box(1000, -300, 1860, 300);  // cells 1025 .. 1825
  const PlannerOutput out = planner.step(in);
  EXPECT_EQ(out.stop, StopReason::kGoalBlocked);
  EXPECT_GT(out.speed_mm_s, 0.0);
  ASSERT_GE(out.path.size(), 2u);
  const Pose end = out.path.back();
  EXPECT_LT(std::hypot(end.x_mm - 2000, end.y_mm), 200.0);
  EXPECT_GT(end.x_mm, 1860.0);  // beyond the box, not before it
  const CostGrid& g = planner.inflated();
  EXPECT_NE(g.at(g.cell_of(end.x_mm, end.y_mm)), kInflated);
  ASSERT_TRUE(out.goal.has_value());
  EXPECT_DOUBLE_EQ(out.goal->x_mm, 2000.0);
  // There, facing the goal, it creeps at it (PlannerConfig::final_approach_mm: the goal is
  // within the inflation, not within the footprint's reach of the box) and says kGoalBlocked
  // still; with the final approach off it stands there and says so.
  PlannerConfig no_approach = config;
  no_approach.final_approach_mm = 0;
  Planner stands(no_approach);
  const PlannerInput first = in;
  ASSERT_EQ(stands.step(first).stop, StopReason::kGoalBlocked);
  in.pose = Pose{end.x_mm, end.y_mm, std::atan2(-end.y_mm, 2000 - end.x_mm)};
  in.now_ns += 600 * kMs;
  in.map_stamp_ns = in.now_ns;
  const PlannerOutput there = stands.step(in);
  expect_stopped(there, StopReason::kGoalBlocked);
  EXPECT_FALSE(there.goal_reached);
  const PlannerOutput creep = planner.step(in);
  EXPECT_EQ(creep.stop, StopReason::kGoalBlocked);
  EXPECT_DOUBLE_EQ(creep.speed_mm_s, config.final_approach_speed_mm_s);
  EXPECT_GT(creep.command.left_mm_s + creep.command.right_mm_s, 0) << "forward";
  // Within the tolerance the goal is reached.
  PlannerInput closer = in;
  closer.pose.x_mm = end.x_mm + (2000 - end.x_mm) * 0.5;
  closer.pose.y_mm = end.y_mm * 0.5;
  closer.now_ns += 100 * kMs;
  closer.map_stamp_ns = closer.now_ns;
  ASSERT_LT(std::hypot(2000 - closer.pose.x_mm, closer.pose.y_mm), config.goal_tolerance_mm);
  expect_stopped(planner.step(closer), StopReason::kGoalReached);
  // Partial plans allocate nothing (a replan every cycle: the goal moves).
  expect_replans_for_a_moving_goal_allocate_nothing(planner, in,
                                                    "Planner::step with a partial plan");
}

TEST_F(PlannerTest, NearAGoalWhoseCorridorIsShutItCreepsOnWhereTheFootprintIsClear) {
  // Issue 8, seed 1 trial 17 of `scripts/trials`: the goal 230 mm from a wall, the robot 200
  // mm from the goal and facing it. The corridor ahead (its inflation margin and stop margin
  // beyond the footprint) reached the wall, so the robot turned off it, turned back toward
  // the goal, and rocked there on the spot for 15 s. A cell at the corridor's right edge, 50
  // mm beyond the front, shuts it here; the goal 390 mm off, 0.24 rad left, is outside every
  // cell's inflation.
  box(270, -230, 280, -220);
  in.goal = Pose{390 * std::cos(0.24), 390 * std::sin(0.24), 0};
  PlannerConfig no_approach = config;
  no_approach.final_approach_mm = 0;
  const PlannerOutput without = Planner(no_approach).step(in);
  ASSERT_EQ(without.stop, StopReason::kNone);
  ASSERT_LE(without.free_ahead_mm, config.stop_margin_mm) << "the corridor is shut";
  EXPECT_EQ(without.command.left_mm_s, -without.command.right_mm_s) << "on the spot";
  const PlannerOutput out = planner.step(in);
  ASSERT_EQ(out.stop, StopReason::kNone);
  EXPECT_DOUBLE_EQ(out.speed_mm_s, config.final_approach_speed_mm_s);
  EXPECT_GT(out.command.left_mm_s + out.command.right_mm_s, 0) << "forward";
  EXPECT_GT(out.command.right_mm_s, out.command.left_mm_s) << "toward the goal, on the left";
  // Nor with a ranger echo closer ahead than the map's cell (glass, a box the colour of the
  // floor): the sweep checks the map alone.
  const std::vector<RangerPlacement> rangers{{200, 0, 0, 4500, 0.26}};
  const std::vector<hal::RangeReading> echo{{30, hal::RangeStatus::kValid, in.now_ns}};
  PlannerInput glass = in;
  glass.rangers = rangers;
  glass.ranges = echo;
  const PlannerOutput held = Planner(config).step(glass);
  EXPECT_NE(held.speed_mm_s, config.final_approach_speed_mm_s);
  EXPECT_FALSE(held.command.left_mm_s + held.command.right_mm_s > 0) << "not forward";
  // Further off than final_approach_mm it does not creep.
  in.goal = Pose{600 * std::cos(0.24), 600 * std::sin(0.24), 0};
  in.now_ns += 100 * kMs;
  in.map_stamp_ns = in.now_ns;
  EXPECT_NE(Planner(config).step(in).speed_mm_s, config.final_approach_speed_mm_s);
}

TEST_F(PlannerTest, StopsOnAMapOfTheWrongCellSize) {
  map.cell_mm = 100;
  map.width = 60;
  map.height = 60;
  map.cells = {cells.data(), 3600};
  expect_stopped(planner.step(in), StopReason::kBadMap);
}

TEST_F(PlannerTest, JoystickModeStopsWhenDisconnectedOrReleased) {
  in.mode = ControlMode::kJoystick;
  in.joystick = std::array<double, 2>{1.0, 0.0};
  EXPECT_EQ(planner.step(in).stop, StopReason::kNone);
  in.joystick_connected = false;
  expect_stopped(planner.step(in), StopReason::kJoystickDisconnected);
  in.joystick_connected = true;
  in.joystick = std::array<double, 2>{0.0, 0.0};
  expect_stopped(planner.step(in), StopReason::kJoystickReleased);
  // Released is the dead band, however small the last change was.
  in.joystick = std::array<double, 2>{0.06, 0.0};  // 90 mm ahead: within the goal tolerance
  EXPECT_EQ(planner.step(in).stop, StopReason::kGoalReached);
  in.joystick = std::array<double, 2>{0.04, 0.0};
  expect_stopped(planner.step(in), StopReason::kJoystickReleased);
  // A disconnected joystick does not matter in autonomous mode.
  in.mode = ControlMode::kAutonomous;
  in.joystick_connected = false;
  EXPECT_EQ(planner.step(in).stop, StopReason::kNone);
}

TEST_F(PlannerTest, EachJoystickInputMovesTheGoalByEq8) {
  in.mode = ControlMode::kJoystick;
  in.pose = {500, 200, 0.5};
  in.joystick = std::array<double, 2>{0.8, 0.0};
  PlannerOutput out = planner.step(in);
  ASSERT_TRUE(out.goal.has_value());
  EXPECT_NEAR(out.goal->x_mm, 500 + 1200 * std::cos(0.5), 1e-6);
  EXPECT_NEAR(out.goal->y_mm, 200 + 1200 * std::sin(0.5), 1e-6);
  in.joystick = std::array<double, 2>{0.0, -0.5};  // to the right of the robot
  in.now_ns += 50 * kMs;
  out = planner.step(in);
  EXPECT_NEAR(out.goal->x_mm, 500 + 750 * std::sin(0.5), 1e-6);
  EXPECT_NEAR(out.goal->y_mm, 200 - 750 * std::cos(0.5), 1e-6);
  EXPECT_GT(out.command.left_mm_s, out.command.right_mm_s);  // turning right
}

TEST_F(PlannerTest, AHeldStickKeepsItsWorldDirectionWhileTheRobotTurnsAndMoves) {
  in.mode = ControlMode::kJoystick;
  in.pose = {0, 0, 0};
  in.joystick = std::array<double, 2>{0.7, 0.7};  // forward-left: 45 degrees left of the robot
  const double reach = config.joystick_scale_mm * std::hypot(0.7, 0.7);
  PlannerOutput out = planner.step(in);
  ASSERT_TRUE(out.goal.has_value());
  EXPECT_NEAR(out.goal->x_mm, reach * std::cos(kPi / 4), 1e-6);
  EXPECT_NEAR(out.goal->y_mm, reach * std::sin(kPi / 4), 1e-6);
  // Held for longer than a replan period, after the robot turned toward it (30 degrees) and
  // moved: the goal moves up from the robot in the same world direction, it does not turn
  // with the robot (which would keep it 45 degrees left of the heading for ever).
  in.pose = {300, 100, kPi / 6};
  in.now_ns += static_cast<core::Nanos>(config.replan_period_ms * 2) * kMs;
  in.map_stamp_ns = in.now_ns;
  out = planner.step(in);
  ASSERT_TRUE(out.goal.has_value());
  EXPECT_NEAR(out.goal->x_mm, 300 + reach * std::cos(kPi / 4), 1e-6);
  EXPECT_NEAR(out.goal->y_mm, 100 + reach * std::sin(kPi / 4), 1e-6);
  // A new stick value is a new command: eq. 8 from the heading now.
  in.joystick = std::array<double, 2>{1.0, 0.0};
  in.now_ns += 50 * kMs;
  in.map_stamp_ns = in.now_ns;
  out = planner.step(in);
  ASSERT_TRUE(out.goal.has_value());
  EXPECT_NEAR(out.goal->x_mm, 300 + config.joystick_scale_mm * std::cos(kPi / 6), 1e-6);
  EXPECT_NEAR(out.goal->y_mm, 100 + config.joystick_scale_mm * std::sin(kPi / 6), 1e-6);
  // Released and pushed again: anchored afresh too.
  in.joystick = std::array<double, 2>{0.0, 0.0};
  in.now_ns += 50 * kMs;
  in.map_stamp_ns = in.now_ns;
  (void)planner.step(in);
  in.pose.yaw_rad = -kPi / 3;
  in.joystick = std::array<double, 2>{1.0, 0.0};
  in.now_ns += 50 * kMs;
  in.map_stamp_ns = in.now_ns;
  out = planner.step(in);
  ASSERT_TRUE(out.goal.has_value());
  EXPECT_NEAR(out.goal->x_mm, 300 + config.joystick_scale_mm * std::cos(-kPi / 3), 1e-6);
  EXPECT_NEAR(out.goal->y_mm, 100 + config.joystick_scale_mm * std::sin(-kPi / 3), 1e-6);
}

TEST_F(PlannerTest, GovernorSlowsForAnObstacleAheadAndForAnOlderMap) {
  config.max_speed_mm_s = 1000;
  config.max_decel_mm_s2 = 300;
  in.goal = Pose{2500, 0, 0};
  const double open = Planner(config).step(in).speed_mm_s;
  box(1500, -100, 1600, 100);  // straight ahead, 1.5 m away
  const double fresh = Planner(config).step(in).speed_mm_s;
  PlannerInput old = in;
  old.now_ns = in.map_stamp_ns + 400 * kMs;  // the same map, 400 ms old: more latency
  const double aged = Planner(config).step(old).speed_mm_s;
  EXPECT_GT(fresh, 0.0);
  EXPECT_LT(fresh, open);
  EXPECT_LT(aged, fresh);
}

TEST_F(PlannerTest, JoystickTowardAWallSlidesTheGoalBackInsteadOfNoPath) {
  box(1300, -3000, 1700, 3000);  // a thick wall 1.3 m ahead, across the room
  in.mode = ControlMode::kJoystick;
  in.joystick = std::array<double, 2>{1.0, 0.0};  // goal 1.5 m ahead: inside the wall
  const PlannerOutput out = planner.step(in);
  EXPECT_EQ(out.stop, StopReason::kNone);
  ASSERT_TRUE(out.goal.has_value());
  // In front of the wall, clear of its inflation (robot radius 266 + margin 60).
  const CostGrid& g = planner.inflated();
  EXPECT_EQ(g.at(g.cell_of(out.goal->x_mm, out.goal->y_mm)), kFree);
  EXPECT_LT(out.goal->x_mm, 1300 - 266 - 60 + 50);  // within a cell of the inflated edge
  EXPECT_GT(out.goal->x_mm, 1300 - 266 - 60 - 50);
  // Autonomous mode keeps the caller's goal but drives to the point before it, and stands
  // there saying why; it is not "reached".
  Planner autonomous(config);
  in.mode = ControlMode::kAutonomous;
  in.goal = Pose{1500, 0, 0};
  const PlannerOutput driving = autonomous.step(in);
  EXPECT_EQ(driving.stop, StopReason::kGoalBlocked);  // driving the partial plan
  EXPECT_GT(driving.speed_mm_s, 0.0);
  ASSERT_TRUE(driving.goal.has_value());
  EXPECT_DOUBLE_EQ(driving.goal->x_mm, 1500.0);  // the goal itself is not moved
  ASSERT_GE(driving.path.size(), 2u);
  EXPECT_LT(driving.path.back().x_mm, 1300 - 266 - 60 + 50);  // the plan ends before the wall
  in.pose = Pose{driving.path.back().x_mm, driving.path.back().y_mm, 0};
  in.now_ns += 600 * kMs;  // a replan from there
  in.map_stamp_ns = in.now_ns;
  const PlannerOutput there = autonomous.step(in);
  expect_stopped(there, StopReason::kGoalBlocked);
  EXPECT_FALSE(there.goal_reached);
}

TEST_F(PlannerTest, AGoalInsideAFalseObstacleIsReachedThroughTheFreeCellNearestItInTolerance) {
  // A lone obstacle cell (centre (1725, 25)) 276 mm before the goal: the goal's cell lies in
  // its inflation (266 + 60 mm), cells beyond the goal such as (2075, 25) do not, and they
  // lie within the 150 mm tolerance of it.
  box(1710, 10, 1740, 40);
  in.goal = Pose{2000, 0, 0};
  const CostGrid& g = planner.inflated();
  const PlannerOutput out = planner.step(in);
  EXPECT_EQ(out.stop, StopReason::kNone);
  ASSERT_EQ(g.at(g.cell_of(2000, 0)), kInflated);
  ASSERT_GE(out.path.size(), 2u);
  // The plan ends within the tolerance (less half a cell) of the goal, on a free cell; the
  // ray back toward the robot would have ended it before the obstacle, 600 mm short.
  const Pose end = out.path.back();
  EXPECT_LE(std::hypot(end.x_mm - 2000, end.y_mm), config.goal_tolerance_mm - 25 + 1e-9);
  EXPECT_EQ(g.at(g.cell_of(end.x_mm, end.y_mm)), kFree);
  ASSERT_TRUE(out.goal.has_value());
  EXPECT_DOUBLE_EQ(out.goal->x_mm, 2000.0);  // the caller's goal is not moved
  // Standing on that cell counts as reached by the one rule: within the goal tolerance.
  in.pose = Pose{end.x_mm, end.y_mm, 0};
  in.now_ns += 600 * kMs;
  in.map_stamp_ns = in.now_ns;
  const PlannerOutput there = planner.step(in);
  expect_stopped(there, StopReason::kGoalReached);
  EXPECT_TRUE(there.goal_reached);
  // The search beside the goal allocates nothing (a replan every cycle: the goal moves).
  expect_replans_for_a_moving_goal_allocate_nothing(
      planner, in, "Planner::step with the goal inside an obstacle");
}

TEST_F(PlannerTest, AnObstacleAtAFrontCornerTurnsTheRobotInsteadOfFreezingIt) {
  // Inscribed-radius inflation (as groundeye sim plans): one cell 25 mm ahead of the right
  // front corner shuts the straight corridor (half width + margin) while the path straight
  // ahead stays clear of its inflation. Without the closed-corridor rule the robot stood
  // there for good: zero speed, heading error near zero, no turn.
  config.robot_radius_mm = 175;
  Planner p(config);
  box(210, -240, 240, -210);
  const PlannerOutput out = p.step(in);
  EXPECT_EQ(out.stop, StopReason::kNone);
  EXPECT_LE(out.free_ahead_mm, config.stop_margin_mm);
  EXPECT_EQ(out.command.left_mm_s, -out.command.right_mm_s);  // on the spot
  EXPECT_GT(std::abs(out.command.left_mm_s), 50);
}

TEST_F(PlannerTest, ATurnOffAShutCorridorKeepsItsSideUntilTheCorridorIsOpenByACell) {
  // Seed 3 trial 62 of `scripts/trials`: the path straight ahead, the corridor shut at a front
  // corner, and the side of the turn following the path's bearing as it jittered about 0: the
  // robot rocked on the spot for 20 s. The side is latched while the corridor stays within a
  // cell of the stop margin.
  config.robot_radius_mm = 175;
  Planner p(config);
  box(210, -240, 240, -210);  // 25 mm ahead of the right front corner
  in.goal = Pose{2000, 20, 0};
  const PlannerOutput first = p.step(in);
  ASSERT_EQ(first.stop, StopReason::kNone);
  ASSERT_LE(first.free_ahead_mm, config.stop_margin_mm);
  ASSERT_EQ(first.command.left_mm_s, -first.command.right_mm_s);
  ASSERT_LT(first.command.left_mm_s, -50) << "counter-clockwise: the goal a hair to the left";
  // The goal a hair to the right: a fresh planner turns clockwise, the latched one does not.
  in.goal = Pose{2000, -20, 0};
  in.now_ns += 33 * kMs;
  in.map_stamp_ns = in.now_ns;
  Planner fresh(config);
  const PlannerOutput other = fresh.step(in);
  ASSERT_GT(other.command.left_mm_s, 50) << "clockwise without the latch";
  const PlannerOutput second = p.step(in);
  EXPECT_EQ(second.command.left_mm_s, -second.command.right_mm_s);
  EXPECT_LT(second.command.left_mm_s, -50) << "still counter-clockwise";
  // The corridor open by less than a cell past the margin: still turning the same way, where
  // a fresh planner drives on.
  std::fill(cells.begin(), cells.end(), std::int8_t{0});
  box(320, -180, 330, -170);  // the cell centred at (325, -175): in the corridor, at its right
  in.now_ns += 33 * kMs;
  in.map_stamp_ns = in.now_ns;
  const PlannerOutput third = p.step(in);
  ASSERT_GT(third.free_ahead_mm, config.stop_margin_mm);
  ASSERT_LT(third.free_ahead_mm, config.stop_margin_mm + config.cell_mm);
  EXPECT_EQ(third.command.left_mm_s, -third.command.right_mm_s);
  EXPECT_LT(third.command.left_mm_s, -50) << "still counter-clockwise";
  Planner fresh2(config);
  const PlannerOutput drive = fresh2.step(in);
  EXPECT_NE(drive.command.left_mm_s, -drive.command.right_mm_s) << "a fresh planner drives on";
  // Open by a cell: the latch lets go, and the robot drives on.
  std::fill(cells.begin(), cells.end(), std::int8_t{0});
  in.now_ns += 33 * kMs;
  in.map_stamp_ns = in.now_ns;
  const PlannerOutput open = p.step(in);
  EXPECT_GT(open.free_ahead_mm, config.stop_margin_mm + config.cell_mm);
  EXPECT_GT(open.command.left_mm_s + open.command.right_mm_s, 0) << "forward";
}

TEST_F(PlannerTest, APathIntoTheCautionBandIsFollowedNotAimedAtTheCellUnderTheRobot) {
  // A corridor whose cells are all in the caution band (walls 300 mm either side of its
  // centre line: inside the 266 + 60 mm band, outside the 175 + 60 mm lethal zone) starts
  // just ahead. The look-ahead may not shortcut into the band from the free cell the robot
  // stands on, and aiming at the nearest path point (the cell under the robot, 35 mm away
  // at 1.2 rad) turned the robot on the spot, round and round as that bearing turned with
  // it. It follows the path instead.
  config.robot_radius_mm = 175;
  Planner p(config);
  box(150, 300, 3000, 350);
  box(150, -350, 3000, -300);
  in.pose = Pose{10, -10, 0};
  const PlannerOutput out = p.step(in);
  ASSERT_EQ(out.stop, StopReason::kNone);
  EXPECT_LT(std::fabs(out.heading_rad), 0.4);
  EXPECT_GT(out.speed_mm_s, 0.0);
}

TEST_F(PlannerTest, RangerEchoNotInTheMapStopsTheRobotShortOfIt) {
  const std::vector<RangerPlacement> rangers{{200, 0, 0, 4500, 0.26}};
  const std::vector<hal::RangeReading> ranges{{150, hal::RangeStatus::kValid, in.now_ns}};
  in.rangers = rangers;
  in.ranges = ranges;  // something 350 mm ahead of the centre the camera missed (glass)
  const PlannerOutput out = planner.step(in);
  EXPECT_EQ(out.stop, StopReason::kNone);
  EXPECT_LT(out.free_ahead_mm, 150);
  // No forward speed: it cannot stop within what is left after the margin and latency.
  EXPECT_LT(out.speed_mm_s, 150.0);
  EXPECT_LE(out.command.left_mm_s + out.command.right_mm_s, 300);
}

TEST_F(PlannerTest, ATurnThatWouldSwingACornerIntoABoxGoesTheOtherWayRound) {
  // A cell beside the right flank near the rear (centre at (-175, -225); the footprint is
  // 400 x 350); the goal is straight to the left, so heading control turns on the spot
  // counter-clockwise, which swings the rear right corner into the cell. The sweep turns
  // it clockwise instead.
  box(-180, -230, -170, -220);
  in.goal = Pose{0, 1500, 0};
  PlannerConfig off = config;
  off.sweep_extra_s = 0;
  const PlannerOutput unchecked = Planner(off).step(in);
  ASSERT_EQ(unchecked.stop, StopReason::kNone);
  EXPECT_LT(unchecked.command.left_mm_s, 0) << "without the sweep: counter-clockwise";
  EXPECT_GT(unchecked.command.right_mm_s, 0);
  const PlannerOutput out = planner.step(in);
  ASSERT_EQ(out.stop, StopReason::kNone);
  EXPECT_GT(out.command.left_mm_s, 0) << "clockwise";
  EXPECT_LT(out.command.right_mm_s, 0);
  EXPECT_EQ(planner.sweep_overrides(), 1u);
  // Turned 0.6 rad clockwise, the short way round is clear again (the cell is now beyond
  // the corners' reach). A planner that has not been turning the long way turns back;
  // this one keeps going, or it rocks at the edge of the cell for good.
  PlannerInput turned = in;
  turned.pose.yaw_rad = -0.6;
  turned.now_ns += 100 * kMs;
  turned.map_stamp_ns = turned.now_ns;
  const PlannerOutput back = Planner(config).step(turned);
  EXPECT_LT(back.command.left_mm_s, 0) << "from scratch: the short way, counter-clockwise";
  const PlannerOutput on = planner.step(turned);
  ASSERT_EQ(on.stop, StopReason::kNone);
  EXPECT_GT(on.command.left_mm_s, 0) << "still clockwise";
  EXPECT_LT(on.command.right_mm_s, 0);
}

TEST_F(PlannerTest, ATurnTheLongWayRoundGoesOnAfterBackingOut) {
  // Issue 8, seed 3 trial 17 of `groundeye sim --trials 20`: turning the long way round
  // (clockwise: counter-clockwise swings the rear right corner into a cell), then blocked
  // that way too, the robot backs out. When backing out ended the long-way turn, the short
  // way was tried first again as soon as the backing was over, and the robot rocked: short
  // way, long way, back out, short way, for 6 s. Backing out makes room for the turn it
  // was making; it goes on with it.
  box(-180, -230, -170, -220);  // the counter-clockwise turn swings into this one
  in.goal = Pose{0, 1500, 0};
  PlannerOutput out = planner.step(in);
  ASSERT_EQ(out.stop, StopReason::kNone);
  ASSERT_GT(out.command.left_mm_s, 0) << "clockwise, the long way round";
  ASSERT_LT(out.command.right_mm_s, 0);
  PlannerInput later = in;
  later.now_ns += 100 * kMs;
  later.map_stamp_ns = later.now_ns;
  box(-180, 220, -170, 230);  // now the clockwise turn swings into this one
  box(270, -60, 280, 60);     // and 40 mm ahead of the (grown) front edge
  out = planner.step(later);
  ASSERT_EQ(out.stop, StopReason::kNone);
  ASSERT_EQ(out.command.left_mm_s, -150) << "straight back, not " << out.command.right_mm_s;
  ASSERT_EQ(out.command.right_mm_s, -150);
  // The backing is over (reverse_time_s later) and both ways are clear now.
  std::fill(cells.begin(), cells.end(), std::int8_t{0});
  later.now_ns += static_cast<core::Nanos>(config.reverse_time_s * 1e3 + 100) * kMs;
  later.map_stamp_ns = later.now_ns;
  const PlannerOutput fresh = Planner(config).step(later);
  EXPECT_LT(fresh.command.left_mm_s, 0) << "from scratch: the short way, counter-clockwise";
  out = planner.step(later);
  ASSERT_EQ(out.stop, StopReason::kNone);
  EXPECT_GT(out.command.left_mm_s, 0) << "still clockwise after backing out";
  EXPECT_EQ(out.command.left_mm_s, -out.command.right_mm_s) << "on the spot";
  // Driving forward again ends the turn: once it has, the short way is the first choice.
  PlannerInput ahead = later;
  ahead.goal = Pose{2000, 0, 0};
  ahead.now_ns += 100 * kMs;
  ahead.map_stamp_ns = ahead.now_ns;
  out = planner.step(ahead);
  ASSERT_GT(out.command.left_mm_s + out.command.right_mm_s, 0) << "forward";
  ahead.goal = Pose{0, 2000, 0};
  ahead.now_ns += 100 * kMs;
  ahead.map_stamp_ns = ahead.now_ns;
  out = planner.step(ahead);
  EXPECT_LT(out.command.left_mm_s, 0) << "the short way again";
}

TEST_F(PlannerTest, BoxedInOnThreeSidesItBacksOutAndOnFourItStopsAndSaysSo) {
  box(-180, -230, -170, -220);  // swings into this one counter-clockwise
  box(-180, 220, -170, 230);    // and into this one clockwise
  in.goal = Pose{0, 1500, 0};
  box(270, -60, 280, 60);  // and 40 mm ahead of the (grown) front edge
  PlannerOutput out = Planner(config).step(in);
  ASSERT_EQ(out.stop, StopReason::kNone);
  EXPECT_EQ(out.command.left_mm_s, -150) << "straight back";
  EXPECT_EQ(out.command.right_mm_s, -150);
  // It goes on backing out for reverse_time_s, though the map is clear again at once (a
  // cycle's worth of backing freed a turn for a moment only, and it rocked on the spot).
  PlannerInput later = in;
  later.now_ns += 100 * kMs;
  later.map_stamp_ns = later.now_ns;
  Planner backing(config);
  ASSERT_EQ(backing.step(in).command.left_mm_s, -150);
  const std::vector<std::int8_t> saved = cells;
  std::fill(cells.begin(), cells.end(), std::int8_t{0});
  const PlannerOutput still = backing.step(later);
  EXPECT_EQ(still.command.left_mm_s, -150) << "still backing";
  EXPECT_EQ(still.command.right_mm_s, -150);
  const PlannerOutput fresh = Planner(config).step(later);
  EXPECT_FALSE(fresh.command.left_mm_s == -150 && fresh.command.right_mm_s == -150)
      << "a fresh planner turns toward the goal";
  cells = saved;
  box(-280, -60, -270, 60);         // and 40 mm behind the rear edge: backing out at 300 mm/s
  config.reverse_speed_mm_s = 300;  // takes 30 mm of latency and 23 mm of braking
  out = Planner(config).step(in);
  expect_stopped(out, StopReason::kNoSafeMove);
}

TEST_F(PlannerTest, NearTheStopMarginTheSweepDoesNotCreepStraightOnForGood) {
  // Issue 8, seed 7 trial 7 and seed 3 trial 10 of `groundeye sim --trials 20`: an obstacle
  // in the corridor ahead less than a cell past the stop margin, the heading a little to the
  // right, and a cell beside the left rear corner that the clockwise turn swings it into.
  // The sweep refused the turn and took "straight on", clear at the governor's ever smaller
  // speed, until the robot stood at the margin creeping at 2 mm/s for the rest of the trial.
  // With less than a cell beyond the margin it turns the other way (or backs out) instead.
  in.goal = Pose{2000, -300, 0};
  box(-180, 220, -170, 230);  // beside the left rear corner
  box(320, 170, 330, 180);    // the cell centred at (325, 175): in the corridor, at its left
  const PlannerOutput out = planner.step(in);
  ASSERT_EQ(out.stop, StopReason::kNone);
  ASSERT_GT(out.free_ahead_mm, config.stop_margin_mm);
  ASSERT_LT(out.free_ahead_mm, config.stop_margin_mm + config.cell_mm);
  EXPECT_EQ(planner.sweep_overrides(), 1u) << "the clockwise command swings into the cell";
  EXPECT_FALSE(out.command.left_mm_s == out.command.right_mm_s && out.command.left_mm_s > 0)
      << "straight on at " << out.command.left_mm_s << " mm/s";
  EXPECT_EQ(out.command.left_mm_s, -out.command.right_mm_s) << "on the spot";
  EXPECT_LT(out.command.left_mm_s, 0) << "counter-clockwise, away from the rear cell";
}

TEST_F(PlannerTest, TheSweepDoesNotCreepStraightOnAtHeadingControlsOwnCreep) {
  // Issue 8, seed 3 trial 56 of `scripts/trials`: the heading 0.78 rad off, just inside
  // turn_in_place_rad, so heading control's speed (cosine-scaled) was a few mm/s; the turn
  // it asked for swung a corner into a cell, and the sweep took "straight on" at that speed,
  // clear every cycle: the robot crept on at 1 mm/s for 5 s. Now it drives a wider arc
  // toward the heading at 100 mm/s (BesideAWall... below); with every arc blocked too, below
  // 20 mm/s it turns on the spot instead.
  box(-180, -230, -170, -220);  // the counter-clockwise turn swings into this one
  in.goal = Pose{2000 * std::cos(0.78), 2000 * std::sin(0.78), 0};
  const PlannerOutput out = planner.step(in);
  ASSERT_EQ(out.stop, StopReason::kNone);
  ASSERT_EQ(planner.sweep_overrides(), 1u);
  EXPECT_FALSE(out.command.left_mm_s == out.command.right_mm_s && out.command.left_mm_s > 0)
      << "straight on at " << out.command.left_mm_s << " mm/s";
  EXPECT_GE(out.speed_mm_s, 100.0) << "an arc, not a creep";
  EXPECT_LT(out.command.left_mm_s, out.command.right_mm_s) << "counter-clockwise, to the goal";
  // Every arc blocked as well (a cell ahead of the front right corner, where each of them
  // goes): on the spot, clockwise, away from the rear cell.
  box(220, -180, 230, -170);
  const PlannerOutput spot = Planner(config).step(in);
  ASSERT_EQ(spot.stop, StopReason::kNone);
  EXPECT_EQ(spot.command.left_mm_s, -spot.command.right_mm_s) << "on the spot";
  EXPECT_GT(spot.command.left_mm_s, 0) << "clockwise, away from the cell";
}

TEST_F(PlannerTest, BesideAWallItTurnsAwayAlongAnArcWhereTurningOnTheSpotWouldSwingIntoIt) {
  // Issue 8, seed 1 trial 19 of `scripts/trials`: a wall 100 mm from the right flank and the
  // path bending 35 degrees to the left. Heading control's turn (1.5 rad/s) swings the rear
  // right corner into the wall within the stopping time; the sweep took "straight on"
  // instead, and the robot drove along the wall until it had to back out, then drove on
  // again, for the last 20 s of the trial. A wider arc toward the heading moves that corner
  // far less: the robot turns away along it.
  box(-1000, -280, 1000, -270);  // cell centres at y = -275: 100 mm from the flank
  in.goal = Pose{2000 * std::cos(0.61), 2000 * std::sin(0.61), 0};
  PlannerConfig off = config;
  off.sweep_extra_s = 0;
  const PlannerOutput unchecked = Planner(off).step(in);
  ASSERT_EQ(unchecked.stop, StopReason::kNone);
  ASSERT_LT(unchecked.command.left_mm_s, unchecked.command.right_mm_s) << "to the left";
  const PlannerOutput out = planner.step(in);
  ASSERT_EQ(out.stop, StopReason::kNone);
  EXPECT_EQ(planner.sweep_overrides(), 1u) << "heading control's turn swings into the wall";
  EXPECT_GE(out.speed_mm_s, 100.0) << "forward, not a creep";
  EXPECT_GT(out.command.left_mm_s + out.command.right_mm_s, 0);
  EXPECT_LT(out.command.left_mm_s, out.command.right_mm_s)
      << "along an arc to the left, not straight on beside the wall";
  // At most half heading control's rate of turn (the tracks' speeds are rounded to mm/s).
  const auto rate = [&](const PlannerOutput& o) {
    return (o.command.right_mm_s - o.command.left_mm_s) / config.track_width_mm;
  };
  EXPECT_LE(rate(out), 0.5 * rate(unchecked) + 0.01);
}

TEST_F(PlannerTest, TracksThatDoNotTurnThoughCommandedStopTheRobotUntilTheGoalMoves) {
  // Driving to the goal straight ahead; the encoders say both tracks stand still (the robot
  // pushes against something the map does not hold). Shorter than stall_time_s: it drives
  // on; longer: it stops, and stays stopped though the tracks would turn again, until the
  // goal moves by more than a cell.
  auto cycle = [&](TrackSpeeds measured) {
    in.now_ns += 50 * kMs;
    in.map_stamp_ns = in.now_ns;
    in.measured_tracks = measured;
    return planner.step(in);
  };
  PlannerOutput out = cycle({0, 0});
  ASSERT_EQ(out.stop, StopReason::kNone);
  ASSERT_GE(out.command.left_mm_s, 50);
  // The tracks following their command for a while (speeding up): no stall however long.
  for (int k = 0; k < 20; ++k) {
    const TrackSpeeds follow{static_cast<double>(out.command.left_mm_s),
                             static_cast<double>(out.command.right_mm_s)};
    out = cycle(follow);
    ASSERT_EQ(out.stop, StopReason::kNone) << "cycle " << k;
  }
  // Then stuck: commanded, not turning. For 0.45 s after the first such cycle: still
  // driving; at 0.5 s (stall_time_s) it stops.
  for (int k = 0; k < 10; ++k) {
    out = cycle({0, 0});
    ASSERT_EQ(out.stop, StopReason::kNone) << "stuck for " << k * 50 << " ms";
  }
  out = cycle({0, 0});
  expect_stopped(out, StopReason::kStalled);
  // Latched: the encoders at rest now (nothing commanded) or even turning, it stays stopped.
  for (int k = 0; k < 10; ++k) expect_stopped(cycle({0, 0}), StopReason::kStalled);
  expect_stopped(cycle({200, 200}), StopReason::kStalled);
  // A goal moved by less than a cell does not release it; by more does.
  in.goal = Pose{2000, 40, 0};
  expect_stopped(cycle({0, 0}), StopReason::kStalled);
  in.goal = Pose{2000, 400, 0};
  out = cycle({0, 0});
  EXPECT_EQ(out.stop, StopReason::kNone);
  EXPECT_GT(out.command.left_mm_s + out.command.right_mm_s, 0) << "driving again";
  // One track jammed (the other turns as commanded) is a stall too.
  Planner other(config);
  PlannerInput j = in;
  PlannerOutput o = other.step(j);
  for (int k = 0; k < 12; ++k) {
    j.now_ns += 50 * kMs;
    j.map_stamp_ns = j.now_ns;
    j.measured_tracks = TrackSpeeds{static_cast<double>(o.command.left_mm_s), 0.0};
    o = other.step(j);
  }
  expect_stopped(o, StopReason::kStalled);
  // Off (stall_time_s 0), or without encoder speeds: never.
  PlannerConfig off = config;
  off.stall_time_s = 0;
  Planner unchecked(off);
  PlannerInput u = in;
  for (int k = 0; k < 30; ++k) {
    u.now_ns += 50 * kMs;
    u.map_stamp_ns = u.now_ns;
    u.measured_tracks = TrackSpeeds{0, 0};
    ASSERT_EQ(unchecked.step(u).stop, StopReason::kNone);
  }
  Planner blind(config);
  PlannerInput b = in;
  b.measured_tracks.reset();
  for (int k = 0; k < 30; ++k) {
    b.now_ns += 50 * kMs;
    b.map_stamp_ns = b.now_ns;
    ASSERT_EQ(blind.step(b).stop, StopReason::kNone);
  }
}

TEST_F(PlannerTest, AStalledRobotInJoystickModeResumesWhenTheStickIsReleased) {
  in.mode = ControlMode::kJoystick;
  in.goal.reset();
  in.joystick = std::array<double, 2>{1.0, 0.0};  // straight ahead
  PlannerOutput out;
  for (int k = 0; k < 14; ++k) {
    in.now_ns += 50 * kMs;
    in.map_stamp_ns = in.now_ns;
    in.measured_tracks = TrackSpeeds{0, 0};
    out = planner.step(in);
  }
  expect_stopped(out, StopReason::kStalled);
  in.now_ns += 50 * kMs;
  in.map_stamp_ns = in.now_ns;
  in.joystick = std::array<double, 2>{0.0, 0.0};
  expect_stopped(planner.step(in), StopReason::kJoystickReleased);
  in.now_ns += 50 * kMs;
  in.map_stamp_ns = in.now_ns;
  in.joystick = std::array<double, 2>{1.0, 0.0};
  out = planner.step(in);
  EXPECT_EQ(out.stop, StopReason::kNone);
  EXPECT_GT(out.command.left_mm_s + out.command.right_mm_s, 0) << "driving again";
}

TEST(StopReason, EveryReasonHasItsOwnName) {
  std::set<std::string> names;
  for (std::size_t r = 0; r < kStopReasons; ++r) {
    names.insert(to_string(static_cast<StopReason>(r)));
  }
  EXPECT_EQ(names.size(), kStopReasons);
  EXPECT_EQ(names.count("unknown"), 0u);
}

TEST(PlannerConfigTest, BadConfigNamesTheField) {
  const auto expect_named = [](const PlannerConfig& c, const std::string& field) {
    try {
      Planner p(c);
      FAIL() << "no exception for " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  PlannerConfig c;
  c.max_decel_mm_s2 = 0;
  expect_named(c, "max_decel_mm_s2");
  PlannerConfig commit;
  commit.path_commit_s = -1;
  expect_named(commit, "path_commit_s");
  PlannerConfig stall;
  stall.stall_fraction = 1;
  expect_named(stall, "stall_fraction");
}

TEST_F(PlannerTest, StepsWithoutAllocating) {
  box(800, -300, 1100, 300);
  const std::vector<RangerPlacement> rangers{{200, 0, 0, 4500, 0.26}};
  std::vector<hal::RangeReading> ranges{{1500, hal::RangeStatus::kValid, 0}};
  in.rangers = rangers;
  in.imu_yaw_rate_rad_s = 0.01;
  (void)planner.step(in);
  test::expect_no_allocations(
      [&] {
        for (int k = 0; k < 300; ++k) {
          in.now_ns += 50 * kMs;
          in.map_stamp_ns = in.now_ns;
          ranges[0].stamp_ns = in.now_ns;
          in.ranges = ranges;
          in.pose.x_mm += 5;
          in.mode = k % 100 < 50 ? ControlMode::kAutonomous : ControlMode::kJoystick;
          in.joystick = std::array<double, 2>{0.5, 0.01 * (k % 7)};
          (void)planner.step(in);
        }
      },
      "Planner::step");
  EXPECT_GT(planner.replans(), 10u);
  EXPECT_GT(planner.paths_kept(), 2u);  // the path hysteresis' re-costing and A* continuation
}

}  // namespace
}  // namespace ge::nav
