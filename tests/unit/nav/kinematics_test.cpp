// HMMR eq. 11 kinematics with slip, online slip estimation, the speed governor and HMMR
// eq. 8 (joystick to goal), against the simulated base (hal/sim SimWorld).

#include <gtest/gtest.h>

#include <cmath>
#include <deque>
#include <numbers>

#include "hal/sim/sim_imu.hpp"
#include "hal/sim/sim_world.hpp"
#include "host/nav/joystick_goal.hpp"
#include "host/nav/speed_governor.hpp"
#include "host/nav/track_kinematics.hpp"

namespace ge::nav {
namespace {

TEST(TrackKinematics, InverseThenForwardGivesTheBodyVelocityBack) {
  const TrackParams p{300, 0.08, 0.03, 10'000};
  for (const BodyVelocity b : {BodyVelocity{300, 0}, BodyVelocity{0, 1.0}, BodyVelocity{250, -0.7},
                               BodyVelocity{-100, 0.3}}) {
    const TrackSpeeds t = body_to_tracks(b, p);
    const BodyVelocity back = tracks_to_body(t, p);
    EXPECT_NEAR(back.v_mm_s, b.v_mm_s, 1e-9);
    EXPECT_NEAR(back.omega_rad_s, b.omega_rad_s, 1e-12);
  }
  // Eq. 11: a slipping side must run faster by 1 / (1 - i) to make good the same ground speed.
  const TrackSpeeds straight = body_to_tracks({300, 0}, p);
  EXPECT_NEAR(straight.left_mm_s, 300 / 0.92, 1e-9);
  EXPECT_NEAR(straight.right_mm_s, 300 / 0.97, 1e-9);
}

TEST(TrackKinematics, SaturationScalesBothSidesAndKeepsTheCurvature) {
  const TrackParams p{300, 0, 0, 500};
  const TrackSpeeds t = body_to_tracks({450, 1.0}, p);  // right side would need 600
  EXPECT_NEAR(t.right_mm_s, 500, 1e-9);
  const BodyVelocity b = tracks_to_body(t, p);
  EXPECT_NEAR(b.omega_rad_s / b.v_mm_s, 1.0 / 450, 1e-12);
}

TEST(TrackKinematics, ForwardModelMatchesTheSimulatedSlippingBase) {
  hal::sim::World w;
  w.base.slip_left = 0.1;
  w.base.slip_right = 0.04;
  core::ManualClock clock;
  hal::sim::SimWorld sim(w, {}, clock);
  const TrackParams p{300, 0.1, 0.04, 500};
  const TrackSpeeds t{200, 320};
  sim.command_tracks(t.left_mm_s, t.right_mm_s);
  sim.step(500 * core::kNanosPerMilli);  // reach the commanded speeds
  const BodyVelocity b = tracks_to_body(t, p);
  EXPECT_NEAR(sim.base().forward_mm_s, b.v_mm_s, 1e-6);
  EXPECT_NEAR(sim.base().yaw_rate_rad_s, b.omega_rad_s, 1e-9);
  const Pose p0{sim.base().x_mm, sim.base().y_mm, sim.base().yaw_rad};
  sim.step(2 * core::kNanosPerSecond);
  const Pose p1 = integrate(p0, b, 2.0);
  EXPECT_NEAR(sim.base().x_mm, p1.x_mm, 1e-3);
  EXPECT_NEAR(sim.base().y_mm, p1.y_mm, 1e-3);
  EXPECT_NEAR(sim.base().yaw_rad, p1.yaw_rad, 1e-6);
}

// Tolerance: within 0.01 of the true slip of each side after 30 s of mixed driving, with
// the simulated IMU's noise and bias and the tracks' acceleration limits.
TEST(SlipEstimator, ConvergesOnASimulatedSlippingTrack) {
  hal::sim::World w;
  w.base.slip_left = 0.08;
  w.base.slip_right = 0.03;
  w.seed = 21;
  core::ManualClock clock;
  hal::sim::SimWorld sim(w, {}, clock);
  hal::sim::SimImu imu(sim);
  SlipEstimatorConfig cfg;
  cfg.track_width_mm = 300;  // initial slips 0: the robot file knows nothing
  SlipEstimator est(cfg);
  const double script[][2] = {{250, 250},  {-150, 150}, {300, 150}, {100, 350},
                              {200, -200}, {400, 300},  {150, 150}, {350, 100}};
  for (int k = 0; k < 3000; ++k) {  // 30 s at 100 Hz
    const auto& c = script[(k / 125) % 8];
    sim.command_tracks(c[0], c[1]);
    sim.step(10 * core::kNanosPerMilli);
    const auto s = imu.read();
    ASSERT_TRUE(s.ok());
    // Encoder speeds (the tracks' surface speed, as MotorState::velocity_mm_s reports it).
    est.update({sim.base().track_mm_s[0], sim.base().track_mm_s[1]},
               s.value().gyro_mrad_s[2] / 1000.0);
  }
  EXPECT_NEAR(est.slip_left(), 0.08, 0.01);
  EXPECT_NEAR(est.slip_right(), 0.03, 0.01);
  EXPECT_NEAR(est.gyro_bias_rad_s(), imu.gyro_bias_mrad_s()[2] / 1000.0, 0.002);
  EXPECT_GT(est.updates(), 2500u);
}

TEST(SlipEstimator, StraightDrivingAloneDoesNotWindUp) {
  SlipEstimatorConfig cfg;
  cfg.slip_left = cfg.slip_right = 0.05;
  SlipEstimator est(cfg);
  // Exact data of a base with no slip at all, driving straight: only i_r - i_l is seen.
  for (int k = 0; k < 5000; ++k) est.update({300, 300}, 0.0);
  EXPECT_NEAR(est.slip_right() - est.slip_left(), 0.0, 1e-3);
  EXPECT_GT(est.slip_left(), 0.0);  // the common part stays near the prior
  EXPECT_LT(est.slip_left(), 0.1);
}

TEST(SpeedGovernor, StopsExactlyWithinTheRoomLeft) {
  const double a = 1500, t = 0.2, m = 50;
  for (double d : {100.0, 300.0, 1000.0, 3000.0}) {
    const double v = governed_speed(d, a, t, m, 1e9);
    EXPECT_NEAR(v * t + v * v / (2 * a), d - m, 1e-6) << d;
  }
  EXPECT_EQ(governed_speed(40, a, t, m, 500), 0.0);
  EXPECT_EQ(governed_speed(5000, a, t, m, 500), 500.0);
  EXPECT_NEAR(governed_speed(1050, a, 0, m, 1e9), std::sqrt(2 * a * 1000), 1e-9);
}

TEST(SpeedGovernor, WhileSlowingDownTheLatencyIsCoveredAtThePresentSpeed) {
  const double a = 2000, t = 0.3, m = 20;
  const double steady = governed_speed(600, a, t, m, 1e9);
  const double fast = governed_speed(600, a, t, m, 1e9, 1200);  // still at 1200 mm/s
  EXPECT_LT(fast, steady);
  EXPECT_NEAR(1200 * t + fast * fast / (2 * a), 600 - m, 1e-6);
  EXPECT_EQ(governed_speed(400, a, t, m, 1e9, 1300), 0.0);  // 390 mm at 1300: brake now
}

// Drive at a wall. The governor knows the distance now (a world-frame map and the current
// pose), but its command reaches the tracks only `true_latency` later (the command path's
// delay). It must stop short of the wall when it accounts for the latency, and not when it
// ignores it.
double approach(double governor_latency_s, double true_latency_s, bool* collided) {
  hal::sim::World w;
  hal::sim::Obstacle wall;
  wall.kind = hal::sim::ObstacleKind::kWall;
  wall.x_mm = 2500;
  wall.length_mm = 100;
  wall.width_mm = 3000;
  wall.height_mm = 1000;
  w.obstacles.push_back(wall);
  core::ManualClock clock;
  hal::sim::BaseModel base;
  base.max_speed_mm_s = 1000;
  hal::sim::SimWorld sim(w, base, clock);
  const double face = 2450 - base.length_mm / 2;  // robot x at contact
  std::deque<double> pending;
  const auto delay = static_cast<std::size_t>(std::lround(true_latency_s / 0.01));
  for (int k = 0; k < 800; ++k) {
    const double v =
        governed_speed(face - sim.base().x_mm, base.max_decel_mm_s2, governor_latency_s, 20,
                       base.max_speed_mm_s, sim.base().forward_mm_s);
    pending.push_back(v);
    const double applied = pending.size() > delay ? pending.front() : 0.0;
    if (pending.size() > delay) pending.pop_front();
    sim.command_tracks(applied, applied);
    sim.step(10 * core::kNanosPerMilli);
  }
  *collided = sim.collision_count() > 0;
  return face - sim.base().x_mm;
}

TEST(SpeedGovernor, StopsShortOfAnObstacleGivenTheLatency) {
  bool collided = true;
  // The 10 ms control period adds to the command path's delay.
  const double gap = approach(0.31, 0.3, &collided);
  EXPECT_FALSE(collided);
  EXPECT_GT(gap, 0.0);
  EXPECT_LT(gap, 150.0);  // and it does get close
  const double gap_ignored = approach(0.0, 0.3, &collided);
  EXPECT_TRUE(collided || gap_ignored < 1.0) << "ignoring 300 ms of latency should not stop short";
}

TEST(JoystickGoal, Eq8RotatesTheScaledStickIntoTheWorldFrame) {
  const Pose robot{1000, -500, kPi / 2};  // facing +y
  const auto g = joystick_goal(robot, 1.0, 0.0, 1500, 0.05);
  ASSERT_TRUE(g.has_value());
  EXPECT_NEAR(g->x_mm, 1000, 1e-9);
  EXPECT_NEAR(g->y_mm, 1000, 1e-9);
  const auto left = joystick_goal(robot, 0.0, 0.5, 1500, 0.05);  // stick left = robot's +y
  EXPECT_NEAR(left->x_mm, 250, 1e-9);
  EXPECT_NEAR(left->y_mm, -500, 1e-9);
  EXPECT_FALSE(joystick_goal(robot, 0.02, -0.03, 1500, 0.05).has_value());
}

}  // namespace
}  // namespace ge::nav
