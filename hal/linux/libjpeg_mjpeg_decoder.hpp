#pragma once
// LibjpegMjpegDecoder: MjpegDecoder on libjpeg-turbo that allocates nothing per frame.
//
// libjpeg allocates its per-image working memory (JPOOL_IMAGE) with malloc on every
// jpeg_start_decompress and frees it at jpeg_finish_decompress. Here the decompressor's
// memory manager methods (cinfo->mem->alloc_small/alloc_large/alloc_sarray/alloc_barray/
// free_pool) are replaced, right after jpeg_create_decompress, by bump allocators over two
// arenas reserved by prepare(): a permanent one (Huffman and quantisation tables, the source
// manager: filled once) and an image one sized from the frame size and reset when libjpeg
// frees the image pool (jpeg_finish_decompress / jpeg_abort_decompress). Virtual arrays
// (needed only by progressive or multi-scan JPEGs, which webcams do not send) are refused.
//
// libjpeg reports fatal errors through error_exit, which must not return: it longjmp()s back
// to decode(), which aborts the image and answers kBadData naming libjpeg's message. Only
// libjpeg's C frames and trivially destructible C++ frames lie between setjmp and longjmp.
// Corrupt-data warnings (e.g. a truncated frame, which libjpeg pads with grey) also make
// the frame kBadData; no message is ever printed.
//
// Output: YCbCr decoded with simple (replicating) chroma upsampling and the accurate integer
// IDCT, packed to YUYV with each pixel pair's chroma averaged. Not thread-safe.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>

#include "hal/linux/mjpeg_decoder.hpp"

namespace ge::hal::linux_hal {

struct MjpegDecoderCounters {
  std::uint64_t frames = 0;         // decoded
  std::uint64_t corrupt = 0;        // kBadData
  std::uint64_t out_of_memory = 0;  // kExhausted
};

class LibjpegMjpegDecoder final : public MjpegDecoder {
 public:
  LibjpegMjpegDecoder();
  ~LibjpegMjpegDecoder() override;
  LibjpegMjpegDecoder(const LibjpegMjpegDecoder&) = delete;
  LibjpegMjpegDecoder& operator=(const LibjpegMjpegDecoder&) = delete;

  [[nodiscard]] core::Status prepare(std::uint32_t width, std::uint32_t height) override;
  [[nodiscard]] core::Status decode(std::span<const std::uint8_t> jpeg,
                                    std::span<std::uint8_t> yuyv) noexcept override;

  [[nodiscard]] const MjpegDecoderCounters& counters() const noexcept;
  // Arena sizes reserved by prepare() and the most either held (tests size the margin).
  [[nodiscard]] std::size_t image_arena_bytes() const noexcept;
  [[nodiscard]] std::size_t image_arena_peak_bytes() const noexcept;
  [[nodiscard]] std::size_t permanent_arena_bytes() const noexcept;
  [[nodiscard]] std::size_t permanent_arena_peak_bytes() const noexcept;

  struct State;  // libjpeg objects and arenas (libjpeg_mjpeg_decoder.cpp)

 private:
  std::unique_ptr<State> state_;
};

}  // namespace ge::hal::linux_hal
