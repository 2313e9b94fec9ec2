// Issue 5's distance figure (Lin et al. V.A, Table I setup) on the simulator: obstacles from
// 1.6 m to 6 m straight ahead, the visual sonar's distance on bearing 0 against the truth;
// the median relative error within 5 m must be under 2% (Lin et al.: within 3% in 5 m).

#include <gtest/gtest.h>

#include <cstdio>

#include "host/app/distance_trials.hpp"
#include "host/app/robot_config.hpp"

namespace ge::app {
namespace {

TEST(SimDistance, MedianRelativeErrorWithinFiveMetresIsUnderTwoPercent) {
  // The demo robot's camera (60 degree pinhole, 300 mm high, 20 degrees down) and its
  // 320 x 240 working resolution, captured at 320 x 240 rather than 640 x 480 so the test
  // renders a quarter of the pixels. (At 640 x 480 -> 320 x 240 the median is 1.5%: the 2 x 2
  // averaging makes the boundary pixel read as obstacle a little more often.)
  RobotConfig robot = default_robot_config();
  robot.camera.width = 320;
  robot.camera.height = 240;
  DistanceTrialOptions options;
  // The criterion's range only (groundeye sim reports 5.5 and 6 m too), one frame after the
  // first: a still scene, so more frames only repeat it.
  options.distances_mm = {1600, 2000, 2500, 3000, 3500, 4000, 4500, 5000};
  options.frames = 2;
  const DistanceReport r = run_distance_trials(robot, 1, options);
  ASSERT_EQ(r.trials.size(), options.distances_mm.size());
  for (const DistanceTrial& t : r.trials) {
    std::printf("true %6.0f mm  estimated %6.0f mm  error %5.2f%%\n", t.true_mm, t.estimated_mm,
                100 * t.relative_error);
    if (t.true_mm <= 5000) {
      EXPECT_TRUE(t.measured) << t.true_mm;
      EXPECT_LT(t.relative_error, 0.06) << "every obstacle within 5 m within 6%: " << t.true_mm;
    }
  }
  EXPECT_EQ(r.trials_within, 8u);
  EXPECT_LT(r.median_relative_error_within, 0.02);
  const std::string json = distance_json(r);
  EXPECT_NE(json.find("\"median_relative_error_within\": "), std::string::npos);
}

}  // namespace
}  // namespace ge::app
