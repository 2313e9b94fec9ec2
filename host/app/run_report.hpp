#pragma once
// What `groundeye run` tells its user: a table on the terminal and a report folder with
// stats.json (per-stage latency, frames, drops) and frame.png (the newest processed frame at
// working resolution). Telemetry lane: runs after the pipeline, never on the frame path.

#include <cstdio>
#include <string>
#include <vector>

#include "host/app/perception_pipeline.hpp"
#include "host/app/robot_config.hpp"
#include "host/core/stage_stats.hpp"

namespace ge::app {

struct StageLine {
  std::string name;
  core::StageStatsSnapshot stats;
};

struct RunReport {
  std::string robot;            // summary(config)
  double wall_s = 0;            // from start() to the end of the drain
  std::uint64_t captured = 0;   // frames the capture stage delivered
  std::uint64_t processed = 0;  // frames that reached the end of the pipeline
  std::uint64_t displaced = 0;  // replaced by a fresher frame before processing
  std::uint64_t pool_empty = 0;
  std::uint64_t device_gaps = 0;
  std::uint64_t device_errors = 0;
  std::uint64_t rejected = 0;  // wrong size or format
  core::Nanos e2e_median_ns = 0;
  core::Nanos e2e_p99_ns = 0;
  std::vector<StageLine> stages;
  std::vector<std::string> thread_notes;  // e.g. "ge-process: SCHED_FIFO 50"
};

[[nodiscard]] RunReport make_report(const RobotConfig& config, const PerceptionPipeline& p,
                                    double wall_s);
void print_report(const RunReport& r, std::FILE* out);
// Writes stats.json; throws std::runtime_error naming the path when it cannot.
void write_report_json(const RunReport& r, const std::string& path);
// Writes the frame's R, G, B planes as a PNG (OpenCV imgcodecs); throws on failure.
void write_frame_png(const pipeline::FrameRecord& frame, const std::string& path);
// The frame with the segmented floor tinted green and its outline drawn; throws on failure.
void write_floor_overlay_png(const pipeline::FrameRecord& frame, const std::string& path);

}  // namespace ge::app
