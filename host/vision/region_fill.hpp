#pragma once
// Scanline region filling with a preallocated span stack (no allocation per frame).
//
// - grow_similar: Gittoes & Green III.D, "a flood fill is performed at the screen location
//   of each feature point that has been determined to be located on the ground plane", so
//   anomalously coloured floor such as tape is not an obstacle. A pixel joins when its Y, U
//   and V are each within a tolerance of the seed pixel's (not of its neighbour's, so the
//   fill cannot creep along a gradient into a wall).
// - keep_connected: keeps only the floor that is 4-connected to a seed, so floor-coloured
//   patches elsewhere (a wall, a reflection) are not floor.

#include <cstdint>
#include <cstring>
#include <span>
#include <utility>
#include <vector>

#include "host/vision/floor_seeds.hpp"
#include "host/vision/image.hpp"
#include "host/vision/simd_dispatch.hpp"

namespace ge::vision {

struct ColourTolerance {
  std::uint8_t luma = 24;
  std::uint8_t chroma = 10;
};

// |a - b| of two channel values (the fills' colour test).
GE_INLINE std::uint8_t abs_diff(std::uint8_t a, std::uint8_t b) noexcept {
  return static_cast<std::uint8_t>(a > b ? a - b : b - a);
}

// The start of the run of non-zero bytes that holds x (row[x] non-zero): the smallest
// l <= x with row[l..x] all non-zero, eight bytes a word where the run is all 0xFF (the
// fills' flag rows hold 0 or 255).
GE_INLINE int start_of_set_run(const std::uint8_t* row, int x) noexcept {
  while (x >= 8) {
    std::uint64_t word;
    std::memcpy(&word, row + x - 8, 8);
    if (word != ~std::uint64_t{0}) break;
    x -= 8;
  }
  while (x > 0 && row[x - 1] != 0) --x;
  return x;
}

class RegionFiller {
 public:
  // Start-up: sizes the span stack for a width x height image.
  RegionFiller(int width, int height);

  // Sets out to 255 on every pixel 4-connected to seed whose colour is within tol of the
  // seed's; at most max_pixels are added. visited is scratch (same size), cleared by the
  // caller once per frame (all zero), and marks pixels already examined by any call.
  // Returns the number of pixels added.
  std::uint32_t grow_similar(const ConstPlaneView& y, const ConstPlaneView& u,
                             const ConstPlaneView& v, ImagePoint seed, ColourTolerance tol,
                             std::uint32_t max_pixels, const PlaneView& visited,
                             const PlaneView& out) noexcept;

  // out = the pixels of mask (non-zero) 4-connected to a pixel where seeds >= min_seed.
  // out must not alias mask. A mask larger than the constructor's size is refused: out is
  // cleared, overflowed() is set and 0 returned. Returns the number of pixels kept. Done on runs,
  // not pixels: each row's runs of floor are found with word-wide scans, runs that overlap between
  // neighbouring rows are joined (union-find), and the components holding a seed are
  // written out, so the cost is one pass over the mask plus a little per run.
  // seed_rows: a caller that knows seeds to be zero outside rows [first, last) says so, and
  // the seeds of the other rows are not read.
  std::uint32_t keep_connected(const ConstPlaneView& mask, const ConstPlaneView& seeds,
                               std::uint8_t min_seed, const PlaneView& out,
                               std::pair<int, int> seed_rows = {0, 1 << 30}) noexcept;

  // True if the last call ran out of stack (the region was left incomplete, never overrun).
  [[nodiscard]] bool overflowed() const noexcept { return overflowed_; }

 private:
  struct Span {
    std::int16_t x0, x1, y;
  };
  template <typename RowOf, typename Mark>
  std::uint32_t fill(int sx, int sy, int w, int h, RowOf&& row_of, Mark&& mark,
                     std::uint32_t max_pixels) noexcept;

  struct Run {
    std::int16_t x0, x1;  // inclusive
  };
  [[nodiscard]] std::uint32_t find(std::uint32_t i) noexcept;

  int width_;
  int height_;
  std::vector<Span> stack_;
  std::vector<Run> runs_;                 // all runs of the image, row by row
  std::vector<std::uint32_t> row_start_;  // index of each row's first run (+ one past the end)
  std::vector<std::uint32_t> parent_;     // union-find over runs
  std::vector<std::uint8_t> seeded_;      // per root: the component holds a seed
  std::vector<std::uint8_t> match_;       // grow_similar: per pixel, still inside the fill
  std::vector<std::uint8_t> row_ready_;   // grow_similar: per row, match_ computed
  bool overflowed_ = false;
};

}  // namespace ge::vision
