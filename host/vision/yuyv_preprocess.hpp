#pragma once
// Preprocess kernel: a YUYV 4:2:2 camera frame at capture resolution becomes luma, R, G, B
// and (optionally) U, V planes at the working resolution, in integer arithmetic.
//
// - Decimation by an integer factor f in {1, 2, 4} with an area (box) average, done on Y, U
//   and V before colour conversion, so only the working-resolution pixels are converted.
//   The averages are kept in Q4 (1/16 LSB), which is exact for these factors.
// - Colour conversion with ITU-R BT.601 limited-range coefficients, the ones webcams use and
//   OpenCV's COLOR_YUV2RGB_YUYV applies (1.164, 1.596, 0.391, 0.813, 2.018), in Q12; the
//   result is rounded and saturated to 0..255.
// Pure: no allocation, no I/O, no OS header.

#include <cstdint>

#include "host/vision/image.hpp"

namespace ge::vision {

struct YuyvView {
  const std::uint8_t* data = nullptr;
  int width = 0;  // pixels, even
  int height = 0;
  int stride = 0;  // bytes per row, >= 2 * width
};

// Q12 BT.601 coefficients (OpenCV's ITUR_BT_601_* constants, which are Q20, rounded to Q12).
inline constexpr int kQ12Cy = 4768;   // 1.164
inline constexpr int kQ12Cvr = 6537;  // 1.596
inline constexpr int kQ12Cug = 1602;  // 0.391
inline constexpr int kQ12Cvg = 3330;  // 0.813
inline constexpr int kQ12Cub = 8266;  // 2.018

[[nodiscard]] constexpr bool valid_decimation(int factor) noexcept {
  return factor == 1 || factor == 2 || factor == 4;
}

// Converts src into out. Preconditions (checked by the stage at start-up, not here):
// valid_decimation(factor), src.width % (2 * factor) == 0 or factor == 1 with even width,
// out planes of src.width / factor x src.height / factor.
void yuyv_to_planes(const YuyvView& src, int factor, const ColourPlanes& out) noexcept;

// One pixel, from Y, U, V averages in Q4: the arithmetic the kernel uses, exposed for tests.
struct Rgb8 {
  std::uint8_t r, g, b;
};
[[nodiscard]] constexpr std::uint8_t saturate_q16(std::int32_t v) noexcept {
  const std::int32_t x = (v + (1 << 15)) >> 16;
  return static_cast<std::uint8_t>(x < 0 ? 0 : (x > 255 ? 255 : x));
}
[[nodiscard]] constexpr Rgb8 yuv_q4_to_rgb(std::int32_t y_q4, std::int32_t u_q4,
                                           std::int32_t v_q4) noexcept {
  const std::int32_t c = (y_q4 - (16 << 4)) * kQ12Cy;  // Q16
  const std::int32_t d = u_q4 - (128 << 4);
  const std::int32_t e = v_q4 - (128 << 4);
  return Rgb8{saturate_q16(c + kQ12Cvr * e), saturate_q16(c - kQ12Cug * d - kQ12Cvg * e),
              saturate_q16(c + kQ12Cub * d)};
}

}  // namespace ge::vision
