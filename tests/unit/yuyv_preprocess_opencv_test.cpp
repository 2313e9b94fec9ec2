// The preprocess kernel against OpenCV's way of the same work (cvtColor YUYV->RGB at
// capture resolution, then resize INTER_AREA). OpenCV converts before averaging and we
// average before converting; on in-gamut camera-like frames the two agree within 2 LSB
// (the difference is rounding, and OpenCV's own fixed-point resize).

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <vector>

#include "host/vision/yuyv_preprocess.hpp"

namespace ge::vision {
namespace {

std::vector<std::uint8_t> camera_like_yuyv(int w, int h, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> noise(-4, 4);
  std::vector<std::uint8_t> v(static_cast<std::size_t>(w) * h * 2);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; x += 2) {
      std::uint8_t* p = &v[static_cast<std::size_t>(y) * w * 2 + x * 2];
      const int base = 60 + (y * 120) / h;
      p[0] = static_cast<std::uint8_t>(std::clamp(base + noise(rng), 16, 235));
      p[1] = static_cast<std::uint8_t>(118 + (x * 16) / w);
      p[2] = static_cast<std::uint8_t>(std::clamp(base + noise(rng), 16, 235));
      p[3] = static_cast<std::uint8_t>(136 - (y * 12) / h);
    }
  }
  return v;
}

class PreprocessVsOpenCV : public ::testing::TestWithParam<int> {};

TEST_P(PreprocessVsOpenCV, AgreesWithinTwoLsbOnCameraLikeFrames) {
  const int f = GetParam();
  const int w = 640, h = 480, ow = w / f, oh = h / f;
  auto yuyv = camera_like_yuyv(w, h, 7);
  std::vector<std::uint8_t> buf(static_cast<std::size_t>(ow) * oh * 4);
  auto plane = [&](int i) {
    return PlaneView{buf.data() + static_cast<std::size_t>(i) * ow * oh, ow, oh, ow};
  };
  yuyv_to_planes({yuyv.data(), w, h, w * 2}, f, {plane(0), plane(1), plane(2), plane(3), {}, {}});

  cv::Mat rgb, small;
  cv::cvtColor(cv::Mat(h, w, CV_8UC2, yuyv.data()), rgb, cv::COLOR_YUV2RGB_YUYV);
  cv::resize(rgb, small, cv::Size(ow, oh), 0, 0, cv::INTER_AREA);
  int worst = 0;
  for (int y = 0; y < oh; ++y) {
    for (int x = 0; x < ow; ++x) {
      const cv::Vec3b c = small.at<cv::Vec3b>(y, x);
      for (int k = 0; k < 3; ++k) {
        worst = std::max(worst, std::abs(c[k] - plane(k + 1).row(y)[x]));
      }
    }
  }
  EXPECT_LE(worst, 2) << "factor " << f;
}

INSTANTIATE_TEST_SUITE_P(Factors, PreprocessVsOpenCV, ::testing::Values(1, 2, 4));

}  // namespace
}  // namespace ge::vision
