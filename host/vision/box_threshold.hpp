#pragma once
// Local mean of the floor score before the threshold: the classification of III.D judges
// each pixel's colour alone, and a floor with grain (carpet, parquet, two-tone tiles, camera
// noise, a real floor's texture) puts a share of its pixels in thin bins of the floor's
// distribution, where they fall under the threshold and leave speckle and holes that the
// 3 x 3 opening and closing only partly mend. Averaging the Q8 score over a small window
// before the threshold is the usual remedy for pixel-wise colour classifiers (a box filter
// of the likelihood, as a smoothing prior over neighbours): a pixel is floor when the mean
// score of its (2r + 1) x (2r + 1) neighbourhood reaches the threshold. The image border is
// replicated (the window is clamped into the image by repeating the edge row and column).
//
// Integer arithmetic: sums of up to 81 bytes (r <= 4) fit uint16; the test is
// sum >= t * (2r + 1)^2, exact (no rounding), so the float reference agrees bit for bit.

#include <cstdint>
#include <span>

#include "host/vision/image.hpp"

namespace ge::vision {

inline constexpr int kBoxMaxRadius = 4;

// Scratch the kernel needs for an image width wide: column sums with r pads each side.
[[nodiscard]] constexpr std::size_t box_threshold_scratch(int width) noexcept {
  return static_cast<std::size_t>(width) + 2 * kBoxMaxRadius;
}

// dst = 255 where the mean of src over the clamped (2r + 1)^2 window is >= t and the pixel's
// own src value is >= min_own, else 0 (min_own 0: the mean alone; the segmenter's floor
// needs some score of its own, SegmenterParams::min_own_score, tested here so the scores
// are read once). radius in 0..kBoxMaxRadius (0: a plain threshold). scratch holds at least
// box_threshold_scratch(src.width) values. src and dst must not overlap.
void box_mean_threshold(const ConstPlaneView& src, int radius, std::uint8_t t, const PlaneView& dst,
                        std::span<std::uint16_t> scratch, std::uint8_t min_own = 0) noexcept;

}  // namespace ge::vision
