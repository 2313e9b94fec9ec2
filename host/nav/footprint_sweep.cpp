#include "host/nav/footprint_sweep.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ge::nav {

FootprintSweep::FootprintSweep(const SweepConfig& c) : config_(c) {
  if (!(c.half_length_mm > 0) || !(c.half_width_mm > 0) || !(c.margin_mm >= 0) || !(c.step_s > 0) ||
      c.max_points == 0 || c.hidden_body_cells < 0 || c.hidden_body_cells >= kFar) {
    throw std::invalid_argument(
        "nav footprint sweep: half_length_mm, half_width_mm and step_s must be > 0, "
        "margin_mm >= 0, max_points >= 1 and hidden_body_cells 0 to 254 (half_length_mm = " +
        std::to_string(c.half_length_mm) + ", half_width_mm = " + std::to_string(c.half_width_mm) +
        ", hidden_body_cells = " + std::to_string(c.hidden_body_cells) + ")");
  }
  x_.assign(c.max_points, 0.0);
  y_.assign(c.max_points, 0.0);
  tx_.assign(c.max_points, 0.0);
  ty_.assign(c.max_points, 0.0);
  td_.assign(c.max_points, 0.0);
  std::size_t window = c.max_window_cells;
  if (window == 0) {
    const auto side =
        static_cast<std::size_t>(std::ceil(std::sqrt(static_cast<double>(c.max_points)))) +
        2 * static_cast<std::size_t>(c.hidden_body_cells) + 2;
    window = side * side;
  }
  steps_.assign(window, kFar);
  queue_.assign(window, 0);
}

bool FootprintSweep::touches(double x_mm, double y_mm, double grow_mm) const noexcept {
  return std::fabs(x_mm) <= config_.half_length_mm + grow_mm &&
         std::fabs(y_mm) <= config_.half_width_mm + grow_mm;
}

double FootprintSweep::depth(double x_mm, double y_mm, double grow_mm) const noexcept {
  return std::min(config_.half_length_mm + grow_mm - std::fabs(x_mm),
                  config_.half_width_mm + grow_mm - std::fabs(y_mm));
}

void FootprintSweep::gather(const LocalMap* map, const Pose& pose, double reach_mm) noexcept {
  n_ = 0;
  nt_ = 0;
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
  const auto cell_at = [&](std::int32_t x, std::int32_t y) {
    return map->cells[static_cast<std::size_t>(y) * static_cast<std::size_t>(map->width) +
                      static_cast<std::size_t>(x)];
  };
  // The hidden bodies: a breadth-first flood from the occupied cells through unknown ones,
  // hidden_body_cells steps deep, over the gathered square grown by that depth (a seed
  // outside the square still reaches into it), shrunk to the scratch buffers' capacity.
  std::int32_t k = config_.hidden_body_cells;
  std::int32_t wx0 = 0, wy0 = 0, ww = 0, wh = 0;
  for (;; --k) {
    wx0 = std::max(0, x0 - k);
    wy0 = std::max(0, y0 - k);
    ww = std::min(map->width - 1, x1 + k) - wx0 + 1;
    wh = std::min(map->height - 1, y1 + k) - wy0 + 1;
    if (static_cast<std::size_t>(ww) * static_cast<std::size_t>(wh) <= steps_.size() || k == 0) {
      break;
    }
  }
  const bool flood =
      k > 0 && static_cast<std::size_t>(ww) * static_cast<std::size_t>(wh) <= steps_.size();
  if (flood) {
    std::size_t head = 0, tail = 0;
    for (std::int32_t y = 0; y < wh; ++y) {
      for (std::int32_t x = 0; x < ww; ++x) {
        const std::int32_t i = y * ww + x;
        if (cell_at(wx0 + x, wy0 + y) >= config_.occupied_percent) {
          steps_[static_cast<std::size_t>(i)] = 0;
          queue_[tail++] = i;
        } else {
          steps_[static_cast<std::size_t>(i)] = kFar;
        }
      }
    }
    while (head < tail) {
      const std::int32_t i = queue_[head++];
      const std::uint8_t d = steps_[static_cast<std::size_t>(i)];
      if (d >= k) continue;
      const std::int32_t x = i % ww, y = i / ww;
      for (std::int32_t dy = -1; dy <= 1; ++dy) {
        for (std::int32_t dx = -1; dx <= 1; ++dx) {
          const std::int32_t nx = x + dx, ny = y + dy;
          if (nx < 0 || ny < 0 || nx >= ww || ny >= wh) continue;
          const std::int32_t j = ny * ww + nx;
          if (steps_[static_cast<std::size_t>(j)] != kFar || cell_at(wx0 + nx, wy0 + ny) != -1) {
            continue;
          }
          steps_[static_cast<std::size_t>(j)] = static_cast<std::uint8_t>(d + 1);
          queue_[tail++] = j;  // each window cell enters once: tail <= ww * wh
        }
      }
    }
  }
  const double reach2 = reach_mm * reach_mm;
  for (std::int32_t cy = y0; cy <= y1; ++cy) {
    for (std::int32_t cx = x0; cx <= x1; ++cx) {
      if (cell_at(cx, cy) < config_.occupied_percent) {
        if (!flood || steps_[static_cast<std::size_t>((cy - wy0) * ww + (cx - wx0))] == kFar) {
          continue;
        }
      }
      const double wx = map->origin_x_mm + (cx + 0.5) * map->cell_mm - pose.x_mm;
      const double wy = map->origin_y_mm + (cy + 0.5) * map->cell_mm - pose.y_mm;
      if (wx * wx + wy * wy > reach2) continue;
      const double rx = c * wx + s * wy, ry = -s * wx + c * wy;
      if (touches(rx, ry, grow_mm_)) {  // already in contact: see the header
        if (nt_ < tx_.size()) {
          tx_[nt_] = rx;
          ty_[nt_] = ry;
          td_[nt_] = depth(rx, ry, grow_mm_);
          ++nt_;
        }
        continue;
      }
      if (n_ == x_.size()) return;
      x_[n_] = rx;
      y_[n_] = ry;
      ++n_;
    }
  }
}

double FootprintSweep::first_contact_s(const Motion& m) const noexcept {
  if ((n_ == 0 && nt_ == 0) || !std::isfinite(m.v_mm_s) || !std::isfinite(m.omega_rad_s) ||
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
    for (std::size_t i = 0; i < nt_; ++i) {
      const double dx = tx_[i] - px, dy = ty_[i] - py;
      if (depth(c * dx + s * dy, -s * dx + c * dy, grow_mm_) > td_[i] + kDeeperMm) return t;
    }
  }
  return kNever;
}

}  // namespace ge::nav
