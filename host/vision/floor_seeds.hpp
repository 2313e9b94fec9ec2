#pragma once
// Seeds: where the floor is for sure, as a weight plane (Q8: 255 = certainly floor, 0 = no
// information). The sources are combined by taking the largest weight at each pixel.

#include <array>
#include <cstdint>
#include <span>

#include "host/vision/image.hpp"

namespace ge::vision {

void clear_plane(const PlaneView& p, std::uint8_t value = 0) noexcept;

// Yu et al. Fig. 6: a safe region at the bottom centre of the image, in front of the robot,
// used when no ranger sees an obstacle close by. A trapezoid: height_q8 of the image height
// from the bottom edge, bottom_width_q8 of the width at the bottom, top_width_q8 at its top.
struct SafeRegion {
  std::uint32_t height_q8 = 51;         // 20%
  std::uint32_t bottom_width_q8 = 154;  // 60%
  std::uint32_t top_width_q8 = 102;     // 40%
};
void seed_safe_region(const PlaneView& weight, const SafeRegion& region) noexcept;
// The number of rows the region covers from the bottom edge of an image height rows high.
[[nodiscard]] int safe_region_rows(int height, const SafeRegion& region) noexcept;

// HMMR eq. 2: the confidence map below the line through the two obstacle base points that
// the sonars give (eq. 1, see ground_projection.hpp): C = max(0, tanh(t)) where t is the
// signed distance below the line, here in units of scale_px pixels. Points in pixels, Q4.
struct ImagePointQ4 {
  std::int32_t x_q4 = 0;
  std::int32_t y_q4 = 0;
};
struct BaseLine {
  ImagePointQ4 a;
  ImagePointQ4 b;
};
// The rangers' view of an obstacle in the image: between columns x0 and x1 (Q4), nothing
// more than margin_px above the base line through the echoes' floor points is floor.
struct ObstacleBand {
  BaseLine line;
  std::int32_t x0_q4 = 0;
  std::int32_t x1_q4 = 0;
};
// The pixel row of a band's line column by column, exact in integers. The line's y at
// column x in Q4 units is y(x) = ay + (16 x - ax) dy / dx (Q4 points, so 16 x is column x in
// Q4); its row floor(y / 16) = floor(num(x) / den) with num(x) = ay dx + (16 x - ax) dy and
// den = 16 dx, stepped as quotient and remainder from one column to the next (a DDA: no
// division per column). A vertical line (dx = 0) counts as level through a.
class BandLineRows {
 public:
  // At column x, moving stride columns per next().
  BandLineRows(const BaseLine& line, int x, int stride = 1) noexcept;
  [[nodiscard]] std::int64_t row() const noexcept { return q_; }
  // The row stride * k columns on (without moving).
  [[nodiscard]] std::int64_t row_after(std::int64_t k) const noexcept;
  void next() noexcept {
    q_ += step_q_;
    rem_ += step_r_;
    if (rem_ >= den_) {
      rem_ -= den_;
      ++q_;
    }
  }

 private:
  std::int64_t den_ = 1, num_ = 0, q_ = 0, rem_ = 0, step_ = 0, step_q_ = 0, step_r_ = 0;
};
// The band's columns clipped to [0, width): floor(x0 / 16) .. ceil(x1 / 16); empty when
// first > last.
struct BandColumns {
  int first = 0, last = -1;
};
[[nodiscard]] BandColumns band_columns(const ObstacleBand& band, int width) noexcept;
// Clears mask above the band's line (by more than margin_px) within its columns.
void clear_above_band(const PlaneView& mask, const ObstacleBand& band,
                      std::int32_t margin_px) noexcept;
// The rows [0, band_whole_rows()) clear_above_band() clears in every one of the band's
// columns: the rows above the line at both of its ends (the line is straight); 0 for a band
// with no columns.
[[nodiscard]] int band_whole_rows(const ObstacleBand& band, int width, int height,
                                  std::int32_t margin_px) noexcept;
// Whether the camera already sees what a sonar cone's echo came from: in at least
// min_columns of the band's columns, the mask (255 floor) has a non-floor pixel within rows
// [line - margin_px - rows_above, line + rows_below] of the band's line, i.e. an obstacle
// whose base lies at the echo's range. An echo is the nearest reflector in the cone, and
// the band's line is that range on the floor; an obstacle the mask shows standing there is
// the reflector. The band then has nothing to add: the obstacle is in the mask already, and
// the rest of the cone's columns above the line are floor beside or behind it that the
// mask has right (the cone is 15 to 30 degrees wide, the obstacle often a part of it).
// When no column shows one, the reflector is invisible to the camera (floor-coloured) and
// the band clears the cone as before. Empty or off-image bands explain nothing.
[[nodiscard]] bool mask_explains_band(const ConstPlaneView& mask, const ObstacleBand& band,
                                      std::int32_t margin_px, std::int32_t rows_above,
                                      std::int32_t rows_below, std::int32_t min_columns) noexcept;
// tanh(t) for t = i / 32, i = 0..255 (t up to 8, where tanh is 1 to 8 digits), in Q8: the
// eq. 2 lookup table.
[[nodiscard]] const std::array<std::uint8_t, 256>& tanh_q8_table() noexcept;
// gain_q8 scales the confidence (256: as eq. 2; less: a weaker seed).
void seed_below_line(const PlaneView& weight, const BaseLine& line, std::int32_t scale_px,
                     std::uint32_t gain_q8 = 256) noexcept;

// Ground feature points from the motion lane (Gittoes & Green III.A-B: regions around the
// features on the ground are known floor): a full-weight disc of radius_px around each.
struct ImagePoint {
  std::int32_t x = 0;
  std::int32_t y = 0;
};
void seed_points(const PlaneView& weight, std::span<const ImagePoint> points,
                 std::int32_t radius_px) noexcept;

}  // namespace ge::vision
