// Projection + grid update of one 320 x 240 floor mask into the default 80 x 80, 50 mm grid
// (issue 5: >= 5x the OpenCV way, < 100 us per frame on one core), against the OpenCV way of
// the same work in the same run: warpPerspective of the mask to a bird's-eye image at 1 px
// per 10 mm (the inverse ground homography, Gittoes & Green III.E), per-cell obstacle
// fractions by resize INTER_AREA to 50 mm cells, the 25% threshold, then a float log-odds
// update of the world grid through the robot's pose (warpAffine of the cell fractions with
// bilinear interpolation, Maier et al. VI.C). Both start from the same mask and pose.

#include <benchmark/benchmark.h>

#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "host/mapping/camera_cells.hpp"
#include "host/mapping/floor_backprojection.hpp"
#include "host/mapping/occupancy_grid.hpp"

namespace {

constexpr double kPi = 3.14159265358979;

ge::vision::CameraGeometry camera() {
  ge::vision::CameraGeometry g;
  g.fx = g.fy = 160.0 / std::tan(30.0 * kPi / 180.0);
  g.cx = 159.5;
  g.cy = 119.5;
  g.height_mm = 300;
  g.pitch_rad = 20.0 * kPi / 180.0;
  return g;
}

// Floor everywhere except a box footprint and what stands above the horizon.
cv::Mat make_mask(const ge::vision::CameraGeometry& g) {
  cv::Mat m(240, 320, CV_8UC1, cv::Scalar(0));
  for (int y = 0; y < 240; ++y) {
    for (int x = 0; x < 320; ++x) {
      const auto p = ge::mapping::pixel_to_floor(g, x, y);
      if (!p) continue;
      const bool box = p->x_mm > 1200 && p->x_mm < 1600 && p->y_mm > -300 && p->y_mm < 200;
      const bool far = p->x_mm > 2600;  // a wall
      m.at<std::uint8_t>(y, x) = (box || far) ? 0 : 255;
    }
  }
  return m;
}

void BM_Grid_Groundeye(benchmark::State& state) {
  const ge::vision::CameraGeometry g = camera();
  const cv::Mat mask = make_mask(g);
  const ge::mapping::GridConfig cfg;
  const ge::mapping::CameraCellProjector projector(g, 320, 240, cfg);
  ge::mapping::CameraObservation obs = projector.make_observation();
  ge::mapping::OccupancyGrid grid(cfg);
  const ge::vision::ConstPlaneView view(mask.data, 320, 240, static_cast<int>(mask.step));
  ge::mapping::Pose2D pose{0, 0, 0};
  for (auto _ : state) {
    pose.x_mm += 1.0;
    pose.yaw_rad += 0.001;
    grid.recentre(pose);
    benchmark::DoNotOptimize(projector.observe(view, obs));
    grid.integrate_camera(obs, pose);
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_Grid_Groundeye)->Unit(benchmark::kMicrosecond);

void BM_Grid_OpenCV(benchmark::State& state) {
  cv::setNumThreads(1);  // one core, as the pipeline's grid stage runs
  const ge::vision::CameraGeometry g = camera();
  const cv::Mat mask = make_mask(g);
  // Bird's-eye image: 10 mm per pixel, x 0..3000 mm (rows, far at the top), y -1800..1800.
  constexpr double kMmPerPx = 10.0;
  const int bw = 360, bh = 300;
  auto bird_to_floor = [&](double u, double v) {
    return cv::Point2d((bh - 0.5 - v) * kMmPerPx, (bw / 2.0 - 0.5 - u) * kMmPerPx);
  };
  std::vector<cv::Point2f> src, dst;
  for (const auto& [u, v] : {std::pair{60.0, 60.0}, {300.0, 60.0}, {60.0, 290.0}, {300.0, 290.0}}) {
    const cv::Point2d f = bird_to_floor(u, v);
    const auto p = ge::vision::project_floor_point(g, f.x, f.y);
    src.emplace_back(static_cast<float>(p->x), static_cast<float>(p->y));
    dst.emplace_back(static_cast<float>(u), static_cast<float>(v));
  }
  const cv::Mat h = cv::getPerspectiveTransform(src, dst);  // image -> bird's eye
  cv::Mat valid_src(240, 320, CV_8UC1, cv::Scalar(255));
  cv::Mat bird, seen, fraction, seen_fraction, occupied;
  const int cell_px = 5;  // 50 mm
  cv::Mat world_logodds(80, 80, CV_32FC1, cv::Scalar(0));
  cv::Mat world_obs, world_seen;
  const float hit = std::log(0.7f / 0.3f), miss = std::log(0.4f / 0.6f), lmax = std::log(99.0f);
  double x_mm = 0, yaw = 0;
  for (auto _ : state) {
    x_mm += 1.0;
    yaw += 0.001;
    cv::warpPerspective(mask, bird, h, cv::Size(bw, bh), cv::INTER_NEAREST, cv::BORDER_CONSTANT,
                        cv::Scalar(0));
    cv::warpPerspective(valid_src, seen, h, cv::Size(bw, bh), cv::INTER_NEAREST,
                        cv::BORDER_CONSTANT, cv::Scalar(0));
    // Area counts per cell: the mean of 255 (floor) / 0 over each 5 x 5 block.
    cv::resize(bird, fraction, cv::Size(bw / cell_px, bh / cell_px), 0, 0, cv::INTER_AREA);
    cv::resize(seen, seen_fraction, cv::Size(bw / cell_px, bh / cell_px), 0, 0, cv::INTER_AREA);
    fraction.convertTo(fraction, CV_32F, 1.0 / 255.0);
    seen_fraction.convertTo(seen_fraction, CV_32F, 1.0 / 255.0);
    // obstacle share of the seen area > 25%
    cv::Mat obstacle = seen_fraction - fraction;
    cv::Mat share;
    cv::divide(obstacle, seen_fraction + 1e-6f, share);
    // Cells into the world grid through the pose: the inverse map takes world cell (col,
    // row) to bird's-eye cell coordinates (robot frame at 50 mm per cell, far at the top).
    const double c = std::cos(yaw), s = std::sin(yaw);
    const double cell = 50.0, ox = std::floor(x_mm / cell) - 40, oy = -40;
    const double px0 = (ox + 0.5) * cell - x_mm, py0 = (oy + 0.5) * cell;
    const double rx0 = c * px0 + s * py0, ry0 = -s * px0 + c * py0;
    const cv::Mat m = (cv::Mat_<double>(2, 3) << s, -c, bw / 10.0 - 0.5 - ry0 / cell, -c, -s,
                       bh / 5.0 - 0.5 - rx0 / cell);
    cv::warpAffine(share, world_obs, m, cv::Size(80, 80), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                   cv::BORDER_CONSTANT, cv::Scalar(-1));
    cv::warpAffine(seen_fraction, world_seen, m, cv::Size(80, 80),
                   cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_CONSTANT, cv::Scalar(0));
    cv::Mat occ = (world_obs > 0.25f) & (world_seen > 0.5f);
    cv::Mat fre = (world_obs <= 0.25f) & (world_seen > 0.5f);
    cv::add(world_logodds, cv::Scalar(hit), world_logodds, occ);
    cv::add(world_logodds, cv::Scalar(miss), world_logodds, fre);
    cv::min(world_logodds, lmax, world_logodds);
    cv::max(world_logodds, -lmax, world_logodds);
    benchmark::DoNotOptimize(world_logodds.data);
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_Grid_OpenCV)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
