// The simulated base against HMMR eq. 11 (tracked kinematics with slip), its acceleration
// limits, encoders and odometry, and footprint collisions.

#include <gtest/gtest.h>

#include <cmath>

#include "hal/sim/random_world.hpp"
#include "hal/sim/sim_motor_controller.hpp"
#include "hal/sim/sim_world.hpp"
#include "tests/sim/sim_test_support.hpp"

namespace ge::hal::sim {
namespace {

constexpr core::Nanos kSecond = core::kNanosPerSecond;

TEST(SimBase, ForwardSpeedAndYawRateFollowEq11WithSlip) {
  // eq. 11: x' = (V_r (1 - i_r) + V_l (1 - i_l)) / 2, psi' = (V_r (1 - i_r) - V_l (1 - i_l)) / 2b.
  World w = test::quiet_world();
  w.base.slip_left = 0.05;
  w.base.slip_right = 0.10;
  core::ManualClock clock;
  BaseModel base;  // track 300 mm = 2b
  SimWorld world(w, base, clock);
  world.command_tracks(200, 400);
  world.step(kSecond);  // accel 1000 mm/s^2: both sides at speed after 0.4 s
  const double vl = 200 * 0.95, vr = 400 * 0.90;
  EXPECT_NEAR(world.base().forward_mm_s, (vr + vl) / 2, 1e-9);
  EXPECT_NEAR(world.base().yaw_rate_rad_s, (vr - vl) / 300.0, 1e-9);
}

TEST(SimBase, StraightDriveCoversTheEq11DistanceIncludingTheRamp) {
  World w = test::quiet_world();
  w.base.slip_left = w.base.slip_right = 0.1;
  core::ManualClock clock;
  SimWorld world(w, {}, clock);
  world.command_tracks(300, 300);
  world.step(2 * kSecond);
  // Track: ramp 0.3 s at 1000 mm/s^2 (45 mm), then 1.7 s at 300 (510 mm); ground 90% of it.
  EXPECT_NEAR(world.base().x_mm, 0.9 * (45 + 510), 0.5);
  EXPECT_NEAR(world.base().y_mm, 0.0, 1e-6);
  // Encoders count track travel: slip shows as odometry running ahead of the truth.
  const double travel = world.base().measured_travel_mm[0];
  EXPECT_NEAR(travel, 555, 0.5);
  EXPECT_NEAR(world.odometry().x_mm, travel, 1e-6);
  EXPECT_EQ(world.base().encoder_counts[0], static_cast<std::int64_t>(std::floor(travel * 10)));
}

TEST(SimBase, DecelerationLimitIsUsedWhenBraking) {
  World w = test::quiet_world();
  core::ManualClock clock;
  BaseModel base;
  base.max_decel_mm_s2 = 2000;
  SimWorld world(w, base, clock);
  world.command_tracks(400, 400);
  world.step(kSecond);
  world.command_tracks(0, 0);
  world.step(100 * core::kNanosPerMilli);
  EXPECT_NEAR(world.base().track_mm_s[0], 200, 1e-6);
}

TEST(SimBase, ATurnOnTheSpotTurnsByTheIntegratedEq11Rate) {
  World w = test::quiet_world();
  core::ManualClock clock;
  BaseModel base;
  base.max_accel_mm_s2 = 1e9;  // instant, so the angle is rate * time
  SimWorld world(w, base, clock);
  world.command_tracks(-150, 150);
  world.step(kSecond);
  EXPECT_NEAR(world.base().yaw_rad, 300.0 / 300.0, 1e-3);
  EXPECT_NEAR(std::hypot(world.base().x_mm, world.base().y_mm), 0.0, 1e-6);
}

TEST(SimBase, DrivingIntoABoxStopsAtItAndCountsOneCollision) {
  World w = test::quiet_world();
  w.obstacles.push_back(test::box_at(1200, 0, 200, 400, 300));  // near face at x = 1100
  core::ManualClock clock;
  SimWorld world(w, {}, clock);  // footprint 400 long: front at x + 200
  world.command_tracks(300, 300);
  world.step(6 * kSecond);
  EXPECT_EQ(world.collision_count(), 1u);
  ASSERT_EQ(world.collision_events().size(), 1u);
  EXPECT_EQ(world.collision_events()[0].obstacle, 0);
  EXPECT_LE(world.base().x_mm + 200, 1100.0);
  EXPECT_GT(world.base().x_mm + 200, 1099.0);
  EXPECT_TRUE(world.base().in_contact);
}

TEST(SimBase, ABallRollingIntoAStandingRobotIsACollision) {
  World w = test::quiet_world();
  Obstacle ball;
  ball.kind = ObstacleKind::kBall;
  ball.radius_mm = 100;
  ball.x_mm = 0;
  ball.y_mm = 1500;
  ball.to_x_mm = 0;
  ball.to_y_mm = -1500;
  ball.speed_mm_s = 1000;
  w.obstacles.push_back(ball);
  core::ManualClock clock;
  SimWorld world(w, {}, clock);
  world.step(2 * kSecond);
  EXPECT_GE(world.collision_count(), 1u);
}

TEST(SimBase, PartsHigherThanTheRobotDoNotCollide) {
  World w = test::quiet_world();
  Obstacle desk;
  desk.kind = ObstacleKind::kDesk;
  desk.x_mm = 1500;
  desk.length_mm = 1600;  // legs at x 750 / 2250, y +-325: the robot passes between them
  desk.width_mm = 700;
  desk.height_mm = 750;
  w.obstacles.push_back(desk);
  core::ManualClock clock;
  BaseModel base;
  base.width_mm = 300;
  base.track_width_mm = 280;
  SimWorld world(w, base, clock);
  EXPECT_FALSE(world.collides(1500, 0, 0));
  EXPECT_TRUE(world.collides(750, 300, 0));  // on a leg
}

TEST(SimBase, TheMotorControllerDrivesTheBaseOnlyWhenEnabled) {
  World w = test::quiet_world();
  core::ManualClock clock;
  SimWorld world(w, {}, clock);
  SimMotorController motors(world);
  EXPECT_EQ(motors.set_velocity({200, 200}).error().code, core::ErrorCode::kStopped);
  ASSERT_TRUE(motors.enable().ok());
  ASSERT_TRUE(motors.set_velocity({200, 200}).ok());
  world.step(kSecond);
  const core::Result<MotorState> s = motors.state();
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->velocity_mm_s[0], 200);
  EXPECT_GT(s->encoder_counts[1], 0);
  ASSERT_TRUE(motors.estop().ok());
  EXPECT_EQ(motors.state()->faults[0], kMotorFaultEstop);
}

TEST(SimBase, CommandsAreClampedToTheSpeedLimit) {
  World w = test::quiet_world();
  core::ManualClock clock;
  BaseModel base;
  base.max_speed_mm_s = 400;
  SimWorld world(w, base, clock);
  world.command_tracks(1000, -1000);
  EXPECT_EQ(world.base().target_mm_s[0], 400);
  EXPECT_EQ(world.base().target_mm_s[1], -400);
}

TEST(SimRandomWorld, IsAPureFunctionOfSeedAndTrialAndStartsClear) {
  const BaseModel base;
  EXPECT_EQ(random_world(5, 3, base), random_world(5, 3, base));
  EXPECT_NE(random_world(5, 3, base), random_world(5, 4, base));
  for (std::uint32_t k = 0; k < 30; ++k) {
    const World w = random_world(9, k, base);
    core::ManualClock clock;
    const SimWorld world(w, base, clock);
    EXPECT_FALSE(
        world.collides(w.start.x_mm, w.start.y_mm, w.start.yaw_deg * 3.14159265358979 / 180))
        << "trial " << k;
    EXPECT_GE(w.obstacles.size(), 4u + 3u);  // four walls and at least three obstacles
  }
}

// The scripted view path drives and turns without touching anything (a drive that would
// hit an obstacle becomes a turn on the spot): the views are never of a box face against
// the lens, and the views count no collision. Seed 3 had two such trials (4 and 13).
TEST(SimRandomWorld, TheViewPathNeverRunsIntoAnObstacle) {
  const BaseModel base;
  int spun = 0;
  for (const std::uint64_t seed : {3ull, 11ull}) {
    for (std::uint32_t k = 0; k < 20; ++k) {
      const World w = random_world(seed, k, base);
      core::ManualClock clock;
      SimWorld world(w, base, clock);
      while (world.time_s() < w.duration_s) {
        double l = 0, r = 0;
        path_command(w.path, world.time_s(), l, r);
        world.command_tracks(l, r);
        world.step(kSecond / 30);
      }
      EXPECT_EQ(world.collision_count(), 0u) << "seed " << seed << " trial " << k;
      for (const PathSegment& s : w.path) spun += s.left_mm_s == -s.right_mm_s ? 1 : 0;
    }
  }
  EXPECT_GT(spun, 0);
}

}  // namespace
}  // namespace ge::hal::sim
