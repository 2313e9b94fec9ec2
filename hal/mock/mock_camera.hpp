#pragma once
// MockCamera: a YUYV camera that renders the procedural test scene (test_scene.hpp), stamps
// frames with an injected clock and can be paced by it. Behaviour and knobs: README.md.

#include <cstdint>
#include <optional>
#include <span>

#include "hal/camera.hpp"
#include "hal/mock/fault_script.hpp"

namespace ge::hal::mock {

class MockCamera final : public Camera {
 public:
  // frame_period_ns > 0 paces capture(): kWouldBlock until that much injected time has
  // passed since the previous frame. 0 delivers a frame on every call.
  MockCamera(const core::Clock& clock, CameraFormat format,
             core::Nanos frame_period_ns = 0) noexcept;

  [[nodiscard]] core::Status start() override;
  void stop() noexcept override;
  [[nodiscard]] CameraFormat format() const noexcept override { return format_; }
  [[nodiscard]] core::Status set_controls(const ExposureControls& controls) override;
  [[nodiscard]] core::Result<FrameInfo> capture(std::span<std::uint8_t> dst,
                                                core::Nanos timeout_ns) noexcept override;

  // Script for capture(): every capture() call counts.
  [[nodiscard]] FaultScript& faults() noexcept { return faults_; }
  [[nodiscard]] bool streaming() const noexcept { return streaming_; }
  // Last controls passed to set_controls() (defaults before any) and how many calls.
  [[nodiscard]] const ExposureControls& controls() const noexcept { return controls_; }
  [[nodiscard]] std::uint32_t controls_set_count() const noexcept { return controls_count_; }
  // Scene frames produced since construction (delivered or dropped); the next frame
  // renders scene index frames_produced(), unless stuck.
  [[nodiscard]] std::uint32_t frames_produced() const noexcept { return scene_index_; }

 private:
  const core::Clock& clock_;
  CameraFormat format_;
  core::Nanos frame_period_ns_;
  FaultScript faults_;
  ExposureControls controls_{};
  std::uint32_t controls_count_ = 0;
  bool streaming_ = false;
  std::uint32_t sequence_ = 0;     // reset by start(), like V4L2 at STREAMON
  std::uint32_t scene_index_ = 0;  // never reset: the box keeps moving across restarts
  std::optional<core::Nanos> last_frame_ns_;
  std::optional<std::uint32_t> last_delivered_scene_;
};

}  // namespace ge::hal::mock
