#pragma once
// Speed governor: the robot must be able to stop inside the free distance d ahead. For the
// latency t (the command's way to the tracks, plus the map's age) it keeps going, then it
// brakes at a. At a steady speed v:
//   v t + v^2 / (2 a) <= d - margin   <=>   v <= -a t + sqrt(a^2 t^2 + 2 a (d - margin)),
// the positive root of v^2 + 2 a t v - 2 a (d - margin) = 0 (0 when d <= margin).
// While slowing down, the robot covers the latency at its present speed u > v, not at v:
// then the budget is u t + v^2 / (2 a) <= d - margin, so v <= sqrt(2 a (d - margin - u t)).

#include <cmath>

namespace ge::nav {

[[nodiscard]] inline double governed_speed(double free_mm, double decel_mm_s2, double latency_s,
                                           double margin_mm, double max_mm_s,
                                           double current_mm_s = 0.0) noexcept {
  const double room = free_mm - margin_mm;
  if (!(room > 0) || !(decel_mm_s2 > 0)) return 0.0;
  const double t = std::fmax(latency_s, 0.0);
  const double at = decel_mm_s2 * t;
  double v = -at + std::sqrt(at * at + 2.0 * decel_mm_s2 * room);
  if (current_mm_s > v) {
    const double left = room - current_mm_s * t;
    v = left > 0 ? std::fmin(v, std::sqrt(2.0 * decel_mm_s2 * left)) : 0.0;
  }
  return std::fmin(v, max_mm_s);
}

}  // namespace ge::nav
