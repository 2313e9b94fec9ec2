// The procedural scene MockCamera renders: layout and colours tests can rely on.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "hal/mock/test_scene.hpp"

namespace ge::hal::mock {
namespace {

constexpr CameraFormat kVga{640, 480, PixelFormat::kYuyv, 30};

std::vector<std::uint8_t> render(std::uint32_t frame_index) {
  std::vector<std::uint8_t> out(kVga.frame_bytes());
  render_test_scene(kVga, frame_index, out);
  return out;
}

std::uint8_t luma(const std::vector<std::uint8_t>& f, std::uint32_t x, std::uint32_t y) {
  return f[(static_cast<std::size_t>(y) * kVga.width + x) * 2];
}

TEST(TestScene, RowsAboveTheHorizonAreWall) {
  const auto f = render(0);
  const std::uint32_t horizon = test_scene_horizon_row(kVga);
  ASSERT_GT(horizon, 0u);
  for (std::uint32_t x = 0; x < kVga.width; x += 37) {
    EXPECT_EQ(luma(f, x, 0), kSceneWallY);
    EXPECT_EQ(luma(f, x, horizon - 1), kSceneWallY);
  }
}

TEST(TestScene, WallIsBrighterThanFloor) {
  const auto f = render(0);
  const std::uint32_t y = kVga.height - 1;
  for (std::uint32_t x = 0; x < kVga.width; ++x) {
    if (!test_scene_is_floor(kVga, 0, x, y)) continue;
    EXPECT_LT(luma(f, x, y), kSceneWallY);
  }
}

TEST(TestScene, FloorIsTexturedWithinItsBand) {
  const auto f = render(0);
  const std::uint32_t y = kVga.height - 1;
  std::uint8_t lo = 255, hi = 0;
  for (std::uint32_t x = 0; x < kVga.width; ++x) {
    lo = std::min(lo, luma(f, x, y));
    hi = std::max(hi, luma(f, x, y));
  }
  EXPECT_GE(lo, kSceneFloorY);
  EXPECT_LE(hi, kSceneFloorY + 15);
  EXPECT_GT(hi, lo);
}

TEST(TestScene, BoxStandsOnTheFloor) {
  const SceneRect box = test_scene_box(kVga, 7);
  EXPECT_GE(box.y, test_scene_horizon_row(kVga));
  EXPECT_LE(box.y + box.height, kVga.height);
  EXPECT_LE(box.x + box.width, kVga.width);
  EXPECT_EQ(box.x % 2, 0u);
}

TEST(TestScene, BoxPixelsHaveTheBoxColour) {
  const auto f = render(7);
  const SceneRect box = test_scene_box(kVga, 7);
  const std::size_t i = (static_cast<std::size_t>(box.y) * kVga.width + box.x) * 2;
  EXPECT_EQ(f[i], kSceneBoxY);
  EXPECT_EQ(f[i + 1], kSceneBoxU);
  EXPECT_EQ(f[i + 3], kSceneBoxV);
  EXPECT_FALSE(test_scene_is_floor(kVga, 7, box.x, box.y));
}

TEST(TestScene, BoxMovesRightWithTheFrameIndex) {
  EXPECT_GT(test_scene_box(kVga, 1).x, test_scene_box(kVga, 0).x);
}

TEST(TestScene, RenderingIsDeterministic) {
  EXPECT_EQ(render(42), render(42));
}

TEST(TestScene, TinyFormatsRenderWithinTheBuffer) {
  constexpr CameraFormat kTiny{2, 2, PixelFormat::kYuyv, 0};
  std::vector<std::uint8_t> out(kTiny.frame_bytes() + 1, 0xAB);
  render_test_scene(kTiny, 3, out);
  EXPECT_EQ(out.back(), 0xAB);
}

}  // namespace
}  // namespace ge::hal::mock
