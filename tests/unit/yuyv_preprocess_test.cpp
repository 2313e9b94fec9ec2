// The preprocess kernel against a float reference.
//
// Reference: average Y, U and V over each f x f block in double precision, convert with the
// exact BT.601 limited-range coefficients, round to nearest and clamp. Tolerance: 1 LSB per
// channel (the kernel's block averages are exact in Q4; the only differences are the Q12
// coefficients, at most 0.5/4096 relative, and rounding).

#include "host/vision/yuyv_preprocess.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "tests/support/alloc_guard.hpp"

namespace ge::vision {
namespace {

struct Planes {
  Planes(int w, int h) : w_(w), h_(h), y(w * h), r(w * h), g(w * h), b(w * h), u(w * h), v(w * h) {}
  ColourPlanes view() {
    return {PlaneView{y.data(), w_, h_, w_}, PlaneView{r.data(), w_, h_, w_},
            PlaneView{g.data(), w_, h_, w_}, PlaneView{b.data(), w_, h_, w_},
            PlaneView{u.data(), w_, h_, w_}, PlaneView{v.data(), w_, h_, w_}};
  }
  int w_, h_;
  std::vector<std::uint8_t> y, r, g, b, u, v;
};

std::uint8_t clamp_round(double v) {
  return static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
}

void reference(const std::vector<std::uint8_t>& yuyv, int w, int h, int f, Planes& out) {
  for (int oy = 0; oy < h / f; ++oy) {
    for (int ox = 0; ox < w / f; ++ox) {
      double ys = 0, us = 0, vs = 0;
      for (int dy = 0; dy < f; ++dy) {
        for (int dx = 0; dx < f; ++dx) {
          const int x = ox * f + dx;
          const int y = oy * f + dy;
          const std::uint8_t* p = &yuyv[static_cast<std::size_t>(y * w * 2 + (x / 2) * 4)];
          ys += p[(x % 2) * 2];
          us += p[1];
          vs += p[3];
        }
      }
      const double n = f * f;
      const double yy = ys / n, u = us / n - 128.0, v = vs / n - 128.0;
      const double c = 1.164 * (yy - 16.0);
      const int i = oy * (w / f) + ox;
      out.y[i] = clamp_round(yy);
      out.u[i] = clamp_round(us / n);
      out.v[i] = clamp_round(vs / n);
      out.r[i] = clamp_round(c + 1.596 * v);
      out.g[i] = clamp_round(c - 0.391 * u - 0.813 * v);
      out.b[i] = clamp_round(c + 2.018 * u);
    }
  }
}

std::vector<std::uint8_t> random_yuyv(int w, int h, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> d(0, 255);
  std::vector<std::uint8_t> v(static_cast<std::size_t>(w * h * 2));
  for (auto& b : v) b = static_cast<std::uint8_t>(d(rng));
  return v;
}

int max_abs_diff(const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b) {
  int m = 0;
  for (std::size_t i = 0; i < a.size(); ++i) m = std::max(m, std::abs(a[i] - b[i]));
  return m;
}

class PreprocessVsReference : public ::testing::TestWithParam<int> {};

TEST_P(PreprocessVsReference, RandomFramesWithinOneLsb) {
  const int f = GetParam();
  const int w = 64, h = 48;
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const auto yuyv = random_yuyv(w, h, seed);
    Planes got(w / f, h / f), want(w / f, h / f);
    yuyv_to_planes(YuyvView{yuyv.data(), w, h, w * 2}, f, got.view());
    reference(yuyv, w, h, f, want);
    EXPECT_LE(max_abs_diff(got.y, want.y), 1) << "Y, factor " << f;
    EXPECT_LE(max_abs_diff(got.u, want.u), 1) << "U, factor " << f;
    EXPECT_LE(max_abs_diff(got.v, want.v), 1) << "V, factor " << f;
    EXPECT_LE(max_abs_diff(got.r, want.r), 1) << "R, factor " << f;
    EXPECT_LE(max_abs_diff(got.g, want.g), 1) << "G, factor " << f;
    EXPECT_LE(max_abs_diff(got.b, want.b), 1) << "B, factor " << f;
  }
}

INSTANTIATE_TEST_SUITE_P(Factors, PreprocessVsReference, ::testing::Values(1, 2, 4));

TEST(Preprocess, GreyInputGivesGreyOutput) {
  // Y=126, U=V=128 is mid grey: R=G=B=1.164*(126-16)=128.04.
  const int w = 16, h = 8;
  std::vector<std::uint8_t> yuyv(static_cast<std::size_t>(w * h * 2));
  for (std::size_t i = 0; i < yuyv.size(); i += 4) {
    yuyv[i] = 126;
    yuyv[i + 1] = 128;
    yuyv[i + 2] = 126;
    yuyv[i + 3] = 128;
  }
  Planes out(w / 2, h / 2);
  yuyv_to_planes(YuyvView{yuyv.data(), w, h, w * 2}, 2, out.view());
  for (std::size_t i = 0; i < out.r.size(); ++i) {
    EXPECT_EQ(out.r[i], 128);
    EXPECT_EQ(out.g[i], 128);
    EXPECT_EQ(out.b[i], 128);
    EXPECT_EQ(out.y[i], 126);
  }
}

TEST(Preprocess, SaturatesInsteadOfWrapping) {
  // Extreme chroma drives R, G and B past both ends; the output must clamp, not wrap.
  EXPECT_EQ(yuv_q4_to_rgb(235 << 4, 255 << 4, 255 << 4).r, 255);
  EXPECT_EQ(yuv_q4_to_rgb(235 << 4, 255 << 4, 255 << 4).b, 255);
  EXPECT_EQ(yuv_q4_to_rgb(16 << 4, 0, 0).r, 0);
  EXPECT_EQ(yuv_q4_to_rgb(16 << 4, 0, 0).b, 0);
  EXPECT_EQ(yuv_q4_to_rgb(235 << 4, 0, 0).g, 255);
}

TEST(Preprocess, BlockAverageUsesTheWholeBlock) {
  // A 4x4 block whose luma is 16 except one pixel at 255: the average is 16 + 239/16.
  const int w = 8, h = 4;
  std::vector<std::uint8_t> yuyv(static_cast<std::size_t>(w * h * 2), 128);
  for (std::size_t i = 0; i < yuyv.size(); i += 2) yuyv[i] = 16;
  yuyv[static_cast<std::size_t>(3 * w * 2 + 3 * 2)] = 255;  // pixel (3, 3)
  Planes out(2, 1);
  yuyv_to_planes(YuyvView{yuyv.data(), w, h, w * 2}, 4, out.view());
  EXPECT_EQ(out.y[0], 31);  // 16 + 14.94 rounds to 31
  EXPECT_EQ(out.y[1], 16);
}

TEST(Preprocess, HonoursRowStride) {
  const int w = 8, h = 4, stride = w * 2 + 16;  // padded rows, as some drivers deliver
  std::vector<std::uint8_t> padded(static_cast<std::size_t>(stride * h), 0);
  const auto tight = random_yuyv(w, h, 9);
  for (int y = 0; y < h; ++y) {
    std::copy_n(&tight[static_cast<std::size_t>(y * w * 2)], w * 2,
                &padded[static_cast<std::size_t>(y * stride)]);
  }
  Planes a(w / 2, h / 2), b(w / 2, h / 2);
  yuyv_to_planes(YuyvView{tight.data(), w, h, w * 2}, 2, a.view());
  yuyv_to_planes(YuyvView{padded.data(), w, h, stride}, 2, b.view());
  EXPECT_EQ(a.r, b.r);
  EXPECT_EQ(a.y, b.y);
}

TEST(Preprocess, MakesNoAllocation) {
  const int w = 640, h = 480;
  const auto yuyv = random_yuyv(w, h, 3);
  Planes out(w / 2, h / 2);
  const ColourPlanes view = out.view();
  ge::test::expect_no_allocations(
      [&] {
        for (int i = 0; i < 20; ++i) yuyv_to_planes(YuyvView{yuyv.data(), w, h, w * 2}, 2, view);
      },
      "yuyv_to_planes");
}

}  // namespace
}  // namespace ge::vision
