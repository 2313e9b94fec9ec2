#include "host/vision/yuyv_preprocess.hpp"

#include "host/vision/simd_dispatch.hpp"

#include <algorithm>
#include <cstddef>

namespace ge::vision {

namespace {

// Each output row is done in three passes over row buffers on the stack:
//   1. vertical: the F capture rows of the block summed byte-wise into 16-bit lanes,
//   2. horizontal: Y, U, V block sums gathered from those lanes and brought to Q4,
//   3. convert: BT.601 in Q12 (16-bit by 16-bit products into 32 bits), saturated to bytes.
// All three are plain loops the compiler vectorises (no intrinsics: the same source is fast
// on x86 SSE/AVX and ARM NEON). Working in chunks keeps the buffers in L1.
constexpr int kOutChunk = 256;  // output pixels per chunk

struct RowQ4 {
  std::int16_t y[kOutChunk];
  std::int16_t u[kOutChunk];
  std::int16_t v[kOutChunk];
};

GE_INLINE std::uint8_t sat_q16(std::int32_t v) noexcept {
  return static_cast<std::uint8_t>(std::clamp((v + (1 << 15)) >> 16, 0, 255));
}

GE_INLINE void convert_chunk(const RowQ4& q, int n, std::uint8_t* __restrict yo,
                             std::uint8_t* __restrict ro, std::uint8_t* __restrict go,
                             std::uint8_t* __restrict bo) noexcept {
  constexpr std::int16_t cy = kQ12Cy, cvr = kQ12Cvr, cug = kQ12Cug, cvg = kQ12Cvg, cub = kQ12Cub;
  for (int i = 0; i < n; ++i) {
    const auto y = static_cast<std::int16_t>(q.y[i] - (16 << 4));
    const auto d = static_cast<std::int16_t>(q.u[i] - (128 << 4));
    const auto e = static_cast<std::int16_t>(q.v[i] - (128 << 4));
    const std::int32_t c = std::int32_t{y} * cy;
    yo[i] = static_cast<std::uint8_t>((q.y[i] + 8) >> 4);
    ro[i] = sat_q16(c + std::int32_t{e} * cvr);
    go[i] = sat_q16(c - std::int32_t{d} * cug - std::int32_t{e} * cvg);
    bo[i] = sat_q16(c + std::int32_t{d} * cub);
  }
}

// Chroma in Q4 back to bytes, rounded.
GE_INLINE void chroma_chunk(const std::int16_t* q, int n, std::uint8_t* __restrict out) noexcept {
  for (int i = 0; i < n; ++i) out[i] = static_cast<std::uint8_t>((q[i] + 8) >> 4);
}

// F x F block sums for output pixels [x0, x0 + n) of output row oy, in Q4.
template <int F>
GE_INLINE void gather_chunk(const YuyvView& src, int oy, int x0, int n, RowQ4& q) noexcept {
  // Shifts that bring the block sums to Q4: F*F luma samples, F*(F/2) chroma samples.
  constexpr int kYShift = F == 2 ? 2 : 0;  // 4 samples -> *4 ; 16 samples -> *1
  constexpr int kCShift = F == 2 ? 3 : 1;  // 2 samples -> *8 ; 8 samples  -> *2
  constexpr int kBytes = kOutChunk * F * 2;
  std::uint16_t acc[kBytes];
  const int bytes = n * F * 2;
  const std::ptrdiff_t offset = static_cast<std::ptrdiff_t>(x0) * F * 2;
  const std::uint8_t* __restrict r0 =
      src.data + static_cast<std::ptrdiff_t>(oy * F) * src.stride + offset;
  for (int j = 0; j < bytes; ++j) acc[j] = r0[j];
  for (int k = 1; k < F; ++k) {
    const std::uint8_t* __restrict rk = r0 + static_cast<std::ptrdiff_t>(k) * src.stride;
    for (int j = 0; j < bytes; ++j) acc[j] = static_cast<std::uint16_t>(acc[j] + rk[j]);
  }
  for (int i = 0; i < n; ++i) {
    const std::uint16_t* b = acc + i * F * 2;  // F pixels = F/2 YUYV macropixels
    int ys = 0, us = 0, vs = 0;
    for (int m = 0; m < F / 2; ++m) {
      ys += b[4 * m] + b[4 * m + 2];
      us += b[4 * m + 1];
      vs += b[4 * m + 3];
    }
    q.y[i] = static_cast<std::int16_t>(ys << kYShift);
    q.u[i] = static_cast<std::int16_t>(us << kCShift);
    q.v[i] = static_cast<std::int16_t>(vs << kCShift);
  }
}

// Full resolution: each pixel takes the chroma of its YUYV pair. n is even.
GE_INLINE void gather_chunk_1(const YuyvView& src, int y, int x0, int n, RowQ4& q) noexcept {
  const std::uint8_t* __restrict p =
      src.data + static_cast<std::ptrdiff_t>(y) * src.stride + x0 * 2;
  for (int j = 0; j < n / 2; ++j) {
    const std::uint8_t* b = p + 4 * j;
    q.y[2 * j] = static_cast<std::int16_t>(b[0] << 4);
    q.y[2 * j + 1] = static_cast<std::int16_t>(b[2] << 4);
    q.u[2 * j] = q.u[2 * j + 1] = static_cast<std::int16_t>(b[1] << 4);
    q.v[2 * j] = q.v[2 * j + 1] = static_cast<std::int16_t>(b[3] << 4);
  }
}

template <int F>
GE_INLINE void convert(const YuyvView& src, const ColourPlanes& out) noexcept {
  RowQ4 q;
  const int out_w = src.width / F;
  const int out_h = src.height / F;
  for (int oy = 0; oy < out_h; ++oy) {
    for (int x0 = 0; x0 < out_w; x0 += kOutChunk) {
      const int n = std::min(kOutChunk, out_w - x0);
      if constexpr (F == 1) {
        gather_chunk_1(src, oy, x0, n, q);
      } else {
        gather_chunk<F>(src, oy, x0, n, q);
      }
      convert_chunk(q, n, out.y.row(oy) + x0, out.r.row(oy) + x0, out.g.row(oy) + x0,
                    out.b.row(oy) + x0);
      if (out.u.data != nullptr) chroma_chunk(q.u, n, out.u.row(oy) + x0);
      if (out.v.data != nullptr) chroma_chunk(q.v, n, out.v.row(oy) + x0);
    }
  }
}

}  // namespace

GE_VECTOR_CLONES void yuyv_to_planes(const YuyvView& src, int factor,
                                     const ColourPlanes& out) noexcept {
  switch (factor) {
    case 1: convert<1>(src, out); break;
    case 2: convert<2>(src, out); break;
    case 4: convert<4>(src, out); break;
    default: break;  // rejected at start-up
  }
}

}  // namespace ge::vision
