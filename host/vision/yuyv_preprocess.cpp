#include "host/vision/yuyv_preprocess.hpp"

namespace ge::vision {

namespace {

// F x F block average. Loops are written so the compiler can vectorise them (no
// intrinsics: the same source is fast on x86 SSE/AVX and ARM NEON).
template <int F>
void convert_rows(const YuyvView& src, const ColourPlanes& out) noexcept {
  static_assert(F == 2 || F == 4);
  // Shifts that bring the block sums to Q4: F*F luma samples, F*(F/2) chroma samples.
  constexpr int kYShift = F == 2 ? 2 : 0;   // 4 samples -> *4 ; 16 samples -> *1
  constexpr int kCShift = F == 2 ? 3 : 1;   // 2 samples -> *8 ; 8 samples  -> *2
  const int out_w = src.width / F;
  const int out_h = src.height / F;
  for (int oy = 0; oy < out_h; ++oy) {
    const std::uint8_t* rows[F];
    for (int k = 0; k < F; ++k) rows[k] = src.data + static_cast<std::ptrdiff_t>(oy * F + k) * src.stride;
    std::uint8_t* yo = out.y.row(oy);
    std::uint8_t* ro = out.r.row(oy);
    std::uint8_t* go = out.g.row(oy);
    std::uint8_t* bo = out.b.row(oy);
    for (int ox = 0; ox < out_w; ++ox) {
      std::int32_t ys = 0;
      std::int32_t us = 0;
      std::int32_t vs = 0;
      for (int k = 0; k < F; ++k) {
        const std::uint8_t* p = rows[k] + ox * F * 2;  // F pixels = F/2 YUYV macropixels
        for (int m = 0; m < F / 2; ++m) {
          ys += p[4 * m] + p[4 * m + 2];
          us += p[4 * m + 1];
          vs += p[4 * m + 3];
        }
      }
      const std::int32_t y_q4 = ys << kYShift;
      yo[ox] = static_cast<std::uint8_t>((y_q4 + 8) >> 4);
      const Rgb8 c = yuv_q4_to_rgb(y_q4, us << kCShift, vs << kCShift);
      ro[ox] = c.r;
      go[ox] = c.g;
      bo[ox] = c.b;
    }
  }
}

// Full resolution: each pixel takes the chroma of its YUYV pair.
void convert_rows_1(const YuyvView& src, const ColourPlanes& out) noexcept {
  for (int y = 0; y < src.height; ++y) {
    const std::uint8_t* p = src.data + static_cast<std::ptrdiff_t>(y) * src.stride;
    std::uint8_t* yo = out.y.row(y);
    std::uint8_t* ro = out.r.row(y);
    std::uint8_t* go = out.g.row(y);
    std::uint8_t* bo = out.b.row(y);
    for (int x = 0; x < src.width; ++x) {
      const int pair = x >> 1;
      const std::int32_t y0 = p[2 * x];
      const std::int32_t u = p[4 * pair + 1];
      const std::int32_t v = p[4 * pair + 3];
      yo[x] = static_cast<std::uint8_t>(y0);
      const Rgb8 c = yuv_q4_to_rgb(y0 << 4, u << 4, v << 4);
      ro[x] = c.r;
      go[x] = c.g;
      bo[x] = c.b;
    }
  }
}

}  // namespace

void yuyv_to_planes(const YuyvView& src, int factor, const ColourPlanes& out) noexcept {
  switch (factor) {
    case 1: convert_rows_1(src, out); break;
    case 2: convert_rows<2>(src, out); break;
    case 4: convert_rows<4>(src, out); break;
    default: break;  // rejected at start-up
  }
}

}  // namespace ge::vision
