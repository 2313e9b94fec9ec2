// SimRangeSensorArray against analytic distances, and SimImu against the base's motion.

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "hal/sim/sim_imu.hpp"
#include "hal/sim/sim_range_sensor_array.hpp"
#include "hal/sim/sim_world.hpp"
#include "tests/sim/sim_test_support.hpp"

namespace ge::hal::sim {
namespace {

RangerModel front_sonar() {
  RangerModel r;
  r.x_mm = 180;
  r.z_mm = 300;
  return r;
}

RangeReading read_one(SimRangeSensorArray& s) {
  std::vector<RangeReading> out(s.count());
  EXPECT_TRUE(s.read(out).ok());
  return out[0];
}

TEST(SimSonar, AWallAheadReadsItsPerpendicularDistance) {
  World w = test::quiet_world();
  w.obstacles.push_back(test::box_at(2050, 0, 100, 4000, 1000));  // face at x = 2000
  core::ManualClock clock;
  SimWorld world(w, {}, clock);
  SimRangeSensorArray sonar(world, {front_sonar()});
  const RangeReading r = read_one(sonar);
  ASSERT_EQ(r.status, RangeStatus::kValid);
  EXPECT_NEAR(r.range_mm, 2000 - 180, 1);
}

TEST(SimSonar, APostInsideTheConeEchoesAndOneOutsideDoesNot) {
  // Beam 15 degrees: half-angle 7.5. A thin post 5 degrees off axis is seen at its surface
  // distance; one 12 degrees off axis is not.
  for (const double angle : {5.0, 12.0}) {
    World w = test::quiet_world();
    Obstacle post;
    post.kind = ObstacleKind::kCylinder;
    post.radius_mm = 20;
    post.height_mm = 1000;
    post.x_mm = 180 + 1500 * std::cos(angle * kDeg);
    post.y_mm = 1500 * std::sin(angle * kDeg);
    w.obstacles.push_back(post);
    core::ManualClock clock;
    SimWorld world(w, {}, clock);
    SimRangeSensorArray sonar(world, {front_sonar()});
    const RangeReading r = read_one(sonar);
    if (angle < 7.5) {
      ASSERT_EQ(r.status, RangeStatus::kValid) << angle;
      // The cone is sampled by 25 rays: the nearest one grazes a thin post off its nearest
      // point, so off-axis ranges are good to about 1%.
      EXPECT_NEAR(r.range_mm, 1500 - 20, 15) << angle;
    } else {
      EXPECT_EQ(r.status, RangeStatus::kNoEcho) << angle;
    }
  }
}

TEST(SimSonar, BeyondMaxRangeIsNoEchoAndBelowMinIsTooClose) {
  World w = test::quiet_world();
  w.obstacles.push_back(test::box_at(5250, 0, 100, 4000, 1000));  // 5 m away
  core::ManualClock clock;
  SimWorld world(w, {}, clock);
  SimRangeSensorArray far(world, {front_sonar()});
  EXPECT_EQ(read_one(far).status, RangeStatus::kNoEcho);
  RangerModel close = front_sonar();
  close.min_mm = 6000;
  close.max_mm = 8000;
  SimRangeSensorArray near(world, {close});
  EXPECT_EQ(read_one(near).status, RangeStatus::kTooClose);
}

TEST(SimSonar, DropoutsHappenAtTheirRateAndNoiseHasItsSpread) {
  World w = test::quiet_world();
  w.sonar.dropout = 0.2;
  w.sonar.noise_mm = 10;
  w.obstacles.push_back(test::box_at(2050, 0, 100, 4000, 1000));
  core::ManualClock clock;
  SimWorld world(w, {}, clock);
  SimRangeSensorArray sonar(world, {front_sonar()});
  int lost = 0, valid = 0;
  double sum = 0, sum2 = 0;
  for (int i = 0; i < 1000; ++i) {
    world.step(60 * core::kNanosPerMilli);
    const RangeReading r = read_one(sonar);
    if (r.status == RangeStatus::kNoEcho) ++lost;
    if (r.status == RangeStatus::kValid) {
      ++valid;
      sum += r.range_mm;
      sum2 += static_cast<double>(r.range_mm) * r.range_mm;
    }
  }
  EXPECT_NEAR(lost / 1000.0, 0.2, 0.04);
  const double mean = sum / valid, sd = std::sqrt(sum2 / valid - mean * mean);
  EXPECT_NEAR(mean, 1820, 2);
  EXPECT_NEAR(sd, 10, 2);
}

TEST(SimSonar, BetweenMeasurementsTheLastReadingIsRepeatedWithItsStamp) {
  World w = test::quiet_world();
  core::ManualClock clock(1000);
  SimWorld world(w, {}, clock);
  SimRangeSensorArray sonar(world, {front_sonar()});
  const RangeReading first = read_one(sonar);
  world.step(20 * core::kNanosPerMilli);
  EXPECT_EQ(read_one(sonar).stamp_ns, first.stamp_ns);
  world.step(40 * core::kNanosPerMilli);
  EXPECT_EQ(read_one(sonar).stamp_ns, first.stamp_ns + 60 * core::kNanosPerMilli);
}

TEST(SimSonar, AnInjectedDropIsWouldBlock) {
  World w = test::quiet_world();
  core::ManualClock clock;
  SimWorld world(w, {}, clock);
  SimRangeSensorArray sonar(world, {front_sonar()});
  ASSERT_TRUE(sonar.faults().drop().ok());
  std::vector<RangeReading> out(1);
  const core::Status s = sonar.read(out);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, core::ErrorCode::kWouldBlock);
}

TEST(SimImu, ATurnOnTheSpotShowsOnTheGyroAndGravityOnZ) {
  World w = test::quiet_world();
  core::ManualClock clock;
  SimWorld world(w, {}, clock);
  SimImu imu(world);
  world.command_tracks(-150, 150);
  world.step(core::kNanosPerSecond);
  const core::Result<ImuSample> s = imu.read();
  ASSERT_TRUE(s.ok());
  EXPECT_NEAR(s->gyro_mrad_s[2], 1000.0 * 300.0 / 300.0, 2);  // (150 + 150) / track 300
  EXPECT_NEAR(s->accel_mm_s2[2], 9807, 1);
  EXPECT_TRUE(s->attitude_valid);
  EXPECT_NEAR(s->yaw_mrad, std::remainder(world.base().yaw_rad, 6.283185307) * 1000.0, 2);
}

TEST(SimImu, BiasIsDrawnWithinItsBoundAndNoiseAveragesOut) {
  World w = test::quiet_world();
  w.imu.gyro_bias_mrad_s = 5;
  w.imu.gyro_noise_mrad_s = 3;
  core::ManualClock clock;
  SimWorld world(w, {}, clock);
  SimImu imu(world);
  double sum = 0;
  for (int i = 0; i < 2000; ++i) sum += imu.read()->gyro_mrad_s[0];
  EXPECT_LE(std::fabs(imu.gyro_bias_mrad_s()[0]), 5.0);
  EXPECT_NEAR(sum / 2000, imu.gyro_bias_mrad_s()[0], 0.5);  // rounding to whole mrad/s
}

}  // namespace
}  // namespace ge::hal::sim
