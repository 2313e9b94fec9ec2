#include "host/vision/morphology.hpp"

#include <algorithm>
#include <cstdint>

#include "host/vision/simd_dispatch.hpp"

namespace ge::vision {

namespace {

// Horizontal then vertical min (erode) or max (dilate) over 2r+1 samples. The inner loops
// run over whole rows so the compiler vectorises them.
template <bool kMax>
GE_INLINE void filter(const PlaneView& mask, const PlaneView& tmp, int r) noexcept {
  const int w = mask.width;
  const int h = mask.height;
  const std::uint8_t outside = kMax ? 0 : 255;
  auto pick = [](std::uint8_t a, std::uint8_t b) { return kMax ? std::max(a, b) : std::min(a, b); };
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* __restrict in = mask.row(y);
    std::uint8_t* __restrict out = tmp.row(y);
    // Borders, where the window leaves the image, one pixel at a time...
    auto at = [&](int x) { return x >= 0 && x < w ? in[x] : outside; };
    auto border = [&](int x) {
      std::uint8_t acc = in[x];
      for (int d = 1; d <= r; ++d) acc = pick(acc, pick(at(x - d), at(x + d)));
      out[x] = acc;
    };
    const int lo = std::min(r, w);
    const int hi = std::max(lo, w - r);
    for (int x = 0; x < lo; ++x) border(x);
    for (int x = hi; x < w; ++x) border(x);
    // ...and the interior as contiguous loops the compiler vectorises.
    for (int x = lo; x < hi; ++x) out[x] = in[x];
    for (int d = 1; d <= r; ++d) {
      for (int x = lo; x < hi; ++x) out[x] = pick(out[x], pick(in[x - d], in[x + d]));
    }
  }
  for (int y = 0; y < h; ++y) {
    std::uint8_t* __restrict out = mask.row(y);
    const std::uint8_t* __restrict centre = tmp.row(y);
    for (int x = 0; x < w; ++x) out[x] = centre[x];
    for (int d = -r; d <= r; ++d) {
      const int yy = y + d;
      // Outside is 0 for dilation and 255 for erosion: neither changes the result.
      if (d == 0 || yy < 0 || yy >= h) continue;
      const std::uint8_t* __restrict other = tmp.row(yy);
      for (int x = 0; x < w; ++x) out[x] = pick(out[x], other[x]);
    }
  }
}

}  // namespace

GE_VECTOR_CLONES void erode(const PlaneView& mask, const PlaneView& scratch, int r) noexcept {
  filter<false>(mask, scratch, r);
}

GE_VECTOR_CLONES void dilate(const PlaneView& mask, const PlaneView& scratch, int r) noexcept {
  filter<true>(mask, scratch, r);
}

}  // namespace ge::vision
