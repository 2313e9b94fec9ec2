#include "hal/linux/libjpeg_mjpeg_decoder.hpp"

// clang-format off
#include <csetjmp>
#include <cstdio>   // jpeglib.h needs FILE and size_t first
#include <jpeglib.h>
#include <jerror.h>
// clang-format on

#include <algorithm>
#include <cstring>
#include <new>
#include <vector>

namespace ge::hal::linux_hal {

namespace {

using core::ErrorCode;
using core::make_error;

// Rows and blocks handed to libjpeg start on 64-byte boundaries: libjpeg-turbo's SIMD code
// wants 16/32-byte alignment (its own jmemmgr.c uses ALIGN_SIZE 32) and may touch the
// padding up to the next boundary at the end of a row.
constexpr std::size_t kAlign = 64;
constexpr std::size_t round_up(std::size_t n, std::size_t to) noexcept {
  return (n + to - 1) / to * to;
}

// Permanent pool: at most 4 DC + 4 AC Huffman tables (JHUFF_TBL, ~280 bytes), 4 quantisation
// tables (JQUANT_TBL, 130 bytes) and jpeg_mem_src's source manager, each allocated once.
constexpr std::size_t kPermanentArenaBytes = 16 * 1024;

// Image pool, from libjpeg-turbo 2.1's decompressor for a single-scan image without fancy
// upsampling: the range-limit table (~1.4 KiB), one MCU of coefficients (10 JBLOCKs), the
// Huffman decoders' derived tables (~1.6 KiB each, up to 8), the IDCT multiplier tables,
// then per component the main controller's v_samp * 8 rows of its width and the upsampler's
// max_v_samp rows of the output width. With sampling factors of at most 4 that is at most
// 3 components x 32 rows of the MCU-padded width, plus 64 KiB for the fixed parts.
// LibjpegMjpegDecoder.ImageArenaPeakIsWellBelowItsSize measures the margin.
std::size_t image_arena_bytes_for(std::uint32_t width) noexcept {
  const std::size_t row = round_up(width, 32) + kAlign;
  return 64 * 1024 + 3 * 32 * row;
}

struct Arena {
  std::vector<unsigned char> storage;  // reserved by prepare(); never resized afterwards
  unsigned char* base = nullptr;       // storage.data() rounded up to kAlign
  std::size_t capacity = 0;
  std::size_t used = 0;
  std::size_t peak = 0;

  void reserve(std::size_t bytes) {
    storage.assign(bytes + kAlign, 0);
    const auto addr = reinterpret_cast<std::uintptr_t>(storage.data());
    base = storage.data() + (round_up(addr, kAlign) - addr);
    capacity = bytes;
    used = 0;
    peak = 0;
  }
  [[nodiscard]] void* take(std::size_t bytes) noexcept {
    const std::size_t n = round_up(bytes == 0 ? 1 : bytes, kAlign);
    if (n > capacity - used) return nullptr;
    void* p = base + used;
    used += n;
    peak = std::max(peak, used);
    return p;
  }
};

}  // namespace

struct LibjpegMjpegDecoder::State {
  jpeg_decompress_struct cinfo{};
  jpeg_error_mgr err{};
  std::jmp_buf jump{};
  bool created = false;
  bool prepared = false;
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  Arena permanent;
  Arena image;
  void (*libjpeg_free_pool)(j_common_ptr, int) = nullptr;
  std::vector<JSAMPLE> row;  // one decoded scanline, 3 samples a pixel, padded
  // Per frame.
  bool out_of_memory = false;
  bool refused_multi_scan = false;
  int warnings = 0;
  char libjpeg_text[JMSG_LENGTH_MAX]{};
  char message[JMSG_LENGTH_MAX + 160]{};
  MjpegDecoderCounters counters;

  [[nodiscard]] core::Status run(std::span<const std::uint8_t> jpeg,
                                 std::span<std::uint8_t> yuyv) noexcept;
  [[nodiscard]] core::Status reject(ErrorCode code) noexcept {
    jpeg_abort_decompress(&cinfo);  // frees the image pool: the arena resets
    if (code == ErrorCode::kExhausted) {
      ++counters.out_of_memory;
    } else {
      ++counters.corrupt;
    }
    return make_error(code, message);
  }
};

namespace {

using State = LibjpegMjpegDecoder::State;

State& state_of(j_common_ptr cinfo) noexcept {
  return *static_cast<State*>(cinfo->client_data);
}

// --- error manager: never returns, never prints ---------------------------------------------

[[noreturn]] void on_error_exit(j_common_ptr cinfo) {
  State& s = state_of(cinfo);
  (*cinfo->err->format_message)(cinfo, s.libjpeg_text);
  std::longjmp(s.jump, 1);
}

void on_emit_message(j_common_ptr cinfo, int msg_level) {
  if (msg_level >= 0) return;  // trace messages
  State& s = state_of(cinfo);
  if (s.warnings++ == 0) (*cinfo->err->format_message)(cinfo, s.libjpeg_text);
}

void on_output_message(j_common_ptr) {}

// --- memory manager over the arenas ----------------------------------------------------------

void* arena_alloc(j_common_ptr cinfo, int pool_id, std::size_t bytes) {
  State& s = state_of(cinfo);
  Arena& arena = pool_id == JPOOL_PERMANENT ? s.permanent : s.image;
  void* p = arena.take(bytes);
  if (p == nullptr) {
    s.out_of_memory = true;
    ERREXIT1(cinfo, JERR_OUT_OF_MEMORY, pool_id == JPOOL_PERMANENT ? 1 : 2);
  }
  return p;
}

JSAMPARRAY arena_alloc_sarray(j_common_ptr cinfo, int pool_id, JDIMENSION samples_per_row,
                              JDIMENSION rows) {
  auto* table = static_cast<JSAMPARRAY>(arena_alloc(cinfo, pool_id, rows * sizeof(JSAMPROW)));
  const std::size_t row_bytes = round_up(std::size_t{samples_per_row} * sizeof(JSAMPLE), kAlign);
  auto* data = static_cast<JSAMPLE*>(arena_alloc(cinfo, pool_id, row_bytes * rows));
  for (JDIMENSION r = 0; r < rows; ++r) table[r] = data + r * row_bytes / sizeof(JSAMPLE);
  return table;
}

JBLOCKARRAY arena_alloc_barray(j_common_ptr cinfo, int pool_id, JDIMENSION blocks_per_row,
                               JDIMENSION rows) {
  auto* table = static_cast<JBLOCKARRAY>(arena_alloc(cinfo, pool_id, rows * sizeof(JBLOCKROW)));
  const std::size_t row_bytes = round_up(std::size_t{blocks_per_row} * sizeof(JBLOCK), kAlign);
  auto* data = static_cast<unsigned char*>(arena_alloc(cinfo, pool_id, row_bytes * rows));
  for (JDIMENSION r = 0; r < rows; ++r) {
    table[r] = reinterpret_cast<JBLOCKROW>(data + r * row_bytes);
  }
  return table;
}

// Whole-image buffers: only progressive or multi-scan files need them.
jvirt_sarray_ptr refuse_virt_sarray(j_common_ptr cinfo, int, boolean, JDIMENSION, JDIMENSION,
                                    JDIMENSION) {
  state_of(cinfo).refused_multi_scan = true;
  ERREXIT(cinfo, JERR_NOT_COMPILED);
  return nullptr;
}
jvirt_barray_ptr refuse_virt_barray(j_common_ptr cinfo, int, boolean, JDIMENSION, JDIMENSION,
                                    JDIMENSION) {
  state_of(cinfo).refused_multi_scan = true;
  ERREXIT(cinfo, JERR_NOT_COMPILED);
  return nullptr;
}
void no_virt_arrays_to_realize(j_common_ptr) {}

void arena_free_pool(j_common_ptr cinfo, int pool_id) {
  State& s = state_of(cinfo);
  s.image.used = 0;
  if (pool_id == JPOOL_PERMANENT) {
    s.permanent.used = 0;
    // What jpeg_create_decompress allocated before the methods were replaced.
    s.libjpeg_free_pool(cinfo, pool_id);
  }
}

void pack_yuyv(const JSAMPLE* ycc, std::uint32_t width, std::uint8_t* out) noexcept {
  for (std::uint32_t x = 0; x < width; x += 2, ycc += 6, out += 4) {
    out[0] = ycc[0];
    out[1] = static_cast<std::uint8_t>((ycc[1] + ycc[4] + 1) >> 1);
    out[2] = ycc[3];
    out[3] = static_cast<std::uint8_t>((ycc[2] + ycc[5] + 1) >> 1);
  }
}

void pack_grey(const JSAMPLE* y, std::uint32_t width, std::uint8_t* out) noexcept {
  for (std::uint32_t x = 0; x < width; x += 2, y += 2, out += 4) {
    out[0] = y[0];
    out[1] = 128;
    out[2] = y[1];
    out[3] = 128;
  }
}

}  // namespace

// Runs inside decode()'s setjmp: holds only trivially destructible locals.
core::Status State::run(std::span<const std::uint8_t> jpeg, std::span<std::uint8_t> yuyv) noexcept {
  jpeg_mem_src(&cinfo, jpeg.data(), static_cast<unsigned long>(jpeg.size()));
  if (jpeg_read_header(&cinfo, TRUE) != JPEG_HEADER_OK) {
    std::snprintf(message, sizeof message, "MJPEG frame holds tables but no image");
    return reject(ErrorCode::kBadData);
  }
  if (cinfo.image_width != width || cinfo.image_height != height) {
    std::snprintf(message, sizeof message,
                  "MJPEG frame is %u x %u, the stream was negotiated at %u x %u", cinfo.image_width,
                  cinfo.image_height, width, height);
    return reject(ErrorCode::kBadData);
  }
  const bool grey = cinfo.jpeg_color_space == JCS_GRAYSCALE && cinfo.num_components == 1;
  if (!grey && !(cinfo.jpeg_color_space == JCS_YCbCr && cinfo.num_components == 3)) {
    std::snprintf(message, sizeof message,
                  "MJPEG frame has %d components in colour space %d; only YCbCr and "
                  "greyscale are decoded",
                  cinfo.num_components, static_cast<int>(cinfo.jpeg_color_space));
    return reject(ErrorCode::kBadData);
  }
  cinfo.out_color_space = grey ? JCS_GRAYSCALE : JCS_YCbCr;
  cinfo.do_fancy_upsampling = FALSE;
  cinfo.dct_method = JDCT_ISLOW;
  (void)jpeg_start_decompress(&cinfo);
  const std::size_t out_row = std::size_t{width} * 2;
  while (cinfo.output_scanline < cinfo.output_height) {
    JSAMPROW rows[1] = {row.data()};
    const JDIMENSION y = cinfo.output_scanline;
    if (jpeg_read_scanlines(&cinfo, rows, 1) != 1) {
      std::snprintf(message, sizeof message, "MJPEG frame: the decoder stopped at line %u", y);
      return reject(ErrorCode::kBadData);
    }
    std::uint8_t* out = yuyv.data() + out_row * y;
    if (grey) {
      pack_grey(row.data(), width, out);
    } else {
      pack_yuyv(row.data(), width, out);
    }
  }
  (void)jpeg_finish_decompress(&cinfo);  // frees the image pool: the arena resets
  if (warnings > 0) {
    std::snprintf(message, sizeof message, "corrupt MJPEG frame (%d libjpeg warnings; first: %s)",
                  warnings, libjpeg_text);
    ++counters.corrupt;
    return make_error(ErrorCode::kBadData, message);
  }
  ++counters.frames;
  return {};
}

LibjpegMjpegDecoder::LibjpegMjpegDecoder() : state_(std::make_unique<State>()) {}

LibjpegMjpegDecoder::~LibjpegMjpegDecoder() {
  if (state_->created) jpeg_destroy_decompress(&state_->cinfo);
}

core::Status LibjpegMjpegDecoder::prepare(std::uint32_t width, std::uint32_t height) {
  State& s = *state_;
  if (width == 0 || height == 0 || width % 2 != 0 || width > JPEG_MAX_DIMENSION ||
      height > JPEG_MAX_DIMENSION) {
    std::snprintf(s.message, sizeof s.message,
                  "MJPEG decoder: %u x %u is not a YUYV frame size (width even, 1..%ld)", width,
                  height, JPEG_MAX_DIMENSION);
    return make_error(ErrorCode::kInvalidArgument, s.message);
  }
  s.prepared = false;
  if (s.created) jpeg_abort_decompress(&s.cinfo);  // nothing of the image pool survives
  // The permanent arena keeps libjpeg's tables and source manager: reserved once.
  if (!s.created) s.permanent.reserve(kPermanentArenaBytes);
  s.image.reserve(image_arena_bytes_for(width));
  s.row.assign(round_up(std::size_t{width} * 3, kAlign) + kAlign, 0);
  s.width = width;
  s.height = height;
  if (!s.created) {
    s.cinfo.err = jpeg_std_error(&s.err);
    s.err.error_exit = on_error_exit;
    s.err.emit_message = on_emit_message;
    s.err.output_message = on_output_message;
    s.cinfo.client_data = &s;
    if (setjmp(s.jump) != 0) {
      std::snprintf(s.message, sizeof s.message, "MJPEG decoder: libjpeg failed to start: %s",
                    s.libjpeg_text);
      return make_error(ErrorCode::kExhausted, s.message);
    }
    jpeg_create_decompress(&s.cinfo);
    s.created = true;
    jpeg_memory_mgr* mem = s.cinfo.mem;
    s.libjpeg_free_pool = mem->free_pool;
    mem->alloc_small = arena_alloc;
    mem->alloc_large = arena_alloc;
    mem->alloc_sarray = arena_alloc_sarray;
    mem->alloc_barray = arena_alloc_barray;
    mem->request_virt_sarray = refuse_virt_sarray;
    mem->request_virt_barray = refuse_virt_barray;
    mem->realize_virt_arrays = no_virt_arrays_to_realize;
    mem->free_pool = arena_free_pool;
  }
  s.prepared = true;
  return {};
}

core::Status LibjpegMjpegDecoder::decode(std::span<const std::uint8_t> jpeg,
                                         std::span<std::uint8_t> yuyv) noexcept {
  State* const s = state_.get();
  if (!s->prepared) return make_error(ErrorCode::kStopped, "MJPEG decoder not prepared");
  if (yuyv.size() < std::size_t{s->width} * s->height * 2) {
    return make_error(ErrorCode::kInvalidArgument, "YUYV buffer smaller than the MJPEG frame");
  }
  if (jpeg.empty()) {
    ++s->counters.corrupt;
    return make_error(ErrorCode::kBadData, "empty MJPEG frame");
  }
  s->out_of_memory = false;
  s->refused_multi_scan = false;
  s->warnings = 0;
  if (setjmp(s->jump) != 0) {
    if (s->out_of_memory) {
      std::snprintf(s->message, sizeof s->message,
                    "MJPEG frame needs more decoder memory than the %zu bytes reserved for "
                    "%u x %u (unusual sampling factors?)",
                    s->image.capacity, s->width, s->height);
      return s->reject(ErrorCode::kExhausted);
    }
    if (s->refused_multi_scan) {
      std::snprintf(s->message, sizeof s->message,
                    "MJPEG frame is progressive or multi-scan; cameras send baseline "
                    "single-scan frames (corrupt frame?)");
    } else {
      std::snprintf(s->message, sizeof s->message, "corrupt MJPEG frame: %s", s->libjpeg_text);
    }
    return s->reject(ErrorCode::kBadData);
  }
  return s->run(jpeg, yuyv);
}

const MjpegDecoderCounters& LibjpegMjpegDecoder::counters() const noexcept {
  return state_->counters;
}
std::size_t LibjpegMjpegDecoder::image_arena_bytes() const noexcept {
  return state_->image.capacity;
}
std::size_t LibjpegMjpegDecoder::image_arena_peak_bytes() const noexcept {
  return state_->image.peak;
}
std::size_t LibjpegMjpegDecoder::permanent_arena_bytes() const noexcept {
  return state_->permanent.capacity;
}
std::size_t LibjpegMjpegDecoder::permanent_arena_peak_bytes() const noexcept {
  return state_->permanent.peak;
}

}  // namespace ge::hal::linux_hal
