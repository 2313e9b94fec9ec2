// The camera-cell lookup table against the double-precision projection (HMMR eq. 1,
// vision::project_floor_point) and Gittoes & Green III.E's 25% rule.

#include "host/mapping/camera_cells.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <vector>

#include "host/mapping/floor_backprojection.hpp"
#include "mapping_test_support.hpp"

namespace ge::mapping {
namespace {

using test::demo_camera;
using test::draw_mask;

TEST(FloorBackprojection, InvertsProjectFloorPointForPitchRollYawAndOffsets) {
  vision::CameraGeometry g = demo_camera();
  g.roll_rad = 0.05;
  g.yaw_rad = -0.1;
  g.x_mm = 120;
  g.y_mm = -30;
  int checked = 0;
  for (int y = 0; y < 240; y += 7) {
    for (int x = 0; x < 320; x += 11) {
      const auto p = pixel_to_floor(g, x, y);
      if (!p) continue;
      const auto back = vision::project_floor_point(g, p->x_mm, p->y_mm);
      ASSERT_TRUE(back.has_value());
      EXPECT_NEAR(back->x, x, 1e-6);
      EXPECT_NEAR(back->y, y, 1e-6);
      ++checked;
    }
  }
  EXPECT_GT(checked, 500);
  EXPECT_FALSE(pixel_to_floor(g, 160, 0).has_value()) << "the top row is above the horizon";
}

TEST(CameraCellProjector, EveryTablePixelLiesInItsCellWithinTheTrustedRange) {
  const vision::CameraGeometry g = demo_camera();
  const GridConfig cfg;
  const CameraCellProjector p(g, 320, 240, cfg);
  std::size_t pixels = 0;
  for (const CameraCellProjector::Run& run : p.runs()) {
    const std::int32_t col = run.cell % p.cols(), row = run.cell / p.cols();
    for (int x = run.x0; x < run.x0 + run.length; ++x) {
      const auto f = pixel_to_floor(g, x, run.y);
      ASSERT_TRUE(f.has_value());
      EXPECT_GE(f->x_mm, p.x0_mm() + col * cfg.cell_mm - 1e-6);
      EXPECT_LT(f->x_mm, p.x0_mm() + (col + 1) * cfg.cell_mm + 1e-6);
      EXPECT_GE(f->y_mm, p.y0_mm() + row * cfg.cell_mm - 1e-6);
      EXPECT_LT(f->y_mm, p.y0_mm() + (row + 1) * cfg.cell_mm + 1e-6);
      const double mx = p.x0_mm() + (col + 0.5) * cfg.cell_mm;
      const double my = p.y0_mm() + (row + 0.5) * cfg.cell_mm;
      EXPECT_LE(std::hypot(mx, my), cfg.trusted_range_mm);
      ++pixels;
    }
  }
  EXPECT_GT(pixels, 30000u);
}

// Reference: the image area of a cell is the shoelace area of its four corners projected
// with project_floor_point (a cell is small enough that its image is close to a
// quadrilateral). The table counts pixel centres, so the two agree up to the pixels cut by
// the outline: within half its perimeter plus one.
TEST(CameraCellProjector, PixelCountsPerCellMatchTheProjectedCellArea) {
  const vision::CameraGeometry g = demo_camera();
  const GridConfig cfg;
  const CameraCellProjector p(g, 320, 240, cfg);
  int compared = 0;
  for (std::int32_t row = 0; row < p.rows(); ++row) {
    for (std::int32_t col = 0; col < p.cols(); ++col) {
      const double x0 = p.x0_mm() + col * cfg.cell_mm, y0 = p.y0_mm() + row * cfg.cell_mm;
      const double cx[4] = {x0, x0 + cfg.cell_mm, x0 + cfg.cell_mm, x0};
      const double cy[4] = {y0, y0, y0 + cfg.cell_mm, y0 + cfg.cell_mm};
      vision::ImagePointF q[4];
      bool inside = true;
      for (int k = 0; k < 4; ++k) {
        const auto pt = vision::project_floor_point(g, cx[k], cy[k]);
        inside = inside && pt && pt->x > 0 && pt->x < 319 && pt->y > 0 && pt->y < 239;
        if (pt) q[k] = *pt;
      }
      if (!inside || std::hypot(x0 + 25, y0 + 25) > cfg.trusted_range_mm - 50) continue;
      double area = 0, perimeter = 0;
      for (int k = 0; k < 4; ++k) {
        const vision::ImagePointF& a = q[k];
        const vision::ImagePointF& b = q[(k + 1) % 4];
        area += a.x * b.y - b.x * a.y;
        perimeter += std::hypot(b.x - a.x, b.y - a.y);
      }
      area = std::fabs(area) / 2;
      const double counted = p.cell_pixels()[static_cast<std::size_t>(row * p.cols() + col)];
      EXPECT_NEAR(counted, area, perimeter / 2 + 1) << "cell " << col << ", " << row;
      ++compared;
    }
  }
  EXPECT_GT(compared, 1000);
}

TEST(CameraCellProjector, CellsPastTheTrustedRangeOrAboveTheHorizonHaveNoPixels) {
  const vision::CameraGeometry g = demo_camera();
  GridConfig cfg;
  cfg.trusted_range_mm = 1500;
  const CameraCellProjector p(g, 320, 240, cfg);
  EXPECT_LE(p.x0_mm() + p.cols() * cfg.cell_mm, 1500 + cfg.cell_mm);
  for (const CameraCellProjector::Run& run : p.runs()) {
    EXPECT_TRUE(pixel_to_floor(g, run.x0, run.y).has_value());
  }
}

TEST(CameraCellProjector, AFloorWithoutObstaclesReadsFreeEverywhereItIsJudged) {
  const vision::CameraGeometry g = demo_camera();
  const CameraCellProjector p(g, 320, 240, GridConfig{});
  const test::Mask m = draw_mask(g, 320, 240, [](double, double) { return false; });
  CameraObservation o = p.make_observation();
  ASSERT_TRUE(p.observe(m.view(), o));
  int judged = 0;
  for (std::size_t c = 0; c < o.fraction_q8.size(); ++c) {
    if (o.fraction_q8[c] == CameraObservation::kUnknown) {
      EXPECT_LT(p.cell_pixels()[c], 2) << "a cell with two pixels is judged";
      continue;
    }
    EXPECT_EQ(o.fraction_q8[c], 0);
    ++judged;
  }
  EXPECT_GT(judged, 1000);
}

TEST(CameraCellProjector, ObstacleFractionIsTheShareOfObstaclePixels) {
  const vision::CameraGeometry g = demo_camera();
  const CameraCellProjector p(g, 320, 240, GridConfig{});
  // Obstacle on the floor strip 1000 <= x < 1025: half of each 50 mm cell at x 1000..1050.
  // The strip lies within the occlusion band (100 mm) of its near edge, so all of it counts.
  const test::Mask m =
      draw_mask(g, 320, 240, [](double x, double) { return x >= 1000 && x < 1025; });
  CameraObservation o = p.make_observation();
  ASSERT_TRUE(p.observe(m.view(), o));
  const std::int32_t col = (1000 - p.x0_mm()) / 50;
  int checked = 0;
  for (std::int32_t row = 0; row < p.rows(); ++row) {
    const std::size_t c = static_cast<std::size_t>(row * p.cols() + col);
    if (p.cell_pixels()[c] < 40) continue;  // enough pixels for a 50% split to show
    EXPECT_NEAR(o.fraction_q8[c], 128, 20) << "row " << row;
    EXPECT_EQ(o.at(col - 1, row), 0);
    EXPECT_EQ(o.at(col + 1, row), 0);
    ++checked;
  }
  EXPECT_GT(checked, 5);
}

// Which cells have every pixel centre satisfying pred(x, y), by the projector's runs.
std::vector<bool> cells_whose_pixels_all(const CameraCellProjector& p,
                                         const std::function<bool(int, int)>& pred) {
  std::vector<bool> all(p.cell_pixels().size(), true);
  for (const CameraCellProjector::Run& run : p.runs()) {
    for (int x = run.x0; x < run.x0 + run.length; ++x) {
      if (!pred(x, run.y)) all[run.cell] = false;
    }
  }
  return all;
}

// The image row where the floor 1000 mm ahead lies, and a wall standing there: columns
// 100..199 are obstacle from that row up to the top of the image.
struct WallScene {
  static constexpr int kX0 = 100, kX1 = 200;
  vision::CameraGeometry g = demo_camera();
  int base_row = 0;
  test::Mask mask;
  WallScene() {
    base_row = static_cast<int>(std::lround(vision::project_floor_point(g, 1000, 0)->y));
    mask = draw_mask(g, 320, 240, [](double, double) { return false; });
    for (int y = 0; y <= base_row; ++y) {
      for (int x = kX0; x < kX1; ++x) mask.data[static_cast<std::size_t>(y * 320 + x)] = 0;
    }
  }
};

TEST(CameraCellProjector, TheOcclusionBandReachesOcclusionBandMmBeyondTheBase) {
  const WallScene w;
  const GridConfig cfg;
  const CameraCellProjector p(w.g, 320, 240, cfg);
  const int top = p.band_top_row(w.base_row);
  ASSERT_LT(top, w.base_row);
  const double base_mm = pixel_to_floor(w.g, w.g.cx, w.base_row)->x_mm;
  EXPECT_LE(pixel_to_floor(w.g, w.g.cx, top)->x_mm, base_mm + cfg.occlusion_band_mm);
  EXPECT_GT(pixel_to_floor(w.g, w.g.cx, top - 1)->x_mm, base_mm + cfg.occlusion_band_mm);
}

TEST(CameraCellProjector, AWallMarksItsBaseOccupiedAndLeavesTheCellsBehindItUnknown) {
  const WallScene w;
  const CameraCellProjector p(w.g, 320, 240, GridConfig{});
  CameraObservation o = p.make_observation();
  ASSERT_TRUE(p.observe(w.mask.view(), o));
  const int top = p.band_top_row(w.base_row);
  for (int x = WallScene::kX0; x < WallScene::kX1; ++x) {
    EXPECT_EQ(o.first_visible_row[static_cast<std::size_t>(x)], top) << "column " << x;
  }
  // The base: the cells the wall's foot stands in, straight ahead at 1000..1100 mm.
  const std::int32_t col = (1000 - p.x0_mm()) / 50, row = (0 - p.y0_mm()) / 50;
  for (std::int32_t c = col; c < col + 2; ++c) {
    for (std::int32_t r = row - 1; r <= row; ++r) {
      EXPECT_GT(o.at(c, r), 64) << "base cell " << c << ", " << r << " is occupied";
      EXPECT_NE(o.at(c, r), CameraObservation::kUnknown);
    }
  }
  // Behind the wall: every pixel above the band, in the wall's columns.
  const std::vector<bool> behind = cells_whose_pixels_all(
      p, [&](int x, int y) { return x >= WallScene::kX0 && x < WallScene::kX1 && y < top; });
  // In front: every pixel below the base, in the wall's columns.
  const std::vector<bool> in_front = cells_whose_pixels_all(
      p, [&](int x, int y) { return x >= WallScene::kX0 && x < WallScene::kX1 && y > w.base_row; });
  int unknown = 0, free = 0;
  for (std::size_t c = 0; c < behind.size(); ++c) {
    if (behind[c]) {
      EXPECT_EQ(o.fraction_q8[c], CameraObservation::kUnknown) << "cell " << c;
      EXPECT_EQ(o.visible_pixels[c], 0) << "cell " << c;
      ++unknown;
    }
    if (in_front[c] && p.cell_pixels()[c] >= 2) {
      EXPECT_EQ(o.fraction_q8[c], 0) << "cell " << c;
      ++free;
    }
  }
  EXPECT_GT(unknown, 50);
  EXPECT_GT(free, 30);
}

TEST(CameraCellProjector, ColumnsWithoutAnObstacleReadAsIfThereWereNoWall) {
  const WallScene w;
  const CameraCellProjector p(w.g, 320, 240, GridConfig{});
  CameraObservation wall = p.make_observation(), open = p.make_observation();
  ASSERT_TRUE(p.observe(w.mask.view(), wall));
  const test::Mask floor = draw_mask(w.g, 320, 240, [](double, double) { return false; });
  ASSERT_TRUE(p.observe(floor.view(), open));
  const std::vector<bool> clear = cells_whose_pixels_all(
      p, [](int x, int) { return x < WallScene::kX0 - 1 || x > WallScene::kX1; });
  int compared = 0;
  for (std::size_t c = 0; c < clear.size(); ++c) {
    if (!clear[c]) continue;
    EXPECT_EQ(wall.fraction_q8[c], open.fraction_q8[c]) << "cell " << c;
    EXPECT_EQ(wall.visible_pixels[c], p.cell_pixels()[c]) << "cell " << c;
    ++compared;
  }
  EXPECT_GT(compared, 500);
}

TEST(CameraCellProjector, ASingleObstaclePixelDoesNotOccludeItsColumn) {
  const vision::CameraGeometry g = demo_camera();
  const CameraCellProjector p(g, 320, 240, GridConfig{});
  test::Mask m = draw_mask(g, 320, 240, [](double, double) { return false; });
  constexpr int kX = 150, kY = 150;  // about 1 m ahead
  m.data[static_cast<std::size_t>(kY * 320 + kX)] = 0;
  CameraObservation o = p.make_observation();
  ASSERT_TRUE(p.observe(m.view(), o));
  EXPECT_EQ(o.first_visible_row[kX], 0);
  for (std::size_t c = 0; c < o.visible_pixels.size(); ++c) {
    EXPECT_EQ(o.visible_pixels[c], p.cell_pixels()[c]) << "cell " << c;
  }
  std::size_t obstacles = 0;
  for (std::uint16_t n : o.obstacle_pixels) obstacles += n;
  EXPECT_EQ(obstacles, 1u) << "the pixel itself still counts as obstacle";
}

TEST(CameraCellProjector, TwoStackedObstaclePixelsAreABase) {
  const vision::CameraGeometry g = demo_camera();
  const CameraCellProjector p(g, 320, 240, GridConfig{});
  test::Mask m = draw_mask(g, 320, 240, [](double, double) { return false; });
  constexpr int kX = 150, kY = 150;
  m.data[static_cast<std::size_t>(kY * 320 + kX)] = 0;
  m.data[static_cast<std::size_t>((kY - 1) * 320 + kX)] = 0;
  CameraObservation o = p.make_observation();
  ASSERT_TRUE(p.observe(m.view(), o));
  EXPECT_EQ(o.first_visible_row[kX], p.band_top_row(kY));
  EXPECT_EQ(o.first_visible_row[kX + 1], 0);
}

TEST(CameraCellProjector, ANegativeOcclusionBandIsRejectedAtStartUp) {
  GridConfig cfg;
  cfg.occlusion_band_mm = -1;
  try {
    const CameraCellProjector p(demo_camera(), 320, 240, cfg);
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("occlusion_band_mm"), std::string::npos);
  }
}

TEST(CameraCellProjector, AMaskOfAnotherSizeIsRefusedAndLeavesEverythingUnknown) {
  const vision::CameraGeometry g = demo_camera();
  const CameraCellProjector p(g, 320, 240, GridConfig{});
  const test::Mask m =
      draw_mask(test::demo_camera(160, 120), 160, 120, [](double, double) { return false; });
  CameraObservation o = p.make_observation();
  EXPECT_FALSE(p.observe(m.view(), o));
  for (std::uint16_t f : o.fraction_q8) EXPECT_EQ(f, CameraObservation::kUnknown);
}

TEST(CameraCellProjector, ACameraThatSeesNoFloorIsRejectedAtStartUp) {
  vision::CameraGeometry g = demo_camera();
  g.pitch_rad = -0.8;  // looking up
  EXPECT_THROW(CameraCellProjector(g, 320, 240, GridConfig{}), std::invalid_argument);
}

}  // namespace
}  // namespace ge::mapping
