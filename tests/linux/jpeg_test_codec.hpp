#pragma once
// Test-side JPEG helpers on plain libjpeg (default memory manager; allocates freely): encode a
// YUYV image as a baseline (or progressive) JPEG with chosen luma sampling factors, and the
// reference decode LibjpegMjpegDecoder must reproduce exactly (same libjpeg settings:
// YCbCr out, no fancy upsampling, accurate integer IDCT, chroma pairs averaged to YUYV).

// clang-format off
#include <cstdio>
#include <jpeglib.h>
// clang-format on

#include <cstdint>
#include <cstdlib>
#include <span>
#include <vector>

namespace ge::test {

struct JpegEncodeOptions {
  int quality = 90;
  int luma_h = 2;  // 2,1 = 4:2:2 (what UVC webcams send); 2,2 = 4:2:0; 1,1 = 4:4:4
  int luma_v = 1;
  bool grey = false;
  bool progressive = false;
};

// A smooth, textured YUYV test picture (gradients plus a slow ripple), seed-dependent.
inline std::vector<std::uint8_t> test_yuyv(std::uint32_t width, std::uint32_t height,
                                           std::uint32_t seed = 0) {
  std::vector<std::uint8_t> img(std::size_t{width} * height * 2);
  for (std::uint32_t y = 0; y < height; ++y) {
    for (std::uint32_t x = 0; x < width; ++x) {
      std::uint8_t* p = &img[(std::size_t{y} * width + x) * 2];
      p[0] = static_cast<std::uint8_t>(16 + (x * 3 + y * 2 + seed * 7) % 200);
      p[1] = static_cast<std::uint8_t>((x % 2 == 0) ? 64 + (y + seed) % 128 : 96 + (x / 4) % 96);
    }
  }
  return img;
}

inline std::vector<std::uint8_t> encode_yuyv_jpeg(std::span<const std::uint8_t> yuyv,
                                                  std::uint32_t width, std::uint32_t height,
                                                  const JpegEncodeOptions& o = {}) {
  jpeg_compress_struct c{};
  jpeg_error_mgr err{};
  c.err = jpeg_std_error(&err);
  jpeg_create_compress(&c);
  unsigned char* out = nullptr;
  unsigned long out_size = 0;
  jpeg_mem_dest(&c, &out, &out_size);
  c.image_width = width;
  c.image_height = height;
  c.input_components = o.grey ? 1 : 3;
  c.in_color_space = o.grey ? JCS_GRAYSCALE : JCS_YCbCr;
  jpeg_set_defaults(&c);
  jpeg_set_quality(&c, o.quality, TRUE);
  if (!o.grey) {
    c.comp_info[0].h_samp_factor = o.luma_h;
    c.comp_info[0].v_samp_factor = o.luma_v;
    for (int k = 1; k < 3; ++k) c.comp_info[k].h_samp_factor = c.comp_info[k].v_samp_factor = 1;
  }
  if (o.progressive) jpeg_simple_progression(&c);
  jpeg_start_compress(&c, TRUE);
  std::vector<JSAMPLE> row(std::size_t{width} * 3);
  while (c.next_scanline < height) {
    const std::uint8_t* src = yuyv.data() + std::size_t{c.next_scanline} * width * 2;
    for (std::uint32_t x = 0; x < width; ++x) {
      const std::uint8_t* pair = src + (x / 2) * 4;
      if (o.grey) {
        row[x] = src[x * 2];
      } else {
        row[x * 3 + 0] = src[x * 2];
        row[x * 3 + 1] = pair[1];
        row[x * 3 + 2] = pair[3];
      }
    }
    JSAMPROW r = row.data();
    jpeg_write_scanlines(&c, &r, 1);
  }
  jpeg_finish_compress(&c);
  std::vector<std::uint8_t> jpeg(out, out + out_size);
  jpeg_destroy_compress(&c);
  std::free(out);
  return jpeg;
}

inline std::vector<std::uint8_t> reference_decode_yuyv(std::span<const std::uint8_t> jpeg) {
  jpeg_decompress_struct d{};
  jpeg_error_mgr err{};
  d.err = jpeg_std_error(&err);
  jpeg_create_decompress(&d);
  jpeg_mem_src(&d, jpeg.data(), static_cast<unsigned long>(jpeg.size()));
  jpeg_read_header(&d, TRUE);
  const bool grey = d.num_components == 1;
  d.out_color_space = grey ? JCS_GRAYSCALE : JCS_YCbCr;
  d.do_fancy_upsampling = FALSE;
  d.dct_method = JDCT_ISLOW;
  jpeg_start_decompress(&d);
  const std::uint32_t w = d.output_width;
  std::vector<std::uint8_t> out(std::size_t{w} * d.output_height * 2);
  std::vector<JSAMPLE> row(std::size_t{w} * 3);
  while (d.output_scanline < d.output_height) {
    std::uint8_t* dst = out.data() + std::size_t{d.output_scanline} * w * 2;
    JSAMPROW r = row.data();
    jpeg_read_scanlines(&d, &r, 1);
    for (std::uint32_t x = 0; x < w; x += 2) {
      if (grey) {
        dst[x * 2 + 0] = row[x];
        dst[x * 2 + 1] = 128;
        dst[x * 2 + 2] = row[x + 1];
        dst[x * 2 + 3] = 128;
      } else {
        const JSAMPLE* p = &row[x * 3];
        dst[x * 2 + 0] = p[0];
        dst[x * 2 + 1] = static_cast<std::uint8_t>((p[1] + p[4] + 1) >> 1);
        dst[x * 2 + 2] = p[3];
        dst[x * 2 + 3] = static_cast<std::uint8_t>((p[2] + p[5] + 1) >> 1);
      }
    }
  }
  jpeg_finish_decompress(&d);
  jpeg_destroy_decompress(&d);
  return out;
}

}  // namespace ge::test
