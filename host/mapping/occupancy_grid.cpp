#include "host/mapping/occupancy_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace ge::mapping {

namespace {

// A pose beyond kMaxCoordinateMm (grid_types.hpp) is not odometry but garbage: ignored, so
// the float-to-int conversions below stay defined.
bool usable(const Pose2D& p) noexcept {
  return std::isfinite(p.x_mm) && std::isfinite(p.y_mm) && std::isfinite(p.yaw_rad) &&
         std::fabs(p.x_mm) < kMaxCoordinateMm && std::fabs(p.y_mm) < kMaxCoordinateMm;
}

double logit(double p) {
  return std::log(p / (1.0 - p));
}

std::int16_t q8_of_probability(double p, const char* what) {
  if (!(p > 0.0 && p < 1.0)) {
    throw std::invalid_argument(std::string("occupancy grid: ") + what + " = " + std::to_string(p) +
                                " must lie strictly between 0 and 1");
  }
  return static_cast<std::int16_t>(std::lround(logit(p) * 256.0));
}

std::int32_t q16(double v) {
  return static_cast<std::int32_t>(std::lround(v * 65536.0));
}
std::int32_t q14(double v) {
  return static_cast<std::int32_t>(std::lround(v * 16384.0));
}

}  // namespace

OccupancyGrid::OccupancyGrid(const GridConfig& config)
    : config_(config),
      n_(config.size_cells),
      max_q8_(q8_of_probability(config.clamp_probability, "clamp_probability")),
      // At or above the probability: rounded up so the threshold never reads below it.
      occupied_q8_(static_cast<std::int16_t>(
          std::ceil(logit(std::clamp(config.occupied_probability, 1e-6, 1 - 1e-6)) * 256.0))),
      camera_hit_q8_(q8_of_probability(config.camera_hit_probability, "camera_hit_probability")),
      camera_only_hit_q8_(
          q8_of_probability(config.camera_only_hit_probability, "camera_only_hit_probability")),
      camera_miss_q8_(q8_of_probability(config.camera_miss_probability, "camera_miss_probability")),
      sonar_hit_q8_(q8_of_probability(config.sonar_hit_probability, "sonar_hit_probability")),
      sonar_miss_q8_(q8_of_probability(config.sonar_miss_probability, "sonar_miss_probability")),
      camera_steady_(static_cast<std::uint8_t>(
          std::clamp<std::int32_t>(config.camera_steady_frames, 0, kMaxRun))),
      sonar_seen_weight_q8_(static_cast<std::int32_t>(
          std::lround(std::clamp(config.sonar_weight_where_camera_sees, 0.0, 1.0) * 256.0))),
      sonar_echo_seen_weight_q8_(static_cast<std::int32_t>(
          std::lround(std::clamp(config.sonar_echo_weight_where_camera_sees, 0.0, 1.0) * 256.0))),
      obstacle_fraction_q8_(static_cast<std::int32_t>(
          std::lround(std::clamp(config.obstacle_fraction, 0.0, 1.0) * 256.0))),
      camera_overrule_(static_cast<std::uint8_t>(
          std::clamp<std::int32_t>(config.camera_misses_to_overrule_echo, 0, 255))) {
  if (config.size_cells < 4 || config.size_cells > 1024) {
    throw std::invalid_argument(
        "occupancy grid: size_cells = " + std::to_string(config.size_cells) +
        " must be 4 to 1024 (grid.size_mm / grid.cell_mm)");
  }
  if (config.cell_mm < 1) {
    throw std::invalid_argument("occupancy grid: cell_mm = " + std::to_string(config.cell_mm) +
                                " must be at least 1");
  }
  if (!(config.occupied_probability > 0.5 && config.occupied_probability < 1.0)) {
    throw std::invalid_argument(
        "occupancy grid: occupied_probability = " + std::to_string(config.occupied_probability) +
        " must lie between 0.5 and 1");
  }
  if (occupied_q8_ > max_q8_) {
    throw std::invalid_argument(
        "occupancy grid: occupied_probability is above clamp_probability, so no cell could "
        "ever read as occupied: raise clamp_probability");
  }
  cells_.assign(static_cast<std::size_t>(n_) * static_cast<std::size_t>(n_), kUnknown);
  marks_.assign(cells_.size(), 0);
  echo_top_.assign(cells_.size(), 0);
  echo_misses_.assign(cells_.size(), 0);
  percent_table_.resize(static_cast<std::size_t>(2 * max_q8_ + 1));
  for (std::int32_t l = -max_q8_; l <= max_q8_; ++l) {
    const double p = 1.0 / (1.0 + std::exp(-l / 256.0));
    percent_table_[static_cast<std::size_t>(l + max_q8_)] =
        static_cast<std::int8_t>(std::lround(p * 100.0));
  }
}

void OccupancyGrid::clear() noexcept {
  std::fill(cells_.begin(), cells_.end(), kUnknown);
  std::fill(marks_.begin(), marks_.end(), std::uint8_t{0});
  std::fill(echo_top_.begin(), echo_top_.end(), std::uint8_t{0});
  std::fill(echo_misses_.begin(), echo_misses_.end(), std::uint8_t{0});
}

std::uint32_t OccupancyGrid::clear_footprint(const Pose2D& robot, std::int32_t half_length_mm,
                                             std::int32_t half_width_mm) noexcept {
  if (!usable(robot) || half_length_mm <= 0 || half_width_mm <= 0) return 0;
  // Integer geometry: the robot's position in mm, its heading as a Q14 unit vector; a cell
  // centre c is inside when |(c - p) . u| <= half_length and |(c - p) x u| <= half_width,
  // both sides scaled by 2^14 (int64: a grid of 1024 cells of 64 km still fits).
  const auto px = static_cast<std::int64_t>(std::llround(robot.x_mm));
  const auto py = static_cast<std::int64_t>(std::llround(robot.y_mm));
  const auto ux = static_cast<std::int64_t>(std::llround(std::cos(robot.yaw_rad) * 16384.0));
  const auto uy = static_cast<std::int64_t>(std::llround(std::sin(robot.yaw_rad) * 16384.0));
  const std::int64_t cell = config_.cell_mm;
  const std::int64_t reach = std::max(half_length_mm, half_width_mm) + half_width_mm;
  const auto lo = [&](std::int64_t c) { return static_cast<std::int32_t>((c - reach) / cell - 1); };
  const auto hi = [&](std::int64_t c) { return static_cast<std::int32_t>((c + reach) / cell + 1); };
  const std::int64_t along = static_cast<std::int64_t>(half_length_mm) << 14;
  const std::int64_t across = static_cast<std::int64_t>(half_width_mm) << 14;
  std::uint32_t n = 0;
  for (std::int32_t wy = std::max(lo(py), origin_row_);
       wy <= std::min(hi(py), origin_row_ + n_ - 1); ++wy) {
    const std::int64_t dy = wy * cell + cell / 2 - py;
    for (std::int32_t wx = std::max(lo(px), origin_col_);
         wx <= std::min(hi(px), origin_col_ + n_ - 1); ++wx) {
      const std::int64_t dx = wx * cell + cell / 2 - px;
      const std::int64_t a = dx * ux + dy * uy, b = dy * ux - dx * uy;
      if (a > along || -a > along || b > across || -b > across) continue;
      const auto k = static_cast<std::size_t>(wrap(wy) * n_ + wrap(wx));
      cells_[k] = static_cast<std::int16_t>(-max_q8_);
      marks_[k] = 0;
      echo_top_[k] = 0;
      echo_misses_[k] = 0;
      ++n;
    }
  }
  return n;
}

void OccupancyGrid::clear_storage_column(std::int32_t sc) noexcept {
  for (std::int32_t r = 0; r < n_; ++r) {
    const auto k = static_cast<std::size_t>(r * n_ + sc);
    cells_[k] = kUnknown;
    marks_[k] = 0;
    echo_top_[k] = 0;
    echo_misses_[k] = 0;
  }
}

void OccupancyGrid::clear_storage_row(std::int32_t sr) noexcept {
  std::fill_n(cells_.begin() + static_cast<std::ptrdiff_t>(sr) * n_, n_, kUnknown);
  std::fill_n(marks_.begin() + static_cast<std::ptrdiff_t>(sr) * n_, n_, std::uint8_t{0});
  std::fill_n(echo_top_.begin() + static_cast<std::ptrdiff_t>(sr) * n_, n_, std::uint8_t{0});
  std::fill_n(echo_misses_.begin() + static_cast<std::ptrdiff_t>(sr) * n_, n_, std::uint8_t{0});
}

void OccupancyGrid::recentre(const Pose2D& robot) noexcept {
  if (!usable(robot)) return;
  const double cell = config_.cell_mm;
  const auto col = static_cast<std::int32_t>(std::floor(robot.x_mm / cell)) - n_ / 2;
  const auto row = static_cast<std::int32_t>(std::floor(robot.y_mm / cell)) - n_ / 2;
  const std::int64_t dc = static_cast<std::int64_t>(col) - origin_col_;
  const std::int64_t dr = static_cast<std::int64_t>(row) - origin_row_;
  if (dc == 0 && dr == 0) return;
  if (dc >= n_ || dc <= -n_ || dr >= n_ || dr <= -n_) {
    clear();
  } else {
    // The columns (then rows) that enter the window take the storage of those that left.
    if (dc > 0) {
      for (std::int32_t wc = origin_col_ + n_; wc < col + n_; ++wc) clear_storage_column(wrap(wc));
    } else {
      for (std::int32_t wc = col; wc < origin_col_; ++wc) clear_storage_column(wrap(wc));
    }
    if (dr > 0) {
      for (std::int32_t wr = origin_row_ + n_; wr < row + n_; ++wr) clear_storage_row(wrap(wr));
    } else {
      for (std::int32_t wr = row; wr < origin_row_; ++wr) clear_storage_row(wrap(wr));
    }
  }
  origin_col_ = col;
  origin_row_ = row;
}

void OccupancyGrid::integrate_camera(const CameraObservation& cam, const Pose2D& robot) noexcept {
  if (cam.cols <= 0 || cam.rows <= 0 || cam.cell_mm != config_.cell_mm) return;
  if (!usable(robot)) return;
  const double cell = config_.cell_mm;
  const double c = std::cos(robot.yaw_rad), s = std::sin(robot.yaw_rad);
  // World bounding box of the camera cells' robot-frame rectangle.
  const double rx[2] = {static_cast<double>(cam.x0_mm),
                        cam.x0_mm + static_cast<double>(cam.cols) * cell};
  const double ry[2] = {static_cast<double>(cam.y0_mm),
                        cam.y0_mm + static_cast<double>(cam.rows) * cell};
  double wx_min = 1e300, wx_max = -1e300, wy_min = 1e300, wy_max = -1e300;
  for (double x : rx) {
    for (double y : ry) {
      const double wx = robot.x_mm + c * x - s * y, wy = robot.y_mm + s * x + c * y;
      wx_min = std::min(wx_min, wx);
      wx_max = std::max(wx_max, wx);
      wy_min = std::min(wy_min, wy);
      wy_max = std::max(wy_max, wy);
    }
  }
  const std::int32_t c0 =
      std::max(origin_col_, static_cast<std::int32_t>(std::floor(wx_min / cell)));
  const std::int32_t c1 =
      std::min(origin_col_ + n_ - 1, static_cast<std::int32_t>(std::floor(wx_max / cell)));
  const std::int32_t r0 =
      std::max(origin_row_, static_cast<std::int32_t>(std::floor(wy_min / cell)));
  const std::int32_t r1 =
      std::min(origin_row_ + n_ - 1, static_cast<std::int32_t>(std::floor(wy_max / cell)));
  if (c0 > c1 || r0 > r1) return;
  // Continuous camera-cell index (0 at the centre of camera cell 0) of world cell (c0, r0)'s
  // centre, and its steps per world column and row, in Q16 cell units.
  const double px = (c0 + 0.5) * cell - robot.x_mm, py = (r0 + 0.5) * cell - robot.y_mm;
  const double u0 = (c * px + s * py - cam.x0_mm) / cell - 0.5;
  const double v0 = (-s * px + c * py - cam.y0_mm) / cell - 0.5;
  const std::int32_t u00 = q16(u0), v00 = q16(v0), cq = q16(c), sq = q16(s);
  const std::uint16_t* const frac = cam.fraction_q8.data();
  const std::int32_t cols = cam.cols, rows = cam.rows;
  constexpr std::uint16_t kU = CameraObservation::kUnknown;
  for (std::int32_t wr = r0; wr <= r1; ++wr) {
    std::int32_t u = u00 + (wr - r0) * sq;
    std::int32_t v = v00 + (wr - r0) * cq;
    const std::ptrdiff_t row0 = static_cast<std::ptrdiff_t>(wrap(wr)) * n_;
    std::int16_t* const row = cells_.data() + row0;
    std::uint8_t* const mark_row = marks_.data() + row0;
    std::uint8_t* const top_row = echo_top_.data() + row0;
    std::uint8_t* const miss_row = echo_misses_.data() + row0;
    std::int32_t sc = wrap(c0);
    for (std::int32_t wc = c0; wc <= c1; ++wc, u += cq, v -= sq) {
      std::int16_t& cell_value = row[sc];
      std::uint8_t& mark = mark_row[sc];
      std::uint8_t& misses = miss_row[sc];
      std::uint8_t& top = top_row[sc];
      if (++sc == n_) sc = 0;
      const std::int32_t iu = u >> 16, iv = v >> 16;  // floor
      if (iu < -1 || iv < -1 || iu >= cols || iv >= rows) continue;
      const std::int32_t fu = (u >> 8) & 0xFF, fv = (v >> 8) & 0xFF;
      const std::int32_t w[4] = {(256 - fu) * (256 - fv), fu * (256 - fv), (256 - fu) * fv,
                                 fu * fv};
      const std::int32_t nu[4] = {iu, iu + 1, iu, iu + 1}, nv[4] = {iv, iv, iv + 1, iv + 1};
      std::int32_t known = 0, weighted = 0;
      for (int k = 0; k < 4; ++k) {
        if (nu[k] < 0 || nv[k] < 0 || nu[k] >= cols || nv[k] >= rows || w[k] == 0) continue;
        const std::uint16_t f = frac[nv[k] * cols + nu[k]];
        if (f == kU) continue;
        known += w[k];
        weighted += w[k] * f;
      }
      // Judged only where known neighbours carry at least half the interpolation weight.
      if (known * 2 < 65536) continue;
      // Gittoes & Green III.E: occupied when the obstacle share exceeds obstacle_fraction
      // (weighted / known > fraction, without the division).
      const bool occupied = weighted > obstacle_fraction_q8_ * known;
      if (!occupied) {
        mark = static_cast<std::uint8_t>(mark & kEchoMark);  // the run of hits ends
        const std::int16_t before = cell_value;
        cell_value = updated(cell_value, camera_miss_q8_, max_q8_);
        if ((mark & kEchoMark) != 0 && camera_overrule_ != 0) {
          // A ranger echoed here and no beam that would have met the obstacle has read it
          // free since (integrate_sonar). The camera's "floor" may be a floor-coloured
          // obstacle, so until camera_overrule_ consecutive misses it does not take an
          // occupied cell below the threshold; then the mark goes and the camera decides.
          if (++misses >= camera_overrule_) {
            mark = 0;
            top = 0;
            misses = 0;
          } else if (before != kUnknown && before >= occupied_q8_ && cell_value < occupied_q8_) {
            cell_value = occupied_q8_;
          }
        }
        continue;
      }
      misses = 0;
      const int run = std::min<int>(mark >> 1, kMaxRun - 1) + 1;  // this hit included
      mark = static_cast<std::uint8_t>((mark & kEchoMark) | (run << 1));
      // Flicker filter (grid_types.hpp): the camera's word alone takes the weaker step, unless
      // a ranger echoed on the cell or the camera has called it occupied steadily.
      const bool full = (mark & kEchoMark) != 0 || (camera_steady_ != 0 && run >= camera_steady_);
      cell_value = updated(cell_value, full ? camera_hit_q8_ : camera_only_hit_q8_, max_q8_);
    }
  }
}

void OccupancyGrid::integrate_sonar(std::span<const hal::RangeReading> ranges,
                                    std::span<const RangerGeometry> rangers, const Pose2D& robot,
                                    const CameraObservation* camera_seen) noexcept {
  if (!usable(robot)) return;
  const std::size_t n = std::min(ranges.size(), rangers.size());
  const double rc = std::cos(robot.yaw_rad), rs = std::sin(robot.yaw_rad);
  const std::int32_t rc14 = q14(rc), rs14 = q14(rs);
  const auto robot_x = static_cast<std::int32_t>(std::lround(robot.x_mm));
  const auto robot_y = static_cast<std::int32_t>(std::lround(robot.y_mm));
  const std::int32_t cell = config_.cell_mm;
  // Half thickness of the occupied arc: 3/4 cell, so every bearing in the cone crosses at
  // least one cell centre on it.
  const std::int64_t arc = std::max<std::int32_t>(1, cell * 3 / 4);
  for (std::size_t i = 0; i < n; ++i) {
    const hal::RangeReading& z = ranges[i];
    const RangerGeometry& g = rangers[i];
    bool echo = false;
    std::int64_t range = g.max_mm;
    if (z.status == hal::RangeStatus::kValid) {
      if (z.range_mm < g.min_mm) continue;
      if (z.range_mm <= g.max_mm) {
        echo = true;
        range = z.range_mm;
      }
    } else if (z.status != hal::RangeStatus::kNoEcho) {
      continue;  // too close, fault, not yet: says nothing about the cone
    }
    const double sx = robot.x_mm + rc * g.x_mm - rs * g.y_mm;
    const double sy = robot.y_mm + rs * g.x_mm + rc * g.y_mm;
    const double yaw = robot.yaw_rad + g.yaw_rad;
    const std::int32_t ux = q14(std::cos(yaw)), uy = q14(std::sin(yaw));
    const double tan_half = std::tan(std::clamp(0.5 * g.beam_width_rad, 0.0, 1.4));
    const std::int64_t tan_half_q16 = q16(tan_half);
    const auto sxi = static_cast<std::int32_t>(std::lround(sx));
    const auto syi = static_cast<std::int32_t>(std::lround(sy));
    // Low obstacles. The beam is a circular cone of half-angle a about its axis at height z,
    // so at a cell a distance d along the axis and s beside it, it spans the heights
    // z -+ sqrt((d tan a)^2 - s^2): its lowest point there is e = z - sqrt((d tan a)^2 - s^2)
    // (z - d tan a on the axis; a 15 degree beam at 300 mm reaches the floor at 2.3 m).
    // (1) An echo at range D came from something inside the beam at D, so an obstacle on a
    //     cell of the echo's arc reaches at least h = max(0, z - D tan a): the cell's
    //     echo_top_ (the largest such h of the echoes since the mark was set; rounded down,
    //     so never more than was shown).
    // (2) A later free cone proves the cell empty only if the beam there would have met an
    //     obstacle of that height, e <= h. Where e > h the beam can pass over what echoed
    //     (seed 1 trial 80: a 150-500 mm floor-coloured box echoes from afar, but within
    //     (z - h) / tan a the beam passes over it), so the cone neither lowers the cell nor
    //     clears its mark. In integers: e > h <=> sqrt(w^2 - s^2) < z - h with w = d tan a,
    //     compared squared in Q14 mm (no square root; w^2 - s^2 >= 0 inside the cone).
    // Such a cell is cleared by a beam low enough there (from farther away, or a lower
    // ranger), by the footprint clearing (the robot stands on it), or by the camera seeing
    // floor on it camera_misses_to_overrule_echo frames running (integrate_camera). z_mm = 0
    // (height not known): e <= h always, the rule before.
    const double z_mm = std::isfinite(g.z_mm) ? std::clamp(g.z_mm, 0.0, 10000.0) : 0.0;
    const auto echo_top = static_cast<std::uint8_t>(std::clamp(
        std::floor((z_mm - static_cast<double>(range) * tan_half) / kTopUnitMm), 0.0, 255.0));
    const auto z_q14 = static_cast<std::int64_t>(std::llround(z_mm * 16384.0));
    const std::int64_t reach = echo ? range + arc : range;
    const std::int64_t free2 = echo ? (range - arc) * (range - arc) : range * range;
    const std::int64_t hit_lo2 = echo ? free2 : 0;
    const std::int64_t hit_hi2 = reach * reach;
    const std::int32_t c0 = std::max<std::int32_t>(
        origin_col_,
        static_cast<std::int32_t>(std::floor((sx - static_cast<double>(reach)) / cell)));
    const std::int32_t c1 = std::min<std::int32_t>(
        origin_col_ + n_ - 1,
        static_cast<std::int32_t>(std::floor((sx + static_cast<double>(reach)) / cell)));
    const std::int32_t r0 = std::max<std::int32_t>(
        origin_row_,
        static_cast<std::int32_t>(std::floor((sy - static_cast<double>(reach)) / cell)));
    const std::int32_t r1 = std::min<std::int32_t>(
        origin_row_ + n_ - 1,
        static_cast<std::int32_t>(std::floor((sy + static_cast<double>(reach)) / cell)));
    for (std::int32_t wr = r0; wr <= r1; ++wr) {
      const std::ptrdiff_t row0 = static_cast<std::ptrdiff_t>(wrap(wr)) * n_;
      std::int16_t* const row = cells_.data() + row0;
      std::uint8_t* const mark_row = marks_.data() + row0;
      std::uint8_t* const top_row = echo_top_.data() + row0;
      std::uint8_t* const miss_row = echo_misses_.data() + row0;
      const std::int32_t cy = wr * cell + cell / 2;
      const std::int64_t dy = cy - syi;
      std::int32_t sc = wrap(c0);
      for (std::int32_t wc = c0; wc <= c1; ++wc) {
        std::int16_t& cell_value = row[sc];
        std::uint8_t& mark = mark_row[sc];
        std::uint8_t& top = top_row[sc];
        std::uint8_t& misses = miss_row[sc];
        if (++sc == n_) sc = 0;
        const std::int32_t cx = wc * cell + cell / 2;
        const std::int64_t dx = cx - sxi;
        const std::int64_t along = dx * ux + dy * uy;  // Q14 mm
        if (along <= 0) continue;
        const std::int64_t across = -dx * uy + dy * ux;
        if ((across < 0 ? -across : across) * 65536 > tan_half_q16 * along) continue;
        const std::int64_t d2 = dx * dx + dy * dy;
        std::int32_t delta = 0;
        if (d2 < free2) {
          if ((mark & kEchoMark) != 0) {
            // (2) above: passes over what echoed here when sqrt(w^2 - s^2) < z - h.
            const std::int64_t rise = z_q14 - static_cast<std::int64_t>(top) * kTopUnitMm * 16384;
            if (rise > 0) {
              const std::int64_t w = along * tan_half_q16 >> 16;  // Q14 mm
              const std::int64_t half2 = w * w - across * across;
              if (half2 < rise * rise) continue;
            }
          }
          delta = sonar_miss_q8_;  // free before the echo (or to max range without one)
          mark = static_cast<std::uint8_t>(mark & ~kEchoMark);
          top = 0;
          misses = 0;
        } else if (echo && d2 >= hit_lo2 && d2 <= hit_hi2) {
          delta = sonar_hit_q8_;  // the echo's arc; camera hits keep full weight
          // (1) above: the lowest top shown since the mark was set.
          top = (mark & kEchoMark) != 0 ? std::max(top, echo_top) : echo_top;
          mark = static_cast<std::uint8_t>(mark | kEchoMark);
          misses = 0;
        } else {
          continue;
        }
        if (camera_seen != nullptr) {
          const std::int64_t ex = cx - robot_x, ey = cy - robot_y;
          const auto fx = static_cast<std::int32_t>((ex * rc14 + ey * rs14) >> 14);
          const auto fy = static_cast<std::int32_t>((-ex * rs14 + ey * rc14) >> 14);
          if (camera_seen->seen_at(fx, fy))
            delta = delta * (delta > 0 ? sonar_echo_seen_weight_q8_ : sonar_seen_weight_q8_) / 256;
        }
        cell_value = updated(cell_value, delta, max_q8_);
      }
    }
  }
}

void OccupancyGrid::integrate_features(std::span<const FeaturePoint> points,
                                       const Pose2D& robot) noexcept {
  if (!usable(robot)) return;
  const double c = std::cos(robot.yaw_rad), s = std::sin(robot.yaw_rad);
  for (const FeaturePoint& p : points) {
    if (p.z_mm == 0) continue;
    std::int32_t wx = 0, wy = 0;
    if (!cell_of(robot.x_mm + c * p.x_mm - s * p.y_mm, robot.y_mm + s * p.x_mm + c * p.y_mm, wx,
                 wy)) {
      continue;
    }
    const std::size_t k = static_cast<std::size_t>(wrap(wy) * n_ + wrap(wx));
    // Below the floor (a ditch's side or bottom) no beam meets it: top 0, which every free
    // cone passes over.
    const auto top = static_cast<std::uint8_t>(
        std::clamp<std::int32_t>(p.z_mm / kTopUnitMm, 0, std::numeric_limits<std::uint8_t>::max()));
    echo_top_[k] = (marks_[k] & kEchoMark) != 0 ? std::max(echo_top_[k], top) : top;
    marks_[k] = static_cast<std::uint8_t>(marks_[k] | kEchoMark);
    echo_misses_[k] = 0;
    cells_[k] = updated(cells_[k], sonar_hit_q8_, max_q8_);
  }
}

GridInfo OccupancyGrid::info() const noexcept {
  return GridInfo{n_, n_, config_.cell_mm, static_cast<double>(origin_col_) * config_.cell_mm,
                  static_cast<double>(origin_row_) * config_.cell_mm};
}

void OccupancyGrid::export_occupancy(std::span<std::int8_t> out,
                                     GridInfo& info_out) const noexcept {
  info_out = info();
  const std::size_t need = static_cast<std::size_t>(n_) * static_cast<std::size_t>(n_);
  if (out.size() < need) {
    info_out.width = info_out.height = 0;
    return;
  }
  std::int8_t* o = out.data();
  for (std::int32_t r = 0; r < n_; ++r) {
    const std::int16_t* const row =
        cells_.data() + static_cast<std::ptrdiff_t>(wrap(origin_row_ + r)) * n_;
    std::int32_t sc = wrap(origin_col_);
    for (std::int32_t c = 0; c < n_; ++c) {
      const std::int16_t l = row[sc];
      if (++sc == n_) sc = 0;
      *o++ =
          l == kUnknown ? std::int8_t{-1} : percent_table_[static_cast<std::size_t>(l + max_q8_)];
    }
  }
}

bool OccupancyGrid::cell_of(double x_mm, double y_mm, std::int32_t& wx,
                            std::int32_t& wy) const noexcept {
  if (!std::isfinite(x_mm) || !std::isfinite(y_mm)) return false;
  const double fx = std::floor(x_mm / config_.cell_mm), fy = std::floor(y_mm / config_.cell_mm);
  if (fx < origin_col_ || fx >= static_cast<double>(origin_col_) + n_ || fy < origin_row_ ||
      fy >= static_cast<double>(origin_row_) + n_) {
    return false;
  }
  wx = static_cast<std::int32_t>(fx);
  wy = static_cast<std::int32_t>(fy);
  return true;
}

std::int16_t OccupancyGrid::log_odds_q8_at(double x_mm, double y_mm) const noexcept {
  std::int32_t wx = 0, wy = 0;
  if (!cell_of(x_mm, y_mm, wx, wy)) return kUnknown;
  return cells_[static_cast<std::size_t>(wrap(wy) * n_ + wrap(wx))];
}

bool OccupancyGrid::occupied_at(double x_mm, double y_mm) const noexcept {
  const std::int16_t l = log_odds_q8_at(x_mm, y_mm);
  return l != kUnknown && l >= occupied_q8_;
}

}  // namespace ge::mapping
