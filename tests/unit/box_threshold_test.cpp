// box_mean_threshold() (host/vision/box_threshold.hpp) against a double-precision
// reference: the mean of the clamped (2r + 1)^2 window compared with the threshold, and the
// pixel's own value with min_own. Tolerance: none. The kernel's test sum >= t * (2r + 1)^2
// is the reference's mean >= t multiplied out in integers, so every pixel must agree.

#include "host/vision/box_threshold.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <random>
#include <vector>

#include "tests/support/alloc_guard.hpp"

namespace ge::vision {
namespace {

// A plane with row padding (stride > width) so that the kernel must honour the stride.
struct Plane {
  Plane(int w_, int h_, int pad = 0) : w(w_), h(h_), stride(w_ + pad) {
    px.assign(static_cast<std::size_t>(stride * h_), 0);
  }
  PlaneView view() { return PlaneView{px.data(), w, h, stride}; }
  ConstPlaneView cview() const { return ConstPlaneView(px.data(), w, h, stride); }
  std::uint8_t& at(int x, int y) { return px[static_cast<std::size_t>(y * stride + x)]; }
  std::uint8_t at(int x, int y) const { return px[static_cast<std::size_t>(y * stride + x)]; }
  int w, h, stride;
  std::vector<std::uint8_t> px;
};

double reference_mean(const Plane& p, int x, int y, int r) {
  double sum = 0;
  for (int dy = -r; dy <= r; ++dy)
    for (int dx = -r; dx <= r; ++dx)
      sum += p.at(std::clamp(x + dx, 0, p.w - 1), std::clamp(y + dy, 0, p.h - 1));
  const double side = 2.0 * r + 1.0;
  return sum / (side * side);
}

bool reference_floor(const Plane& p, int x, int y, int r, int t, int min_own) {
  return reference_mean(p, x, y, r) >= t && p.at(x, y) >= min_own;
}

// Scores like the classification's: blocks of floor-like and obstacle-like values with
// noise, so that windows straddle the threshold often.
void fill_scores(Plane& p, std::mt19937& rng) {
  std::uniform_int_distribution<int> noise(-60, 60);
  for (int y = 0; y < p.h; ++y)
    for (int x = 0; x < p.w; ++x) {
      const int base = ((x / 5 + y / 3) % 3 == 0) ? 20 : 140;
      p.at(x, y) = static_cast<std::uint8_t>(std::clamp(base + noise(rng), 0, 255));
    }
}

TEST(BoxMeanThreshold, MatchesTheDoubleReferenceExactly) {
  std::mt19937 rng(7);
  const int sizes[][2] = {{1, 1},   {2, 3},   {3, 3},  {4, 7}, {7, 5},
                          {33, 17}, {64, 48}, {97, 9}, {3, 40}};
  for (const auto& sz : sizes) {
    for (int pad : {0, 5}) {
      Plane src(sz[0], sz[1], pad), dst(sz[0], sz[1], pad);
      fill_scores(src, rng);
      std::vector<std::uint16_t> scratch(box_threshold_scratch(sz[0]));
      for (int r = 0; r <= kBoxMaxRadius; ++r) {
        for (int t : {0, 1, 48, 100, 255}) {
          for (int own : {0, 1, 100}) {
            std::fill(dst.px.begin(), dst.px.end(), std::uint8_t{7});
            box_mean_threshold(src.cview(), r, static_cast<std::uint8_t>(t), dst.view(), scratch,
                               static_cast<std::uint8_t>(own));
            for (int y = 0; y < sz[1]; ++y)
              for (int x = 0; x < sz[0]; ++x) {
                ASSERT_EQ(dst.at(x, y), reference_floor(src, x, y, r, t, own) ? 255 : 0)
                    << sz[0] << "x" << sz[1] << " pad " << pad << " r " << r << " t " << t
                    << " own " << own << " at " << x << "," << y;
              }
            // Padding bytes are not written.
            for (int y = 0; y < sz[1]; ++y)
              for (int x = sz[0]; x < src.stride; ++x) ASSERT_EQ(dst.at(x, y), 7);
          }
        }
      }
    }
  }
}

// Rows of one value (a wall's or the sky's score: 0, 255 or any) between textured rows, in
// runs of every length up to past the window, at the top and the bottom: the kernel fills
// the output of windows whose rows are each uniform and rebuilds its column sums after them.
void fill_uniform_runs(Plane& p, std::mt19937& rng) {
  fill_scores(p, rng);
  const std::uint8_t values[] = {0, 255, 47, 48, 16, 200};
  int y = 0;
  int run = 1;
  while (y < p.h) {
    const std::uint8_t v = values[rng() % 6];
    for (int k = 0; k < run && y < p.h; ++k, ++y)
      for (int x = 0; x < p.w; ++x) p.at(x, y) = v;
    y += static_cast<int>(rng() % 4);  // textured rows between (sometimes none)
    run = run % 11 + 1;
  }
  // A row uniform but in its last byte (the tail after the 64-byte blocks).
  if (p.h > 2)
    for (int x = 0; x < p.w; ++x) p.at(x, p.h / 2) = x + 1 == p.w && p.w > 1 ? 100 : 0;
}

TEST(BoxMeanThreshold, UniformRowsMatchTheDoubleReference) {
  std::mt19937 rng(11);
  const int sizes[][2] = {{1, 1}, {1, 30}, {3, 2}, {65, 40}, {130, 57}, {64, 9}};
  for (const auto& sz : sizes) {
    for (int trial = 0; trial < 3; ++trial) {
      Plane src(sz[0], sz[1], trial), dst(sz[0], sz[1], trial);
      fill_uniform_runs(src, rng);
      std::vector<std::uint16_t> scratch(box_threshold_scratch(sz[0]));
      for (int r = 0; r <= kBoxMaxRadius; ++r) {
        for (int t : {0, 16, 47, 48, 200, 255}) {
          // min_own 1 (the segmenter's) and 48: uniform rows of 0, 47 and 48 on both sides.
          for (int own : {0, 1, 48}) {
            box_mean_threshold(src.cview(), r, static_cast<std::uint8_t>(t), dst.view(), scratch,
                               static_cast<std::uint8_t>(own));
            for (int y = 0; y < sz[1]; ++y)
              for (int x = 0; x < sz[0]; ++x)
                ASSERT_EQ(dst.at(x, y), reference_floor(src, x, y, r, t, own) ? 255 : 0)
                    << sz[0] << "x" << sz[1] << " trial " << trial << " r " << r << " t " << t
                    << " own " << own << " at " << x << "," << y;
          }
        }
      }
    }
  }
}

TEST(BoxMeanThreshold, RadiusZeroIsThePlainThreshold) {
  std::mt19937 rng(3);
  Plane src(40, 30), dst(40, 30);
  fill_scores(src, rng);
  std::vector<std::uint16_t> scratch(box_threshold_scratch(40));
  box_mean_threshold(src.cview(), 0, 48, dst.view(), scratch);
  for (int y = 0; y < 30; ++y)
    for (int x = 0; x < 40; ++x) ASSERT_EQ(dst.at(x, y), src.at(x, y) >= 48 ? 255 : 0);
}

TEST(BoxMeanThreshold, FillsSpeckleAndKeepsAnEdgeWhereItWas) {
  // A floor of score 200 with isolated zero-score pixels (grain), next to an obstacle of
  // score 0: the per-pixel rule leaves holes, the 3 x 3 mean fills them (8 * 200 / 9 >= 48)
  // and the floor/obstacle edge stays in place (mean 3 * 200 / 9 = 67 on the last floor
  // column, 67 >= 48; 3 * 200 / 9 on the first obstacle column is 67 too: the edge moves by
  // at most r = 1 pixel into the obstacle, and no further).
  Plane src(30, 20), dst(30, 20);
  for (int y = 0; y < 20; ++y)
    for (int x = 0; x < 30; ++x) src.at(x, y) = x < 15 ? 200 : 0;
  for (int y = 2; y < 18; y += 4)
    for (int x = 2; x < 13; x += 4) src.at(x, y) = 0;
  std::vector<std::uint16_t> scratch(box_threshold_scratch(30));
  box_mean_threshold(src.cview(), 1, 48, dst.view(), scratch);
  for (int y = 0; y < 20; ++y) {
    for (int x = 0; x < 15; ++x) ASSERT_EQ(dst.at(x, y), 255) << x << "," << y;
    ASSERT_EQ(dst.at(15, y), 255) << "one column into the obstacle";
    for (int x = 16; x < 30; ++x) ASSERT_EQ(dst.at(x, y), 0) << x << "," << y;
  }
}

TEST(BoxMeanThreshold, TooSmallScratchLeavesTheOutputAlone) {
  Plane src(16, 4), dst(16, 4);
  std::fill(src.px.begin(), src.px.end(), std::uint8_t{200});
  std::fill(dst.px.begin(), dst.px.end(), std::uint8_t{9});
  std::vector<std::uint16_t> scratch(box_threshold_scratch(16) - 1);
  box_mean_threshold(src.cview(), 1, 48, dst.view(), scratch);
  EXPECT_TRUE(std::all_of(dst.px.begin(), dst.px.end(), [](std::uint8_t b) { return b == 9; }));
}

TEST(BoxMeanThreshold, MakesNoAllocation) {
  std::mt19937 rng(5);
  Plane src(320, 240), dst(320, 240);
  fill_scores(src, rng);
  std::vector<std::uint16_t> scratch(box_threshold_scratch(320));
  ge::test::expect_no_allocations(
      [&] {
        for (int i = 0; i < ge::test::steady_state_frames(100); ++i)
          box_mean_threshold(src.cview(), 1, 48, dst.view(), scratch);
      },
      "box_mean_threshold");
}

}  // namespace
}  // namespace ge::vision
