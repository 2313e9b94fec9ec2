#pragma once
// The camera's view of the floor as robot-frame grid cells (Gittoes & Green III.E: "for
// each of these cells, a mask is computed that reveals just the area of the obstacle mask
// covered by the cell ... if the number of obstacle pixels is greater than a certain
// threshold (25%), then the cell is considered occupied").
//
// Start-up: every pixel of the working resolution is back-projected to the floor
// (floor_backprojection.hpp) and assigned the robot-frame cell it lands in, or none (above
// the horizon, or a cell whose centre lies beyond the trusted range). Pixels of one row
// that fall in one cell form a run; the table is the list of runs in image order.
// Per frame: the floor mask's obstacle pixels are counted per run (a byte sum the compiler
// vectorises) and added to their cell; a cell with at least min_cell_pixels visible pixels
// gets its obstacle fraction of them (Q8), the others stay unknown. Integer only, no
// allocation.
//
// Occlusion: the mask says "not floor", not where the obstacle stands, and an obstacle's
// face projected as if on the floor lands behind its base (the inverse-perspective shadow).
// So per image column the base is the lowest obstacle pixel with another obstacle pixel just
// above it (one noisy pixel does not count). Pixels below the base count as usual; from the
// base up, pixels count while their floor projection is within occlusion_band_mm beyond the
// base's (a row count per base row, measured at start-up along the optical axis' column: exact
// without roll); everything above that band is occluded and counts neither as obstacle nor as
// a pixel. A column without a base is seen to the top. Floor seen over the top of an
// obstacle is not used either: it cannot be told from a floor-coloured part of the obstacle.

#include <cstdint>
#include <vector>

#include "host/mapping/grid_types.hpp"
#include "host/vision/ground_projection.hpp"
#include "host/vision/image.hpp"

namespace ge::mapping {

// One frame's camera cells. Cell (col, row) covers robot-frame x in
// [x0_mm + col * cell_mm, + cell_mm) and y in [y0_mm + row * cell_mm, + cell_mm).
struct CameraObservation {
  static constexpr std::uint16_t kUnknown = 0xFFFF;  // fraction_q8 of a cell not judged
  std::int32_t cols = 0, rows = 0, cell_mm = 0;
  std::int32_t x0_mm = 0, y0_mm = 0;
  // Obstacle pixels / pixels, Q8 (256 = all obstacle), or kUnknown. Sized at start-up.
  std::vector<std::uint16_t> fraction_q8;
  std::vector<std::uint16_t> obstacle_pixels;  // this frame's counts of visible obstacle pixels
  std::vector<std::uint16_t> visible_pixels;   // this frame's counts of pixels not occluded
  // Per image column, this frame's first row not occluded (0: the whole column is seen).
  std::vector<std::uint16_t> first_visible_row;
  std::vector<std::uint8_t> occlusion_scratch;  // observe()'s working bytes: width + height

  [[nodiscard]] std::uint16_t at(std::int32_t col, std::int32_t row) const noexcept {
    if (col < 0 || row < 0 || col >= cols || row >= rows) return kUnknown;
    return fraction_q8[static_cast<std::size_t>(row) * static_cast<std::size_t>(cols) +
                       static_cast<std::size_t>(col)];
  }
  // The cell that holds robot-frame point (x, y) judged this frame.
  [[nodiscard]] bool seen_at(std::int32_t x_mm, std::int32_t y_mm) const noexcept;
  void clear() noexcept;  // every cell unknown (a frame without a floor model)
};

class CameraCellProjector {
 public:
  struct Run {
    std::uint16_t y, x0, length, cell;
  };

  // geometry at the working resolution (width x height). Throws std::invalid_argument
  // when no pixel sees the floor within the trusted range, or the grid config is invalid
  // (also a negative occlusion_band_mm, or a cell of more than 65535 pixels).
  CameraCellProjector(const vision::CameraGeometry& geometry, int width, int height,
                      const GridConfig& config);

  // A CameraObservation sized for this projector (start-up: allocates).
  [[nodiscard]] CameraObservation make_observation() const;

  // mask: 255 floor, 0 not floor (values >= 128 count as floor), width x height.
  // False (and out cleared) when the mask has another size; false when out was not made by
  // this projector's make_observation.
  [[nodiscard]] bool observe(vision::ConstPlaneView mask, CameraObservation& out) const noexcept;

  [[nodiscard]] const std::vector<Run>& runs() const noexcept { return runs_; }
  // Pixel centres per cell (row-major as CameraObservation), before occlusion.
  [[nodiscard]] const std::vector<std::uint16_t>& cell_pixels() const noexcept { return pixels_; }
  [[nodiscard]] std::int32_t cols() const noexcept { return cols_; }
  [[nodiscard]] std::int32_t rows() const noexcept { return rows_; }
  [[nodiscard]] std::int32_t x0_mm() const noexcept { return x0_mm_; }
  [[nodiscard]] std::int32_t y0_mm() const noexcept { return y0_mm_; }
  [[nodiscard]] int width() const noexcept { return width_; }
  [[nodiscard]] int height() const noexcept { return height_; }
  // For an obstacle base at image row y: the first row above it not occluded (the top of the
  // occlusion band).
  [[nodiscard]] int band_top_row(int y) const noexcept {
    return band_top_[static_cast<std::size_t>(y)];
  }

 private:
  int width_, height_;
  std::int32_t cell_mm_, min_pixels_;
  std::int32_t cols_ = 0, rows_ = 0, x0_mm_ = 0, y0_mm_ = 0;
  int run_y_min_ = 0, run_y_max_ = 0;  // image rows that hold runs
  std::vector<Run> runs_;
  std::vector<std::uint16_t> pixels_;
  std::vector<std::uint16_t> band_top_;        // per image row, see band_top_row()
  std::vector<std::uint32_t> reciprocal_q24_;  // by visible pixel count: 2^24 / n, 0 below min
};

}  // namespace ge::mapping
