#include "host/mapping/visual_sonar.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ge::mapping {

std::size_t VisualSonarBins::bin_of(double bearing) const noexcept {
  if (count == 0 || !(bin_width_rad > 0)) return 0;
  const double k = std::round(bearing / bin_width_rad + (count - 1) / 2.0);
  return static_cast<std::size_t>(std::clamp(k, 0.0, static_cast<double>(count - 1)));
}

VisualSonar::VisualSonar(const vision::CameraGeometry& g, int width, int height,
                         const VisualSonarConfig& config)
    : config_(config), width_(width), height_(height) {
  if (!(config.bin_width_rad >= 0.5 * 3.14159265358979 / 180.0) ||
      config.bin_width_rad > 3.14159265358979 / 4) {
    throw std::invalid_argument(
        "visual sonar: bin_width_rad = " + std::to_string(config.bin_width_rad) +
        " must be 0.5 to 45 degrees");
  }
  if (config.max_range_mm < 1 || config.max_range_mm > 65000) {
    throw std::invalid_argument("visual sonar: max_range_mm = " +
                                std::to_string(config.max_range_mm) + " must be 1 to 65000");
  }
  if (width <= 0 || height <= 0) {
    throw std::invalid_argument("visual sonar: empty working resolution");
  }
  const auto half = static_cast<std::int32_t>(
      std::min<double>((VisualSonarBins::kMaxBins - 1) / 2,
                       std::floor(3.14159265358979 / 2 / config.bin_width_rad)));
  const std::int32_t count = 2 * half + 1;
  offsets_.reserve(static_cast<std::size_t>(count) + 1);
  offsets_.push_back(0);
  constexpr double kStepMm = 2.0;
  constexpr double kCoarseStepMm = 50.0;
  auto pixel_of = [&](double r, double c, double s, std::int64_t& px, std::int64_t& py) {
    const std::optional<vision::ImagePointF> p = vision::project_floor_point(g, r * c, r * s);
    if (!p || !(p->x > -0.5 && p->y > -0.5 && p->x < width - 0.5 && p->y < height - 0.5)) {
      return false;
    }
    px = static_cast<std::int64_t>(std::lround(p->x));
    py = static_cast<std::int64_t>(std::lround(p->y));
    return true;
  };
  for (std::int32_t i = 0; i < count; ++i) {
    const double bearing = (i - half) * config.bin_width_rad;
    const double c = std::cos(bearing), s = std::sin(bearing);
    // Coarse pass: where the ray is in view at all (most bins of a 180 degree fan are not),
    // then 2 mm steps over that stretch only.
    double first = -1, last = -1;
    std::int64_t px = 0, py = 0;
    for (double r = kCoarseStepMm; r <= config.max_range_mm + kCoarseStepMm; r += kCoarseStepMm) {
      if (!pixel_of(std::min<double>(r, config.max_range_mm), c, s, px, py)) continue;
      if (first < 0) first = r;
      last = r;
    }
    if (first > 0) {
      std::int64_t previous = -1;
      const double r0 = std::max(kStepMm, first - kCoarseStepMm);
      const double r1 = std::min<double>(config.max_range_mm, last + kCoarseStepMm);
      for (double r = r0; r <= r1; r += kStepMm) {
        if (!pixel_of(r, c, s, px, py)) continue;
        const std::int64_t pixel = py * width + px;
        if (pixel == previous) continue;
        previous = pixel;
        samples_.push_back(Sample{static_cast<std::uint16_t>(px), static_cast<std::uint16_t>(py),
                                  static_cast<std::uint16_t>(std::lround(r - 0.5 * kStepMm))});
      }
    }
    offsets_.push_back(static_cast<std::uint32_t>(samples_.size()));
  }
}

void VisualSonar::not_seen(VisualSonarBins& out) const noexcept {
  out.count = static_cast<std::uint16_t>(bins());
  out.bin_width_rad = static_cast<float>(config_.bin_width_rad);
  out.distance_mm.fill(VisualSonarBins::kNotSeen);
  out.seen_mm.fill(0);
}

void VisualSonar::measure(vision::ConstPlaneView mask, VisualSonarBins& out) const noexcept {
  not_seen(out);
  if (mask.data == nullptr || mask.width != width_ || mask.height != height_) return;
  const auto run_needed = static_cast<std::uint32_t>(std::max(1, config_.min_obstacle_run));
  for (std::size_t b = 0; b + 1 < offsets_.size(); ++b) {
    const std::uint32_t begin = offsets_[b], end = offsets_[b + 1];
    if (begin == end) continue;
    std::uint32_t run = 0;
    std::uint16_t run_start = 0;
    std::uint16_t found = VisualSonarBins::kNoObstacle;
    for (std::uint32_t k = begin; k < end; ++k) {
      const Sample& s = samples_[k];
      const bool floor = mask.row(s.y)[s.x] >= 128;
      if (floor) {
        run = 0;
        continue;
      }
      if (run++ == 0) run_start = s.entry_mm;
      if (run >= run_needed) {
        found = run_start;
        break;
      }
    }
    // A run cut short by the end of the view still marks an obstacle there.
    if (found == VisualSonarBins::kNoObstacle && run > 0) found = run_start;
    out.distance_mm[b] = found;
    out.seen_mm[b] = samples_[end - 1].entry_mm;
  }
}

}  // namespace ge::mapping
