// Visual sonar (Lin et al. II: distance by projection and ray tracing) on masks drawn from
// known floor geometry: the per-bearing distance against the true one.

#include "host/mapping/visual_sonar.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "mapping_test_support.hpp"

namespace ge::mapping {
namespace {

// A wall across the floor at x = d (everything beyond it is non-floor in the image).
test::Mask wall_at(const vision::CameraGeometry& g, double d) {
  return test::draw_mask(g, 320, 240, [d](double x, double) { return x >= d; });
}

TEST(VisualSonar, StraightAheadTheDistanceToAWallIsWithinHalfAPixelOfTheTruth) {
  const vision::CameraGeometry g = test::demo_camera();
  const VisualSonar sonar(g, 320, 240, {});
  VisualSonarBins bins;
  for (double d : {800.0, 1600.0, 2500.0, 3300.0, 4100.0, 5000.0}) {
    const test::Mask m = wall_at(g, d);
    sonar.measure(m.view(), bins);
    const std::size_t b = bins.bin_of(0.0);
    ASSERT_LT(bins.distance_mm[b], VisualSonarBins::kNoObstacle) << d;
    // Half a pixel row at distance d: d^2 / (f h) / 2 (HMMR eq. 1 differentiated).
    const double half_pixel_mm = d * d / (g.fy * g.height_mm) / 2 * 1.1 + 2;
    EXPECT_NEAR(bins.distance_mm[b], d, half_pixel_mm) << d;
  }
}

TEST(VisualSonar, EachBearingMeasuresAlongItsOwnRay) {
  const vision::CameraGeometry g = test::demo_camera();
  const VisualSonar sonar(g, 320, 240, {});
  const test::Mask m = wall_at(g, 2000);
  VisualSonarBins bins;
  sonar.measure(m.view(), bins);
  int measured = 0;
  for (std::size_t b = 0; b < bins.count; ++b) {
    if (bins.distance_mm[b] >= VisualSonarBins::kNoObstacle) continue;
    const double truth = 2000 / std::cos(bins.bearing_rad(b));
    EXPECT_NEAR(bins.distance_mm[b], truth, truth * 0.03) << "bearing " << bins.bearing_rad(b);
    ++measured;
  }
  EXPECT_GE(measured, 50) << "about the 60 degree field of view at 1 degree";
  EXPECT_EQ(bins.distance_mm[bins.bin_of(80 * std::numbers::pi / 180)], VisualSonarBins::kNotSeen);
}

TEST(VisualSonar, OpenFloorReadsNoObstacleOutToWhereTheRayIsSeen) {
  const vision::CameraGeometry g = test::demo_camera();
  const VisualSonar sonar(g, 320, 240, {});
  const test::Mask m = test::draw_mask(g, 320, 240, [](double, double) { return false; });
  VisualSonarBins bins;
  sonar.measure(m.view(), bins);
  const std::size_t b = bins.bin_of(0.0);
  EXPECT_EQ(bins.distance_mm[b], VisualSonarBins::kNoObstacle);
  EXPECT_GT(bins.seen_mm[b], 5500) << "the last pixel before 6 m spans about 400 mm";
}

TEST(VisualSonar, ASinglePixelSpeckleDoesNotStopTheRay) {
  const vision::CameraGeometry g = test::demo_camera();
  const VisualSonar sonar(g, 320, 240, {});
  test::Mask m = wall_at(g, 3000);
  const auto speckle = vision::project_floor_point(g, 1500, 0);
  ASSERT_TRUE(speckle.has_value());
  m.data[static_cast<std::size_t>(std::lround(speckle->y)) * 320 +
         static_cast<std::size_t>(std::lround(speckle->x))] = 0;
  VisualSonarBins bins;
  sonar.measure(m.view(), bins);
  EXPECT_NEAR(bins.distance_mm[bins.bin_of(0.0)], 3000, 120);
}

}  // namespace
}  // namespace ge::mapping
