#include "host/nav/footprint_sweep.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ge::nav {

FootprintSweep::FootprintSweep(const SweepConfig& c) : config_(c) {
  if (!(c.half_length_mm > 0) || !(c.half_width_mm > 0) || !(c.margin_mm >= 0) || !(c.step_s > 0) ||
      c.max_points == 0) {
    throw std::invalid_argument(
        "nav footprint sweep: half_length_mm, half_width_mm and step_s must be > 0, "
        "margin_mm >= 0 and max_points >= 1 (half_length_mm = " +
        std::to_string(c.half_length_mm) + ", half_width_mm = " + std::to_string(c.half_width_mm) +
        ")");
  }
  x_.assign(c.max_points, 0.0);
  y_.assign(c.max_points, 0.0);
}

bool FootprintSweep::touches(double x_mm, double y_mm, double grow_mm) const noexcept {
  return std::fabs(x_mm) <= config_.half_length_mm + grow_mm &&
         std::fabs(y_mm) <= config_.half_width_mm + grow_mm;
}

void FootprintSweep::gather(const LocalMap* map, const Pose& pose, double reach_mm) noexcept {
  n_ = 0;
  if (map == nullptr || map->width <= 0 || map->height <= 0 || !(map->cell_mm > 0)) return;
  grow_mm_ = map->cell_mm / 2 + config_.margin_mm;
  const double c = std::cos(pose.yaw_rad), s = std::sin(pose.yaw_rad);
  const auto clampi = [](double v, std::int32_t hi) {
    return static_cast<std::int32_t>(std::clamp(v, 0.0, static_cast<double>(hi)));
  };
  const std::int32_t x0 =
      clampi(std::floor((pose.x_mm - reach_mm - map->origin_x_mm) / map->cell_mm), map->width - 1);
  const std::int32_t x1 =
      clampi(std::floor((pose.x_mm + reach_mm - map->origin_x_mm) / map->cell_mm), map->width - 1);
  const std::int32_t y0 =
      clampi(std::floor((pose.y_mm - reach_mm - map->origin_y_mm) / map->cell_mm), map->height - 1);
  const std::int32_t y1 =
      clampi(std::floor((pose.y_mm + reach_mm - map->origin_y_mm) / map->cell_mm), map->height - 1);
  const double reach2 = reach_mm * reach_mm;
  for (std::int32_t cy = y0; cy <= y1; ++cy) {
    for (std::int32_t cx = x0; cx <= x1; ++cx) {
      const std::int8_t p =
          map->cells[static_cast<std::size_t>(cy) * static_cast<std::size_t>(map->width) +
                     static_cast<std::size_t>(cx)];
      if (p < config_.occupied_percent) {
        // An unseen cell beside an occupied one: the hidden body behind an obstacle's face.
        if (p != -1) continue;
        const auto at = [&](std::int32_t x, std::int32_t y) {
          if (x < 0 || y < 0 || x >= map->width || y >= map->height) return false;
          return map->cells[static_cast<std::size_t>(y) * static_cast<std::size_t>(map->width) +
                            static_cast<std::size_t>(x)] >= config_.occupied_percent;
        };
        if (!at(cx - 1, cy) && !at(cx + 1, cy) && !at(cx, cy - 1) && !at(cx, cy + 1)) continue;
      }
      const double wx = map->origin_x_mm + (cx + 0.5) * map->cell_mm - pose.x_mm;
      const double wy = map->origin_y_mm + (cy + 0.5) * map->cell_mm - pose.y_mm;
      if (wx * wx + wy * wy > reach2) continue;
      const double rx = c * wx + s * wy, ry = -s * wx + c * wy;
      if (touches(rx, ry, grow_mm_)) continue;  // already in contact: see the header
      if (n_ == x_.size()) return;
      x_[n_] = rx;
      y_[n_] = ry;
      ++n_;
    }
  }
}

double FootprintSweep::first_contact_s(const Motion& m) const noexcept {
  if (n_ == 0 || !std::isfinite(m.v_mm_s) || !std::isfinite(m.omega_rad_s) ||
      !(m.decel_mm_s2 > 0) || !(m.latency_s >= 0) || !(m.extra_s >= 0)) {
    return kNever;
  }
  const double v = m.v_mm_s;
  const double horizon = m.latency_s + std::fabs(v) / m.decel_mm_s2 + m.extra_s;
  const auto steps = static_cast<std::int32_t>(std::ceil(horizon / config_.step_s));
  const double dt = steps > 0 ? horizon / steps : 0.0;
  // Integrated by the midpoint rule: at 50 ms steps and 1.5 rad/s the error is far below a
  // millimetre per step.
  double px = 0, py = 0, th = 0, t = 0;
  const auto speed = [&](double at) {
    if (at <= m.latency_s) return v;
    const double left = std::fabs(v) - m.decel_mm_s2 * (at - m.latency_s);
    return left <= 0 ? 0.0 : std::copysign(left, v);
  };
  for (std::int32_t k = 1; k <= steps; ++k) {
    const double mid = t + dt / 2;
    const double heading = th + m.omega_rad_s * dt / 2;
    const double u = speed(mid);
    px += u * std::cos(heading) * dt;
    py += u * std::sin(heading) * dt;
    th += m.omega_rad_s * dt;
    t += dt;
    const double c = std::cos(th), s = std::sin(th);
    for (std::size_t i = 0; i < n_; ++i) {
      const double dx = x_[i] - px, dy = y_[i] - py;
      if (touches(c * dx + s * dy, -s * dx + c * dy, grow_mm_)) return t;
    }
  }
  return kNever;
}

}  // namespace ge::nav
