#include "host/vision/floor_segmenter.hpp"

#include <algorithm>
#include <climits>
#include <cstddef>

#include "host/vision/box_threshold.hpp"
#include "host/vision/decal_fill.hpp"
#include "host/vision/morphology.hpp"
#include "host/vision/simd_dispatch.hpp"

namespace ge::vision {

namespace {

// Pixels with a value >= t, in sums the compiler vectorises: byte counters over blocks of
// kBlock pixels (a 32-bit counter would widen every lane by four; the block is a multiple of
// every vector width and below 256), then added up. The segmenter's planes have no row
// padding and are counted as one row.
GE_VECTOR_CLONES std::uint32_t count_at_least(const ConstPlaneView& p, std::uint8_t t) noexcept {
  constexpr std::ptrdiff_t kBlock = 192;
  const bool flat = p.stride == p.width;
  const std::ptrdiff_t len = flat ? static_cast<std::ptrdiff_t>(p.width) * p.height : p.width;
  const int rows = flat ? std::min(p.height, 1) : p.height;
  std::uint32_t n = 0;
  for (int row = 0; row < rows; ++row) {
    const std::uint8_t* __restrict s = p.row(row);
    std::ptrdiff_t x0 = 0;
    for (; x0 + kBlock <= len; x0 += kBlock) {
      std::uint8_t c = 0;
      for (std::ptrdiff_t k = 0; k < kBlock; ++k)
        c = static_cast<std::uint8_t>(c + (s[x0 + k] >= t ? 1 : 0));
      n += c;
    }
    for (; x0 < len; ++x0) n += s[x0] >= t ? 1U : 0U;
  }
  return n;
}

}  // namespace

namespace {

using Rows = FloorSegmenter::Rows;

// The smallest row range holding both (an empty one holds nothing).
Rows hull(Rows a, Rows b) noexcept {
  if (b.lo >= b.hi) return a;
  if (a.lo >= a.hi) return b;
  return Rows{std::min(a.lo, b.lo), std::max(a.hi, b.hi)};
}

// The rows seed_points() writes (the discs' rows inside the image).
Rows point_rows(std::span<const ImagePoint> points, std::int32_t radius, int height) noexcept {
  Rows r;
  for (const ImagePoint& p : points) {
    r = hull(r, Rows{std::max(0, p.y - radius), std::min(height, p.y + radius + 1)});
  }
  return r;
}

// Rows r of a plane as a plane; lo rounded down to a multiple of step, so that a histogram
// sampling every step-th row from its first samples the rows the whole plane's would.
PlaneView rows_of(const PlaneView& p, Rows r, int step = 1) noexcept {
  const int lo = r.lo - r.lo % std::max(step, 1);
  return PlaneView{p.row(lo), p.width, std::max(0, r.hi - lo), p.stride};
}
CodePlaneView rows_of(const CodePlaneView& p, Rows r, int step) noexcept {
  const int lo = r.lo - r.lo % std::max(step, 1);
  return CodePlaneView{p.row(lo), p.width, std::max(0, r.hi - lo), p.stride};
}

// The rows [0, n) that the bands over every column of the image clear whole in step 4 (the
// seed lane's horizon band: above the image of the floor far ahead nothing is floor).
int rows_cleared_whole(std::span<const ObstacleBand> bands, int width, int height,
                       std::int32_t margin_px) noexcept {
  int rows = 0;
  for (const ObstacleBand& b : bands) {
    const BandColumns c = band_columns(b, width);
    if (c.first == 0 && c.last == width - 1)
      rows = std::max(rows, band_whole_rows(b, width, height, margin_px));
  }
  return rows;
}

}  // namespace

BaseLine level_base_line(const BaseLine& line) noexcept {
  BaseLine level = line;
  const std::int32_t low = std::max(line.a.y_q4, line.b.y_q4);
  level.a.y_q4 = low;
  level.b.y_q4 = low;
  return level;
}

FloorSegmenter::FloorSegmenter(int width, int height, const SegmenterParams& params)
    : width_(width),
      height_(height),
      params_(params),
      seeds_(static_cast<std::size_t>(width) * static_cast<std::size_t>(height)),
      model_seeds_(seeds_.size()),
      raw_(seeds_.size()),
      scratch_(seeds_.size()),
      codes_(seeds_.size()),
      box_(box_threshold_scratch(width)),
      filler_(width, height),
      decals_(width, height),
      thin_rows_(thin_band_scratch_size(width, height)) {}

void FloorSegmenter::reset() noexcept {
  model_.reset();
  memory_.clear();
  have_previous_ = false;
  carried_n_ = 0;
}

SegmentResult FloorSegmenter::segment(const ConstPlaneView& y, const ConstPlaneView& u,
                                      const ConstPlaneView& v, const SeedInputs& in,
                                      const PlaneView& mask, const PlaneView& confidence) noexcept {
  SegmentResult result;
  const PlaneView seeds = view(seeds_);
  const PlaneView raw = view(raw_);

  // 1. Seeds: one plane weighs the floor model, the other anchors the connected floor.
  // The model comes from the geometric seeds (safe region, sonar base line). Ground points
  // come from a tracker and can be wrong (a feature on the foot of an obstacle, a stale
  // point after the robot moved): they anchor the connected floor and start decal fills,
  // and weigh the model only when the geometric seeds are too few to make one (Gittoes &
  // Green III.B, where they are the only seed); otherwise they make its second mode when
  // enough of them agree on a colour (step 2, SegmenterParams::point_mode_min_support).
  // Tried and dropped (session 6): points left on obstacle (decal rule rejected) voting for
  // their colour (r = 1 disc, >= 200/256 of it one code, codes within a bin pooled), the
  // votes halved per frame, a colour admitted into the model (its bins raised to 1/2 of
  // the densest) at 5 points' weight, at most 4 a frame, so that 2 wrong points a frame
  // never admit one. The sim's points land on wrongly-called obstacle ~0.7-1.2 times a
  // frame (16 x the false obstacle rate), half of them on discs across an edge, so the rule
  // almost never fired: `groundeye sim --trials 20 --no-navigation --no-distance`, seed 3
  // unchanged (no colour admitted in 200 frames), seed 11 mean Tanimoto 0.9400 -> 0.9399,
  // obstacle miss 0.0185 -> 0.0190; seed 5 x 100 0.9160 -> 0.9169, false obstacle 0.0754 ->
  // 0.0746. A threshold of 3 or 4 points' weight fired more and only raised the obstacle
  // miss (seed 11: 0.0248), the false obstacle rate unchanged.
  // Both planes are zero outside their Rows from the last frame (floor_segmenter.hpp): only
  // those are cleared and copied.
  const PlaneView model_seeds = view(model_seeds_);
  clear_plane(rows_of(model_seeds, model_rows_));
  Rows model_rows;
  if (in.safe_region) {
    seed_safe_region(model_seeds, params_.safe_region);
    const int rows = std::min(height_, safe_region_rows(height_, params_.safe_region));
    model_rows = hull(model_rows, Rows{height_ - rows, height_});
  }
  const bool line = in.sonar_base_line.has_value();
  const std::int32_t line_scale = std::max<std::int32_t>(1, height_ / params_.line_scale_div);
  const BaseLine base = line ? level_base_line(*in.sonar_base_line) : BaseLine{};
  if (line) {
    seed_below_line(model_seeds, base, line_scale,
                    std::min<std::uint32_t>(params_.line_model_gain_q8, 256));
    model_rows = Rows{0, height_};  // any row below the line
  }
  // The copy also clears the rows of last frame's seeds that this frame's model seeds miss.
  const Rows copied = hull(model_rows, seed_rows_);
  std::copy_n(model_seeds.row(copied.lo), static_cast<std::size_t>(copied.hi - copied.lo) * width_,
              seeds.row(copied.lo));
  seed_points(seeds, in.ground_points, params_.point_radius_px);
  if (line && params_.line_model_gain_q8 < 256) seed_below_line(seeds, base, line_scale);
  const Rows points = point_rows(in.ground_points, params_.point_radius_px, height_);
  seed_rows_ = hull(model_rows, points);

  // 2. Model (eq. 4 over the seeds, eq. 5 with the previous frame's floor). Every other
  // pixel of every other row (seed_step): the seed regions are hundreds of pixels or more,
  // and a quarter of them estimates the distribution as well. The colour codes of the frame
  // serve both histograms and the classification.
  const CodePlaneView codes = this->codes();
  colour_codes(y, u, v, codes);
  current_.clear();
  accumulate_floor_histogram(rows_of(codes, model_rows, params_.seed_step),
                             rows_of(model_seeds, model_rows, params_.seed_step), current_,
                             params_.seed_step, copies_);
  // The seed memory takes the geometric seeds only, and only when they are trusted; it
  // weighs the model only then too (not over the ground-point fallback).
  const bool geometric = current_.total >= params_.model.min_seed_weight;
  if (geometric && params_.seed_memory_shift > 0)
    update_seed_memory(memory_, current_, params_.seed_memory_shift);
  if (!geometric && !in.ground_points.empty()) {
    seed_points(model_seeds, in.ground_points, params_.point_radius_px);
    model_rows = hull(model_rows, points);
    current_.clear();
    accumulate_floor_histogram(rows_of(codes, model_rows, params_.seed_step),
                               rows_of(model_seeds, model_rows, params_.seed_step), current_,
                               params_.seed_step, copies_);
  }
  model_rows_ = model_rows;
  // The ground points' own mode (FloorModel::update(), SegmenterParams), when
  // the geometric seeds made the first (otherwise the points are in it already).
  const bool point_mode =
      params_.point_mode_min_support > 0 && geometric &&
      in.ground_points.size() >= static_cast<std::size_t>(params_.point_mode_min_support);
  if (point_mode) {
    points_.clear();
    accumulate_point_histogram(codes, in.ground_points, params_.point_radius_px,
                               params_.point_mode_min_support, points_);
  }
  result.model_valid =
      model_.update(current_, have_previous_ ? &previous_ : nullptr, params_.model,
                    geometric && params_.seed_memory_shift > 0 ? &memory_ : nullptr,
                    point_mode ? &points_ : nullptr);
  // The second class (negative_model.hpp): what lies above the seed lane's bands (the
  // horizon) is not floor, and a colour it shows far more often than the floor does is
  // vetoed. Not the rangers' obstacle band: sampling above it too gave on `groundeye sim
  // --trials 20 --no-navigation --no-distance`, seeds 3 / 11, mean Tanimoto 0.8705 /
  // 0.9321 and false obstacle 0.0767 / 0.0598, against 0.8707 / 0.9334 and 0.0767 / 0.0586
  // with the horizon alone (its columns hold whatever stands in front, often the floor's
  // own colour at another shade).
  // The motion lane's obstacle features are known obstacle below the horizon: their discs
  // join the sample (SegmenterParams::negative_obstacle_points).
  const bool obstacle_sample = params_.negative_obstacle_points && !in.obstacle_points.empty();
  if (params_.negative_model && result.model_valid && (!in.bands.empty() || obstacle_sample)) {
    negative_.clear();
    for (const ObstacleBand& b : in.bands)
      accumulate_above_band(codes, b, params_.neg_margin_px, negative_, params_.negative_step);
    if (obstacle_sample)
      accumulate_point_histogram(codes, in.obstacle_points, params_.point_radius_px, 0, negative_);
    (void)veto_codes(model_, negative_, params_.negative);
  }

  // 3. Classification, the threshold on the scores' local mean (box_threshold.hpp) unless
  // score_box_radius is 0.
  // Not of the rows that step 4 clears whole (`cleared`: the horizon's band, 8% of the demo
  // camera's rows): only as many of them as the box mean and the clean-up of the rows below
  // read (score_box_radius + 4 morph_radius: the opening and the closing each reach twice
  // the radius), so that every row below is as if the whole image had been classified.
  // Then they are set to what step 4 leaves of them, not floor and confidence 0, before the
  // decal fill and the echo test see them.
  const int cleared = rows_cleared_whole(in.bands, width_, height_, params_.band_margin_px);
  const int reach = 4 * std::max(params_.morph_radius, 0) + std::max(params_.score_box_radius, 0);
  const Rows work{std::max(0, cleared - reach), height_};
  const PlaneView work_confidence = rows_of(confidence, work);
  const PlaneView work_raw = rows_of(raw, work);
  const CodePlaneView work_codes = rows_of(codes, work, 1);
  // With the box the per-pixel threshold would be overwritten: the scores alone then.
  if (params_.score_box_radius > 0 && result.model_valid) {
    floor_scores(work_codes, model_, work_confidence);
    // Floor needs some score of its own too (min_own_score): the box mean lets a pixel whose
    // colour the floor never shows (score 0) become floor when enough of its neighbours
    // are, and at an obstacle's edge (3 of 9 floor in a straight edge give a mean of 85) the
    // obstacle lost a row on every side; the first obstacle row above the floor is what the
    // distance to an obstacle is measured from (one row is 190 mm at 4 m at 320 x 240).
    box_mean_threshold(work_confidence, params_.score_box_radius, params_.model.score_threshold,
                       work_raw, box_, params_.min_own_score);
  } else {
    classify_floor(work_codes, model_, params_.model, work_raw, work_confidence);
  }
  clear_plane(rows_of(confidence, Rows{0, cleared}));
  clear_plane(rows_of(raw, Rows{0, work.lo}));  // rows work.lo.. still feed the clean-up
  if (!result.model_valid) {
    clear_plane(mask);
    have_previous_ = false;
    carried_n_ = 0;
    return result;
  }

  // 4. Clean-up, the decal fill, then the floor connected to the seeds.
  if (params_.morph_radius > 0)
    morph_open_close(work_raw, rows_of(view(scratch_), work), params_.morph_radius);
  clear_plane(rows_of(raw, Rows{work.lo, cleared}));
  // Decal fill from the ground points over anomalous floor (Gittoes & Green III.D). On the
  // cleaned mask: the enclosure test then sees regions rather than speckle, and a thin strip
  // filled here is not opened away again.
  // On hal/sim/worlds/semi-autonomous.yaml the 48 mm dark tape was accepted every time a
  // point landed on it (11 of 11 in 346 frames: 390-912 px, 87-99% of its border floor),
  // but a point lands on it in about one frame of six it is in view (16 points, the tape
  // ~1% of the floor): where it reads as obstacle, the points' rate is the cause, not the
  // rule (session 6).
  // So each decal accepted under a point is carried to the next frames (decal_carry_frames):
  // fresh points first (a carried decal a point accepts again is not grown twice: its pixels
  // are floor by then), then the carried ones, each judged by the same rule as a fresh one,
  // so a carried point that slid onto an obstacle face does not make it floor.
  const bool thin = params_.thin_band_depth_q8 > 0 && in.horizon.has_value();
  if (!in.ground_points.empty() || carried_n_ > 0 || thin) {
    decals_.begin_frame();
    DecalRule rule;
    rule.tol = params_.fill_tolerance;
    rule.max_pixels = (static_cast<std::uint32_t>(width_) * static_cast<std::uint32_t>(height_) *
                       params_.fill_max_q8) >>
                      8;
    rule.min_enclosed_q8 = params_.decal_min_enclosed_q8;
    rule.min_top_enclosed_q8 = params_.decal_min_top_enclosed_q8;
    rule.foot_q8 = params_.decal_foot_q8;
    rule.open_enclosed_q8 = params_.decal_open_enclosed_q8;
    rule.open_top_enclosed_q8 = params_.decal_open_top_enclosed_q8;
    // The horizon's row at a point's column (the foot test), clamped to the int32 range.
    auto horizon_at = [&in](int x) {
      if (!in.horizon) return DecalRule::kNoHorizon;
      const std::int64_t row = BandLineRows(*in.horizon, x).row();
      return static_cast<std::int32_t>(std::clamp<std::int64_t>(row, INT32_MIN + 1, INT32_MAX));
    };
    const bool carry = params_.decal_carry_frames > 0;
    int n = 0;
    for (const ImagePoint& p : in.ground_points) {
      rule.horizon_row = horizon_at(p.x);
      const DecalResult r = decals_.fill(y, u, v, p, rule, raw);
      if (carry && r.accepted && n < kMaxCarriedDecals)
        carried_next_[static_cast<std::size_t>(n++)] = CarriedDecal{r.kept, r.colour, 0};
    }
    for (int k = 0; k < carried_n_; ++k) {
      const CarriedDecal& c = carried_[static_cast<std::size_t>(k)];
      if (c.age >= params_.decal_carry_frames) continue;
      rule.horizon_row = horizon_at(c.point.x);
      const DecalResult r =
          decals_.refill(y, u, v, c.point, c.colour, params_.decal_carry_probe_rows, rule, raw);
      if (r.accepted && n < kMaxCarriedDecals)
        carried_next_[static_cast<std::size_t>(n++)] = CarriedDecal{r.kept, c.colour, c.age + 1};
    }
    std::copy_n(carried_next_.begin(), n, carried_.begin());
    carried_n_ = n;
    // Thin bands (decal_fill.hpp scan_thin_bands()): a strip lying flat across the view
    // with floor below and above it is grown and judged like a decal without a ground point
    // on it, always by the enclosure shares, and refused when it grows up to the horizon's
    // rows or the top of the view (DecalRule::min_row) or is thicker in some column than a
    // flat strip there (DecalRule::band_depth_q8).
    if (thin) {
      DecalRule flat = rule;
      flat.horizon_row = DecalRule::kNoHorizon;
      flat.band_depth_q8 = params_.thin_band_region_depth_q8;
      scan_thin_bands(raw, *in.horizon, params_.thin_band_depth_q8, params_.thin_band_column_step,
                      params_.thin_band_max_points, thin_rows_, [&](ImagePoint p) noexcept {
                        flat.band_horizon_row = horizon_at(p.x);
                        flat.min_row = static_cast<std::int32_t>(std::clamp<std::int64_t>(
                            std::int64_t{flat.band_horizon_row} + 3, 1, INT32_MAX));
                        (void)decals_.fill(y, u, v, p, flat, raw);
                      });
    }
  }
  // The rangers' echoes overrule appearance above the obstacle's base (sensor fusion in the
  // spirit of HMMR III: the sonar finds what the camera cannot tell from the floor).
  // An echo band the mask already explains (the obstacle that echoed is in it) adds nothing
  // but the floor beside that obstacle; it is left out (SegmenterParams). Each band is
  // judged on the mask before any band clears (one cone's band must not explain the other).
  const std::size_t echoes = std::min<std::size_t>(in.echo_bands.size(), 32);
  std::uint32_t apply = 0;  // bit k: echo band k clears
  for (std::size_t k = 0; k < echoes; ++k) {
    const bool explained =
        params_.echo_explain_min_columns > 0 &&
        mask_explains_band(raw, in.echo_bands[k], params_.band_margin_px,
                           params_.echo_explain_rows_above, params_.echo_explain_rows_below,
                           params_.echo_explain_min_columns);
    if (!explained) apply |= 1u << k;
  }
  for (std::size_t k = 0; k < echoes; ++k)
    if ((apply >> k) & 1u) clear_above_band(raw, in.echo_bands[k], params_.band_margin_px);
  for (const ObstacleBand& b : in.bands) clear_above_band(raw, b, params_.band_margin_px);
  // The motion lane's obstacle features (seed_lane.hpp): each proves an obstacle standing on
  // the floor below it, so its columns hold no floor above that floor's row, whatever the
  // colour says (a floor-coloured face; the grid then maps the obstacle's base there and
  // nothing behind it). `groundeye sim --trials 100 --no-navigation --no-distance`, seeds
  // 1 / 3, 16 features a frame: obstacle miss 0.0238 / 0.0345 -> 0.0180 / 0.0256, false
  // obstacle 0.0497 / 0.0527 -> 0.0505 / 0.0536 (a strip beside an obstacle's edge, or over
  // a low one, clears floor too), mean Tanimoto 0.9395 / 0.9314 -> 0.9406 / 0.9334.
  for (const ObstacleBand& b : in.feature_bands) clear_above_band(raw, b, params_.band_margin_px);
  result.floor_pixels = filler_.keep_connected(view(raw_), view(seeds_), params_.connect_min_seed,
                                               mask, {seed_rows_.lo, seed_rows_.hi});
  result.seed_pixels = count_at_least(rows_of(seeds, seed_rows_), params_.connect_min_seed);

  // The final floor is the recall term of the next frame (eq. 5's F_p), sampled at
  // recall_step (floor_segmenter.hpp).
  previous_.clear();
  accumulate_floor_histogram(codes, mask, previous_, params_.recall_step, copies_);
  have_previous_ = true;
  return result;
}

}  // namespace ge::vision
