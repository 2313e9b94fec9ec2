#pragma once
// Decal fill: Gittoes & Green III.D flood-fill the anomalously coloured floor under a ground
// feature point (tape, paper, a dark tile) so that it does not read as an obstacle. A ground
// point can be wrong, though (a feature tracked onto the foot of a box, a stale point after
// the robot moved), and an unchecked fill then paints a whole obstacle face as floor. So the
// region grown from the point is a candidate that is kept only if it looks like something
// lying flat on the floor:
//   - it is small: at most max_pixels (a larger candidate is dropped whole, not cut off);
//   - it is enclosed by floor: a flat patch on the floor is seen with floor all round it,
//     while an obstacle standing on the floor shows, above it in the image, what is behind
//     it (a wall, another obstacle) rather than floor. Of the pixels that border the region
//     (4-neighbours outside it, inside the image), at least min_enclosed_q8 / 256 must be
//     floor in the mask, and of those directly above it at least min_top_enclosed_q8 / 256.
//     The image border counts neither way (a patch may run out of the view).
//   - unless the point cannot be a wrong one (the foot test): the motion lane's ground test
//     (Gittoes & Green III.A; host/app/sim_ground_features.hpp) passes an obstacle's
//     feature only below H e / (B + e), H the camera's height, B the baseline, e the test's
//     threshold. A ray at row r below the horizon row r_h meets the floor at about
//     D(r) = H f / (r - r_h) (small angles), so a vertical face whose foot is the candidate's
//     lowest row b in the point's column meets the ray of the point's row s at height
//     H (1 - D(b) / D(s)) = H (b - s) / (b - r_h). A wrong point therefore lies within
//     (b - s) < e / (B + e) (b - r_h) rows of the bottom of its candidate (e / (B + e) =
//     40 / 340: 30 / 256). A point with at most foot_q8 / 256 (b - r_h) candidate rows below
//     it and more above is judged by the enclosure shares above; any other point is judged
//     by the open shares (0: none, the paper's plain fill), so a sheet or a floor covering
//     that runs out of the view or under furniture is kept when a point lies inside it.
//     Without a horizon (no calibration) or with foot_q8 = 0 every point is a possible foot.
// The region is the pixels 4-connected to the point that are not floor in the mask yet and
// whose Y, U and V are each within tol of the point's own (as RegionFiller::grow_similar:
// the seed's colour, not the neighbour's, so the region cannot creep along a gradient).
//
// Each candidate is judged once per frame: a later point inside it grows nothing. A dropped
// oversized candidate is judged as far as it was grown; a point in the part beyond grows the
// rest anew, and the dropped part then borders it as not floor. A carried decal (refill())
// does not grow into a candidate judged this frame either.
// Tried and dropped (session 18): judging it on its own kept point there instead (only the
// floor stopping it), as a point near a strip's lower edge is a possible foot and its
// rejection dropped the carry of a tape (`groundeye sim --trials 100 --seed 3` trial 56).
// `--trials 100 --no-navigation --no-distance` seeds 1 / 3: false obstacle 0.0279 / 0.0343
// -> 0.0274 / 0.0340, obstacle miss 0.0207 / 0.0231 -> 0.0207 / 0.0232; taped-floor.yaml
// false obstacle 0.0309 -> 0.0198; but floor-covering-change.yaml obstacle miss 0.0348 ->
// 0.0383 (its box was floor for 3 frames: the kept point's open verdict took what the fresh
// point's enclosure refused), and `scripts/trials` 90 of 99 + 91 of 98 against 91 + 91.
//
// Carrying a decal to the next frame (refill()): an accepted candidate reports a kept point
// (DecalResult::kept: its pixel nearest to its centroid, so the middle of a strip or sheet,
// a few pixels from every edge however it moves) and the colour it was grown with. Next
// frame refill() grows a candidate from there again with that colour (not the pixel's, so
// a decal carried over many frames cannot drift in colour) and judges it by the same rule;
// floor_segmenter.hpp decides how long a decal is carried.
//
// Per frame: begin_frame(), then fill() per point and refill() per carried decal. No allocation
// after construction; the cost is a few operations per candidate pixel and one vectorised
// membership test of each row the fill reaches, nothing per image pixel (labels carry a candidate
// id, so no plane is cleared per frame).

#include <algorithm>
#include <climits>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <vector>

#include "host/vision/floor_seeds.hpp"
#include "host/vision/image.hpp"
#include "host/vision/region_fill.hpp"

namespace ge::vision {

struct DecalRule {
  ColourTolerance tol;
  std::uint32_t max_pixels = 0;
  // Thresholds: see floor_segmenter.hpp (SegmenterParams), where the defaults are chosen.
  std::uint32_t min_enclosed_q8 = 192;
  std::uint32_t min_top_enclosed_q8 = 192;
  // The foot test (above): the horizon's row at the seed's column (kNoHorizon: none), the
  // share of the rows from it to the candidate's bottom within which the seed is a possible
  // foot (Q8; 0: always), and the shares that a seed that is not must meet.
  static constexpr std::int32_t kNoHorizon = INT32_MIN;
  std::int32_t horizon_row = kNoHorizon;
  std::uint32_t foot_q8 = 0;
  std::uint32_t open_enclosed_q8 = 0;
  std::uint32_t open_top_enclosed_q8 = 0;
  // The candidate is refused when it reaches a row above min_row (0: never). The thin bands'
  // fills (scan_thin_bands()) pass the row below the horizon band, and row 1 at least: what
  // lies flat on the floor is seen below the horizon, while a band that is the unlit face of
  // a leg or a box edge whose lit face reads as floor grows up to the top of the view.
  std::int32_t min_row = 0;
  // And when band_depth_q8 > 0, refused unless it is thin in every column it covers: its
  // rows there (from its top row t to its bottom row b in that column) satisfy
  // (b - t + 1) * 256 <= band_depth_q8 * (t - band_horizon_row), the rule by which
  // scan_thin_bands() found its start (a flat strip is thin all along; the non-floor part of
  // a floor-coloured box whose face reads as floor in places is not).
  std::uint32_t band_depth_q8 = 0;
  std::int32_t band_horizon_row = 0;
};

struct DecalColour {
  std::uint8_t y = 0, u = 0, v = 0;
};

struct DecalResult {
  std::uint32_t pixels = 0;        // size of the candidate (0: none grown)
  std::uint32_t border = 0;        // border pixels counted
  std::uint32_t border_floor = 0;  // of which floor
  std::uint32_t top = 0;           // border pixels directly above the region
  std::uint32_t top_floor = 0;     // of which floor
  bool too_large = false;
  bool too_high = false;   // reaches above DecalRule::min_row (refused; no border counted)
  bool too_thick = false;  // a column fails DecalRule::band_depth_q8 (refused; no border)
  bool foot = false;       // judged as a possible foot point (the enclosure shares)
  bool accepted = false;   // the candidate was written into the mask
  // When accepted: the region's pixel nearest to its centroid (squared distance to the
  // centroid rounded down, ties to the smaller row, then column) and the colour it was grown
  // with; refill() takes them next frame.
  ImagePoint kept;
  DecalColour colour;
};

// Thin bands: the decal fill's start points where no ground point lies (SegmenterParams::
// thin_band_depth_q8, floor_segmenter.hpp). Row r below the horizon row r_h sees the floor at
// D(r) = H f / (r - r_h) (small angles). A flat strip lying across a column from row b (its
// near edge, distance D) up to row t (its far edge, D + w) spans (b - t) / (t - r_h) = w / D
// of it; a face of height h standing at D spans up to the row whose ray passes over its top,
// which meets the floor at D H / (H - h): (b - t) / (t - r_h) = h / (H - h) however far it
// stands. So a run of non-floor rows with floor below and above it and
// (b - t + 1) * 256 <= depth_q8 * (t - r_h) lies flat, or is a face lower than
// H depth / (1 + depth) (depth = depth_q8 / 256; 39 mm for 38 at the stand-in's H = 300 mm,
// as low as what the motion lane's ground test passes as floor, 35 mm: host/app/
// sim_ground_features.hpp), or is the non-floor part of something whose rest reads as floor.
// Its middle is handed to DecalFiller::fill(), whose enclosure rule judges it (the caller
// passes no horizon, so the shares all round and above always apply), and whose candidate
// must stay below the horizon's rows (DecalRule::min_row: the unlit face of a leg whose lit
// face reads as floor is a band with "floor" above it too, but it rises past the horizon)
// and be thin in every column it covers (DecalRule::band_depth_q8).
// Per column x = column_step / 2, then every column_step columns, from the bottom row up to
// the rows just below the horizon (rows > r_h + 2; r_h is the horizon row floor(y) of the line
// at x, at least -1): a run [t, b] of mask == 0 rows counts when rows b + 1 and b + 2 are floor
// and rows t - 1 and t - 2 are floor below the horizon rows (t - 2 > r_h + 1). A run that
// reaches the bottom two rows (the robot's own foot of the view: nothing below it to tell a
// strip from a face) ends the column, so does a run without two floor rows above it; a run
// without two floor rows below it is passed over. on_band(p) is called with
// p = (x, (t + b) / 2) for each band until max_points were found, columns left to right and
// each bottom up; the caller may change mask in between (an accepted fill makes the band
// floor; the scan reads the mask as it is then). No allocation: scratch
// (thin_band_scratch_size() entries; a smaller one makes the scan jump nothing) holds, per
// block of kThinBandBlock columns and per row, the nearest row at or above it that is not
// floor across the block, and the nearest that is not obstacle across it, made by one pass
// over the mask before the scan, so a column jumps over the rows that are floor across its
// block (a fill only makes floor: they stay so) or, until the first band is handed out
// (after which a fill may have changed them), obstacle across it. Blocks rather than whole
// rows: an obstacle in one part of the view leaves the other columns' rows jumpable.
// The scan cost 8 us a 320 x 240 frame of tests/bench without the jumps, about 5 us with
// jumps over whole rows; a row at a time with a state per column was slower still (22 us: a
// branch per column per row). The whole segmentation (ge_bench_segmentation .../1, three
// runs of 5 repetitions each, medians): 51.5 / 51.4 / 51.5 us at 320 x 240 with whole rows,
// 51.5 / 51.3 / 50.8 with blocks of 32 columns, 50.3 / 50.0 / 49.7 with blocks of 64 (its
// words per block are one test per row of the pre-pass, which costs more than the walk),
// and 44.4-46.1 without the thin bands; at 640 x 480, 164-170, 164-177, 160 and 140-155.
inline constexpr int kThinBandBlock = 64;
[[nodiscard]] constexpr std::size_t thin_band_scratch_size(int width, int height) noexcept {
  if (width <= 0 || height <= 0) return 0;
  const int blocks = (width + kThinBandBlock - 1) / kThinBandBlock;
  return 2 * static_cast<std::size_t>(blocks) * static_cast<std::size_t>(height);
}
template <class OnBand>
void scan_thin_bands(const ConstPlaneView& mask, const BaseLine& horizon, std::uint32_t depth_q8,
                     int column_step, int max_points, std::span<std::int16_t> scratch,
                     OnBand&& on_band) noexcept {
  if (column_step <= 0 || max_points <= 0) return;
  const int h = mask.height;
  const int w = mask.width;
  const int blocks = (w + kThinBandBlock - 1) / kThinBandBlock;
  const bool jumps = scratch.size() >= thin_band_scratch_size(w, h) && h > 0;
  // Block k's rows: not_floor_above[k * h + r], then not_obstacle_above[k * h + r].
  std::int16_t* const not_floor_above = scratch.data();
  std::int16_t* const not_obstacle_above =
      jumps ? scratch.data() + static_cast<std::size_t>(blocks) * static_cast<std::size_t>(h)
            : nullptr;
  auto clamped_row = [&horizon, h](int x) {
    return static_cast<int>(std::clamp<std::int64_t>(BandLineRows(horizon, x).row(), -1, h));
  };
  if (jumps) {
    // Only the rows below every column's horizon rows are read (the line's rows are extreme
    // at its ends); the row above them counts as neither, which ends a jump there as the
    // horizon would.
    const int from = std::clamp(std::min(clamped_row(0), clamped_row(w - 1)) + 3, 0, h);
    for (int r = from; r < h; ++r) {
      const std::uint8_t* const row = mask.row(r);
      for (int k = 0; k < blocks; ++k) {
        const int x0 = k * kThinBandBlock;
        const int n = std::min(w - x0, kThinBandBlock);
        // Floor across the block: every byte 255 (the mask's floor value; a block of other
        // non-zero values is not jumped, which is only slower). Obstacle across it: all 0.
        // A full block in 64-bit words: no byte reductions.
        bool floor_across = true, obstacle_across = true;
        if (n == kThinBandBlock) {
          std::uint64_t all = ~std::uint64_t{0}, any = 0;
          for (int i = 0; i < kThinBandBlock; i += 8) {
            std::uint64_t word;
            std::memcpy(&word, row + x0 + i, sizeof word);
            all &= word;
            any |= word;
          }
          floor_across = all == ~std::uint64_t{0};
          obstacle_across = any == 0;
        } else {
          for (int x = x0; x < x0 + n; ++x) {
            floor_across = floor_across && row[x] == 255;
            obstacle_across = obstacle_across && row[x] == 0;
          }
        }
        const std::size_t at =
            static_cast<std::size_t>(k) * static_cast<std::size_t>(h) + static_cast<std::size_t>(r);
        const auto here = static_cast<std::int16_t>(r);
        const std::int16_t above_floor =
            r == from ? static_cast<std::int16_t>(r - 1) : not_floor_above[at - 1];
        const std::int16_t above_obstacle =
            r == from ? static_cast<std::int16_t>(r - 1) : not_obstacle_above[at - 1];
        not_floor_above[at] = floor_across ? above_floor : here;
        not_obstacle_above[at] = obstacle_across ? above_obstacle : here;
      }
    }
  }
  bool obstacle_jumps = jumps;
  int found = 0;
  for (int x = column_step / 2; x < w && found < max_points; x += column_step) {
    // A horizon above the image counts as row -1 (stricter: t - r_h is smaller), so that
    // every row read lies in the image.
    const int rh = clamped_row(x);
    auto floor_at = [&mask, x](int row) noexcept { return mask.row(row)[x] != 0; };
    const std::size_t block =
        jumps ? static_cast<std::size_t>(x / kThinBandBlock) * static_cast<std::size_t>(h) : 0;
    const std::int16_t* const floor_jump = jumps ? not_floor_above + block : nullptr;
    const std::int16_t* const obstacle_jump = jumps ? not_obstacle_above + block : nullptr;
    int row = h - 1;
    while (row > rh + 2 && row > 1 && found < max_points) {
      // Up over floor rows (a row floor all across in one jump: to -1 when all above are).
      while (row > rh + 2) {
        if (jumps && floor_jump[row] < row) {
          row = floor_jump[row];
        } else if (floor_at(row)) {
          --row;
        } else {
          break;
        }
      }
      const int b = row;
      if (b >= h - 2 || b <= rh + 2) break;
      const bool floor_below = floor_at(b + 1) && floor_at(b + 2);
      // Up over the run's rows (a row obstacle all across in one jump, while no band has been
      // handed out).
      while (row > rh + 2) {
        if (obstacle_jumps && obstacle_jump[row] < row) {
          row = obstacle_jump[row];
        } else if (!floor_at(row)) {
          --row;
        } else {
          break;
        }
      }
      if (!floor_below) continue;
      const int t = row + 1;
      if (row <= rh + 2 || !floor_at(row - 1)) break;
      if (static_cast<std::int64_t>(b - t + 1) * 256 <=
          static_cast<std::int64_t>(depth_q8) * (t - rh)) {
        on_band(ImagePoint{x, (t + b) / 2});
        obstacle_jumps = false;
        ++found;
      }
    }
  }
}

class DecalFiller {
 public:
  // Start-up: sizes the label plane and the span lists for a width x height image.
  DecalFiller(int width, int height);

  // Starts a frame: candidates of earlier frames are forgotten.
  void begin_frame() noexcept;

  // Grows the candidate under seed and, if it passes the rule, sets it to 255 in mask. A seed
  // outside the image, on floor already, or inside a candidate already judged this frame
  // grows nothing.
  DecalResult fill(const ConstPlaneView& y, const ConstPlaneView& u, const ConstPlaneView& v,
                   ImagePoint seed, const DecalRule& rule, const PlaneView& mask) noexcept;

  // A carried decal: the candidate of the pixels within rule.tol of colour (not of the pixel
  // under the point), grown from the first pixel of the column through point, probed at rows
  // point.y, +1, -1, ..., +probe_rows, -probe_rows (the image moves a few rows a frame),
  // that is a member (not floor, not judged this frame, within tol of colour); judged as
  // fill(). No member pixel there: grows nothing.
  DecalResult refill(const ConstPlaneView& y, const ConstPlaneView& u, const ConstPlaneView& v,
                     ImagePoint point, DecalColour colour, int probe_rows, const DecalRule& rule,
                     const PlaneView& mask) noexcept;

 private:
  struct Span {
    std::int16_t x0, x1, y;
  };
  [[nodiscard]] std::uint8_t* label_row(int row) noexcept {
    return label_.data() + static_cast<std::size_t>(row) * static_cast<std::size_t>(width_);
  }

  DecalResult grow(const ConstPlaneView& y, const ConstPlaneView& u, const ConstPlaneView& v,
                   ImagePoint seed, DecalColour colour, const DecalRule& rule,
                   const PlaneView& mask) noexcept;

  int width_;
  int height_;
  std::vector<std::uint8_t> label_;  // candidate id per pixel (0: none)
  std::vector<Span> stack_;
  std::vector<Span> region_;  // the current candidate's spans
  // During a fill(): per pixel, still a member candidate (255) or not (0), computed a row at
  // a time when the fill first reaches the row (row_ready_), cleared as spans are labelled.
  std::vector<std::uint8_t> match_;
  std::vector<std::uint8_t> row_ready_;
  // The candidate's top and bottom row per column (DecalRule::band_depth_q8), set only over
  // the columns its spans cover.
  std::vector<std::int16_t> col_top_;
  std::vector<std::int16_t> col_bottom_;
  std::uint8_t frame_first_ = 1;  // first candidate id of this frame
  std::uint8_t next_ = 1;         // id of the next candidate
};

}  // namespace ge::vision
