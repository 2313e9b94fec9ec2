#pragma once
// V4L2 capture: device discovery (list_devices(), describe()) and V4l2Camera, a hal::Camera
// on a /dev/video node with mmap streaming (libcamera's V4L2VideoDevice is the model).
//
// V4l2Camera::start() opens the node, checks it is a single-planar streaming capture device,
// sets width x height YUYV and the frame rate (S_PARM), maps `buffer_count` kernel buffers
// and streams. capture() waits with poll(), dequeues one buffer, copies it into the caller's
// pool slot (row by row when the driver pads lines) and queues it again at once, so the
// kernel always owns buffers to fill. Frame stamps are the driver's, which must be
// CLOCK_MONOTONIC (V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC); a driver that stamps otherwise is
// stamped at dequeue on CLOCK_MONOTONIC instead and counted. A buffer flagged
// V4L2_BUF_FLAG_ERROR or shorter than a frame is kBadData (skipped, counted).
//
// ENODEV/EIO/ENXIO (unplugged) close everything and give kDisconnected; start() reopens, at
// most as often as the back-off allows (ReconnectBackoff on the injected clock), and applies
// the last set_controls() again.
//
// MJPEG: given an MjpegDecoder (LibjpegMjpegDecoder, target ge_hal_jpeg), start() negotiates
// MJPEG when config.format asks for it or when the camera has no YUYV at the wanted size,
// prepares the decoder for that size (start-up: its arenas are allocated then) and capture()
// decodes each frame into the caller's slot as YUYV, without allocating; format().format
// stays kYuyv (what capture() delivers), wire_format() says what the camera sends. A frame
// the decoder rejects is kBadData (skipped, counted in jpeg_errors). Without a decoder MJPEG
// is refused with kNotSupported. Not thread-safe: one capture thread.

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "hal/camera.hpp"
#include "hal/linux/mjpeg_decoder.hpp"
#include "hal/linux/reconnect_backoff.hpp"
#include "hal/linux/unique_fd.hpp"
#include "host/core/clock.hpp"

namespace ge::hal::linux_hal {

// --- Discovery (start-up and tool paths: allocates) -----------------------------------------

struct V4l2FrameRate {
  std::uint32_t numerator = 0;  // frame interval numerator / denominator seconds
  std::uint32_t denominator = 0;
  [[nodiscard]] double fps() const noexcept {
    return numerator == 0 ? 0.0 : static_cast<double>(denominator) / numerator;
  }
};

struct V4l2FrameSize {
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  // Discrete rates; empty when the driver gives a range (then min/max_fps) or none.
  std::vector<V4l2FrameRate> rates;
  double min_fps = 0.0;
  double max_fps = 0.0;
};

struct V4l2FormatInfo {
  std::uint32_t fourcc = 0;
  std::string fourcc_text;  // "YUYV", "MJPG"
  std::string description;  // the driver's text
  bool compressed = false;
  bool supported = false;  // V4l2Camera captures it without a decoder (YUYV; MJPEG needs one)
  // Discrete sizes; for a stepwise/continuous range, two entries (min and max) and
  // size_range set.
  std::vector<V4l2FrameSize> sizes;
  bool size_range = false;
};

struct V4l2DeviceInfo {
  std::string path;
  std::string driver;  // "uvcvideo", "vivid"
  std::string card;
  std::string bus_info;
  std::uint32_t device_caps = 0;
  std::vector<V4l2FormatInfo> formats;
};

// describe()'s answer: info, or why not (the message names the path).
struct V4l2Probe {
  bool ok = false;
  core::ErrorCode error = core::ErrorCode::kOk;
  int os_errno = 0;
  std::string message;
  V4l2DeviceInfo info;
};

// /dev/video* paths (dir is for tests), in numeric order. Lists nodes, capture or not.
[[nodiscard]] std::vector<std::string> list_devices(const std::string& dir = "/dev");
// Opens path, checks it is a V4L2 capture device and enumerates formats, sizes and rates.
[[nodiscard]] V4l2Probe describe(const std::string& path);
// "YUYV" from V4L2_PIX_FMT_YUYV.
[[nodiscard]] std::string fourcc_to_string(std::uint32_t fourcc);

// --- Capture ---------------------------------------------------------------------------------

// One mmap()ed kernel buffer, unmapped exactly once (before the fd that owns it closes).
class MappedBuffer {
 public:
  MappedBuffer() noexcept = default;
  MappedBuffer(void* data, std::size_t length) noexcept : data_(data), length_(length) {}
  ~MappedBuffer() { reset(); }
  MappedBuffer(const MappedBuffer&) = delete;
  MappedBuffer& operator=(const MappedBuffer&) = delete;
  MappedBuffer(MappedBuffer&& o) noexcept
      : data_(std::exchange(o.data_, nullptr)), length_(std::exchange(o.length_, 0)) {}
  MappedBuffer& operator=(MappedBuffer&& o) noexcept {
    if (this != &o) {
      reset();
      data_ = std::exchange(o.data_, nullptr);
      length_ = std::exchange(o.length_, 0);
    }
    return *this;
  }
  [[nodiscard]] std::span<const std::uint8_t> bytes() const noexcept {
    return {static_cast<const std::uint8_t*>(data_), length_};
  }
  void reset() noexcept;

 private:
  void* data_ = nullptr;
  std::size_t length_ = 0;
};

// What capture() does with the bytes of one dequeued buffer (src: its bytesused bytes):
// YUYV rows are copied into dst dropping the driver's line padding (bytes_per_line), MJPEG
// is decoded into dst by decoder. dst holds width * height * 2 bytes. Errors: kBadData
// (fewer bytes than a YUYV frame, or a frame the decoder rejects, with its message),
// kNotSupported (MJPEG without a decoder), and the decoder's kExhausted. No allocation.
struct V4l2FrameLayout {
  PixelFormat wire = PixelFormat::kYuyv;
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::uint32_t bytes_per_line = 0;  // YUYV only; 0 means width * 2
};
[[nodiscard]] core::Status unpack_frame(const V4l2FrameLayout& layout,
                                        std::span<const std::uint8_t> src, MjpegDecoder* decoder,
                                        std::span<std::uint8_t> dst) noexcept;

struct V4l2CameraConfig {
  std::string device = "/dev/video0";
  std::uint32_t width = 640;
  std::uint32_t height = 480;
  std::uint32_t fps = 30;                   // 0 leaves the device's rate
  PixelFormat format = PixelFormat::kYuyv;  // preferred wire format (MJPEG needs a decoder)
  std::uint32_t buffer_count = 4;           // kernel buffers asked for (the driver may give more)
  BackoffConfig reopen;
};

struct V4l2Counters {
  std::uint64_t frames = 0;            // delivered
  std::uint64_t error_frames = 0;      // V4L2_BUF_FLAG_ERROR
  std::uint64_t short_frames = 0;      // fewer bytes than a frame (YUYV) or empty (MJPEG)
  std::uint64_t jpeg_errors = 0;       // MJPEG frames the decoder rejected (corrupt)
  std::uint64_t unstamped_frames = 0;  // driver timestamp not CLOCK_MONOTONIC
  std::uint64_t sequence_gaps = 0;     // frames the device dropped (from sequence numbers)
  std::uint64_t disconnects = 0;
  std::uint64_t reopens = 0;  // successful start() after a disconnect
};

// Controls set_controls() could not apply because the device has no such control.
enum V4l2MissingControl : std::uint32_t {
  kMissingNone = 0,
  kMissingExposureAuto = 1u << 0,
  kMissingExposureAbsolute = 1u << 1,
  kMissingAutoWhiteBalance = 1u << 2,
  kMissingWhiteBalanceTemperature = 1u << 3,
  kMissingGain = 1u << 4,
};

class V4l2Camera final : public Camera {
 public:
  // mjpeg: the decoder for MJPEG cameras, or null (YUYV only).
  V4l2Camera(const core::Clock& clock, V4l2CameraConfig config,
             std::unique_ptr<MjpegDecoder> mjpeg = nullptr);
  ~V4l2Camera() override;
  V4l2Camera(const V4l2Camera&) = delete;
  V4l2Camera& operator=(const V4l2Camera&) = delete;

  // Errors: kDisconnected (no such node, permission, unplugged, or waiting out the back-off:
  // the message says which and names the path), kNotSupported (not a capture device, no
  // streaming, format or size not offered, MJPEG without a decoder), kIo.
  [[nodiscard]] core::Status start() override;
  void stop() noexcept override;
  [[nodiscard]] CameraFormat format() const noexcept override { return format_; }
  // Applies what the device has; a missing control is reported (kNotSupported naming them,
  // the others still applied), not fatal. Remembered and applied again on reopen.
  [[nodiscard]] core::Status set_controls(const ExposureControls& controls) override;
  [[nodiscard]] core::Result<FrameInfo> capture(std::span<std::uint8_t> dst,
                                                core::Nanos timeout_ns) noexcept override;

  // What the camera sends (kMjpeg: decoded to YUYV by capture()); valid after start().
  [[nodiscard]] PixelFormat wire_format() const noexcept { return wire_; }
  [[nodiscard]] bool streaming() const noexcept { return streaming_; }
  [[nodiscard]] const V4l2Counters& counters() const noexcept { return counters_; }
  [[nodiscard]] std::uint32_t missing_controls() const noexcept { return missing_controls_; }
  [[nodiscard]] std::size_t buffer_count() const noexcept { return buffers_.size(); }
  [[nodiscard]] const ReconnectBackoff& backoff() const noexcept { return backoff_; }
  [[nodiscard]] int fd() const noexcept { return fd_.get(); }

 private:
  [[nodiscard]] core::Status open_and_stream() noexcept;
  [[nodiscard]] core::Status configure_format() noexcept;
  [[nodiscard]] core::Status map_and_queue() noexcept;
  [[nodiscard]] core::Status apply_controls() noexcept;
  [[nodiscard]] core::Error fail(core::ErrorCode code, const char* what, int err) noexcept;
  [[nodiscard]] core::Error lost(int err) noexcept;
  void release() noexcept;

  const core::Clock& clock_;
  V4l2CameraConfig config_;
  UniqueFd fd_;
  std::vector<MappedBuffer> buffers_;  // filled at start(); emptied (unmapped) by release()
  std::unique_ptr<MjpegDecoder> mjpeg_;
  CameraFormat format_{};
  PixelFormat wire_ = PixelFormat::kYuyv;
  std::uint32_t bytes_per_line_ = 0;
  std::uint32_t size_image_ = 0;
  bool streaming_ = false;
  bool was_lost_ = false;
  bool have_controls_ = false;
  ExposureControls controls_{};
  std::uint32_t missing_controls_ = 0;
  bool have_sequence_ = false;
  std::uint32_t last_sequence_ = 0;
  ReconnectBackoff backoff_;
  V4l2Counters counters_;
  std::array<char, 256> message_{};  // owner-held text for errors that name the device
};

}  // namespace ge::hal::linux_hal
