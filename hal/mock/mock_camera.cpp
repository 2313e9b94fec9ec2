#include "hal/mock/mock_camera.hpp"

#include "hal/mock/test_scene.hpp"

namespace ge::hal::mock {

using core::ErrorCode;
using core::make_error;

MockCamera::MockCamera(const core::Clock& clock, CameraFormat format,
                       core::Nanos frame_period_ns) noexcept
    : clock_(clock), format_(format), frame_period_ns_(frame_period_ns) {}

core::Status MockCamera::start() {
  if (format_.format != PixelFormat::kYuyv) {
    return make_error(ErrorCode::kNotSupported,
                      "MockCamera::start: format is not YUYV; the mock renders YUYV only");
  }
  if (format_.width == 0 || format_.height == 0 || format_.width % 2 != 0) {
    return make_error(ErrorCode::kInvalidArgument,
                      "MockCamera::start: width and height must be > 0 and width even (YUYV)");
  }
  if (faults_.disconnected()) return injected_disconnect();
  if (streaming_) return core::Status::ok_status();
  streaming_ = true;
  sequence_ = 0;
  last_frame_ns_.reset();
  return core::Status::ok_status();
}

void MockCamera::stop() noexcept {
  streaming_ = false;
}

core::Status MockCamera::set_controls(const ExposureControls& controls) {
  controls_ = controls;
  ++controls_count_;
  return core::Status::ok_status();
}

core::Result<FrameInfo> MockCamera::capture(
    std::span<std::uint8_t> dst, core::Nanos /*timeout_ns: the mock never waits*/) noexcept {
  const FaultAction fault = faults_.on_call();
  if (fault.disconnected) return injected_disconnect();
  if (dst.size() < format_.frame_bytes()) {
    return make_error(ErrorCode::kInvalidArgument,
                      "MockCamera::capture: dst is smaller than format().frame_bytes(); pass a "
                      "buffer of at least that size");
  }
  if (!streaming_) {
    return make_error(ErrorCode::kStopped, "MockCamera::capture: not streaming; call start()");
  }
  const core::Nanos now_ns = clock_.now_ns();
  if (frame_period_ns_ > 0 && last_frame_ns_ && now_ns - *last_frame_ns_ < frame_period_ns_) {
    return make_error(ErrorCode::kWouldBlock,
                      "MockCamera::capture: next frame not due yet; advance the clock");
  }
  if (fault.error != ErrorCode::kOk) return injected_error(fault.error);
  // A lost frame still consumed its slot in time, its sequence number and its scene, as
  // on a real device: the caller sees the gap in sequence.
  last_frame_ns_ = now_ns;
  const std::uint32_t scene = scene_index_++;
  const std::uint32_t sequence = sequence_++;
  if (fault.drop) {
    return make_error(ErrorCode::kWouldBlock, "MockCamera::capture: frame dropped (injected)");
  }

  const std::uint32_t rendered =
      fault.stuck && last_delivered_scene_ ? *last_delivered_scene_ : scene;
  render_test_scene(format_, rendered, dst);
  last_delivered_scene_ = rendered;

  FrameInfo info;
  info.stamp_ns = now_ns - fault.lag_ns;
  info.sequence = sequence;
  info.width = format_.width;
  info.height = format_.height;
  info.format = PixelFormat::kYuyv;
  info.bytes_used = format_.frame_bytes();
  return info;
}

}  // namespace ge::hal::mock
