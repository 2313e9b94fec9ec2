#include "host/nav/polar_histogram.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace ge::nav {

namespace {}  // namespace

PolarHistogram::PolarHistogram(const ReactiveConfig& config) : config_(config) {
  if (config.sectors < 8 || config.sectors > 720) {
    throw std::invalid_argument("nav reactive: sectors must be in 8..720 (got " +
                                std::to_string(config.sectors) + ")");
  }
  if (!(config.window_mm > 0) || !(config.robot_radius_mm >= 0) ||
      !(config.density_half_speed > 0)) {
    throw std::invalid_argument(
        "nav reactive: window_mm and density_half_speed must be > 0 and robot_radius_mm >= 0");
  }
  sector_rad_ = 2 * kPi / static_cast<double>(config.sectors);
  density_.assign(config.sectors, 0);
  clearance_.assign(config.sectors, config.window_mm);
}

std::size_t PolarHistogram::sector_of(double bearing_rad) const noexcept {
  const double u = (wrap_angle(bearing_rad) + kPi) / sector_rad_;
  const auto s = static_cast<std::int64_t>(std::floor(u));
  const auto n = static_cast<std::int64_t>(config_.sectors);
  return static_cast<std::size_t>(((s % n) + n) % n);
}

double PolarHistogram::sector_centre_rad(std::size_t s) const noexcept {
  return -kPi + (static_cast<double>(s) + 0.5) * sector_rad_;
}

void PolarHistogram::add_point(double ax, double ay, std::uint32_t percent, double extra_mm,
                               double corridor_extra_mm) noexcept {
  const double d = std::hypot(ax, ay);
  if (d > config_.window_mm) return;
  // Corridor ahead: the robot sweeps |y| <= half_width + margin while driving forward.
  if (ax > 0 &&
      std::fabs(ay) <= config_.half_width_mm + config_.corridor_margin_mm + corridor_extra_mm) {
    free_ahead_mm_ =
        std::min(free_ahead_mm_, std::max(0.0, ax - config_.half_length_mm - extra_mm));
  }
  const double r = config_.robot_radius_mm + extra_mm;
  const double bearing = std::atan2(ay, ax);
  const double gamma = d <= r ? kPi / 2 : std::asin(r / d);  // VFH+ enlargement
  const auto k = static_cast<std::int64_t>(std::ceil(gamma / sector_rad_));
  const auto mag = static_cast<std::uint32_t>(static_cast<double>(percent * percent) *
                                              (config_.window_mm - d) / config_.window_mm);
  const double clear = d - r;
  const auto n = static_cast<std::int64_t>(config_.sectors);
  const auto centre = static_cast<std::int64_t>(sector_of(bearing));
  const double offset = sector_centre_rad(static_cast<std::size_t>(centre)) - bearing;
  for (std::int64_t i = centre - k; i <= centre + k; ++i) {
    // Only sectors whose centre lies within the enlarged cone (plus half a sector).
    if (std::fabs(static_cast<double>(i - centre) * sector_rad_ + offset) >
        gamma + sector_rad_ / 2) {
      continue;
    }
    const auto s = static_cast<std::size_t>(((i % n) + n) % n);
    density_[s] += mag;
    clearance_[s] = std::min(clearance_[s], clear);
  }
}

void PolarHistogram::build(const LocalMap* map, const Pose& pose,
                           std::span<const hal::RangeReading> ranges,
                           std::span<const RangerPlacement> rangers, std::int64_t now_ns) noexcept {
  std::fill(density_.begin(), density_.end(), 0u);
  std::fill(clearance_.begin(), clearance_.end(), config_.window_mm);
  free_ahead_mm_ = config_.window_mm;
  const double c = std::cos(pose.yaw_rad), s = std::sin(pose.yaw_rad);
  if (map != nullptr && map->width > 0 && map->height > 0 && map->cell_mm > 0 &&
      map->cells.size() >= static_cast<std::size_t>(map->width) * map->height) {
    const double cell = map->cell_mm;
    const double fx = (pose.x_mm - map->origin_x_mm) / cell;
    const double fy = (pose.y_mm - map->origin_y_mm) / cell;
    const double wc = config_.window_mm / cell;
    const auto x0 = static_cast<std::int32_t>(std::max(0.0, std::floor(fx - wc)));
    const auto y0 = static_cast<std::int32_t>(std::max(0.0, std::floor(fy - wc)));
    const auto x1 = static_cast<std::int32_t>(
        std::min(static_cast<double>(map->width - 1), std::ceil(fx + wc)));
    const auto y1 = static_cast<std::int32_t>(
        std::min(static_cast<double>(map->height - 1), std::ceil(fy + wc)));
    for (std::int32_t y = y0; y <= y1; ++y) {
      const std::int8_t* row = map->cells.data() + static_cast<std::size_t>(y) * map->width;
      const double dy = map->origin_y_mm + (y + 0.5) * cell - pose.y_mm;
      for (std::int32_t x = x0; x <= x1; ++x) {
        if (row[x] < config_.occupied_percent) continue;
        const double dx = map->origin_x_mm + (x + 0.5) * cell - pose.x_mm;
        // Cells are squares: their nearest point may be half a diagonal closer than the centre.
        // The corridor is judged on cell centres, as the planner's inflation is (half the
        // width plus the margin from a centre): otherwise a cell the A* path may pass shuts
        // the corridor, and the robot stands still on a path it is allowed to drive.
        add_point(c * dx + s * dy, -s * dx + c * dy, static_cast<std::uint32_t>(row[x]),
                  0.71 * cell, 0.0);
      }
    }
  }
  map_free_ahead_mm_ = free_ahead_mm_;
  const std::size_t nr = std::min(ranges.size(), rangers.size());
  const auto max_age_ns = static_cast<std::int64_t>(config_.ranger_max_age_ms * 1e6);
  for (std::size_t i = 0; i < nr; ++i) {
    const hal::RangeReading& rd = ranges[i];
    if (now_ns - rd.stamp_ns > max_age_ns) continue;
    double range = 0;
    if (rd.status == hal::RangeStatus::kValid) {
      range = static_cast<double>(rd.range_mm);
    } else if (rd.status != hal::RangeStatus::kTooClose) {
      continue;
    }
    const RangerPlacement& p = rangers[i];
    // The echo may come from anywhere in the cone: spread it by the cone's half width.
    const double spread = range * std::tan(p.beam_width_rad / 2);
    add_point(p.x_mm + range * std::cos(p.yaw_rad), p.y_mm + range * std::sin(p.yaw_rad), 100,
              spread, spread);
  }
}

ReactiveResult PolarHistogram::fuse(double goal_bearing_rad,
                                    double closed_ahead_rad) const noexcept {
  ReactiveResult r;
  r.free_ahead_mm = free_ahead_mm_;
  const std::size_t g = sector_of(goal_bearing_rad);
  auto blocked = [&](std::size_t s) {
    return clearance_[s] < config_.block_distance_mm ||
           std::fabs(sector_centre_rad(s)) < closed_ahead_rad;
  };
  std::size_t chosen = g;
  if (!blocked(g)) {
    r.goal_direction_free = true;
    r.heading_rad = wrap_angle(goal_bearing_rad);
  } else {
    // Avoidance: the free sector nearest to the goal bearing (ties: nearer straight ahead).
    double best = std::numeric_limits<double>::infinity();
    bool any = false;
    for (std::size_t s = 0; s < config_.sectors; ++s) {
      if (blocked(s)) continue;
      const double a = sector_centre_rad(s);
      const double cost = std::fabs(wrap_angle(a - goal_bearing_rad)) + 1e-3 * std::fabs(a);
      if (cost < best) {
        best = cost;
        chosen = s;
        any = true;
      }
    }
    if (!any) {
      r.all_blocked = true;
      r.heading_rad = wrap_angle(goal_bearing_rad);
      r.speed_factor = 0;
      return r;
    }
    r.heading_rad = sector_centre_rad(chosen);
  }
  r.speed_factor = 1.0 / (1.0 + static_cast<double>(density_[chosen]) / config_.density_half_speed);
  return r;
}

}  // namespace ge::nav
