#include "host/pipeline/seed_lane.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>

namespace ge::pipeline {

namespace {

// Image columns far outside the image carry no information and must fit Q4 in 32 bits.
std::int32_t column_q4(double x) noexcept {
  return static_cast<std::int32_t>(std::lround(std::clamp(x, -4096.0, 8192.0) * 16.0));
}

}  // namespace

std::optional<vision::ObstacleBand> horizon_band(const vision::CameraGeometry& g) noexcept {
  // The floor 100 m ahead lies 0.8 px below the horizon at fy = 260 px and a 300 mm camera
  // height (demo.yaml at 320 x 240), within the bands' 2 px margin (band_margin_px): the
  // band takes no floor that a flat floor can show, except beyond 100 m.
  constexpr double kFarMm = 100000.0;
  constexpr double kSideMm = kFarMm / 4;  // +-14 degrees: inside any camera's view
  const double c = std::cos(g.yaw_rad), s = std::sin(g.yaw_rad);
  // Two floor points kFarMm ahead of the camera, kSideMm to either side.
  const auto a =
      project_floor_point(g, g.x_mm + kFarMm * c - kSideMm * s, g.y_mm + kFarMm * s + kSideMm * c);
  const auto b =
      project_floor_point(g, g.x_mm + kFarMm * c + kSideMm * s, g.y_mm + kFarMm * s - kSideMm * c);
  if (!a || !b || std::abs(a->x - b->x) < 1.0) return std::nullopt;
  const vision::ImagePointF& left = a->x <= b->x ? *a : *b;
  const vision::ImagePointF& right = a->x <= b->x ? *b : *a;
  vision::ObstacleBand band;
  band.line = vision::BaseLine{vision::ImagePointQ4{column_q4(left.x), column_q4(left.y)},
                               vision::ImagePointQ4{column_q4(right.x), column_q4(right.y)}};
  band.x0_q4 = column_q4(-4096.0);
  band.x1_q4 = column_q4(8192.0);
  return band;
}

SeedLane::SeedLane(SeedLaneConfig config) : config_(std::move(config)) {
  std::vector<std::size_t> order(config_.rangers.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return std::abs(config_.rangers[a].yaw_rad) < std::abs(config_.rangers[b].yaw_rad);
  });
  if (order.size() > 2) order.resize(2);
  forward_ = order;
}

SeedState SeedLane::compute(
    std::span<const hal::RangeReading> ranges, const hal::ImuSample* imu,
    std::span<const vision::ImagePoint> ground_points, core::Nanos stamp_ns,
    std::span<const mapping::FeaturePoint> obstacle_features) const noexcept {
  SeedState s;
  s.stamp_ns = stamp_ns;
  for (std::size_t i = 0; i < ranges.size() && i < config_.rangers.size(); ++i) {
    const hal::RangeReading& r = ranges[i];
    if ((r.status == hal::RangeStatus::kValid && r.range_mm < config_.safe_distance_mm) ||
        r.status == hal::RangeStatus::kTooClose) {
      s.obstacle_close = true;
    }
  }
  if (config_.camera) {
    vision::CameraGeometry g = *config_.camera;
    if (imu != nullptr && imu->attitude_valid) {
      g.pitch_rad += static_cast<double>(imu->pitch_mrad) / 1000.0;
      g.roll_rad += static_cast<double>(imu->roll_mrad) / 1000.0;
    }
    // The horizon (horizon_band()). On `groundeye sim --trials 20 --no-navigation
    // --no-distance`, seeds 3 / 11: obstacle miss 0.104 / 0.055 -> 0.095 / 0.039, mean
    // Tanimoto 0.865 / 0.922 -> 0.868 / 0.927, false obstacle unchanged (0.076 / 0.058).
    if (const auto band = horizon_band(g)) {
      s.bands[s.band_count++] = *band;
      s.has_horizon = true;
      s.horizon = band->line;
    }
    // The obstacle features: the floor under each, as a level line over its columns, and
    // the feature's own pixel. At most SeedState::kMaxObstaclePoints are used.
    const std::int32_t w = config_.feature_band_half_width_px;
    struct Foot {
      vision::ImagePointF px;
      double x_mm, y_mm;
    };
    std::array<Foot, SeedState::kMaxObstaclePoints> feet;
    std::size_t n_feet = 0;
    const std::size_t n = std::min(obstacle_features.size(), SeedState::kMaxObstaclePoints);
    for (std::size_t k = 0; k < n; ++k) {
      const mapping::FeaturePoint& f = obstacle_features[k];
      if (const auto at = vision::project_point(g, f.x_mm, f.y_mm, f.z_mm);
          at && at->x >= 0 && at->y >= 0 && at->x < 1e6 && at->y < 1e6) {
        s.obstacle_points[s.obstacle_point_count++] =
            vision::ImagePoint{static_cast<std::int32_t>(std::lround(at->x)),
                               static_cast<std::int32_t>(std::lround(at->y))};
      }
      const auto foot = project_floor_point(g, f.x_mm, f.y_mm);
      // A foot far out of the view (a feature beside the camera) clears nothing in it, and
      // its Q4 coordinates would not fit.
      if (!foot || !(std::abs(foot->x) < 1e6 && std::abs(foot->y) < 1e6)) continue;
      const vision::ImagePointF a{foot->x - w, foot->y}, b{foot->x + w, foot->y};
      s.feature_bands[s.feature_band_count++] =
          vision::ObstacleBand{vision::BaseLine{vision::to_q4(a), vision::to_q4(b)},
                               static_cast<std::int32_t>(std::lround(a.x * 16)),
                               static_cast<std::int32_t>(std::lround(b.x * 16))};
      feet[n_feet++] = Foot{*foot, static_cast<double>(f.x_mm), static_cast<double>(f.y_mm)};
    }
    // HMMR eq. 1-2 with the features' feet as the obstacle base points: two feet next to
    // each other in the image (by column) and at most feature_join_mm apart on the floor
    // are taken as one obstacle's base, and the line through them as a band over the
    // columns between them. A gap that narrow is one the robot cannot drive through
    // anyway, so joining two obstacles across it costs the planner nothing; features on a
    // floor-coloured face then clear the face between them, not only their own columns.
    if (config_.feature_join_mm > 0 && n_feet > 1) {
      std::array<std::uint8_t, SeedState::kMaxObstaclePoints> order;
      for (std::size_t k = 0; k < n_feet; ++k) order[k] = static_cast<std::uint8_t>(k);
      std::sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(n_feet),
                [&feet](std::uint8_t a, std::uint8_t b) { return feet[a].px.x < feet[b].px.x; });
      const double join2 = config_.feature_join_mm * config_.feature_join_mm;
      for (std::size_t k = 0; k + 1 < n_feet; ++k) {
        const Foot& a = feet[order[k]];
        const Foot& b = feet[order[k + 1]];
        const double dx = a.x_mm - b.x_mm, dy = a.y_mm - b.y_mm;
        if (dx * dx + dy * dy > join2 || b.px.x - a.px.x < 1.0) continue;
        if (s.feature_band_count == SeedState::kMaxFeatureBands) break;
        s.feature_bands[s.feature_band_count++] =
            vision::ObstacleBand{vision::BaseLine{vision::to_q4(a.px), vision::to_q4(b.px)},
                                 static_cast<std::int32_t>(std::lround(a.px.x * 16)),
                                 static_cast<std::int32_t>(std::lround(b.px.x * 16))};
      }
    }
  }
  if (config_.camera && forward_.size() == 2 && ranges.size() >= config_.rangers.size()) {
    vision::CameraGeometry g = *config_.camera;
    if (imu != nullptr && imu->attitude_valid) {
      g.pitch_rad += static_cast<double>(imu->pitch_mrad) / 1000.0;
      g.roll_rad += static_cast<double>(imu->roll_mrad) / 1000.0;
    }
    std::optional<vision::ImagePointF> pts[2];
    bool usable = true;
    for (int k = 0; k < 2; ++k) {
      const RangerPlacement& p = config_.rangers[forward_[static_cast<std::size_t>(k)]];
      const hal::RangeReading& r = ranges[forward_[static_cast<std::size_t>(k)]];
      double range_mm = 0;
      if (r.status == hal::RangeStatus::kValid)
        range_mm = r.range_mm;
      else if (r.status == hal::RangeStatus::kNoEcho)
        range_mm = p.max_mm;
      else
        usable = false;  // faulty or not yet measured: no base line this time
      pts[k] = project_floor_point(g, p.x_mm + range_mm * std::cos(p.yaw_rad),
                                   p.y_mm + range_mm * std::sin(p.yaw_rad));
      if (!pts[k]) usable = false;
    }
    if (usable && std::abs(pts[0]->x - pts[1]->x) >= 1.0) {
      s.has_base_line = true;
      s.base_line = vision::BaseLine{vision::to_q4(*pts[0]), vision::to_q4(*pts[1])};
      // The echo bands, when both cones echo: per cone, the image columns of its edges at
      // its echo range, above the base line through both echoes.
      const bool both_echo = ranges[forward_[0]].status == hal::RangeStatus::kValid &&
                             ranges[forward_[1]].status == hal::RangeStatus::kValid;
      for (int k = 0; k < 2 && both_echo; ++k) {
        const std::size_t idx = forward_[static_cast<std::size_t>(k)];
        const RangerPlacement& p = config_.rangers[idx];
        const hal::RangeReading& r = ranges[idx];
        double x_min = 1e9, x_max = -1e9;
        for (const double side : {-0.5, 0.5}) {
          const double a = p.yaw_rad + side * p.beam_width_rad;
          const auto q = project_floor_point(g, p.x_mm + r.range_mm * std::cos(a),
                                             p.y_mm + r.range_mm * std::sin(a));
          if (!q) continue;
          x_min = std::min(x_min, q->x);
          x_max = std::max(x_max, q->x);
        }
        if (x_max > x_min)
          s.echo_bands[s.echo_band_count++] =
              vision::ObstacleBand{s.base_line, static_cast<std::int32_t>(std::lround(x_min * 16)),
                                   static_cast<std::int32_t>(std::lround(x_max * 16))};
      }
    }
  }
  const std::size_t n = std::min(ground_points.size(), SeedState::kMaxGroundPoints);
  std::copy_n(ground_points.begin(), n, s.ground_points.begin());
  s.ground_point_count = static_cast<std::uint32_t>(n);
  return s;
}

}  // namespace ge::pipeline
