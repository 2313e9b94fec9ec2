#include "host/pipeline/grid_stage.hpp"

#include <algorithm>
#include <span>
#include <stdexcept>
#include <string>

namespace ge::pipeline {

namespace {

const mapping::GridConfig& checked(const mapping::GridConfig& g) {
  if (g.size_cells > GridSnapshot::kMaxSide) {
    throw std::invalid_argument(
        "grid stage: " + std::to_string(g.size_cells) +
        " cells per side (grid.size_mm / grid.cell_mm) exceed the grid channel's " +
        std::to_string(GridSnapshot::kMaxSide) +
        ": use a larger grid.cell_mm or a smaller grid.size_mm");
  }
  return g;
}

}  // namespace

GridStage::GridStage(const FrameGeometry& geometry, const GridStageConfig& config,
                     core::FramePool<FrameRecord>& pool, core::SpscRing<core::FrameHandle>& in,
                     core::SpscRing<core::FrameHandle>& out,
                     const core::LatestValue<PoseState>* pose,
                     const core::LatestValue<RangeState>* ranges,
                     core::LatestValue<GridSnapshot>& grid_out,
                     const core::LatestValue<FeatureState>* features)
    : core::Stage("grid"),
      pool_(pool),
      in_(in),
      out_(out),
      pose_in_(pose),
      ranges_in_(ranges),
      features_in_(features),
      grid_out_(grid_out),
      rangers_(config.rangers),
      projector_(config.camera, geometry.working_width(), geometry.working_height(),
                 checked(config.grid)),
      sonar_(config.camera, geometry.working_width(), geometry.working_height(), config.sonar),
      grid_(config.grid),
      observation_(projector_.make_observation()),
      footprint_half_length_mm_(config.footprint_half_length_mm),
      footprint_half_width_mm_(config.footprint_half_width_mm) {
  if (rangers_.size() > RangeState::kMaxRangers) {
    throw std::invalid_argument("grid stage: " + std::to_string(rangers_.size()) +
                                " rangers, at most " + std::to_string(RangeState::kMaxRangers) +
                                " are supported");
  }
}

core::StepResult GridStage::step() noexcept {
  core::FrameHandle* slot = in_.front();
  if (slot == nullptr) return core::StepResult::kIdle;
  const core::FrameHandle h = *slot;
  in_.pop();
  FrameRecord& rec = pool_[h];

  if (pose_in_ != nullptr && pose_in_->read(pose_read_, pose_cursor_)) {
    robot_ = pose_read_.value.pose;
  }
  grid_.recentre(robot_);

  const bool camera = rec.floor_valid && projector_.observe(rec.floor_mask(), observation_);
  if (camera) {
    grid_.integrate_camera(observation_, robot_);
    sonar_.measure(rec.floor_mask(), snapshot_.sonar);
  } else {
    observation_.clear();
    sonar_.not_seen(snapshot_.sonar);
  }
  // New ranger readings only: a reading is evidence once, however many frames pass.
  const std::uint64_t seen_ranges = range_cursor_;
  if (ranges_in_ != nullptr && ranges_in_->read(range_read_, range_cursor_) &&
      range_cursor_ != seen_ranges) {
    const RangeState& r = range_read_.value;
    const std::size_t n = std::min<std::size_t>(r.count, RangeState::kMaxRangers);
    grid_.integrate_sonar(std::span<const hal::RangeReading>(r.readings.data(), n), rangers_,
                          robot_, camera ? &observation_ : nullptr);
  }

  const std::uint64_t seen_features = feature_cursor_;
  if (features_in_ != nullptr && features_in_->read(feature_read_, feature_cursor_) &&
      feature_cursor_ != seen_features) {
    const FeatureState& f = feature_read_.value;
    grid_.integrate_features(std::span<const mapping::FeaturePoint>(
                                 f.points.data(), std::min<std::size_t>(f.count, f.kMaxPoints)),
                             robot_);
  }

  (void)grid_.clear_footprint(robot_, footprint_half_length_mm_, footprint_half_width_mm_);

  grid_.export_occupancy(snapshot_.cells, snapshot_.info);
  snapshot_.pose = robot_;
  snapshot_.frame_stamp_ns = rec.info.stamp_ns;
  snapshot_.frame_sequence = rec.info.sequence;
  snapshot_.camera_valid = camera;
  grid_out_.publish(snapshot_);

  if (!out_.try_push(h)) {
    pool_.release(h);
    stats().add_drops();
  }
  return core::StepResult::kWorked;
}

}  // namespace ge::pipeline
