#pragma once
// The appearance model of the floor: histograms of chroma and luma of the pixels known to be
// floor (Gittoes & Green III.C), blended with the previous frame's model (HMMR eq. 5), and
// the per-pixel rule that says whether a colour lies well inside that distribution (III.D).
//
// Colour space: the camera's own opponent space, Y (luma) and U, V (chroma), at working
// resolution. Chroma direction plays the part of hue and chroma magnitude against luma the
// part of saturation, without a division per pixel. Pixels with low saturation or low
// intensity are "colourless" (Lin et al. IV.A: saturation < 0.1 or intensity <= 0.1): their
// chroma is noise, so they all share one chroma bin and are judged by luma alone against the
// share of colourless pixels in the floor seeds (Gittoes & Green III.C leave low-saturation
// pixels out of the hue histogram for the same reason).
//
// Fixed point throughout: histogram weights are the seeds' Q8 confidences, distributions are
// Q16 (a distribution sums to 65536), scores are Q8 (255 = the most floor-like colour).

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "host/vision/floor_seeds.hpp"
#include "host/vision/image.hpp"

namespace ge::vision {

inline constexpr int kChromaShift = 3;                     // U >> 3, V >> 3: 32 levels each
inline constexpr int kChromaLevels = 256 >> kChromaShift;  // 32
inline constexpr int kColourlessBin = kChromaLevels * kChromaLevels;  // 1024
inline constexpr int kChromaBins = kColourlessBin + 1;
inline constexpr int kLumaShift = 3;
inline constexpr int kLumaBins = 256 >> kLumaShift;  // 32

// Lin et al. IV.A: intensity <= 0.1 of full scale.
inline constexpr int kColourlessMaxLuma = 25;
// Saturation < 0.1: HSV saturation is (max - min) / max, and for YUV input max - min is about
// three times the larger chroma offset, so saturation < 0.1 is 30 * chroma < luma.
inline constexpr int kColourlessChromaFactor = 30;

[[nodiscard]] constexpr int abs_diff_128(int c) noexcept {
  return c >= 128 ? c - 128 : 128 - c;
}

// The chroma bin of a pixel. The colourless test is made on the centre of the pixel's
// (Y, U, V) cell (8 levels wide in each), so the bin depends on Y >> 3, U >> 3, V >> 3 only
// and the whole rule fits one lookup table indexed by colour_code() (FloorModel::score()).
// Chroma magnitude of the centre of chroma cell j = (U >> 3) << 5 | (V >> 3).
[[nodiscard]] constexpr int cell_chroma(int j) noexcept {
  const int du = abs_diff_128(((j >> 5) << kChromaShift) + 4);
  const int dv = abs_diff_128(((j & 31) << kChromaShift) + 4);
  return du > dv ? du : dv;
}
[[nodiscard]] constexpr bool colourless_cell(int yq, int j) noexcept {
  const int yc = (yq << kLumaShift) + 4;
  return yc <= kColourlessMaxLuma || kColourlessChromaFactor * cell_chroma(j) < yc;
}
[[nodiscard]] constexpr int chroma_bin(int y, int u, int v) noexcept {
  const int j = ((u >> kChromaShift) << 5) | (v >> kChromaShift);
  return colourless_cell(y >> kLumaShift, j) ? kColourlessBin : j;
}
[[nodiscard]] constexpr int cell_index(int y, int u, int v) noexcept {
  return ((y >> kLumaShift) << 10) | ((u >> kChromaShift) << 5) | (v >> kChromaShift);
}
inline constexpr int kCells = 32 * 32 * 32;
[[nodiscard]] constexpr int luma_bin(int y) noexcept {
  return y >> kLumaShift;
}

// The colour code of a pixel: its luma bin and its chroma bin (the colourless test folded
// in), (luma_bin << 11) | chroma_bin, chroma_bin in 0..1024. Both histogram passes and the
// classification take their bins from it with a mask and a shift, no look-up, so the
// segmenter computes it once per frame into a uint16 plane (colour_codes()).
inline constexpr int kCodeChromaBits = 11;
inline constexpr int kCodes = kLumaBins << kCodeChromaBits;  // 65536, 1025 of 2048 used per row
[[nodiscard]] constexpr int colour_code(int y, int u, int v) noexcept {
  return (luma_bin(y) << kCodeChromaBits) | chroma_bin(y, u, v);
}
[[nodiscard]] constexpr int code_chroma_bin(int code) noexcept {
  return code & ((1 << kCodeChromaBits) - 1);
}
[[nodiscard]] constexpr int code_luma_bin(int code) noexcept {
  return code >> kCodeChromaBits;
}

// A plane of colour codes, rows of width codes stride codes apart.
struct CodePlaneView {
  std::uint16_t* data = nullptr;
  int width = 0;
  int height = 0;
  int stride = 0;  // codes from one row to the next
  [[nodiscard]] std::uint16_t* row(int y) const noexcept {
    return data + static_cast<std::ptrdiff_t>(y) * stride;
  }
};

// colour_code() of every pixel (vectorised arithmetic, no table).
void colour_codes(const ConstPlaneView& y, const ConstPlaneView& u, const ConstPlaneView& v,
                  const CodePlaneView& codes) noexcept;

// Sums of seed weights per bin, before normalisation.
struct FloorHistogram {
  std::array<std::uint32_t, kChromaBins> chroma{};
  std::array<std::uint32_t, kLumaBins> luma{};
  std::uint64_t total = 0;  // sum of weights
  void clear() noexcept {
    chroma.fill(0);
    luma.fill(0);
    total = 0;
  }
};

// floor(n / d) without a division per value: inv = floor(2^shift / d), computed once for
// many n. The estimate (n * inv) >> shift is low by less than 1 + n / 2^shift, and the
// correction steps make it exact, provided n * inv fits 64 bits (the caller's bound).
[[nodiscard]] constexpr std::uint32_t reciprocal_div(std::uint64_t n, std::uint64_t d,
                                                     std::uint64_t inv, int shift) noexcept {
  std::uint64_t q = (n * inv) >> shift;
  while ((q + 1) * d <= n) ++q;
  return static_cast<std::uint32_t>(q);
}

// Adds every pixel whose seed weight is non-zero, weighted by it (HMMR eq. 4: the expected
// floor appearance is the confidence-weighted mean over the image). step > 1 samples every
// step-th pixel of every step-th row, for large regions whose distribution is all we need.
void accumulate_floor_histogram(const ConstPlaneView& y, const ConstPlaneView& u,
                                const ConstPlaneView& v, const ConstPlaneView& seed_weight,
                                FloorHistogram& hist, int step = 1) noexcept;
// The same from the frame's colour codes (colour_codes()): the same sums.
void accumulate_floor_histogram(const CodePlaneView& codes, const ConstPlaneView& seed_weight,
                                FloorHistogram& hist, int step = 1) noexcept;

// The histogram passes' working copies (consecutive samples of a uniform floor fall in the
// same bin, and one table would make every add wait for the previous one's store: samples
// rotate over kHistogramCopies tables, summed at the end). All zero between calls: a pass
// clears each entry as it sums it, so a caller that keeps one (the segmenter) saves clearing
// 17 KB per pass. Start-up: value-initialised.
inline constexpr int kHistogramCopies = 4;
struct HistogramCopies {
  std::uint32_t chroma[kHistogramCopies][kChromaBins];
  std::uint32_t luma[kHistogramCopies][kLumaBins];
};
// accumulate_floor_histogram() with the caller's copies (all zero, and left all zero).
void accumulate_floor_histogram(const CodePlaneView& codes, const ConstPlaneView& seed_weight,
                                FloorHistogram& hist, int step, HistogramCopies& copies) noexcept;

// The histogram of the ground points' mode (FloorModel::update()): the pixels of the discs
// of radius_px around the points (seed_points(), floor_seeds.hpp), weight 255, a pixel in two
// discs counted twice, but only the pixels whose chroma bin at least min_support points
// support (0: every disc pixel). A point supports the chroma bins next to (3 x 3 in the
// (U, V) grid, as the model's smoothing; the colourless bin alone) its disc's most common
// chroma bin (ties: the lowest bin). One point on a wrong place (a feature low on an
// obstacle's face that passed the ground test) then brings in no colour of its own: a colour
// needs min_support points that agree, where a floor covering that the motion lane sees
// holds several a frame. Points whose disc lies off the image support nothing. At most
// kMaxSupportPoints points are used. The segmenter also samples the obstacle features' discs
// into the negative sample with it (min_support 0).
inline constexpr std::size_t kMaxSupportPoints = 64;
void accumulate_point_histogram(const CodePlaneView& codes, std::span<const ImagePoint> points,
                                std::int32_t radius_px, int min_support,
                                FloorHistogram& hist) noexcept;

struct FloorModelParams {
  std::uint32_t alpha_q8 = 192;              // HMMR eq. 5: alpha = 0.75, current frame's share
  std::uint32_t min_seed_weight = 255 * 12;  // fewer than ~12 full-weight samples: no model
  // A colour is floor when both its chroma score and its luma score reach this (about 12.5%
  // of the density of the most floor-like bin). Chosen with the decal fill and the levelled
  // base line (floor_segmenter.hpp) on `groundeye sim --trials 20` seeds 3 and 11 from 24,
  // 32, 40 and 48: mean Tanimoto 0.833/0.908, 0.849/0.910, 0.846/0.903, 0.843/0.896; on the
  // default world 32 gives 0.945 and 48 0.920. Those stages reject the wrong floor that a
  // lower threshold lets in at the edges of the floor's distribution (textured floors'
  // second tone, the far floor under a light gradient), so the rule can be wider.
  // The segmenter applies it to the 3 x 3 mean of the scores (box_threshold.hpp), which
  // averages out grain, so it can be stricter there: on the same runs, 32, 40, 48 and 56 on
  // the mean gave mean Tanimoto 0.865/0.927, 0.867/0.926, 0.868/0.924, 0.863/0.923 and
  // obstacle miss 0.133/0.104, 0.120/0.084, 0.105/0.062, 0.104/0.049; 48 is the first that
  // lowered the miss rate on both seeds against the per-pixel rule at 32 (0.112/0.090).
  // Lowered to 40 since the motion lane's obstacle features (their bands, joins and
  // negative sample) and the points' mode took over what the strict threshold guarded.
  // `groundeye sim --trials 100 --no-navigation --no-distance`, seeds 1 / 3 (pixel accuracy
  // / obstacle miss / false obstacle / mean Tanimoto / frames >= 0.9): 48: 0.9733 / 0.0194 /
  // 0.0300 / 0.9605 / 0.895 and 0.9675 / 0.0220 / 0.0376 / 0.9503 / 0.835; 40: 0.9743 /
  // 0.0207 / 0.0279 / 0.9619 / 0.899 and 0.9694 / 0.0231 / 0.0343 / 0.9530 / 0.845; 32:
  // 0.9753 / 0.0228 / 0.0256 / 0.9632 / 0.910 and 0.9704 / 0.0259 / 0.0314 / 0.9547 / 0.849;
  // 24 on seed 1: miss 0.0287, false obstacle 0.0228, Tanimoto 0.9633. `scripts/trials`
  // (goals, collision trials, median path ratio): seed 1 x 100: 48: 85 of 99, trial 0, 1.019;
  // 40: 88 of 99, trial 0, 1.018; 32: 88 of 99, trial 0, 1.020. Seeds 3 / 7 / 11 x 20 at 40:
  // 16 / 15 / 20 goals, no collision; at 32 seed 7 collides (trial 13: turning round a
  // 207 mm box) where 40 and 48 time out. The distance trials (metrics.json distance) are the
  // same at 32 and 48.
  std::uint8_t score_threshold = 40;
  // The seed memory's weight in the model (Q8): F_n = max(F_n, g M) bin by bin (SeedMemory).
  // On the runs of SegmenterParams::seed_memory_shift (beta 1/8), seeds 3 / 11, against
  // obstacle miss 0.0638 / 0.0161 without the memory: g = 1 gave mean Tanimoto 0.8977 /
  // 0.9442, false obstacle 0.0661 / 0.0486, miss 0.0688 / 0.0165; g = 3/4: 0.8983 / 0.9423,
  // 0.0660 / 0.0494, miss 0.0683 / 0.0196; g = 1/2: 0.8985 / 0.9400, 0.0672 / 0.0521, miss
  // 0.0647 / 0.0185. All gain on both seeds; 1/2 raises the miss rate least (+0.0009 /
  // +0.0024, where the others reach +0.0045-0.0049 on seed 3: lighting change and tiles
  // let obstacles of the floor's hue in), and keeps the default world unchanged.
  std::uint32_t memory_gain_q8 = 128;
  // Luma widened where the chroma is sure: a colour whose (U, V) bin's chroma score reaches
  // luma_widen_gate takes, instead of its luma bin's score, the best luma score within
  // luma_widen_bins bins of it (0: off; never the colourless bin, which has no hue to be
  // sure of). The floor's own colour in shade or light (a gradient, a lamp, the far floor)
  // keeps its chroma but moves its luma off the seeds' few bins; an obstacle of the floor's
  // hue is the price, and the motion lane's obstacle features (floor_segmenter.hpp) take
  // most of it back. 1 bin = 8 luma levels. `groundeye sim --trials 100 --no-navigation
  // --no-distance`, seeds 1 / 3, with the obstacle features and the decal fill's foot test,
  // 0 -> 2 bins (gate 128): false obstacle 0.0438 / 0.0477 -> 0.0369 / 0.0415, obstacle miss
  // 0.0191 / 0.0265 -> 0.0278 / 0.0326, mean Tanimoto 0.9470 / 0.9391 -> 0.9504 / 0.9426,
  // frames >= 0.9 0.816 / 0.807 -> 0.841 / 0.806. `scripts/trials --seed 1`: 86 of 99 goals
  // (83), collision trials 0 and 94 (0 and 17; 94 grazes a 912 mm beige cylinder on a beige
  // carpet turning past it, its far half mapped free). Without the obstacle features
  // (session 12, the perfect ground test) it traded misses for false obstacles one for one:
  // 0.0502 -> 0.0417 false obstacle for 0.0232 -> 0.0340 miss.
  int luma_widen_bins = 2;
  std::uint8_t luma_widen_gate = 128;
  // The ground points' own mode (FloorModel::update()): made only from at least this much
  // weight (a disc of radius 3 around one point is 29 pixels of 255).
  std::uint32_t point_min_weight = 255 * 12;
};

// The slow seed memory: a decaying average of the distributions of the geometric seeds
// alone (the safe region and the sonar base line, never the final floor), Q16 per bin like
// FloorModel's. M = (1 - beta) M + beta F_c per frame, beta = 2^-shift. The recall term of
// HMMR eq. 5 is the previous FINAL floor, and a floor tone the classification once left
// out never comes back through it (two-tone tiles: the tone the safe region saw little of
// stays obstacle); the seeds have no such loop, and as the robot drives the safe region
// sees each tone within a few frames, so M keeps both.
struct SeedMemory {
  std::array<std::uint32_t, kChromaBins> chroma{};
  std::array<std::uint32_t, kLumaBins> luma{};
  bool valid = false;
  void clear() noexcept { valid = false; }
};
// Folds this frame's seed histogram into the memory (the first frame sets it). Call only
// with trusted seeds (current.total >= min_seed_weight).
void update_seed_memory(SeedMemory& memory, const FloorHistogram& current, int shift) noexcept;

struct NegativeRule;
class FloorModel;
// negative_model.hpp: the second class's veto of codes in the per-pixel table.
std::uint32_t veto_codes(FloorModel& model, const FloorHistogram& negative,
                         const NegativeRule& rule) noexcept;

class FloorModel {
 public:
  // HMMR eq. 5: F_n = alpha F_c + (1 - alpha) F_p, where F_c is the distribution of this
  // frame's seeds and F_p that of the previous frame's final floor (null: none). When the
  // seeds are too few to be trusted the previous floor alone is used (recall); with neither
  // the model becomes invalid. Returns valid().
  // memory (null or not valid: none): each bin of the blend is raised to at least the
  // memory's (F_n = max(F_n, M)), see SeedMemory.
  // points (null, or below params.point_min_weight: none): the histogram of the regions
  // around this frame's ground feature points, Gittoes & Green III.B-C's reference area, as a
  // second mode of the model. It is smoothed and scored on its own (its densest bin 255) by
  // the same rule, and a colour code's score is the better of the two modes' (score()). The
  // distributions (chroma_q16(), luma_q16()) stay the first mode's. So a floor covering of
  // another colour whose ground points are a share of the frame's points is floor, however
  // small that share is of the seeds' weight (the safe region is thousands of pixels).
  bool update(const FloorHistogram& current, const FloorHistogram* previous,
              const FloorModelParams& params, const SeedMemory* memory = nullptr,
              const FloorHistogram* points = nullptr) noexcept;
  void reset() noexcept {
    valid_ = false;
    point_mode_ = false;
  }
  [[nodiscard]] bool valid() const noexcept { return valid_; }
  // The ground points' mode was made in the last update() (and its scores below are set;
  // otherwise they are 0).
  [[nodiscard]] bool point_mode() const noexcept { return point_mode_; }

  // Q8 scores per bin, after smoothing: 255 for the densest bin, proportional below.
  [[nodiscard]] std::uint8_t chroma_score(int bin) const noexcept { return chroma_score_[bin]; }
  [[nodiscard]] std::uint8_t luma_score(int bin) const noexcept { return luma_score_[bin]; }
  [[nodiscard]] std::uint8_t point_chroma_score(int bin) const noexcept {
    return point_chroma_score_[bin];
  }
  [[nodiscard]] std::uint8_t point_luma_score(int bin) const noexcept {
    return point_luma_score_[bin];
  }
  // min(chroma score, luma score) of a colour code (colour_code()), the per-pixel table, the
  // luma score widened where the chroma score reaches the gate (FloorModelParams); with the
  // points' mode, the larger of that and the same of the points' scores.
  [[nodiscard]] std::uint8_t score(int code) const noexcept {
    return code_score_[static_cast<std::size_t>(code)];
  }
  [[nodiscard]] const std::uint8_t* code_scores() const noexcept { return code_score_.data(); }
  [[nodiscard]] const std::array<std::uint32_t, kChromaBins>& chroma_q16() const noexcept {
    return chroma_q16_;
  }
  [[nodiscard]] const std::array<std::uint32_t, kLumaBins>& luma_q16() const noexcept {
    return luma_q16_;
  }

 private:
  friend std::uint32_t veto_codes(FloorModel&, const FloorHistogram&, const NegativeRule&) noexcept;
  void rebuild_scores(const FloorModelParams& params, const FloorHistogram* points) noexcept;
  std::array<std::uint32_t, kChromaBins> chroma_q16_{};
  std::array<std::uint32_t, kLumaBins> luma_q16_{};
  std::array<std::uint8_t, kChromaBins> chroma_score_{};
  std::array<std::uint8_t, kLumaBins> luma_score_{};
  std::array<std::uint8_t, kChromaBins> point_chroma_score_{};
  std::array<std::uint8_t, kLumaBins> point_luma_score_{};
  std::array<std::uint8_t, kCodes> code_score_{};  // entries of unused codes stay 0
  bool valid_ = false;
  bool point_mode_ = false;
};

// Gittoes & Green III.D, the rule: a pixel is floor when its chroma score and its luma score
// both reach params.score_threshold; its confidence is the smaller of the two scores. Writes mask
// (255 floor, 0 not) and confidence (0..255), which must not overlap. A model that is not
// valid marks nothing.
void classify_floor(const ConstPlaneView& y, const ConstPlaneView& u, const ConstPlaneView& v,
                    const FloorModel& model, const FloorModelParams& params, const PlaneView& mask,
                    const PlaneView& confidence) noexcept;
// The same from the frame's colour codes (colour_codes()).
void classify_floor(const CodePlaneView& codes, const FloorModel& model,
                    const FloorModelParams& params, const PlaneView& mask,
                    const PlaneView& confidence) noexcept;
// The confidence alone (the scores classify_floor() writes), for a caller that thresholds
// them another way (box_threshold.hpp). A model that is not valid gives zeros.
void floor_scores(const CodePlaneView& codes, const FloorModel& model,
                  const PlaneView& confidence) noexcept;

}  // namespace ge::vision
