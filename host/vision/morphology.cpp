#include "host/vision/morphology.hpp"

#include <algorithm>
#include <cstdint>

#include "host/vision/simd_dispatch.hpp"

namespace ge::vision {

namespace {

template <bool kMax>
GE_INLINE std::uint8_t pick(std::uint8_t a, std::uint8_t b) noexcept {
  return kMax ? std::max(a, b) : std::min(a, b);
}

// Horizontal min (erode) or max (dilate) over 2r+1 samples of one row.
template <bool kMax>
GE_INLINE void filter_row(const std::uint8_t* __restrict in, std::uint8_t* __restrict out, int w,
                          int r) noexcept {
  const std::uint8_t outside = kMax ? 0 : 255;
  // Borders, where the window leaves the image, one pixel at a time...
  auto at = [&](int x) { return x >= 0 && x < w ? in[x] : outside; };
  auto border = [&](int x) {
    std::uint8_t acc = in[x];
    for (int d = 1; d <= r; ++d) acc = pick<kMax>(acc, pick<kMax>(at(x - d), at(x + d)));
    out[x] = acc;
  };
  const int lo = std::min(r, w);
  const int hi = std::max(lo, w - r);
  for (int x = 0; x < lo; ++x) border(x);
  for (int x = hi; x < w; ++x) border(x);
  // ...and the interior as contiguous loops the compiler vectorises.
  if (r == 1) {
    for (int x = lo; x < hi; ++x) out[x] = pick<kMax>(pick<kMax>(in[x - 1], in[x]), in[x + 1]);
    return;
  }
  for (int x = lo; x < hi; ++x) out[x] = in[x];
  for (int d = 1; d <= r; ++d) {
    for (int x = lo; x < hi; ++x) out[x] = pick<kMax>(out[x], pick<kMax>(in[x - d], in[x + d]));
  }
}

template <bool kMax>
GE_INLINE void pick_rows(const std::uint8_t* __restrict a, const std::uint8_t* __restrict b,
                         std::uint8_t* __restrict out, int w) noexcept {
  for (int x = 0; x < w; ++x) out[x] = pick<kMax>(a[x], b[x]);
}

template <bool kMax>
GE_INLINE void pick_into(const std::uint8_t* __restrict other, std::uint8_t* __restrict out,
                         int w) noexcept {
  for (int x = 0; x < w; ++x) out[x] = pick<kMax>(out[x], other[x]);
}

// Separable: the horizontal pass of row y into tmp, then, r rows behind it, the vertical
// pass of row y - r back into mask. Interleaving them keeps the rows in use in the L1 cache
// (2r + 1 rows of tmp); mask row y - r is written only after rows up to y were read.
template <bool kMax>
GE_INLINE void filter_by_rows(const PlaneView& mask, const PlaneView& tmp, int r) noexcept {
  const int w = mask.width;
  const int h = mask.height;
  for (int y = 0; y < h + r; ++y) {
    if (y < h) filter_row<kMax>(mask.row(y), tmp.row(y), w, r);
    const int yo = y - r;
    if (yo < 0) continue;
    // Outside is 0 for dilation and 255 for erosion: neither changes the result, so rows
    // outside the image are left out.
    const int y0 = std::max(0, yo - r);
    const int y1 = std::min(h - 1, yo + r);
    std::uint8_t* out = mask.row(yo);
    if (y1 == y0) {
      std::copy_n(tmp.row(y0), w, out);
      continue;
    }
    pick_rows<kMax>(tmp.row(y0), tmp.row(y0 + 1), out, w);
    for (int yy = y0 + 2; yy <= y1; ++yy) pick_into<kMax>(tmp.row(yy), out, w);
  }
}

// The same on planes without row padding (stride == width), the segmenter's own buffers:
// each pass is one loop over bands of whole rows, so a 320-pixel row does not pay a loop's
// set-up and remainder several times. The horizontal loop runs across row ends; the 2r
// pixels at each row's ends that saw the neighbouring row are then redone one by one.
constexpr int kBandRows = 16;

template <bool kMax>
GE_INLINE void hpass_flat(const std::uint8_t* __restrict in, std::uint8_t* __restrict out,
                          std::ptrdiff_t n, int r) noexcept {
  if (r == 1) {
    for (std::ptrdiff_t i = 1; i + 1 < n; ++i)
      out[i] = pick<kMax>(pick<kMax>(in[i - 1], in[i]), in[i + 1]);
    return;
  }
  for (std::ptrdiff_t i = r; i + r < n; ++i) out[i] = in[i];
  for (int d = 1; d <= r; ++d) {
    for (std::ptrdiff_t i = r; i + r < n; ++i)
      out[i] = pick<kMax>(out[i], pick<kMax>(in[i - d], in[i + d]));
  }
}

template <bool kMax>
GE_INLINE void filter_flat(const PlaneView& mask, const PlaneView& tmp, int r) noexcept {
  const int w = mask.width;
  const int h = mask.height;
  const std::uint8_t outside = kMax ? 0 : 255;
  for (int b0 = 0; b0 < h; b0 += kBandRows) {
    // Horizontal pass of rows [b0, b1).
    const int b1 = std::min(h, b0 + kBandRows);
    {
      const std::uint8_t* in = mask.row(b0);
      std::uint8_t* out = tmp.row(b0);
      hpass_flat<kMax>(in, out, static_cast<std::ptrdiff_t>(b1 - b0) * w, r);
      for (int y = b0; y < b1; ++y) {
        const std::uint8_t* ir = mask.row(y);
        std::uint8_t* orow = tmp.row(y);
        auto at = [&](int x) { return x >= 0 && x < w ? ir[x] : outside; };
        auto border = [&](int x) {
          std::uint8_t acc = ir[x];
          for (int d = 1; d <= r; ++d) acc = pick<kMax>(acc, pick<kMax>(at(x - d), at(x + d)));
          orow[x] = acc;
        };
        const int lo = std::min(r, w);
        const int hi = std::max(lo, w - r);
        for (int x = 0; x < lo; ++x) border(x);
        for (int x = hi; x < w; ++x) border(x);
      }
    }
    // Vertical pass of the rows whose window is now complete: [b0 - r, b1 - r), and all the
    // rest in the last band. Rows whose window lies inside the image go in one loop.
    const int v0 = std::max(0, b0 - r);
    const int v1 = b1 >= h ? h : b1 - r;
    int y = v0;
    // Top rows (window cut by the image edge), one row at a time.
    for (; y < v1 && y < r; ++y) {
      const int y1 = std::min(h - 1, y + r);
      std::uint8_t* out = mask.row(y);
      if (y1 == 0) {
        std::copy_n(tmp.row(0), w, out);
        continue;
      }
      pick_rows<kMax>(tmp.row(0), tmp.row(1), out, w);
      for (int yy = 2; yy <= y1; ++yy) pick_into<kMax>(tmp.row(yy), out, w);
    }
    const int full_end = std::min(v1, h - r);
    if (y < full_end) {
      const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(full_end - y) * w;
      std::uint8_t* out = mask.row(y);
      const std::uint8_t* centre = tmp.row(y);
      pick_rows<kMax>(centre - w, centre + w, out, static_cast<int>(n));
      pick_into<kMax>(centre, out, static_cast<int>(n));
      for (int d = 2; d <= r; ++d) {
        pick_into<kMax>(centre - static_cast<std::ptrdiff_t>(d) * w, out, static_cast<int>(n));
        pick_into<kMax>(centre + static_cast<std::ptrdiff_t>(d) * w, out, static_cast<int>(n));
      }
      y = full_end;
    }
    // Bottom rows.
    for (; y < v1; ++y) {
      const int y0 = std::max(0, y - r);
      std::uint8_t* out = mask.row(y);
      if (y0 == h - 1) {
        std::copy_n(tmp.row(y0), w, out);
        continue;
      }
      pick_rows<kMax>(tmp.row(y0), tmp.row(y0 + 1), out, w);
      for (int yy = y0 + 2; yy < h; ++yy) pick_into<kMax>(tmp.row(yy), out, w);
    }
  }
}

template <bool kMax>
GE_INLINE void filter(const PlaneView& mask, const PlaneView& tmp, int r) noexcept {
  if (mask.stride == mask.width && tmp.stride == tmp.width && mask.width > 2 * r) {
    filter_flat<kMax>(mask, tmp, r);
  } else {
    filter_by_rows<kMax>(mask, tmp, r);
  }
}

}  // namespace

GE_VECTOR_CLONES void erode(const PlaneView& mask, const PlaneView& scratch, int r) noexcept {
  filter<false>(mask, scratch, r);
}

GE_VECTOR_CLONES void dilate(const PlaneView& mask, const PlaneView& scratch, int r) noexcept {
  filter<true>(mask, scratch, r);
}

void morph_open_close(const PlaneView& mask, const PlaneView& scratch, int r) noexcept {
  // open then close = erode, dilate, dilate, erode. Two dilations by a (2r+1)-square are one
  // by a (4r+1)-square, also at the border: a pixel within 2r of a set pixel inside the image
  // has a neighbour within r of both inside the image (the box is convex).
  erode(mask, scratch, r);
  dilate(mask, scratch, 2 * r);
  erode(mask, scratch, r);
}

}  // namespace ge::vision
