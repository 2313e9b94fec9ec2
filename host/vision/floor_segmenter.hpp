#pragma once
// The floor segmentation of one frame, composed of the kernels in this folder:
//   1. seeds: safe region (Yu et al. Fig. 6), the sonar base line (HMMR eq. 1-2), ground
//      feature points (Gittoes & Green III.B), as a Q8 weight plane;
//   2. model: chroma/luma histograms of the seeds (III.C, HMMR eq. 4) blended with the
//      previous frame's final floor (HMMR eq. 5, alpha = 0.75), and a second mode from the
//      regions around the ground points where enough of them agree (III.B-C), all from the
//      frame's colour codes (floor_model.hpp: computed once, shared by the histograms and
//      step 3); the colours above SeedInputs::bands (the horizon) and around the obstacle
//      features veto the codes they show far more often than the floor
//      (negative_model.hpp); each bin raised to the slow memory of the
//      geometric seeds (SeedMemory), so a floor tone the safe region saw a few frames ago is
//      not lost to the recall term's loop;
//   3. classification (III.D, floor_model.hpp states the rule and thresholds), the
//      threshold applied to the 3 x 3 mean of the per-pixel scores (box_threshold.hpp);
//   4. clean-up: opening then closing (Yu et al. eqs. 8-9);
//   5. decal fill from each ground feature point, absorbing anomalous floor such as tape
//      (III.D) when the region it grows is small and enclosed by floor (decal_fill.hpp),
//      the decals accepted in the last frames grown again from where they were, and, with a
//      horizon, the fill of each thin band lying flat across the view (scan_thin_bands());
//   6. the rangers' obstacle band, SeedInputs::bands and SeedInputs::feature_bands (the
//      motion lane's obstacle features, Gittoes & Green III.A), then only floor connected
//      to a seed is kept.
// Buffers are allocated in the constructor; segment() allocates nothing.

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "host/vision/decal_fill.hpp"
#include "host/vision/floor_model.hpp"
#include "host/vision/floor_seeds.hpp"
#include "host/vision/image.hpp"
#include "host/vision/negative_model.hpp"
#include "host/vision/region_fill.hpp"

namespace ge::vision {

struct SegmenterParams {
  FloorModelParams model;
  // The classification's threshold on the mean score over (2r + 1)^2 (box_threshold.hpp);
  // 0: on each pixel's own score. On `groundeye sim --trials 20 --no-navigation
  // --no-distance`, seeds 3 / 11, threshold 32: r = 0 (per pixel) mean Tanimoto 0.853 /
  // 0.912, false obstacle rate 0.085 / 0.056; r = 1: 0.865 / 0.927, 0.062 / 0.037; r = 2:
  // 0.864 / 0.926, 0.059 / 0.034. r = 1 with the threshold at 48 (floor_model.hpp): 0.868 /
  // 0.924, false obstacle 0.072 / 0.053, obstacle miss 0.105 / 0.062 (r = 0: 0.112 / 0.090);
  // r = 2 at 48 gained nothing more (0.867 / 0.926) for twice the window.
  int score_box_radius = 1;
  // With the box, a pixel is floor only when its own score reaches this too, so an
  // obstacle's edge pixels (colours the floor never shows, score 0) stay obstacle. Without
  // it the box ate an obstacle's bottom row, and the distance to a box 1.6-5 m ahead
  // (`groundeye sim`, metrics.json distance) was off by a median 3.9% instead of 1.5%;
  // with it, seeds 3 / 11 give mean Tanimoto 0.865 / 0.922 (0.868 / 0.924 without).
  std::uint8_t min_own_score = 1;
  SafeRegion safe_region;
  int morph_radius = 1;            // 3 x 3 structuring element
  ColourTolerance fill_tolerance;  // flood fill from ground points
  std::uint32_t fill_max_q8 = 26;  // a decal is at most ~10% of the image
  // Decal enclosure (decal_fill.hpp): the shares of a candidate's border, all round and
  // directly above it, that must be floor. 3/4: a strip or sheet on the floor is bordered by
  // floor except where it runs under an obstacle or into the classification's noise, while
  // a box face whose foot a wrong ground point hit has floor below it only (about half its
  // border) and the box top or the wall above. On `groundeye sim --trials 20 --seed 3`,
  // 1/2, 5/8 and 3/4 all round with or without the top rule moved mean Tanimoto by < 0.003.
  std::uint32_t decal_min_enclosed_q8 = 192;
  std::uint32_t decal_min_top_enclosed_q8 = 192;
  // The foot test (decal_fill.hpp): those shares are asked only of a point within
  // decal_foot_q8 / 256 of the rows from the horizon (SeedInputs::horizon) to its
  // candidate's bottom, where the ground test's wrong points lie (30 / 256 at the stand-in's
  // 300 mm baseline; 43 = 1/6 leaves room for the small-angle rows). Any other point's
  // candidate needs decal_open_* (0: none, Gittoes & Green III.D's plain fill). On `groundeye
  // sim --trials 100 --no-navigation --no-distance` with the stand-in's wrong points,
  // seed 1 / seed 3 (pixel accuracy, obstacle miss, false obstacle, mean Tanimoto, frames
  // >= 0.9), before -> after: 0.9583 / 0.0238 / 0.0497 / 0.9395 / 0.782 -> 0.9625 / 0.0255 /
  // 0.0429 / 0.9458 / 0.813, and 0.9532 / 0.0345 / 0.0527 / 0.9314 / 0.773 -> 0.9569 /
  // 0.0357 / 0.0467 / 0.9370 / 0.801. Seed 1 with other values: the open shares at 64 all
  // round: false obstacle 0.0449, miss 0.0251; 64 above: 0.0465, 0.0244; foot_q8 64 / 96:
  // 0.0437 / 0.0440, miss 0.0253 / 0.0251; a fixed 8 rows instead of the share: 0.0419,
  // miss 0.0279 (near obstacles' feet are taller); no test at all (every point open):
  // 0.0376, miss 0.0510. fill_max_q8 51 with the test: 0.0385, miss 0.0326.
  // It was reverted (session 12) for the closed loop: `scripts/trials --seed 1` reached 81 of
  // 99 goals but with 9 collision trials, mostly low floor-coloured boxes whose face a true
  // point's unenclosed candidate took. With the motion lane's obstacle features in (the
  // grid's feature points and the seed lane's feature bands) it is back: 83 of 99 goals,
  // collision trials 0 and 17 as without it (79 of 99), median path ratio 1.025; seeds 1 / 3
  // then 0.9639 / 0.0191 / 0.0438 / 0.9470 / 0.816 and 0.9592 / 0.0265 / 0.0477 / 0.9391 /
  // 0.807.
  std::uint32_t decal_foot_q8 = 43;
  std::uint32_t decal_open_enclosed_q8 = 0;
  std::uint32_t decal_open_top_enclosed_q8 = 0;
  // Carrying accepted decals (decal_fill.hpp refill()): a decal accepted under a ground point
  // is grown again the next frames from its kept point with its colour, judged by the same
  // rule, until decal_carry_frames frames have passed without a ground point accepting it
  // afresh (0: off); the kept point is probed decal_carry_probe_rows rows down and up. At
  // most kMaxCarriedDecals are carried (fresh ones first). A ground point lands on the 48 mm
  // tape of hal/sim/worlds/semi-autonomous.yaml about one frame in six (floor_segmenter.cpp,
  // step 4): carried 15 frames (0.5 s at 30 fps), it lapses only after a run of 15 frames
  // without one, (5/6)^15 = 6% of the time. Release build, before -> after (pixel accuracy /
  // obstacle miss / false obstacle / mean Tanimoto):
  //   semi-autonomous world 0.9722 / 0.0575 / 0.0168 / 0.9619 -> 0.9888 / 0.0023 / 0.0140 /
  //     0.9852 (frames with Tanimoto >= 0.9: 0.922 -> 0.997; the planner's "no path to the
  //     goal" stops 14 -> 0, so the frames differ; the run still hits the rolling ball);
  //   default world 0.9724 / 0.0044 / 0.0348 / 0.9645 -> 0.9788 / 0.0045 / 0.0264 / 0.9729;
  //   `--trials 20 --no-navigation --no-distance` (10 frames a trial), seed 3: 0.9337 /
  //     0.0647 / 0.0672 / 0.8985 -> 0.9342 / 0.0647 / 0.0664 / 0.8993; seed 11: 0.9576 /
  //     0.0185 / 0.0521 / 0.9400 -> 0.9577 / 0.0191 / 0.0517 / 0.9402; seed 5 x 100: 0.9423 /
  //     0.0188 / 0.0754 / 0.9160 -> 0.9427 / 0.0189 / 0.0748 / 0.9165.
  // 5 and 30 frames gave the same on seeds 3 / 11, Tanimoto 0.9847 / 0.9852 on the
  // semi-autonomous world; probing the kept point's row alone (0 rows) 0.9851 there and
  // 0.9728 on the default world.
  int decal_carry_frames = 15;
  int decal_carry_probe_rows = 4;
  // Thin bands (decal_fill.hpp scan_thin_bands()): with a horizon (a calibrated camera), a
  // run of non-floor rows in a column, with floor below and above it, whose rows span at most
  // thin_band_depth_q8 / 256 of its top row's rows below the horizon (a strip lying flat
  // whose width is at most that share of its distance, or a face lower than about 39 mm at
  // a 300 mm camera height), starts a decal fill judged by the enclosure shares above, as a
  // ground point would: dark tape read as an obstacle when no point lands on it laid a wall
  // of occupied cells across the grid, and seed 3 trial 56 of `scripts/trials` stood boxed
  // in between one and a cylinder for 21 s. Every thin_band_column_step-th column, at most
  // thin_band_max_points fills a frame (columns left to right, rows bottom up); 0: off.
  std::uint32_t thin_band_depth_q8 = 38;
  int thin_band_column_step = 4;
  int thin_band_max_points = 24;
  // A thin band's fill is refused when it reaches the horizon's rows or the view's top row
  // (the unlit face of a leaning leg whose lit face reads as floor: in seed 1 trial 0 of
  // `scripts/trials` a desk's leg was floor up to the top of the view, the drive's obstacle
  // miss 0.133 against 0.009 without thin bands)
  // or when in some column its rows span more than thin_band_region_depth_q8 / 256 of its
  // top row's rows below the horizon (DecalRule::band_depth_q8: a floor-coloured box whose
  // face reads as floor in places, the rest a thin band; `groundeye sim --trials 100
  // --seed 1` trial 31 read the whole box as floor in its first view). 152 (4 x 38) leaves
  // room for a tape's blurred edges and its slant across a column; at 76 the tapes lost
  // more than the boxes gained (`--no-navigation --no-distance` seed 1 false obstacle
  // 0.0227 against 0.0213, obstacle miss 0.0206 both).
  std::uint32_t thin_band_region_depth_q8 = 152;
  // Measured (session 24) against the same code without thin bands:
  //   `groundeye sim --trials 100 --seed S --no-navigation --no-distance` (the views), pixel
  //   accuracy / obstacle miss / false obstacle / mean Tanimoto / frames with Tanimoto >= 0.9:
  //   seed 1 0.9743 / 0.0207 / 0.0279 / 0.9619 / 0.899 -> 0.9789 / 0.0206 / 0.0213 / 0.9686 /
  //   0.925; seed 3 0.9694 / 0.0231 / 0.0343 / 0.9530 / 0.845 -> 0.9733 / 0.0233 / 0.0284 /
  //   0.9586 / 0.864. With only the first refusal above: obstacle miss 0.0217 / 0.0238; with
  //   neither: 0.0226 / 0.0246. `scripts/trials --seed S`, goals: seed 1 93 of 99 -> 90 (collision
  //   runs 0 -> 0 and 31), seed 3 92 of 98 -> 93, seed 5 94 of 96 -> 95, none with a collision,
  //   seed 7 88 of 98 -> 90 (collision runs 48 and 56 -> 26, 48 and 56; mean Tanimoto over the
  //   drives' frames 0.9810 -> 0.9845);
  //   over the drives' frames of seeds 1, 3 and 5, 0.9792 -> 0.9754, 0.9835 -> 0.9852 and 0.9833
  //   -> 0.9846.
  //   The goals changed both ways (seed 1 lost 19, 31, 64, 72, 82 and gained 4, 74; seed 3 lost 58,
  //   62 and gained 7, 56, 69; seed 5 lost 43 and gained 38, 41), a drive's path moving with any
  //   change of its frames: 367 -> 368 of 391 is no change we can tell, the collision runs
  //   3 -> 5 the weak side of it. Seed 1 trial 31's
  //   collision is a floor-coloured box's far corner, mapped free, clipped turning past it on
  //   the route the tape read as floor opened.
  //   `tests/bench` segmentation at 320 x 240 with one ground point: 44 -> 52 us a frame
  //   (about 50 with the scan's jumps by blocks of columns, decal_fill.hpp).
  std::int32_t point_radius_px = 3;     // seed disc around a ground point
  std::uint8_t connect_min_seed = 128;  // seeds this sure anchor the connected floor
  std::int32_t line_scale_div = 24;     // eq. 2's t is in units of height / line_scale_div
  // Weight of the sonar base-line seeds in the floor model (Q8; 256 = eq. 2's confidence).
  // Everything below the line is floor only as far as the sonar cones see: an obstacle
  // beside the cones lies below the line too. Its colour is concentrated in a few bins while
  // a textured floor spreads over many, so at full weight it would read as floor. The line
  // still anchors the connected floor at full strength.
  //
  // The base line itself is used levelled, through the lower (nearer) of its two points
  // (level_base_line()): the segment through two echoes' floor points says nothing about
  // the floor beyond them, and extrapolated over the whole width it cuts through whatever
  // the cones did not see (a low box under the beams, a second obstacle), painting its
  // face as seed. Rows below both points are below every measured obstacle base.
  //
  // The first frame in a room (no previous floor, no ground points: the motion lane needs a
  // frame before) scores worst: `groundeye sim --trials 100 --no-navigation --no-distance`
  // seed 1, view 0 against views 1-9 (metrics.json segmentation_by_view), false obstacle
  // 0.062 against 0.019-0.031, frames with Tanimoto >= 0.9 0.77 against 0.85-0.96. Tried
  // there (session 18) and dropped: the base line at full gain on such a frame, seeds 1 / 3
  // frames >= 0.9 0.899 / 0.845 -> 0.903 / 0.849, obstacle miss 0.0207 / 0.0231 -> 0.0207 /
  // 0.0233 (a rule for one frame in ten of the bench, not of a robot's run); segmenting it
  // twice, the first pass's floor the second's recall: 0.899 / 0.845 unchanged.
  std::uint32_t line_model_gain_q8 = 64;
  std::int32_t band_margin_px = 2;  // obstacle band: floor may reach this far above its line
  // An echo band is not applied where the mask, before the bands, already shows the
  // obstacle that echoed (mask_explains_band(), floor_seeds.hpp): non-floor in at least
  // echo_explain_min_columns of the cone's columns within rows_above above the line (less
  // the margin) to rows_below below it. The cone is wider than most obstacles in it; applied
  // whole, the band took the floor beside and behind the obstacle, 17% of all false-obstacle
  // pixels on `groundeye sim --trials 100 --no-navigation --no-distance` seed 1 (559 k of
  // the base floor's 1.53 M). With the rule, seed 1 / seed 3: false obstacle 0.0610 /
  // 0.0609 -> 0.0487 / 0.0508, obstacle miss 0.0232 / 0.0339 -> 0.0249 / 0.0371, mean
  // Tanimoto 0.9278 / 0.9225 -> 0.9401 / 0.9321. rows_above 4 / 16 and min_columns 5 moved
  // those by at most 0.0016; rows_below 0 / 6 by less than 0.0005. Clearing only the
  // columns that show the obstacle (first to last) instead: 0.0526 / 0.0546 false obstacle,
  // 0.0245 / 0.0357 miss (a worse Tanimoto, 0.9363 / 0.9287). 0 columns: every band clears.
  std::int32_t echo_explain_rows_above = 8;
  std::int32_t echo_explain_rows_below = 2;
  std::int32_t echo_explain_min_columns = 2;
  // Sampling step of the seed histogram (every step-th pixel of every step-th row) and of
  // the recall histogram of the final floor (HMMR eq. 5's F_p). The final floor is tens of
  // thousands of pixels, a sixteenth of them estimates its distribution as well: recall step
  // 4 against 2 on `groundeye sim --trials 20 --no-navigation --no-distance`, seed 3: pixel
  // accuracy 0.90539 -> 0.90538, mean Tanimoto 0.85328 -> 0.85325; seed 11: unchanged
  // (0.93386, 0.91189); default world: 0.95719 -> 0.95729, 0.94466 -> 0.94479.
  int seed_step = 2;
  int recall_step = 4;
  // The second class (negative_model.hpp): the colours above SeedInputs::bands (the
  // horizon) veto the codes the floor hardly shows. neg_margin_px: the sample stays this far
  // above the band lines (8 instead of 4, the obstacle band sampled too: mean Tanimoto 0.8702 /
  // 0.9317 against 0.8703 / 0.9325 on the runs of negative_model.hpp).
  // The veto compares the sample with the first mode's shares, not the ground points'
  // mode's, so it takes back a covering that mode admits: seed 1 trial 30 of
  // `scripts/trials`, from a carpet, the grey parquet beyond (its points' discs in the
  // mode's colourless bin) scores 26 on average with the veto, 142 without (at 15 s). Tried
  // (session 21) on `groundeye sim --trials 100 --no-navigation --no-distance`, seeds 1 / 3
  // (false obstacle, obstacle miss; 0.0279 / 0.0343 and 0.0207 / 0.0231 before):
  //   - no veto while that mode is on: 0.0265 / 0.0339, 0.0513 / 0.0470;
  //   - the veto, then the codes that mode scores raised back to its scores: 0.0267 /
  //     0.0341, 0.0434 / 0.0413: the veto also takes back obstacle colours the points' mode
  //     admits (wrong ground points that agree), and those come back with the covering.
  //   - the same for the colourless bin alone: 0.0274 / 0.0342, 0.0218 / 0.0235;
  //   - the points' colourless pixels scored on their own luma, at full chroma: unchanged.
  // The cause is the veto's product of the sample's chroma and luma marginals: a white wall
  // and a blue box in the sample veto grey at the box's luma too. A veto by the sample's own
  // codes (a count per code, kept for the codes counted) gave seeds 1 / 3 obstacle miss
  // 0.0137 / 0.0196, false obstacle 0.0282 / 0.0346, mean Tanimoto 0.9650 / 0.9545, frames
  // with Tanimoto >= 0.9 0.905 / 0.852 (against 0.0207 / 0.0231, 0.0279 / 0.0343, 0.9619 /
  // 0.9530, 0.899 / 0.845), but `scripts/trials` reached fewer goals: seeds 1 / 3 / 5, 89 of
  // 99 / 89 of 98 / 92 of 96 against 93 / 92 / 94, collision runs seed 1 trial 0 as before
  // and seed 3 trial 47 (a box flank never in view, its far corner 500 mm from any cell seen
  // occupied, past hidden_body_mm; host/nav/README.md item 7). Over the drives' own frames
  // (metrics.json navigation.segmentation, seed 1 trials 0-39) it was no better: mean
  // Tanimoto 0.9757 against 0.9790, false obstacle 0.0177 / 0.0171, obstacle miss 0.0082 /
  // 0.0078; per trial the median change was 0.0001, 6 drives worse by over 0.002 and 3
  // better. The worst, trial 17 (0.0858 lower), read parts of a shaded grey wall as floor; a
  // wall spread over several luma bins may have no code that holds the 1/16 of the sample
  // min_joint_q32 asks for (not traced). A lower share (1/32, 1/64) improved the views again
  // (obstacle miss 0.0119 / 0.0173, mean Tanimoto 0.9656 / 0.9553) but was not driven.
  // Not kept (sessions 21-22): the views are a cold start on a scripted path, and their
  // figures did not carry over to what the planner was fed.
  bool negative_model = true;
  NegativeRule negative;
  std::int32_t neg_margin_px = 4;
  // Sampling step of the negative sample (as recall_step): 4 against 2 on those runs, mean
  // Tanimoto 0.8707 / 0.9334 -> 0.8711 / 0.9334, a quarter of the samples.
  int negative_step = 4;
  // The obstacle features' pixels (SeedInputs::obstacle_points) join the negative sample,
  // a disc of point_radius_px around each: known obstacle below the horizon, where the
  // horizon's sample sees none of what stands on the floor. `groundeye sim --trials 100
  // --no-navigation --no-distance`, seeds 1 / 3, with the points' mode (pixel accuracy /
  // obstacle miss / false obstacle / mean Tanimoto / frames >= 0.9): 0.9720 / 0.0246 /
  // 0.0295 / 0.9587 / 0.883 -> 0.9725 / 0.0223 / 0.0298 / 0.9596 / 0.888 and 0.9648 / 0.0293
  // / 0.0381 / 0.9469 / 0.827 -> 0.9665 / 0.0260 / 0.0372 / 0.9492 / 0.835.
  bool negative_obstacle_points = true;
  // The slow seed memory (SeedMemory, floor_model.hpp): beta = 2^-seed_memory_shift of the
  // geometric seeds' distribution per frame (only frames whose safe region / base line give
  // a trusted histogram; the ground-point fallback never enters it), the model raised to
  // it bin by bin (FloorModelParams::memory_gain_q8); 0: off. On `groundeye sim --trials 20
  // --no-navigation --no-distance`, seeds 3 / 11, gain 1/2 (pixel accuracy / obstacle miss /
  // false obstacle / mean Tanimoto): off 0.9317 / 0.0638 / 0.0706 / 0.8959 and 0.9536 /
  // 0.0161 / 0.0586 / 0.9334; shift 3: 0.9337 / 0.0647 / 0.0672 / 0.8985 and 0.9575 /
  // 0.0185 / 0.0521 / 0.9400; shift 2: Tanimoto 0.8974 / 0.9361; shift 4: 0.8974 / 0.9407.
  // Default world: 0.9723 / 0.0044 / 0.0349 / 0.9644 off, 0.9724 / 0.0044 / 0.0348 / 0.9645
  // at shift 3. Seed 5 x 100: false obstacle 0.0789 -> 0.0754, Tanimoto 0.9133 -> 0.9160,
  // obstacle miss 0.0168 -> 0.0188 (trial 41, two-tone tiles: 0.254 -> 0.181 false obstacle).
  int seed_memory_shift = 3;
  // The ground points' own mode of the model (FloorModel::update(): Gittoes & Green III.B-C,
  // the regions around the ground features as the reference area), scored on its own: a
  // floor covering of another colour, too large and too textured for the decal fill, is
  // floor where the motion lane finds ground features on it. A colour needs the support of
  // this many points (accumulate_point_histogram(), floor_model.hpp; 0: no such mode).
  // On those runs, seeds 1 / 3, before -> after (support 3): 0.9671 / 0.0227 / 0.0374 /
  // 0.9516 / 0.848 -> 0.9720 / 0.0246 / 0.0295 / 0.9587 / 0.883 and 0.9631 / 0.0261 / 0.0421
  // / 0.9444 / 0.816 -> 0.9648 / 0.0293 / 0.0381 / 0.9469 / 0.827; floor covering change
  // (seed 1) false obstacle 0.0647 -> 0.0466. Seed 1 with support 1 (any point's colour):
  // 0.0293 false obstacle, 0.0247 miss; support 5: 0.0304, 0.0246. Support 1 let one wrong
  // point a frame make a box face floor (the tests below it pin); `scripts/trials --seed 1`
  // with support 1: 86 of 99 goals, collision trials 0 and 32; support 3: 85 of 99, trial 0.
  // Support 2 (session 18, against 3 on the same code): seeds 1 / 3 0.9744 / 0.0208 / 0.0277
  // / 0.9621 / 0.900 and 0.9700 / 0.0236 / 0.0331 / 0.9538 / 0.851 (3: 0.9743 / 0.0207 /
  // 0.0279 / 0.9619 / 0.899 and 0.9694 / 0.0231 / 0.0343 / 0.9530 / 0.845); `scripts/trials`
  // seed 1 92 of 99 (collision trial 0 as with 3), seed 3 88 of 98, against 91 and 91.
  int point_mode_min_support = 3;
};

// The seed use of a sonar base line: the level line through the lower of its two points.
[[nodiscard]] BaseLine level_base_line(const BaseLine& line) noexcept;

inline constexpr int kMaxCarriedDecals = 8;

struct SeedInputs {
  bool safe_region = true;                      // false when a ranger sees an obstacle close by
  std::optional<BaseLine> sonar_base_line;      // from two sonar ranges (ground_projection.hpp)
  std::span<const ObstacleBand> echo_bands;     // where valid echoes put an obstacle, per cone
  std::span<const ObstacleBand> bands;          // always cleared (the seed lane's horizon)
  std::span<const ObstacleBand> feature_bands;  // always cleared (the motion lane's obstacles)
  std::optional<BaseLine> horizon;              // the horizon's line (the decal fill's foot test)
  std::span<const ImagePoint> ground_points;    // from the motion lane, working-resolution pixels
  std::span<const ImagePoint> obstacle_points;  // its obstacle features' pixels (not floor)
};

struct SegmentResult {
  bool model_valid = false;  // false: no trusted seeds and no previous floor, mask empty
  std::uint32_t floor_pixels = 0;
  std::uint32_t seed_pixels = 0;  // pixels with a seed weight >= connect_min_seed
};

class FloorSegmenter {
 public:
  struct Rows {  // image rows [lo, hi)
    int lo = 0;
    int hi = 0;
  };

  FloorSegmenter(int width, int height, const SegmenterParams& params = {});

  // mask: 255 floor, 0 not floor; confidence: the model's Q8 floor score of each pixel's
  // colour (before connectivity), 0 in the rows a band of seeds.bands over every column
  // clears whole (above the horizon: those are not classified). Both width x height.
  SegmentResult segment(const ConstPlaneView& y, const ConstPlaneView& u, const ConstPlaneView& v,
                        const SeedInputs& seeds, const PlaneView& mask,
                        const PlaneView& confidence) noexcept;

  // Forget the previous frame (e.g. after the camera was reopened), the carried decals too.
  void reset() noexcept;
  [[nodiscard]] const FloorModel& model() const noexcept { return model_; }
  [[nodiscard]] ConstPlaneView seed_weights() const noexcept { return view(seeds_); }
  [[nodiscard]] const SegmenterParams& params() const noexcept { return params_; }
  [[nodiscard]] int width() const noexcept { return width_; }
  [[nodiscard]] int height() const noexcept { return height_; }

 private:
  [[nodiscard]] PlaneView view(std::vector<std::uint8_t>& buf) noexcept {
    return PlaneView{buf.data(), width_, height_, width_};
  }
  [[nodiscard]] ConstPlaneView view(const std::vector<std::uint8_t>& buf) const noexcept {
    return ConstPlaneView(buf.data(), width_, height_, width_);
  }
  [[nodiscard]] CodePlaneView codes() noexcept {
    return CodePlaneView{codes_.data(), width_, height_, width_};
  }

  int width_;
  int height_;
  SegmenterParams params_;
  std::vector<std::uint8_t> seeds_, model_seeds_, raw_, scratch_;
  // Rows outside which seeds_ and model_seeds_ are all zero (a superset of the rows the
  // seeds of the last frame wrote): clearing, copying, counting and the seed histogram skip
  // the rest (most of the image when the seeds are the safe region and a few ground points).
  Rows seed_rows_, model_rows_;
  std::vector<std::uint16_t> codes_;  // colour_code() of every pixel of the frame
  std::vector<std::uint16_t> box_;    // box_mean_threshold() column sums
  FloorHistogram current_, previous_, negative_, points_;
  SeedMemory memory_;
  bool have_previous_ = false;
  FloorModel model_;
  RegionFiller filler_;
  DecalFiller decals_;
  std::vector<std::int16_t> thin_rows_;  // scan_thin_bands() scratch, two per row
  struct CarriedDecal {
    ImagePoint point;    // DecalResult::kept of its last acceptance
    DecalColour colour;  // of the ground point's pixel that first grew it
    int age = 0;         // frames since a ground point accepted it
  };
  std::array<CarriedDecal, kMaxCarriedDecals> carried_{}, carried_next_{};
  int carried_n_ = 0;
  // The histogram passes' copies, all zero between them (floor_model.hpp).
  HistogramCopies copies_{};
};

}  // namespace ge::vision
