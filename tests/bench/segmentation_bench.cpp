// The floor segmentation of one frame against the OpenCV way of the same work, in the same
// run (issue 4): cvtColor to HSV, calcHist of the seed region, calcBackProject, threshold,
// morphologyEx open and close, floodFill from a seed. Both on one thread, at 320x240 and
// 640x480, on the same synthetic scene (textured floor, wall, box, tape strip); groundeye's
// with the seed lane's horizon band, as the stage runs with a calibrated camera, and one or
// 16 ground points.
// BM_OpenClose_* time the clean-up step alone on the same mask: morph_open_close (bit-packed)
// against morphologyEx open then close with the same 3x3 rectangle.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdint>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <vector>

#include "host/vision/floor_segmenter.hpp"
#include "host/vision/morphology.hpp"

namespace {

struct Scene {
  int w, h;
  std::vector<std::uint8_t> y, u, v;
  cv::Mat bgr;
};

Scene make_scene(int w, int h) {
  Scene s{w, h, {}, {}, {}, cv::Mat(h, w, CV_8UC3)};
  const std::size_t n = static_cast<std::size_t>(w) * h;
  s.y.resize(n);
  s.u.resize(n);
  s.v.resize(n);
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> noise(-8, 8);
  for (int yy = 0; yy < h; ++yy) {
    for (int x = 0; x < w; ++x) {
      int Y = 130 + noise(rng), U = 112, V = 146;
      if (yy < h * 2 / 5) {
        Y = 215;
        U = V = 128;
      } else if (x > w / 2 && x < w * 3 / 4 && yy > h / 2 && yy < h * 3 / 4) {
        Y = 80 + noise(rng);
        U = 170;
        V = 110;
      } else if (yy > h * 3 / 5 && yy < h * 3 / 5 + h / 40) {
        Y = 22;
        U = V = 128;
      }
      const std::size_t i = static_cast<std::size_t>(yy) * w + x;
      s.y[i] = static_cast<std::uint8_t>(std::clamp(Y, 0, 255));
      s.u[i] = static_cast<std::uint8_t>(U);
      s.v[i] = static_cast<std::uint8_t>(V);
      const double c = 1.164 * (s.y[i] - 16), d = U - 128, e = V - 128;
      s.bgr.at<cv::Vec3b>(yy, x) =
          cv::Vec3b(cv::saturate_cast<std::uint8_t>(c + 2.018 * d),
                    cv::saturate_cast<std::uint8_t>(c - 0.391 * d - 0.813 * e),
                    cv::saturate_cast<std::uint8_t>(c + 1.596 * e));
    }
  }
  return s;
}

void BM_Segment_Groundeye(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const Scene s = make_scene(w, h);
  ge::vision::FloorSegmenter seg(w, h);
  std::vector<std::uint8_t> mask(s.y.size()), conf(s.y.size());
  const ge::vision::ConstPlaneView y(s.y.data(), w, h, w), u(s.u.data(), w, h, w),
      v(s.v.data(), w, h, w);
  const ge::vision::PlaneView m{mask.data(), w, h, w}, c{conf.data(), w, h, w};
  // range(2) ground points: the first on the tape, the rest on the floor beside the box
  // (columns at 1/10, 3/10 and 9/10 of the width, five rows from the horizon down), as the
  // motion lane hands 16 a frame in the simulator; with three or more agreeing points the
  // model makes its second mode (floor_model.hpp).
  std::vector<ge::vision::ImagePoint> pts{{w / 8, h * 3 / 5 + 2}};
  for (int k = 0; static_cast<int>(pts.size()) < state.range(2); ++k) {
    const int col[] = {w / 10, w * 3 / 10, w * 9 / 10};
    pts.push_back({col[k % 3], h * 2 / 5 + 4 + (h * 3 / 5 - 8) * (k / 3) / 5});
  }
  // The seed lane's horizon band as the demo camera has it (300 mm up, 20 degrees down, 60
  // degrees across: row 19 of 240), so the negative model and the band clear run as in use.
  const std::int32_t horizon_q4 = 16 * h * 19 / 240;
  const ge::vision::ObstacleBand horizon[] = {
      {ge::vision::BaseLine{{0, horizon_q4}, {16 * (w - 1), horizon_q4}}, 0, 16 * (w - 1)}};
  ge::vision::SeedInputs in;
  in.ground_points = pts;
  in.bands = horizon;
  in.horizon = horizon[0].line;  // as the stage has it from the calibration (the decal fill's
                                 // foot test and the thin bands' scan run)
  for (auto _ : state) {
    seg.segment(y, u, v, in, m, c);
    benchmark::DoNotOptimize(mask.data());
  }
}

void BM_Segment_OpenCV(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const Scene s = make_scene(w, h);
  cv::Mat hsv, back, mask, hist;
  // The same seed region as groundeye's default safe region (bottom 20%, middle 60%).
  cv::Mat seed = cv::Mat::zeros(h, w, CV_8U);
  seed(cv::Rect(w / 5, h * 4 / 5, w * 3 / 5, h / 5)).setTo(255);
  const int channels[] = {0, 2};
  const int bins[] = {30, 32};
  const float hrange[] = {0, 180}, vrange[] = {0, 256};
  const float* ranges[] = {hrange, vrange};
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, {3, 3});
  for (auto _ : state) {
    cv::cvtColor(s.bgr, hsv, cv::COLOR_BGR2HSV);
    cv::calcHist(&hsv, 1, channels, seed, hist, 2, bins, ranges);
    cv::normalize(hist, hist, 0, 255, cv::NORM_MINMAX);
    cv::calcBackProject(&hsv, 1, channels, hist, back, ranges);
    cv::threshold(back, mask, 24, 255, cv::THRESH_BINARY);
    cv::morphologyEx(mask, mask, cv::MORPH_OPEN, kernel);
    cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, kernel);
    cv::floodFill(mask, cv::Point(w / 2, h - 1), 128);
    benchmark::DoNotOptimize(mask.data);
  }
}

// The OpenCV pipeline's thresholded back-projection of the scene: the mask both clean-up
// benchmarks start from (a realistic one: blobs with ragged edges and specks).
cv::Mat scene_mask(const Scene& s) {
  cv::Mat hsv, back, mask, hist;
  cv::Mat seed = cv::Mat::zeros(s.h, s.w, CV_8U);
  seed(cv::Rect(s.w / 5, s.h * 4 / 5, s.w * 3 / 5, s.h / 5)).setTo(255);
  const int channels[] = {0, 2};
  const int bins[] = {30, 32};
  const float hrange[] = {0, 180}, vrange[] = {0, 256};
  const float* ranges[] = {hrange, vrange};
  cv::cvtColor(s.bgr, hsv, cv::COLOR_BGR2HSV);
  cv::calcHist(&hsv, 1, channels, seed, hist, 2, bins, ranges);
  cv::normalize(hist, hist, 0, 255, cv::NORM_MINMAX);
  cv::calcBackProject(&hsv, 1, channels, hist, back, ranges);
  cv::threshold(back, mask, 24, 255, cv::THRESH_BINARY);
  return mask;
}

void BM_OpenClose_Groundeye(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const cv::Mat src = scene_mask(make_scene(w, h));
  std::vector<std::uint8_t> mask(static_cast<std::size_t>(w) * h), scratch(mask.size());
  const ge::vision::PlaneView m{mask.data(), w, h, w}, sc{scratch.data(), w, h, w};
  // Same work: the result must be OpenCV's (whose default border for morphology is the same
  // "outside is set for erosion, not set for dilation").
  {
    cv::Mat ref;
    const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, {3, 3});
    cv::morphologyEx(src, ref, cv::MORPH_OPEN, kernel);
    cv::morphologyEx(ref, ref, cv::MORPH_CLOSE, kernel);
    std::copy_n(src.data, mask.size(), mask.data());
    ge::vision::morph_open_close(m, sc, 1);
    if (!std::equal(mask.begin(), mask.end(), ref.data)) {
      state.SkipWithError("morph_open_close differs from OpenCV's open + close");
      return;
    }
  }
  for (auto _ : state) {
    std::copy_n(src.data, mask.size(), mask.data());
    ge::vision::morph_open_close(m, sc, 1);
    benchmark::DoNotOptimize(mask.data());
  }
}

void BM_OpenClose_OpenCV(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const cv::Mat src = scene_mask(make_scene(w, h));
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, {3, 3});
  cv::Mat mask;
  for (auto _ : state) {
    cv::morphologyEx(src, mask, cv::MORPH_OPEN, kernel);
    cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, kernel);
    benchmark::DoNotOptimize(mask.data);
  }
}

}  // namespace

BENCHMARK(BM_Segment_Groundeye)
    ->Args({320, 240, 1})
    ->Args({320, 240, 16})
    ->Args({640, 480, 1})
    ->Args({640, 480, 16})
    ->Unit(benchmark::kMicrosecond);
// range(2), the ground points, only pairs it with groundeye's runs: the OpenCV pipeline's
// work does not depend on them (its floodFill is the connected floor's, from one seed).
BENCHMARK(BM_Segment_OpenCV)
    ->Args({320, 240, 1})
    ->Args({320, 240, 16})
    ->Args({640, 480, 1})
    ->Args({640, 480, 16})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_OpenClose_Groundeye)->Args({320, 240})->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_OpenClose_OpenCV)->Args({320, 240})->Unit(benchmark::kMicrosecond);

int main(int argc, char** argv) {
  cv::setNumThreads(1);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
