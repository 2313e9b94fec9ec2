#pragma once
// SimCamera: a hal::Camera that renders the SimWorld as the robot's camera sees it at the
// clock's time, into the caller's buffer (a frame-pool slot), stamped on the injected clock.
// Alongside each delivered frame it keeps the ground truth (label image, depth in mm, the
// true pose) for the last truth_slots frames, looked up by the frame's sequence number, so
// an evaluator downstream can score the frame the pipeline processed.
//
// Behaves as MockCamera does (hal/mock/README.md) for start/stop, pacing and faults: script
// faults() counts every capture(); drop = the frame's time, sequence and noise pattern are
// used up and nothing is delivered; stuck = the last delivered pixels again (fresh stamp).
// Exposure: fixed unless set_controls() turns auto exposure on or the world's lighting says
// the camera drifts anyway (World::Lighting::auto_exposure); then the gain follows the mean
// luma toward the target with the world's time constant.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "hal/camera.hpp"
#include "hal/mock/fault_script.hpp"
#include "hal/sim/camera_model.hpp"
#include "hal/sim/renderer.hpp"
#include "hal/sim/sim_world.hpp"

namespace ge::hal::sim {

struct GroundTruth {
  bool valid = false;
  std::uint32_t sequence = 0;
  core::Nanos stamp_ns = 0;
  double x_mm = 0.0;  // the robot's true pose when the frame was taken
  double y_mm = 0.0;
  double yaw_rad = 0.0;
  RenderStats stats;
  std::vector<std::uint8_t> labels;     // Label per pixel, capture resolution
  std::vector<std::uint16_t> depth_mm;  // z-depth, 0 where nothing is visible
};

class SimCamera final : public Camera {
 public:
  // frame_period_ns > 0 paces capture() on the clock (kWouldBlock until due). Start-up.
  SimCamera(SimWorld& world, const CameraModel& model, core::Nanos frame_period_ns,
            std::size_t truth_slots = 8);

  [[nodiscard]] core::Status start() override;
  void stop() noexcept override;
  [[nodiscard]] CameraFormat format() const noexcept override;
  [[nodiscard]] core::Status set_controls(const ExposureControls& controls) override;
  [[nodiscard]] core::Result<FrameInfo> capture(std::span<std::uint8_t> dst,
                                                core::Nanos timeout_ns) noexcept override;

  [[nodiscard]] mock::FaultScript& faults() noexcept { return faults_; }
  [[nodiscard]] const CameraModel& model() const noexcept { return renderer_.model(); }
  // Ground truth of delivered frame `sequence` while it is among the last truth_slots
  // frames; null otherwise.
  [[nodiscard]] const GroundTruth* truth(std::uint32_t sequence) const noexcept;
  [[nodiscard]] double exposure_gain() const noexcept { return exposure_gain_; }
  [[nodiscard]] std::uint64_t frames_produced() const noexcept { return frames_produced_; }

 private:
  SimWorld& world_;
  Renderer renderer_;
  core::Nanos frame_period_ns_;
  mock::FaultScript faults_;
  ExposureControls controls_{};
  bool streaming_ = false;
  std::uint32_t sequence_ = 0;
  std::uint64_t frames_produced_ = 0;
  std::optional<core::Nanos> last_frame_ns_;
  double exposure_gain_ = 1.0;
  std::optional<double> last_exposure_s_;
  std::vector<GroundTruth> truth_;
  std::vector<std::uint8_t> last_delivered_;
  bool has_delivered_ = false;
};

}  // namespace ge::hal::sim
