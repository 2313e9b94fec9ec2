#include "hal/linux/v4l2_camera.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <time.h>

#include <algorithm>
#include <cerrno>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "host/core/clock.hpp"

namespace ge::hal::linux_hal {

namespace {

using core::ErrorCode;
using core::make_error;

int xioctl(int fd, unsigned long request, void* arg) noexcept {
  int r = 0;
  do {
    r = ::ioctl(fd, request, arg);
  } while (r < 0 && errno == EINTR);
  return r;
}

// The errors a USB camera gives once it is unplugged (uvcvideo: ENODEV; some drivers EIO).
bool is_disconnect(int err) noexcept {
  return err == ENODEV || err == EIO || err == ENXIO;
}

void format_into(std::span<char> out, const char* fmt, ...) noexcept
    __attribute__((format(printf, 2, 3)));
void format_into(std::span<char> out, const char* fmt, ...) noexcept {
  va_list args;
  va_start(args, fmt);
  (void)std::vsnprintf(out.data(), out.size(), fmt, args);
  va_end(args);
}

std::uint32_t capture_caps(const v4l2_capability& cap) noexcept {
  return (cap.capabilities & V4L2_CAP_DEVICE_CAPS) != 0 ? cap.device_caps : cap.capabilities;
}

std::string text_of(const __u8* field, std::size_t size) {
  const char* p = reinterpret_cast<const char*>(field);
  return std::string(p, strnlen(p, size));
}

// Opens path and checks that it is a single-planar V4L2 capture node. On failure, the error
// with a message naming the path in msg.
core::Result<UniqueFd> open_capture_node(const std::string& path, std::span<char> msg,
                                         v4l2_capability& cap) noexcept {
  UniqueFd fd(::open(path.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC));
  if (!fd) {
    const int err = errno;
    if (err == ENOENT) {
      format_into(msg,
                  "%s: no such device node (camera unplugged or wrong camera.device? "
                  "`groundeye devices` lists the cameras)",
                  path.c_str());
    } else if (err == EACCES || err == EPERM) {
      format_into(msg, "%s: permission denied (add the user to the 'video' group)", path.c_str());
    } else {
      format_into(msg, "%s: cannot open: %s", path.c_str(), std::strerror(err));
    }
    return make_error(ErrorCode::kDisconnected, msg.data(), err);
  }
  struct stat st {};
  if (::fstat(fd.get(), &st) != 0 || !S_ISCHR(st.st_mode)) {
    format_into(msg, "%s: not a V4L2 capture device (not a character device node)", path.c_str());
    return make_error(ErrorCode::kNotSupported, msg.data(), ENOTTY);
  }
  cap = {};
  if (xioctl(fd.get(), VIDIOC_QUERYCAP, &cap) != 0) {
    const int err = errno;
    if (is_disconnect(err)) {
      format_into(msg, "%s: device went away while opening: %s", path.c_str(), std::strerror(err));
      return make_error(ErrorCode::kDisconnected, msg.data(), err);
    }
    format_into(msg, "%s: not a V4L2 capture device (VIDIOC_QUERYCAP: %s)", path.c_str(),
                std::strerror(err));
    return make_error(ErrorCode::kNotSupported, msg.data(), err);
  }
  const std::uint32_t caps = capture_caps(cap);
  if ((caps & V4L2_CAP_VIDEO_CAPTURE) == 0) {
    const char* why = (caps & V4L2_CAP_VIDEO_CAPTURE_MPLANE) != 0
                          ? "multi-planar capture only, which this driver does not support"
                          : "an output, metadata or other kind of node";
    format_into(msg, "%s: not a V4L2 capture device (%s '%s': %s)", path.c_str(),
                reinterpret_cast<const char*>(cap.driver), reinterpret_cast<const char*>(cap.card),
                why);
    return make_error(ErrorCode::kNotSupported, msg.data(), 0);
  }
  return fd;
}

void frame_rates(int fd, std::uint32_t fourcc, V4l2FrameSize& size) {
  v4l2_frmivalenum iv{};
  iv.pixel_format = fourcc;
  iv.width = size.width;
  iv.height = size.height;
  for (iv.index = 0; xioctl(fd, VIDIOC_ENUM_FRAMEINTERVALS, &iv) == 0; ++iv.index) {
    if (iv.type == V4L2_FRMIVAL_TYPE_DISCRETE) {
      size.rates.push_back({iv.discrete.numerator, iv.discrete.denominator});
      continue;
    }
    // Stepwise or continuous: the longest interval is the slowest rate.
    const V4l2FrameRate slow{iv.stepwise.max.numerator, iv.stepwise.max.denominator};
    const V4l2FrameRate fast{iv.stepwise.min.numerator, iv.stepwise.min.denominator};
    size.min_fps = slow.fps();
    size.max_fps = fast.fps();
    return;
  }
  for (const V4l2FrameRate& r : size.rates) {
    size.min_fps = size.min_fps == 0.0 ? r.fps() : std::min(size.min_fps, r.fps());
    size.max_fps = std::max(size.max_fps, r.fps());
  }
}

void frame_sizes(int fd, V4l2FormatInfo& format) {
  v4l2_frmsizeenum fs{};
  fs.pixel_format = format.fourcc;
  for (fs.index = 0; xioctl(fd, VIDIOC_ENUM_FRAMESIZES, &fs) == 0; ++fs.index) {
    if (fs.type == V4L2_FRMSIZE_TYPE_DISCRETE) {
      V4l2FrameSize size;
      size.width = fs.discrete.width;
      size.height = fs.discrete.height;
      frame_rates(fd, format.fourcc, size);
      format.sizes.push_back(std::move(size));
      continue;
    }
    format.size_range = true;
    for (const auto& [w, h] : {std::pair{fs.stepwise.min_width, fs.stepwise.min_height},
                               std::pair{fs.stepwise.max_width, fs.stepwise.max_height}}) {
      V4l2FrameSize size;
      size.width = w;
      size.height = h;
      frame_rates(fd, format.fourcc, size);
      format.sizes.push_back(std::move(size));
    }
    return;
  }
}

}  // namespace

// --- Discovery -------------------------------------------------------------------------------

std::string fourcc_to_string(std::uint32_t fourcc) {
  std::string text;
  for (int shift = 0; shift < 32; shift += 8) {
    const char c = static_cast<char>((fourcc >> shift) & 0xFF);
    if (c != ' ' && c != '\0') text += c >= 0x20 && c < 0x7F ? c : '?';
  }
  if ((fourcc & (1u << 31)) != 0) text += "-BE";
  return text;
}

std::vector<std::string> list_devices(const std::string& dir) {
  std::vector<std::pair<unsigned long, std::string>> found;
  DIR* d = ::opendir(dir.c_str());
  if (d == nullptr) return {};
  while (const dirent* e = ::readdir(d)) {
    const std::string_view name = e->d_name;
    if (name.size() <= 5 || name.substr(0, 5) != "video") continue;
    const std::string_view digits = name.substr(5);
    if (!std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) {
      continue;
    }
    found.emplace_back(std::strtoul(std::string(digits).c_str(), nullptr, 10),
                       dir + "/" + std::string(name));
  }
  ::closedir(d);
  std::sort(found.begin(), found.end());
  std::vector<std::string> paths;
  for (auto& [n, path] : found) paths.push_back(std::move(path));
  return paths;
}

V4l2Probe describe(const std::string& path) {
  V4l2Probe probe;
  std::array<char, 256> msg{};
  v4l2_capability cap{};
  core::Result<UniqueFd> fd = open_capture_node(path, msg, cap);
  if (!fd.ok()) {
    probe.error = fd.error().code;
    probe.os_errno = fd.error().os_errno;
    probe.message = msg.data();
    return probe;
  }
  V4l2DeviceInfo& info = probe.info;
  info.path = path;
  info.driver = text_of(cap.driver, sizeof cap.driver);
  info.card = text_of(cap.card, sizeof cap.card);
  info.bus_info = text_of(cap.bus_info, sizeof cap.bus_info);
  info.device_caps = capture_caps(cap);
  v4l2_fmtdesc desc{};
  desc.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  for (desc.index = 0; xioctl(fd->get(), VIDIOC_ENUM_FMT, &desc) == 0; ++desc.index) {
    V4l2FormatInfo format;
    format.fourcc = desc.pixelformat;
    format.fourcc_text = fourcc_to_string(desc.pixelformat);
    format.description = text_of(desc.description, sizeof desc.description);
    format.compressed = (desc.flags & V4L2_FMT_FLAG_COMPRESSED) != 0;
    format.supported = desc.pixelformat == V4L2_PIX_FMT_YUYV;
    frame_sizes(fd->get(), format);
    info.formats.push_back(std::move(format));
  }
  probe.ok = true;
  return probe;
}

// --- Capture ---------------------------------------------------------------------------------

void MappedBuffer::reset() noexcept {
  if (data_ != nullptr) ::munmap(data_, length_);
  data_ = nullptr;
  length_ = 0;
}

core::Status unpack_frame(const V4l2FrameLayout& layout, std::span<const std::uint8_t> src,
                          MjpegDecoder* decoder, std::span<std::uint8_t> dst) noexcept {
  const std::size_t row_bytes = static_cast<std::size_t>(layout.width) * 2;
  if (dst.size() < row_bytes * layout.height) {
    return make_error(ErrorCode::kInvalidArgument, "frame buffer smaller than the frame");
  }
  if (layout.wire == PixelFormat::kMjpeg) {
    if (decoder == nullptr) return make_error(ErrorCode::kNotSupported, "MJPEG without a decoder");
    if (src.empty()) return make_error(ErrorCode::kBadData, "empty MJPEG buffer (skipped)");
    return decoder->decode(src, dst);
  }
  const std::size_t stride = layout.bytes_per_line != 0 ? layout.bytes_per_line : row_bytes;
  if (layout.height == 0) return {};
  const std::size_t needed = stride * (layout.height - 1) + row_bytes;
  if (stride < row_bytes || src.size() < needed) {
    return make_error(ErrorCode::kBadData, "camera frame shorter than the format (skipped)");
  }
  if (stride == row_bytes) {
    std::memcpy(dst.data(), src.data(), row_bytes * layout.height);
  } else {
    for (std::uint32_t y = 0; y < layout.height; ++y) {
      std::memcpy(dst.data() + y * row_bytes, src.data() + y * stride, row_bytes);
    }
  }
  return {};
}

V4l2Camera::V4l2Camera(const core::Clock& clock, V4l2CameraConfig config,
                       std::unique_ptr<MjpegDecoder> mjpeg)
    : clock_(clock),
      config_(std::move(config)),
      mjpeg_(std::move(mjpeg)),
      backoff_(clock, config_.reopen) {
  format_ = {config_.width, config_.height, PixelFormat::kYuyv, config_.fps};
}

V4l2Camera::~V4l2Camera() {
  release();
}

core::Error V4l2Camera::fail(ErrorCode code, const char* what, int err) noexcept {
  format_into(message_, "%s: %s: %s", config_.device.c_str(), what,
              err != 0 ? std::strerror(err) : "refused");
  return make_error(code, message_.data(), err);
}

core::Error V4l2Camera::lost(int err) noexcept {
  release();
  ++counters_.disconnects;
  was_lost_ = true;
  have_sequence_ = false;
  backoff_.failed();  // the first reopen waits the initial back-off
  format_into(message_, "%s: camera went away (%s); start() reopens it", config_.device.c_str(),
              std::strerror(err));
  return make_error(ErrorCode::kDisconnected, message_.data(), err);
}

void V4l2Camera::release() noexcept {
  if (fd_ && streaming_) {
    v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    (void)xioctl(fd_.get(), VIDIOC_STREAMOFF, &type);
  }
  streaming_ = false;
  const bool had_buffers = !buffers_.empty();
  buffers_.clear();  // munmap before the buffers are freed
  if (fd_ && had_buffers) {
    v4l2_requestbuffers req{};
    req.count = 0;
    req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    req.memory = V4L2_MEMORY_MMAP;
    (void)xioctl(fd_.get(), VIDIOC_REQBUFS, &req);
  }
  fd_.reset();
}

void V4l2Camera::stop() noexcept {
  release();
}

core::Status V4l2Camera::start() {
  if (streaming_) return {};
  if (!backoff_.may_attempt()) {
    const core::Nanos wait_ms =
        (backoff_.next_attempt_ns() - clock_.now_ns()) / core::kNanosPerMilli;
    format_into(message_, "%s: camera not available; next reopen attempt in %lld ms",
                config_.device.c_str(), static_cast<long long>(wait_ms));
    return make_error(ErrorCode::kDisconnected, message_.data());
  }
  const core::Status s = open_and_stream();
  if (!s.ok()) {
    release();
    backoff_.failed();
    return s;
  }
  backoff_.succeeded();
  if (was_lost_) {
    ++counters_.reopens;
    was_lost_ = false;
  }
  return {};
}

core::Status V4l2Camera::open_and_stream() noexcept {
  if (config_.format == PixelFormat::kMjpeg && !mjpeg_) {
    format_into(message_,
                "%s: MJPEG capture needs an MJPEG decoder and this camera was built without "
                "one (LibjpegMjpegDecoder, ge_hal_jpeg); choose a YUYV mode (`groundeye "
                "devices` lists them)",
                config_.device.c_str());
    return make_error(ErrorCode::kNotSupported, message_.data());
  }
  v4l2_capability cap{};
  core::Result<UniqueFd> fd = open_capture_node(config_.device, message_, cap);
  if (!fd.ok()) return fd.error();
  fd_ = std::move(fd).value();
  if ((capture_caps(cap) & V4L2_CAP_STREAMING) == 0) {
    format_into(message_, "%s: the device cannot stream (no V4L2_CAP_STREAMING)",
                config_.device.c_str());
    return make_error(ErrorCode::kNotSupported, message_.data());
  }
  if (const core::Status s = configure_format(); !s.ok()) return s;
  if (const core::Status s = map_and_queue(); !s.ok()) return s;
  if (have_controls_) (void)apply_controls();  // best effort; set_controls() reported it
  return {};
}

core::Status V4l2Camera::configure_format() noexcept {
  // Wire formats in order of preference: the configured one first; MJPEG only with a decoder.
  std::array<std::uint32_t, 2> order{V4L2_PIX_FMT_YUYV, V4L2_PIX_FMT_MJPEG};
  if (config_.format == PixelFormat::kMjpeg) std::swap(order[0], order[1]);
  v4l2_format fmt{};
  bool taken = false;
  for (const std::uint32_t fourcc : order) {
    if (fourcc == V4L2_PIX_FMT_MJPEG && !mjpeg_) continue;
    fmt = {};
    fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    fmt.fmt.pix.width = config_.width;
    fmt.fmt.pix.height = config_.height;
    fmt.fmt.pix.pixelformat = fourcc;
    fmt.fmt.pix.field = V4L2_FIELD_NONE;
    if (xioctl(fd_.get(), VIDIOC_S_FMT, &fmt) != 0) {
      const int err = errno;
      if (is_disconnect(err)) return lost(err);
      return fail(ErrorCode::kIo, "VIDIOC_S_FMT", err);
    }
    const v4l2_pix_format& got = fmt.fmt.pix;
    if (got.pixelformat == fourcc && got.width == config_.width && got.height == config_.height) {
      taken = true;
      break;
    }
  }
  const v4l2_pix_format& pix = fmt.fmt.pix;
  if (!taken) {
    const std::string offered = fourcc_to_string(pix.pixelformat);
    format_into(message_,
                "%s: the device does not capture %u x %u %s (it offers %u x %u %s); "
                "`groundeye devices` lists its modes",
                config_.device.c_str(), config_.width, config_.height,
                mjpeg_ ? "YUYV or MJPEG" : "YUYV", pix.width, pix.height, offered.c_str());
    return make_error(ErrorCode::kNotSupported, message_.data());
  }
  size_image_ = pix.sizeimage;
  if (pix.pixelformat == V4L2_PIX_FMT_MJPEG) {
    wire_ = PixelFormat::kMjpeg;
    bytes_per_line_ = 0;
    // Start-up: the decoder reserves its working memory for this size now.
    if (const core::Status s = mjpeg_->prepare(pix.width, pix.height); !s.ok()) {
      format_into(message_, "%s: %s", config_.device.c_str(), s.error().message);
      return make_error(s.error().code, message_.data());
    }
  } else {
    wire_ = PixelFormat::kYuyv;
    bytes_per_line_ = pix.bytesperline != 0 ? pix.bytesperline : pix.width * 2;
    if (bytes_per_line_ < pix.width * 2 ||
        size_image_ < bytes_per_line_ * (pix.height - 1) + pix.width * 2) {
      format_into(message_, "%s: driver reports an impossible layout (%u bytes per line, %u bytes)",
                  config_.device.c_str(), bytes_per_line_, size_image_);
      return make_error(ErrorCode::kBadData, message_.data());
    }
  }
  format_ = {pix.width, pix.height, PixelFormat::kYuyv, 0};

  v4l2_streamparm parm{};
  parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (xioctl(fd_.get(), VIDIOC_G_PARM, &parm) == 0 &&
      (parm.parm.capture.capability & V4L2_CAP_TIMEPERFRAME) != 0) {
    if (config_.fps > 0) {
      parm.parm.capture.timeperframe = {1, config_.fps};
      if (xioctl(fd_.get(), VIDIOC_S_PARM, &parm) != 0) {
        const int err = errno;
        if (is_disconnect(err)) return lost(err);
        return fail(ErrorCode::kIo, "VIDIOC_S_PARM (frame rate)", err);
      }
    }
    const v4l2_fract tpf = parm.parm.capture.timeperframe;
    if (tpf.numerator != 0) format_.fps = (tpf.denominator + tpf.numerator / 2) / tpf.numerator;
  }
  return {};
}

core::Status V4l2Camera::map_and_queue() noexcept {
  v4l2_requestbuffers req{};
  req.count = config_.buffer_count;
  req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  req.memory = V4L2_MEMORY_MMAP;
  if (xioctl(fd_.get(), VIDIOC_REQBUFS, &req) != 0) {
    const int err = errno;
    if (is_disconnect(err)) return lost(err);
    return fail(err == EINVAL ? ErrorCode::kNotSupported : ErrorCode::kIo,
                "VIDIOC_REQBUFS (mmap streaming)", err);
  }
  if (req.count < 2) {
    format_into(message_, "%s: the driver gave %u buffers; streaming needs at least 2",
                config_.device.c_str(), req.count);
    return make_error(ErrorCode::kExhausted, message_.data());
  }
  buffers_.reserve(req.count);  // start-up path: the one allocation of the camera
  for (std::uint32_t i = 0; i < req.count; ++i) {
    v4l2_buffer buf{};
    buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buf.memory = V4L2_MEMORY_MMAP;
    buf.index = i;
    if (xioctl(fd_.get(), VIDIOC_QUERYBUF, &buf) != 0) {
      return fail(ErrorCode::kIo, "VIDIOC_QUERYBUF", errno);
    }
    void* data = ::mmap(nullptr, buf.length, PROT_READ, MAP_SHARED, fd_.get(), buf.m.offset);
    if (data == MAP_FAILED) return fail(ErrorCode::kIo, "mmap of a capture buffer", errno);
    buffers_.emplace_back(data, buf.length);
  }
  for (std::uint32_t i = 0; i < req.count; ++i) {
    v4l2_buffer buf{};
    buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buf.memory = V4L2_MEMORY_MMAP;
    buf.index = i;
    if (xioctl(fd_.get(), VIDIOC_QBUF, &buf) != 0)
      return fail(ErrorCode::kIo, "VIDIOC_QBUF", errno);
  }
  v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (xioctl(fd_.get(), VIDIOC_STREAMON, &type) != 0) {
    const int err = errno;
    if (is_disconnect(err)) return lost(err);
    return fail(ErrorCode::kIo, "VIDIOC_STREAMON", err);
  }
  streaming_ = true;
  return {};
}

core::Status V4l2Camera::set_controls(const ExposureControls& controls) {
  controls_ = controls;
  have_controls_ = true;
  if (!fd_) return {};  // applied when start() opens the device
  return apply_controls();
}

core::Status V4l2Camera::apply_controls() noexcept {
  enum class Applied : std::uint8_t { kOk, kMissing, kFailed };
  std::uint32_t missing = 0;
  int failed_errno = 0;
  const char* failed_name = nullptr;
  // Sets one control, clamped to the device's range.
  const auto set = [&](std::uint32_t id, std::int32_t value) -> Applied {
    v4l2_queryctrl q{};
    q.id = id;
    if (xioctl(fd_.get(), VIDIOC_QUERYCTRL, &q) != 0 || (q.flags & V4L2_CTRL_FLAG_DISABLED) != 0) {
      return Applied::kMissing;
    }
    v4l2_control c{id, std::clamp(value, q.minimum, q.maximum)};
    return xioctl(fd_.get(), VIDIOC_S_CTRL, &c) == 0 ? Applied::kOk : Applied::kFailed;
  };
  // Records the outcome: a missing control by its bit, the first failure with its errno.
  const auto note = [&](Applied r, std::uint32_t missing_bit, const char* name) {
    if (r == Applied::kMissing) missing |= missing_bit;
    if (r == Applied::kFailed && failed_name == nullptr) {
      failed_errno = errno;
      failed_name = name;
    }
  };
  const ExposureControls& w = controls_;
  Applied exposure = set(V4L2_CID_EXPOSURE_AUTO,
                         w.auto_exposure ? V4L2_EXPOSURE_APERTURE_PRIORITY : V4L2_EXPOSURE_MANUAL);
  // UVC cameras call their automatic mode aperture priority; others only V4L2_EXPOSURE_AUTO.
  if (exposure == Applied::kFailed && w.auto_exposure) {
    exposure = set(V4L2_CID_EXPOSURE_AUTO, V4L2_EXPOSURE_AUTO);
  }
  note(exposure, kMissingExposureAuto, "exposure_auto");
  if (!w.auto_exposure) {
    note(set(V4L2_CID_EXPOSURE_ABSOLUTE, w.exposure_100us), kMissingExposureAbsolute,
         "exposure_absolute");
  }
  note(set(V4L2_CID_AUTO_WHITE_BALANCE, w.auto_white_balance ? 1 : 0), kMissingAutoWhiteBalance,
       "white_balance_automatic");
  if (!w.auto_white_balance) {
    note(set(V4L2_CID_WHITE_BALANCE_TEMPERATURE, w.white_balance_k),
         kMissingWhiteBalanceTemperature, "white_balance_temperature");
  }
  if (w.gain >= 0) {
    // A fixed gain needs automatic gain off; a camera without autogain is fine.
    if (const Applied r = set(V4L2_CID_AUTOGAIN, 0); r == Applied::kFailed) {
      note(r, 0, "gain_automatic");
    }
    note(set(V4L2_CID_GAIN, w.gain), kMissingGain, "gain");
  }
  missing_controls_ = missing;
  if (failed_name != nullptr) {
    if (is_disconnect(failed_errno)) return lost(failed_errno);
    format_into(message_, "%s: setting %s failed: %s", config_.device.c_str(), failed_name,
                std::strerror(failed_errno));
    return make_error(ErrorCode::kIo, message_.data(), failed_errno);
  }
  if (missing != 0) {
    format_into(message_, "%s: the camera has no%s%s%s%s%s control; the others were applied",
                config_.device.c_str(), (missing & kMissingExposureAuto) ? " exposure_auto" : "",
                (missing & kMissingExposureAbsolute) ? " exposure_absolute" : "",
                (missing & kMissingAutoWhiteBalance) ? " white_balance_automatic" : "",
                (missing & kMissingWhiteBalanceTemperature) ? " white_balance_temperature" : "",
                (missing & kMissingGain) ? " gain" : "");
    return make_error(ErrorCode::kNotSupported, message_.data());
  }
  return {};
}

core::Result<FrameInfo> V4l2Camera::capture(std::span<std::uint8_t> dst,
                                            core::Nanos timeout_ns) noexcept {
  if (!streaming_) {
    if (was_lost_) {
      format_into(message_, "%s: camera gone; start() reopens it", config_.device.c_str());
      return make_error(ErrorCode::kDisconnected, message_.data());
    }
    return make_error(ErrorCode::kStopped, "V4L2 camera not started (call start())");
  }
  if (dst.size() < format_.frame_bytes()) {
    return make_error(ErrorCode::kInvalidArgument,
                      "capture buffer smaller than format().frame_bytes()");
  }
  const core::Nanos deadline = core::monotonic_now_ns() + std::max<core::Nanos>(timeout_ns, 0);
  v4l2_buffer buf{};
  for (;;) {
    buf = {};
    buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buf.memory = V4L2_MEMORY_MMAP;
    if (xioctl(fd_.get(), VIDIOC_DQBUF, &buf) == 0) break;
    const int err = errno;
    if (is_disconnect(err)) return lost(err);
    if (err != EAGAIN) return fail(ErrorCode::kIo, "VIDIOC_DQBUF", err);
    const core::Nanos left = deadline - core::monotonic_now_ns();
    if (left <= 0) return make_error(ErrorCode::kWouldBlock, "no camera frame in time");
    pollfd p{fd_.get(), POLLIN, 0};
    const timespec ts{static_cast<time_t>(left / core::kNanosPerSecond),
                      static_cast<long>(left % core::kNanosPerSecond)};
    const int r = ::ppoll(&p, 1, &ts, nullptr);
    if (r == 0) return make_error(ErrorCode::kWouldBlock, "no camera frame in time");
    if (r < 0 && errno != EINTR) return fail(ErrorCode::kIo, "poll", errno);
    if (r > 0 && (p.revents & POLLIN) == 0 && (p.revents & (POLLERR | POLLHUP | POLLNVAL)) != 0) {
      // The V4L2 core answers POLLERR | POLLHUP for an unregistered (unplugged) node; a
      // live one gives POLLERR only when nothing is queued, which never happens here. Ask
      // DQBUF once more for the errno that tells which.
      buf = {};
      buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
      buf.memory = V4L2_MEMORY_MMAP;
      if (xioctl(fd_.get(), VIDIOC_DQBUF, &buf) == 0) break;
      const int again = errno;
      if (is_disconnect(again) || (p.revents & POLLHUP) != 0) return lost(again);
      return fail(ErrorCode::kIo, "poll reported an error on the capture queue", again);
    }
  }

  const auto requeue = [&]() -> core::Status {
    if (xioctl(fd_.get(), VIDIOC_QBUF, &buf) == 0) return {};
    const int err = errno;
    if (is_disconnect(err)) return lost(err);
    return fail(ErrorCode::kIo, "VIDIOC_QBUF", err);
  };
  if (buf.index >= buffers_.size()) {
    return fail(ErrorCode::kIo, "VIDIOC_DQBUF returned an unknown buffer index", 0);
  }
  if ((buf.flags & V4L2_BUF_FLAG_ERROR) != 0) {
    ++counters_.error_frames;
    if (const core::Status s = requeue(); !s.ok()) return s.error();
    return make_error(ErrorCode::kBadData, "camera frame flagged V4L2_BUF_FLAG_ERROR (skipped)");
  }
  const std::size_t row_bytes = static_cast<std::size_t>(format_.width) * 2;
  const std::span<const std::uint8_t> mapped = buffers_[buf.index].bytes();
  const std::span<const std::uint8_t> src =
      mapped.first(std::min<std::size_t>(buf.bytesused, mapped.size()));
  const V4l2FrameLayout layout{wire_, format_.width, format_.height, bytes_per_line_};
  if (const core::Status s = unpack_frame(layout, src, mjpeg_.get(), dst); !s.ok()) {
    if (wire_ == PixelFormat::kMjpeg && !src.empty()) {
      ++counters_.jpeg_errors;
    } else {
      ++counters_.short_frames;
    }
    if (const core::Status q = requeue(); !q.ok()) return q.error();
    return s.error();
  }
  FrameInfo info;
  if ((buf.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC) {
    info.stamp_ns = static_cast<core::Nanos>(buf.timestamp.tv_sec) * core::kNanosPerSecond +
                    static_cast<core::Nanos>(buf.timestamp.tv_usec) * core::kNanosPerMicro;
  } else {
    ++counters_.unstamped_frames;
    info.stamp_ns = core::monotonic_now_ns();
  }
  if (have_sequence_ && buf.sequence != last_sequence_ + 1) {
    counters_.sequence_gaps += buf.sequence - last_sequence_ - 1;
  }
  have_sequence_ = true;
  last_sequence_ = buf.sequence;
  info.sequence = buf.sequence;
  info.width = format_.width;
  info.height = format_.height;
  info.format = PixelFormat::kYuyv;
  info.bytes_used = row_bytes * format_.height;
  if (const core::Status s = requeue(); !s.ok()) return s.error();
  ++counters_.frames;
  return info;
}

}  // namespace ge::hal::linux_hal
