#pragma once
// The floor segmentation of one frame, composed of the kernels in this folder:
//   1. seeds: safe region (Yu et al. Fig. 6), the sonar base line (HMMR eq. 1-2), ground
//      feature points (Gittoes & Green III.B), as a Q8 weight plane;
//   2. model: chroma/luma histograms of the seeds (III.C, HMMR eq. 4) blended with the
//      previous frame's final floor (HMMR eq. 5, alpha = 0.75);
//   3. classification (III.D, floor_model.hpp states the rule and thresholds);
//   4. flood fill from each ground feature point, absorbing anomalous floor such as tape
//      (III.D);
//   5. clean-up: opening then closing (Yu et al. eqs. 8-9), then only floor connected to a
//      seed is kept.
// Buffers are allocated in the constructor; segment() allocates nothing.

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "host/vision/floor_model.hpp"
#include "host/vision/floor_seeds.hpp"
#include "host/vision/image.hpp"
#include "host/vision/region_fill.hpp"

namespace ge::vision {

struct SegmenterParams {
  FloorModelParams model;
  SafeRegion safe_region;
  int morph_radius = 1;                 // 3 x 3 structuring element
  ColourTolerance fill_tolerance;       // flood fill from ground points
  std::uint32_t fill_max_q8 = 26;       // a fill may add at most ~10% of the image
  std::int32_t point_radius_px = 3;     // seed disc around a ground point
  std::uint8_t connect_min_seed = 128;  // seeds this sure anchor the connected floor
  std::int32_t line_scale_div = 24;     // eq. 2's t is in units of height / line_scale_div
  // Weight of the sonar base-line seeds in the floor model (Q8; 256 = eq. 2's confidence).
  // Everything below the line is floor only as far as the sonar cones see: an obstacle
  // beside the cones lies below the line too. Its colour is concentrated in a few bins while
  // a textured floor spreads over many, so at full weight it would read as floor. The line
  // still anchors the connected floor at full strength.
  std::uint32_t line_model_gain_q8 = 64;
  std::int32_t band_margin_px = 2;  // obstacle band: floor may reach this far above its line
};

struct SeedInputs {
  bool safe_region = true;                    // false when a ranger sees an obstacle close by
  std::optional<BaseLine> sonar_base_line;    // from two sonar ranges (ground_projection.hpp)
  std::optional<ObstacleBand> obstacle_band;  // where valid echoes put an obstacle
  std::span<const ImagePoint> ground_points;  // from the motion lane, working-resolution pixels
};

struct SegmentResult {
  bool model_valid = false;  // false: no trusted seeds and no previous floor, mask empty
  std::uint32_t floor_pixels = 0;
  std::uint32_t seed_pixels = 0;  // pixels with a seed weight >= connect_min_seed
};

class FloorSegmenter {
 public:
  FloorSegmenter(int width, int height, const SegmenterParams& params = {});

  // mask: 255 floor, 0 not floor; confidence: the model's Q8 floor score of each pixel's
  // colour (before connectivity). Both width x height.
  SegmentResult segment(const ConstPlaneView& y, const ConstPlaneView& u, const ConstPlaneView& v,
                        const SeedInputs& seeds, const PlaneView& mask,
                        const PlaneView& confidence) noexcept;

  // Forget the previous frame (e.g. after the camera was reopened).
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

  int width_;
  int height_;
  SegmenterParams params_;
  std::vector<std::uint8_t> seeds_, model_seeds_, raw_, scratch_, visited_;
  FloorHistogram current_, previous_;
  bool have_previous_ = false;
  FloorModel model_;
  RegionFiller filler_;
};

}  // namespace ge::vision
