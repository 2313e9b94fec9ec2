// MPU-6050 driver against a register model, and the fixed-point complementary filter
// against a double-precision reference of the same equations.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "firmware/core/complementary_filter.hpp"
#include "firmware/core/fixed_math.hpp"
#include "firmware/core/mpu6050.hpp"
#include "firmware/virtual/sim_peripherals.hpp"

namespace ge::firmware {
namespace {

constexpr double kQ16 = 65536.0;

TEST(FixedMath, Atan2MatchesStdAtan2OverTheCircle) {
  double worst = 0;
  for (int deg = -180; deg <= 180; deg += 3) {
    for (double r : {1.0, 100.0, 16384.0, 2.0e9}) {
      const double a = deg * 3.14159265358979323846 / 180.0;
      const auto y = static_cast<std::int32_t>(std::lround(r * std::sin(a)));
      const auto x = static_cast<std::int32_t>(std::lround(r * std::cos(a)));
      if (x == 0 && y == 0) continue;
      const double want = std::atan2(static_cast<double>(y), static_cast<double>(x));
      double err = std::fabs(atan2_q16(y, x) / kQ16 - want);
      err = std::min(err, 2 * 3.14159265358979323846 - err);  // +-pi are the same angle
      worst = std::max(worst, err);
    }
  }
  EXPECT_LT(worst, 2e-4);  // the tolerance stated in fixed_math.hpp
}

TEST(FixedMath, IsqrtIsExactFloor) {
  for (std::uint64_t v : {0ull, 1ull, 2ull, 15ull, 16ull, 17ull, 536870912ull, 4294967295ull})
    EXPECT_EQ(isqrt_u64(v),
              static_cast<std::uint32_t>(std::floor(std::sqrt(static_cast<double>(v)))));
}

TEST(Mpu6050, InitWakesThePartAndWritesRatesAndRanges) {
  sim::SimMpu6050 part;
  Mpu6050 imu(part);
  ASSERT_TRUE(part.asleep());
  ASSERT_TRUE(imu.init(Mpu6050Config{}));
  EXPECT_FALSE(part.asleep());
  EXPECT_EQ(part.reg(mpu6050::kRegSmplrtDiv), 9);
  EXPECT_EQ(part.reg(mpu6050::kRegConfig), 3);
  EXPECT_EQ(part.reg(mpu6050::kRegGyroConfig), 1 << 3);
  EXPECT_EQ(part.reg(mpu6050::kRegAccelConfig), 1 << 3);
}

TEST(Mpu6050, MissingPartFailsInit) {
  sim::SimMpu6050 part;
  part.set_present(false);
  Mpu6050 imu(part);
  EXPECT_FALSE(imu.init(Mpu6050Config{}));
}

TEST(Mpu6050, ReadsBigEndianRegistersAndScalesThem) {
  sim::SimMpu6050 part;
  Mpu6050 imu(part);
  ASSERT_TRUE(imu.init(Mpu6050Config{}));   // +-4 g: 8192 LSB/g; +-500 deg/s: 65.5 LSB/(deg/s)
  part.set_raw_accel(-8192, 4096, 0x7FFF);  // -1 g, 0.5 g, ~4 g: bytes 0xE0 0x00 ...
  ImuSampleFixed s;
  ASSERT_TRUE(imu.read(s));
  EXPECT_EQ(s.accel_mg[0], -1000);
  EXPECT_EQ(s.accel_mg[1], 500);
  EXPECT_EQ(s.accel_mg[2], 3999);
  part.set_state(0, 0, 1.0, -0.5, 0.0);  // rad/s
  ASSERT_TRUE(imu.read(s));
  EXPECT_NEAR(s.gyro_mrad_s[0], 1000, 3);
  EXPECT_NEAR(s.gyro_mrad_s[1], -500, 3);
  EXPECT_NEAR(s.gyro_rad_s_q16[0] / kQ16, 1.0, 3e-3);
  EXPECT_NEAR(s.temperature_cdeg, 2500, 1);
  part.fail_next_reads(1);
  EXPECT_FALSE(imu.read(s));
}

// The same filter in double precision: the reference the fixed-point one must track.
struct ReferenceFilter {
  double alpha = 32113.0 / 32768.0;
  double roll = 0, pitch = 0;
  bool init = false;
  void update(double ax, double ay, double az, double gx, double gy, double dt) {
    const double ra = std::atan2(ay, az);
    const double pa = std::atan2(-ax, std::sqrt(ay * ay + az * az));
    if (!init) {
      roll = ra;
      pitch = pa;
      init = true;
      return;
    }
    roll = alpha * (roll + gx * dt) + (1 - alpha) * ra;
    pitch = alpha * (pitch + gy * dt) + (1 - alpha) * pa;
  }
};

TEST(ComplementaryFilter, TracksTheFloatReferenceWithin5mradOnA10sManoeuvre) {
  sim::SimMpu6050 part;
  Mpu6050 imu(part);
  ASSERT_TRUE(imu.init(Mpu6050Config{}));
  ComplementaryFilter filt;
  ReferenceFilter ref;
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.02);
  double worst = 0;
  const double dt = 0.01;
  for (int k = 0; k < 1000; ++k) {
    const double t = k * dt;
    // Rocking in roll and pitch, up to 0.4 rad, with the true rates as gyro input plus a
    // gyro bias the filter has to reject.
    const double roll = 0.4 * std::sin(1.3 * t);
    const double pitch = 0.25 * std::sin(0.7 * t + 1.0);
    const double gx = 0.4 * 1.3 * std::cos(1.3 * t) + 0.01 + noise(rng);
    const double gy = 0.25 * 0.7 * std::cos(0.7 * t + 1.0) - 0.02 + noise(rng);
    part.set_state(roll + noise(rng) * 0.5, pitch + noise(rng) * 0.5, gx, gy, 0.0);
    ImuSampleFixed s;
    ASSERT_TRUE(imu.read(s));
    filt.update(s.accel_mg[0], s.accel_mg[1], s.accel_mg[2], s.gyro_rad_s_q16[0],
                s.gyro_rad_s_q16[1], 10'000);
    // The reference gets the same quantised sensor values, in double.
    ref.update(s.accel_mg[0], s.accel_mg[1], s.accel_mg[2], s.gyro_rad_s_q16[0] / kQ16,
               s.gyro_rad_s_q16[1] / kQ16, dt);
    worst = std::max(worst, std::fabs(filt.attitude().roll_q16 / kQ16 - ref.roll));
    worst = std::max(worst, std::fabs(filt.attitude().pitch_q16 / kQ16 - ref.pitch));
    if (k > 300) {  // and both follow the truth after the start-up transient
      EXPECT_NEAR(filt.attitude().roll_q16 / kQ16, roll, 0.06);
      EXPECT_NEAR(filt.attitude().pitch_q16 / kQ16, pitch, 0.06);
    }
  }
  EXPECT_LT(worst, 5e-3);
}

}  // namespace
}  // namespace ge::firmware
