// The preprocess stage's kernel against the OpenCV way of doing the same work, in the same
// run: YUYV at capture resolution to colour at working resolution.
//   groundeye: vision::yuyv_to_planes (box-average Y/U/V, then BT.601 in Q12) -> Y, R, G, B
//   OpenCV:    cv::cvtColor(COLOR_YUV2RGB_YUYV) at capture resolution, then
//              cv::resize(INTER_AREA); the luma plane by cv::extractChannel + cv::resize.
// OpenCV is limited to one thread (cv::setNumThreads(1) in main), as our kernel uses one.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdint>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <vector>

#include "host/vision/yuyv_preprocess.hpp"

namespace {

std::vector<std::uint8_t> scene_yuyv(int w, int h) {
  // Smooth gradients plus noise: like a camera frame, not like white noise.
  std::mt19937 rng(42);
  std::uniform_int_distribution<int> noise(-6, 6);
  std::vector<std::uint8_t> v(static_cast<std::size_t>(w) * h * 2);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; x += 2) {
      std::uint8_t* p = &v[static_cast<std::size_t>(y) * w * 2 + x * 2];
      const int base = 40 + (y * 160) / h;
      p[0] = static_cast<std::uint8_t>(std::clamp(base + noise(rng), 16, 235));
      p[1] = static_cast<std::uint8_t>(110 + (x * 30) / w);
      p[2] = static_cast<std::uint8_t>(std::clamp(base + noise(rng), 16, 235));
      p[3] = static_cast<std::uint8_t>(140 - (y * 20) / h);
    }
  }
  return v;
}

void BM_Preprocess_Groundeye(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const int f = static_cast<int>(state.range(2));
  const auto yuyv = scene_yuyv(w, h);
  const int ow = w / f, oh = h / f;
  std::vector<std::uint8_t> planes(static_cast<std::size_t>(ow) * oh * 6);
  auto plane = [&](int i) {
    return ge::vision::PlaneView{planes.data() + static_cast<std::size_t>(i) * ow * oh, ow, oh, ow};
  };
  // All six planes, as the stage writes them (OpenCV's side makes only R, G, B and Y).
  const ge::vision::ColourPlanes out{plane(0), plane(1), plane(2), plane(3), plane(4), plane(5)};
  for (auto _ : state) {
    ge::vision::yuyv_to_planes({yuyv.data(), w, h, w * 2}, f, out);
    benchmark::DoNotOptimize(planes.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_Preprocess_OpenCV(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const int f = static_cast<int>(state.range(2));
  auto yuyv = scene_yuyv(w, h);
  const cv::Mat src(h, w, CV_8UC2, yuyv.data());
  cv::Mat rgb, rgb_small, luma, luma_small;
  const cv::Size out_size(w / f, h / f);
  for (auto _ : state) {
    cv::cvtColor(src, rgb, cv::COLOR_YUV2RGB_YUYV);
    cv::resize(rgb, rgb_small, out_size, 0, 0, cv::INTER_AREA);
    cv::extractChannel(src, luma, 0);
    cv::resize(luma, luma_small, out_size, 0, 0, cv::INTER_AREA);
    benchmark::DoNotOptimize(rgb_small.data);
    benchmark::DoNotOptimize(luma_small.data);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations());
}

}  // namespace

// {capture width, capture height, decimation}: the default 640x480 -> 320x240, full
// resolution 320x240, and 1280x720 -> 320x180.
#define GE_PREPROCESS_ARGS \
  ->Args({640, 480, 2})->Args({320, 240, 1})->Args({1280, 720, 4})->Unit(benchmark::kMicrosecond)
BENCHMARK(BM_Preprocess_Groundeye) GE_PREPROCESS_ARGS;
BENCHMARK(BM_Preprocess_OpenCV) GE_PREPROCESS_ARGS;

int main(int argc, char** argv) {
  cv::setNumThreads(1);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
