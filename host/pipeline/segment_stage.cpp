#include "host/pipeline/segment_stage.hpp"

#include <span>

namespace ge::pipeline {

SegmentStage::SegmentStage(const FrameGeometry& geometry, core::FramePool<FrameRecord>& pool,
                           core::SpscRing<core::FrameHandle>& in,
                           core::SpscRing<core::FrameHandle>& out,
                           const core::LatestValue<SeedState>* seeds,
                           const vision::SegmenterParams& params)
    : core::Stage("segment"),
      pool_(pool),
      in_(in),
      out_(out),
      seeds_(seeds),
      segmenter_(geometry.working_width(), geometry.working_height(), params) {}

core::StepResult SegmentStage::step() noexcept {
  core::FrameHandle* slot = in_.front();
  if (slot == nullptr) return core::StepResult::kIdle;
  const core::FrameHandle h = *slot;
  in_.pop();
  FrameRecord& rec = pool_[h];

  vision::SeedInputs in;
  const bool have_seeds = seeds_ != nullptr && seeds_->read(seed_read_, seed_cursor_);
  if (have_seeds) {
    const SeedState& s = seed_read_.value;
    in.safe_region = !s.obstacle_close;
    if (s.has_base_line) in.sonar_base_line = s.base_line;
    in.echo_bands = std::span<const vision::ObstacleBand>(
        s.echo_bands.data(), std::min<std::size_t>(s.echo_band_count, SeedState::kMaxEchoBands));
    in.bands = std::span<const vision::ObstacleBand>(
        s.bands.data(), std::min<std::size_t>(s.band_count, SeedState::kMaxBands));
    in.feature_bands = std::span<const vision::ObstacleBand>(
        s.feature_bands.data(),
        std::min<std::size_t>(s.feature_band_count, SeedState::kMaxFeatureBands));
    in.obstacle_points = std::span<const vision::ImagePoint>(
        s.obstacle_points.data(),
        std::min<std::size_t>(s.obstacle_point_count, SeedState::kMaxObstaclePoints));
    if (s.has_horizon) in.horizon = s.horizon;
    in.ground_points = std::span<const vision::ImagePoint>(
        s.ground_points.data(),
        std::min<std::size_t>(s.ground_point_count, SeedState::kMaxGroundPoints));
  }
  using P = FrameRecord::Plane;
  const vision::SegmentResult r =
      segmenter_.segment(rec.plane(P::kY), rec.plane(P::kU), rec.plane(P::kV), in, rec.floor_mask(),
                         rec.floor_confidence());
  rec.floor_valid = r.model_valid;
  if (!r.model_valid) ++no_model_;
  if (!out_.try_push(h)) {
    pool_.release(h);
    stats().add_drops();
  }
  return core::StepResult::kWorked;
}

}  // namespace ge::pipeline
