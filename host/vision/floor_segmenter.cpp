#include "host/vision/floor_segmenter.hpp"

#include <algorithm>

#include "host/vision/morphology.hpp"
#include "host/vision/simd_dispatch.hpp"

namespace ge::vision {

namespace {

// Pixels with a value >= t, in per-row sums the compiler vectorises.
GE_VECTOR_CLONES std::uint32_t count_at_least(const ConstPlaneView& p, std::uint8_t t) noexcept {
  std::uint32_t n = 0;
  for (int row = 0; row < p.height; ++row) {
    const std::uint8_t* s = p.row(row);
    std::uint32_t c = 0;
    for (int x = 0; x < p.width; ++x) c += s[x] >= t ? 1U : 0U;
    n += c;
  }
  return n;
}

}  // namespace

FloorSegmenter::FloorSegmenter(int width, int height, const SegmenterParams& params)
    : width_(width),
      height_(height),
      params_(params),
      seeds_(static_cast<std::size_t>(width) * static_cast<std::size_t>(height)),
      model_seeds_(seeds_.size()),
      raw_(seeds_.size()),
      scratch_(seeds_.size()),
      visited_(seeds_.size()),
      filler_(width, height) {}

void FloorSegmenter::reset() noexcept {
  model_.reset();
  have_previous_ = false;
}

SegmentResult FloorSegmenter::segment(const ConstPlaneView& y, const ConstPlaneView& u,
                                      const ConstPlaneView& v, const SeedInputs& in,
                                      const PlaneView& mask, const PlaneView& confidence) noexcept {
  SegmentResult result;
  const PlaneView seeds = view(seeds_);
  const PlaneView raw = view(raw_);

  // 1. Seeds: one plane anchors the connected floor, the other weighs the floor model.
  const PlaneView model_seeds = view(model_seeds_);
  clear_plane(seeds);
  if (in.safe_region) seed_safe_region(seeds, params_.safe_region);
  seed_points(seeds, in.ground_points, params_.point_radius_px);
  const bool line = in.sonar_base_line.has_value();
  const std::int32_t line_scale = std::max<std::int32_t>(1, height_ / params_.line_scale_div);
  if (line && params_.line_model_gain_q8 < 256) {
    std::copy(seeds_.begin(), seeds_.end(), model_seeds_.begin());
    seed_below_line(model_seeds, *in.sonar_base_line, line_scale, params_.line_model_gain_q8);
  }
  if (line) seed_below_line(seeds, *in.sonar_base_line, line_scale);
  const ConstPlaneView hist_seeds =
      line && params_.line_model_gain_q8 < 256 ? view(model_seeds_) : view(seeds_);

  // 2. Model (eq. 4 over the seeds, eq. 5 with the previous frame's floor). Every other
  // pixel of every other row: the seed regions are hundreds of pixels or more, and a quarter
  // of them estimates the distribution as well.
  current_.clear();
  accumulate_floor_histogram(y, u, v, hist_seeds, current_, 2);
  result.model_valid =
      model_.update(current_, have_previous_ ? &previous_ : nullptr, params_.model);

  // 3. Classification.
  classify_floor(y, u, v, model_, params_.model, raw, confidence);
  if (!result.model_valid) {
    clear_plane(mask);
    have_previous_ = false;
    return result;
  }

  // 4. Flood fill from the ground points over anomalous floor.
  if (!in.ground_points.empty()) {
    clear_plane(view(visited_));
    const std::uint32_t budget = (static_cast<std::uint32_t>(width_) *
                                  static_cast<std::uint32_t>(height_) * params_.fill_max_q8) >>
                                 8;
    for (const ImagePoint& p : in.ground_points) {
      // Only anomalous floor needs the fill: a point whose colour the model already calls
      // floor adds nothing the classification has not.
      if (p.x < 0 || p.y < 0 || p.x >= width_ || p.y >= height_ || raw.row(p.y)[p.x] != 0) continue;
      filler_.grow_similar(y, u, v, p, params_.fill_tolerance, budget, view(visited_), raw);
    }
  }

  // 5. Clean-up, then the floor connected to the seeds.
  if (params_.morph_radius > 0) morph_open_close(raw, view(scratch_), params_.morph_radius);
  // The rangers' echoes overrule appearance above the obstacle's base (sensor fusion in the
  // spirit of HMMR III: the sonar finds what the camera cannot tell from the floor).
  if (in.obstacle_band) clear_above_band(raw, *in.obstacle_band, params_.band_margin_px);
  result.floor_pixels =
      filler_.keep_connected(view(raw_), view(seeds_), params_.connect_min_seed, mask);
  result.seed_pixels = count_at_least(view(seeds_), params_.connect_min_seed);

  // The final floor is the recall term of the next frame (eq. 5's F_p). A distribution of
  // tens of thousands of pixels: every other pixel of every other row is plenty.
  previous_.clear();
  accumulate_floor_histogram(y, u, v, mask, previous_, 2);
  have_previous_ = true;
  return result;
}

}  // namespace ge::vision
