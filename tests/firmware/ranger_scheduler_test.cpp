// HC-SR04 schedule: staggered triggers on a fixed 60 ms grid, echo widths to mm, no-echo
// and dead-sensor time-outs, all against a stepped clock and modelled echo lines.
#include <gtest/gtest.h>

#include "firmware/core/ranger_scheduler.hpp"
#include "firmware/virtual/sim_peripherals.hpp"

namespace ge::firmware {
namespace {

using proto::RangeStatus;

class RangerSchedulerTest : public ::testing::Test {
 protected:
  void run_us(std::uint32_t duration_us, std::uint32_t step_us = 100) {
    for (std::uint32_t t = 0; t < duration_us; t += step_us) {
      clock_.advance_us(step_us);
      sched_.update(clock_.now_us());
    }
  }
  sim::SimClock clock_;
  sim::SimRangers rangers_{clock_};
  RangerScheduler sched_{rangers_, rangers_};
};

TEST_F(RangerSchedulerTest, TriggersAreStaggeredEvenlyAcrossTheCycle) {
  clock_.set_us(1000);
  sched_.configure(RangerConfig{}, clock_.now_us());  // 4 rangers, 60 ms
  sched_.update(clock_.now_us());
  EXPECT_EQ(rangers_.trigger_count(0), 1u);
  EXPECT_EQ(rangers_.last_trigger_us(0), 1000u);
  run_us(15'000);
  EXPECT_EQ(rangers_.last_trigger_us(1), 16'000u);
  run_us(15'000);
  EXPECT_EQ(rangers_.last_trigger_us(2), 31'000u);
  run_us(15'000);
  EXPECT_EQ(rangers_.last_trigger_us(3), 46'000u);
  run_us(15'000);
  EXPECT_EQ(rangers_.trigger_count(0), 2u);
  EXPECT_EQ(rangers_.last_trigger_us(0), 61'000u);
}

TEST_F(RangerSchedulerTest, ScheduleDoesNotDriftWhenUpdatesAreLate) {
  sched_.configure(RangerConfig{}, 0);
  run_us(599'000, 700);  // an update only every 700 us
  EXPECT_EQ(rangers_.trigger_count(0), 10u);
  // The 10th trigger of ranger 0 belongs to the slot at 540 ms: fired within one update.
  EXPECT_GE(rangers_.last_trigger_us(0), 540'000u);
  EXPECT_LT(rangers_.last_trigger_us(0), 540'700u);
}

TEST_F(RangerSchedulerTest, MeasuresTheEchoWidthAsDistance) {
  rangers_.set_distance_mm(0, 1000);
  rangers_.set_distance_mm(1, 15);  // below 2 cm
  sched_.configure(RangerConfig{}, 0);
  sched_.update(0);
  run_us(60'000);
  const auto r = sched_.readings();
  EXPECT_EQ(r[0].status, RangeStatus::kValid);
  EXPECT_NEAR(r[0].range_mm, 1000, 2);
  EXPECT_EQ(r[0].stamp_us, 0u);
  EXPECT_EQ(r[1].status, RangeStatus::kTooClose);
}

TEST_F(RangerSchedulerTest, NothingInRangeIsNoEchoAfterThe38msPulse) {
  rangers_.set_distance_mm(0, 0);  // the sensor holds echo for 38 ms
  sched_.configure(RangerConfig{}, 0);
  sched_.update(0);
  run_us(38'000);
  EXPECT_EQ(sched_.readings()[0].status, RangeStatus::kNotYet);
  run_us(1'000);
  EXPECT_EQ(sched_.readings()[0].status, RangeStatus::kNoEcho);
}

TEST_F(RangerSchedulerTest, ASensorThatNeverRaisesEchoIsAFaultAfterTheRiseTimeout) {
  rangers_.set_dead(2, true);
  rangers_.set_distance_mm(0, 800);
  sched_.configure(RangerConfig{}, 0);
  sched_.update(0);
  run_us(30'000 + 2'100);  // ranger 2 fires at 30 ms
  EXPECT_EQ(sched_.readings()[2].status, RangeStatus::kFault);
  EXPECT_EQ(sched_.readings()[0].status, RangeStatus::kValid);
}

TEST_F(RangerSchedulerTest, ReportsOnceEveryCycle) {
  sched_.configure(RangerConfig{}, 0);
  int reports = 0;
  for (int i = 0; i < 3000; ++i) {
    clock_.advance_us(100);
    sched_.update(clock_.now_us());
    reports += sched_.take_cycle_complete() ? 1 : 0;
  }
  EXPECT_EQ(reports, 5);  // 300 ms / 60 ms
}

TEST_F(RangerSchedulerTest, DisabledRangersAreNotTriggered) {
  RangerConfig c;
  c.enabled_mask = 0b0101;
  sched_.configure(c, 0);
  run_us(120'000);
  EXPECT_GT(rangers_.trigger_count(0), 0u);
  EXPECT_EQ(rangers_.trigger_count(1), 0u);
  EXPECT_EQ(rangers_.trigger_count(3), 0u);
}

}  // namespace
}  // namespace ge::firmware
