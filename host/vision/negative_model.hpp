#pragma once
// A second class for the floor model: colours of pixels known NOT to be floor (above an
// ObstacleBand of floor_seeds.hpp; the segmenter samples above the seed lane's horizon
// band, which a calibrated camera and a flat floor give every frame, and around the motion
// lane's obstacle features, Gittoes & Green III.A), and the veto of
// the codes whose colour the known obstacle shows far more often than the floor does (a
// likelihood ratio; Gittoes & Green III.D classify by the floor's distribution alone, so a
// wall with a floor-like colour becomes floor wherever it touches the floor).
//
// The rule, per colour code (luma bin l, chroma bin c; the histograms' marginals, taken as
// independent): with F the floor model's Q16 distributions (HMMR eq. 5's blend) and N the
// negative sample's, the code is vetoed (score 0) when
//     N_c N_l >= 2^ratio_shift * F_c F_l   and   N_c N_l >= min_joint (Q32),
// i.e. an obstacle pixel is at least 2^ratio_shift times likelier to have that colour than a
// floor pixel. A floor-coloured obstacle shares the floor's bins at a similar share (ratio
// near 1) and vetoes nothing: the rule takes away only colours the floor seeds hardly show.
// In integers: (N_c N_l) >> ratio_shift >= F_c F_l, shares in Q16 (clamped to 65535), so
// the products are Q32 in 32 bits. `groundeye label` (no calibration, no horizon) has no
// negative sample: the rule then changes nothing.

#include <cstdint>

#include "host/vision/floor_model.hpp"
#include "host/vision/floor_seeds.hpp"

namespace ge::vision {

// The pixel row above which a band clears column x, as clear_above_band() does (rows
// 0 .. limit - 1 are above the line by more than margin_px), clamped to [0, height].
[[nodiscard]] int band_row_limit(const ObstacleBand& band, int x, std::int32_t margin_px,
                                 int height) noexcept;

// Adds every step-th pixel of every step-th row in the band's columns above its line (by
// more than margin_px) to hist with weight 255.
void accumulate_above_band(const CodePlaneView& codes, const ObstacleBand& band,
                           std::int32_t margin_px, FloorHistogram& hist, int step) noexcept;

// Chosen on `groundeye sim --trials 20 --no-navigation --no-distance`, seeds 3 / 11, the
// horizon as the negative sample (mean Tanimoto / false obstacle rate; without the veto
// 0.8681 / 0.9270, 0.0761 / 0.0576): ratio 4, 8, 32 (min_joint 1/256): 0.8707 / 0.9314,
// 0.8703 / 0.9325, 0.8687 / 0.9329, false obstacle 0.0821 / 0.0610, 0.0777 / 0.0597,
// 0.0769 / 0.0589; at ratio 8, min_joint 1/1024, 1/256, 1/64, 1/16, 1/4: mean Tanimoto
// 0.8704 / 0.9332, 0.8706 / 0.9333, 0.8704 / 0.9331, 0.8707 / 0.9334, 0.8696 / 0.9328, false
// obstacle 0.0777 / 0.0592, 0.0775 / 0.0591, 0.0771 / 0.0591, 0.0767 / 0.0586, 0.0763 /
// 0.0580. 1/16: only colours that make up a real part of the known obstacle veto. Ratio 16
// at 1/16: 0.8689 / 0.9334, false obstacle 0.0765 / 0.0583 (seed 3 loses the gain).
// With the sample at step 4 (floor_segmenter.hpp), ratio 8 at 1/16: 0.8711 / 0.9334.
struct NegativeRule {
  std::uint32_t min_total = 255 * 64;      // fewer than 64 samples: no veto
  int ratio_shift = 3;                     // likelihood ratio 8
  std::uint32_t min_joint_q32 = 1U << 28;  // N_c N_l >= 1/16
};

// Zeroes the model's per-code scores (FloorModel::score()) for the vetoed codes. A model
// that is not valid, or a negative sample below rule.min_total, is left alone. Returns the
// number of vetoed codes.
std::uint32_t veto_codes(FloorModel& model, const FloorHistogram& negative,
                         const NegativeRule& rule) noexcept;

}  // namespace ge::vision
