#include "host/app/perception_pipeline.hpp"

#include <cmath>

#include "hal/sim/camera_model.hpp"
#include "host/app/drivers.hpp"

namespace ge::app {

namespace {

pipeline::FrameGeometry geometry_of(const RobotConfig& c) {
  return pipeline::FrameGeometry{static_cast<int>(c.camera.width),
                                 static_cast<int>(c.camera.height),
                                 static_cast<int>(c.decimation())};
}

core::ThreadSpec spec(const char* name, const ThreadConfig& t) {
  return core::ThreadSpec{name, t.cpu, t.priority};
}

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

}  // namespace

std::optional<vision::CameraGeometry> working_camera_geometry(const RobotConfig& c) {
  if (!c.camera.intrinsics && c.camera.driver != "sim") return std::nullopt;
  // The simulator's model: the intrinsics, or its 60 degree pinhole when uncalibrated.
  const hal::sim::CameraModel m = sim_camera_model(c);
  const double f = std::max<double>(1.0, c.decimation());
  vision::CameraGeometry g;
  g.fx = m.fx / f;
  g.fy = m.fy / f;
  g.cx = (m.cx + 0.5) / f - 0.5;
  g.cy = (m.cy + 0.5) / f - 0.5;
  g.x_mm = m.x_mm;
  g.y_mm = m.y_mm;
  g.height_mm = m.height_mm;
  g.pitch_rad = m.pitch_deg * kDegToRad;
  g.yaw_rad = m.yaw_deg * kDegToRad;
  g.distortion = m.distortion;
  return g;
}

pipeline::GridStageConfig grid_stage_config(const RobotConfig& c,
                                            const vision::CameraGeometry& camera) {
  pipeline::GridStageConfig g;
  g.camera = camera;
  g.grid.size_cells = static_cast<std::int32_t>(c.grid.cells_per_side());
  g.grid.cell_mm = static_cast<std::int32_t>(c.grid.cell_mm);
  g.grid.occupied_probability = c.grid.occupied_probability;
  g.grid.obstacle_fraction = c.grid.obstacle_fraction;
  g.grid.trusted_range_mm = static_cast<std::int32_t>(c.grid.trusted_range_mm);
  g.grid.occlusion_band_mm = static_cast<std::int32_t>(c.grid.occlusion_band_mm);
  g.footprint_half_length_mm = static_cast<std::int32_t>(c.base.length_mm / 2);
  g.footprint_half_width_mm = static_cast<std::int32_t>(c.base.width_mm / 2);
  for (const RangerConfig& r : c.rangers.sensors) {
    g.rangers.push_back({r.x_mm, r.y_mm, r.yaw_deg * kDegToRad, r.beam_width_deg * kDegToRad,
                         r.min_mm, r.max_mm, c.ranger_z_mm(r)});
  }
  return g;
}

pipeline::SeedLaneConfig seed_lane_config(const RobotConfig& c) {
  pipeline::SeedLaneConfig lc;
  lc.camera = working_camera_geometry(c);
  for (const RangerConfig& r : c.rangers.sensors) {
    lc.rangers.push_back(
        {r.x_mm, r.y_mm, r.yaw_deg * kDegToRad, r.max_mm, r.beam_width_deg * kDegToRad});
  }
  return lc;
}

std::unique_ptr<pipeline::GridStage> PerceptionPipeline::make_grid_stage(const RobotConfig& c) {
  if (!camera_geometry_) return nullptr;
  try {
    return std::make_unique<pipeline::GridStage>(geometry_, grid_stage_config(c, *camera_geometry_),
                                                 pool_, segmented_, mapped_, &poses_, &ranges_,
                                                 grid_channel_, &features_);
  } catch (const std::invalid_argument& e) {
    // A robot file the grid cannot be built from (grid too large, camera sees no floor).
    throw ConfigError(c.source + ": " + e.what());
  }
}

PerceptionPipeline::PerceptionPipeline(const RobotConfig& config, hal::Camera& camera,
                                       const core::Clock& clock, const core::Clock& timing_clock,
                                       const PipelineOptions& options, core::StageRunner::LogFn log)
    : geometry_(geometry_of(config)),
      pool_(config.pipeline.frame_pool,
            [this](std::size_t) { return pipeline::FrameRecord(geometry_); }),
      preprocessed_(config.pipeline.ring_capacity),
      segmented_(config.pipeline.ring_capacity),
      mapped_(config.pipeline.ring_capacity),
      camera_geometry_(working_camera_geometry(config)),
      capture_(camera, pool_, captured_, options.capture_timeout_ns, options.max_frames),
      preprocess_(geometry_, pool_, captured_, preprocessed_, clock),
      segment_(geometry_, pool_, preprocessed_, segmented_, &seeds_),
      grid_(make_grid_stage(config)),
      sink_(pool_, grid_ ? mapped_ : segmented_, clock),
      runner_(timing_clock, std::move(log)),
      timing_clock_(timing_clock) {
  runner_.add_group(spec("ge-capture", config.pipeline.capture), {&capture_});
  if (grid_) {
    runner_.add_group(spec("ge-process", config.pipeline.process),
                      {&preprocess_, &segment_, grid_.get(), &sink_});
  } else {
    runner_.add_group(spec("ge-process", config.pipeline.process),
                      {&preprocess_, &segment_, &sink_});
  }
}

bool PerceptionPipeline::step_once() noexcept {
  const std::uint64_t before = sink_.frames();
  // Pipeline order, as the runner's groups were added.
  core::Stage* const stages[] = {&capture_, &preprocess_, &segment_, grid_.get(), &sink_};
  for (core::Stage* stage : stages) {
    if (stage == nullptr) continue;
    const core::Nanos t0 = timing_clock_.now_ns();
    if (stage->step() == core::StepResult::kWorked) {
      stage->stats().record_latency(timing_clock_.now_ns() - t0);
    }
  }
  return sink_.frames() > before;
}

core::Status PerceptionPipeline::start() {
  return runner_.start();
}

const pipeline::FrameRecord* PerceptionPipeline::last_frame() const noexcept {
  const core::FrameHandle h = sink_.last_frame();
  return h.valid() ? &pool_[h] : nullptr;
}

}  // namespace ge::app
