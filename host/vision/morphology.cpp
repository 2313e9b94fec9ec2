#include "host/vision/morphology.hpp"

#include <algorithm>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>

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

// Any non-zero byte to 255, as the bit path reads it (the byte path's min/max would keep it).
GE_INLINE void to_binary(const PlaneView& mask) noexcept {
  for (int y = 0; y < mask.height; ++y) {
    std::uint8_t* __restrict m = mask.row(y);
    for (int x = 0; x < mask.width; ++x) m[x] = m[x] != 0 ? 255 : 0;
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

// ---- bit-packed path ---------------------------------------------------------------------
// A binary mask as bits, 64 pixels per word (bit k of word i of a row is pixel 64 i + k), so
// one 64-bit OR/AND does the work of 64 byte max/min. Horizontal: the row shifted by one
// pixel left and right (with the carry from the neighbouring word), r times (a (2r+1) box
// is r 3-boxes in a row). Vertical: the OR/AND of the 2r+1 rows around, rows outside the
// image left out. The pixels past the row's end in its last word ("pad") and the words
// beyond either end hold the outside value of the operation (0 for dilation, 1 for
// erosion), which is what the byte path does pixel by pixel: extending the image by its
// outside value and running the box there gives the same result inside (a pad pixel set
// after k steps is within k of a set image pixel, which already reaches whatever the pad
// pixel reaches later). Each row ends in a guard word of the outside value, so that the
// horizontal step runs over the whole plane in one loop with no row-end cases (a row's first
// word sees the previous row's guard, its last word its own guard).

using Word = std::uint64_t;
constexpr int kWordBits = 64;
constexpr Word kOnes = ~Word{0};

static_assert(std::endian::native == std::endian::little,
              "the 8-byte packing below reads byte 0 as the lowest bits");

struct BitPlane {
  Word* words;
  int words_per_row;  // the row's words and its guard word
  int height;
  [[nodiscard]] Word* row(int y) const noexcept {
    return words + static_cast<std::ptrdiff_t>(y) * words_per_row;
  }
};

// Bit j of the result = byte j of x is non-zero (SWAR: fold each byte onto its bit 0, then
// one multiply gathers the eight bit-0s into the top byte; the partial products land on
// distinct bits, so nothing carries into it).
GE_INLINE Word pack8(Word x) noexcept {
  x |= x >> 4;
  x |= x >> 2;
  x |= x >> 1;
  x &= 0x0101010101010101ULL;
  return (x * 0x0102040810204080ULL) >> 56;
}

// Byte j = 0xFF where bit j of b is set.
struct UnpackTable {
  Word bytes[256];
  constexpr UnpackTable() : bytes{} {
    for (int b = 0; b < 256; ++b) {
      Word v = 0;
      for (int j = 0; j < 8; ++j)
        if ((b >> j) & 1) v |= Word{0xFF} << (8 * j);
      bytes[b] = v;
    }
  }
};
constexpr UnpackTable kUnpack{};

GE_INLINE void pack_row(const std::uint8_t* __restrict in, int w, Word* __restrict out) noexcept {
  const int full = w / kWordBits;
  const int rest = w - full * kWordBits;
  // A whole row of 0 or of 255 (above the floor, inside it): one vectorised OR/AND.
  std::uint8_t row_any = 0;
  std::uint8_t row_all = 255;
  for (int x = 0; x < w; ++x) {
    row_any |= in[x];
    row_all &= in[x];
  }
  if (row_any == 0 || row_all == 255) {
    const Word fill = row_any == 0 ? 0 : kOnes;
    for (int i = 0; i < full; ++i) out[i] = fill;
    if (rest > 0) out[full] = fill & ((Word{1} << rest) - 1);
    return;
  }
  for (int i = 0; i < full; ++i) {
    const std::uint8_t* p = in + static_cast<std::ptrdiff_t>(i) * kWordBits;
    // Most of a classified mask is uniform over 64 pixels: all 0 or all 255 is one
    // vectorised OR/AND and a test.
    std::uint8_t any = 0;
    std::uint8_t all = 255;
    for (int k = 0; k < kWordBits; ++k) {
      any |= p[k];
      all &= p[k];
    }
    if (any == 0 || all == 255) {
      out[i] = any == 0 ? 0 : kOnes;
      continue;
    }
    Word x[8];
    std::memcpy(x, p, sizeof x);
    Word acc = 0;
    for (int g = 0; g < 8; ++g) acc |= pack8(x[g]) << (8 * g);
    out[i] = acc;
  }
  if (rest > 0) {
    const std::uint8_t* p = in + static_cast<std::ptrdiff_t>(full) * kWordBits;
    Word acc = 0;
    for (int k = 0; k < rest; ++k) acc |= Word{p[k] != 0} << k;
    out[full] = acc;
  }
}

GE_INLINE void unpack_row(const Word* __restrict in, int w, std::uint8_t* __restrict out) noexcept {
  const int full = w / kWordBits;
  for (int i = 0; i < full; ++i) {
    const Word bits = in[i];
    std::uint8_t* o = out + static_cast<std::ptrdiff_t>(i) * kWordBits;
    if (bits == 0 || bits == kOnes) {
      std::memset(o, bits == 0 ? 0 : 255, kWordBits);
      continue;
    }
    for (int g = 0; g < 8; ++g) std::memcpy(o + 8 * g, &kUnpack.bytes[(bits >> (8 * g)) & 0xFF], 8);
  }
  for (int x = full * kWordBits; x < w; ++x)
    out[x] = ((in[x / kWordBits] >> (x % kWordBits)) & 1) != 0 ? 255 : 0;
}

// The pad bits of each row's last word and its guard word set to the outside value.
GE_INLINE void set_pad(const BitPlane& p, int w, bool ones) noexcept {
  const int used = w % kWordBits;
  const Word pad = used == 0 ? 0 : kOnes << used;
  const Word guard = ones ? kOnes : 0;
  for (int y = 0; y < p.height; ++y) {
    Word* row = p.row(y);
    Word& last = row[p.words_per_row - 2];
    last = ones ? (last | pad) : (last & ~pad);
    row[p.words_per_row - 1] = guard;
  }
}

// One 3-box step along the rows: out = in OP (in shifted one pixel either way). The plane's
// rows are contiguous and separated by guard words, so this is one loop over all its words
// (vectorised: the carry from a neighbouring word is a load at i - 1 or i + 1); the guards,
// which saw the neighbouring rows, are then set to the outside value again.
template <bool kMax>
GE_INLINE Word step_word(Word prev, Word cur, Word next) noexcept {
  const Word left = (cur << 1) | (prev >> 63);   // pixel x - 1 at x
  const Word right = (cur >> 1) | (next << 63);  // pixel x + 1 at x
  return kMax ? (cur | left | right) : (cur & left & right);
}

template <bool kMax>
GE_INLINE void step_plane(const Word* __restrict in, Word* __restrict out, int stride,
                          int h) noexcept {
  const Word outside = kMax ? 0 : kOnes;
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(stride) * h;  // stride >= 2
  out[0] = step_word<kMax>(outside, in[0], in[1]);
  for (std::ptrdiff_t i = 1; i + 1 < n; ++i) out[i] = step_word<kMax>(in[i - 1], in[i], in[i + 1]);
  for (std::ptrdiff_t g = stride - 1; g < n; g += stride) out[g] = outside;
}

// OP over rows y - r .. y + r of src that lie inside the image, into dst. Rows whose window
// lies inside the image are one loop over their words.
template <bool kMax>
GE_INLINE void vertical(const Word* __restrict src, Word* __restrict dst, int nw, int h,
                        int r) noexcept {
  auto window = [&](int y) {
    const int y0 = std::max(0, y - r);
    const int y1 = std::min(h - 1, y + r);
    Word* __restrict o = dst + static_cast<std::ptrdiff_t>(y) * nw;
    for (int i = 0; i < nw; ++i) {
      Word acc = src[static_cast<std::ptrdiff_t>(y0) * nw + i];
      for (int yy = y0 + 1; yy <= y1; ++yy) {
        const Word s = src[static_cast<std::ptrdiff_t>(yy) * nw + i];
        acc = kMax ? (acc | s) : (acc & s);
      }
      o[i] = acc;
    }
  };
  const int top = std::min(r, h);
  const int bottom = std::max(top, h - r);
  for (int y = 0; y < top; ++y) window(y);
  for (int y = bottom; y < h; ++y) window(y);
  if (top >= bottom) return;
  const std::ptrdiff_t row = nw;
  const std::ptrdiff_t i0 = static_cast<std::ptrdiff_t>(top) * nw;
  const std::ptrdiff_t i1 = static_cast<std::ptrdiff_t>(bottom) * nw;
  for (std::ptrdiff_t i = i0; i < i1; ++i) dst[i] = src[i];
  for (int d = 1; d <= r; ++d) {
    const Word* __restrict up = src - d * row;
    const Word* __restrict down = src + d * row;
    for (std::ptrdiff_t i = i0; i < i1; ++i)
      dst[i] = kMax ? (dst[i] | up[i] | down[i]) : (dst[i] & up[i] & down[i]);
  }
}

// The (2r+1)-square erosion or dilation of *a; b is scratch. r horizontal steps alternate
// between the planes, the vertical pass goes into the other one: the result ends in *a or
// *b, and the pointers are swapped so that it is in *a.
template <bool kMax>
GE_INLINE void box(Word*& a, Word*& b, int nw, int w, int h, int r) noexcept {
  set_pad(BitPlane{a, nw, h}, w, !kMax);
  for (int k = 0; k < r; ++k) {
    step_plane<kMax>(a, b, nw, h);
    std::swap(a, b);
  }
  vertical<kMax>(a, b, nw, h, r);
  std::swap(a, b);
}

// Two bit planes carved from the scratch plane's bytes, if it is large enough (it is from
// about 32 pixels wide on: two planes of a word and a guard per row; smaller images, and
// padded scratch planes, take the byte path).
struct BitScratch {
  BitPlane a, b;
  bool ok = false;
};

BitScratch carve(const PlaneView& mask, const PlaneView& scratch) noexcept {
  BitScratch s;
  const int nw = (mask.width + kWordBits - 1) / kWordBits + 1;  // and the guard
  const std::size_t words = static_cast<std::size_t>(nw) * static_cast<std::size_t>(mask.height);
  // Only a scratch plane without row padding: the bytes between a padded plane's rows may
  // belong to a larger image around it.
  if (mask.width <= 0 || mask.height <= 0 || scratch.width != mask.width ||
      scratch.height != mask.height || scratch.stride != scratch.width)
    return s;
  const std::size_t bytes =
      static_cast<std::size_t>(scratch.width) * static_cast<std::size_t>(scratch.height);
  const auto base = reinterpret_cast<std::uintptr_t>(scratch.data);
  const std::size_t skip = (alignof(Word) - base % alignof(Word)) % alignof(Word);
  if (skip + 2 * words * sizeof(Word) > bytes) return s;
  // The scratch bytes are dead between calls, so they are reused as words here.
  Word* const w0 = reinterpret_cast<Word*>(scratch.data + skip);
  s.a = BitPlane{w0, nw, mask.height};
  s.b = BitPlane{w0 + words, nw, mask.height};
  s.ok = true;
  return s;
}

GE_INLINE void pack(const PlaneView& mask, const BitPlane& p) noexcept {
  for (int y = 0; y < mask.height; ++y) pack_row(mask.row(y), mask.width, p.row(y));
}

GE_INLINE void unpack(const BitPlane& p, const PlaneView& mask) noexcept {
  for (int y = 0; y < mask.height; ++y) unpack_row(p.row(y), mask.width, mask.row(y));
}

}  // namespace

GE_VECTOR_CLONES void erode(const PlaneView& mask, const PlaneView& scratch, int r) noexcept {
  if (r <= 0) return;
  const BitScratch s = carve(mask, scratch);
  if (!s.ok) {
    to_binary(mask);
    filter<false>(mask, scratch, r);
    return;
  }
  Word* a = s.a.words;
  Word* b = s.b.words;
  pack(mask, s.a);
  box<false>(a, b, s.a.words_per_row, mask.width, mask.height, r);
  unpack(BitPlane{a, s.a.words_per_row, mask.height}, mask);
}

GE_VECTOR_CLONES void dilate(const PlaneView& mask, const PlaneView& scratch, int r) noexcept {
  if (r <= 0) return;
  const BitScratch s = carve(mask, scratch);
  if (!s.ok) {
    to_binary(mask);
    filter<true>(mask, scratch, r);
    return;
  }
  Word* a = s.a.words;
  Word* b = s.b.words;
  pack(mask, s.a);
  box<true>(a, b, s.a.words_per_row, mask.width, mask.height, r);
  unpack(BitPlane{a, s.a.words_per_row, mask.height}, mask);
}

GE_VECTOR_CLONES void morph_open_close(const PlaneView& mask, const PlaneView& scratch,
                                       int r) noexcept {
  // open then close = erode, dilate, dilate, erode. Two dilations by a (2r+1)-square are one
  // by a (4r+1)-square, also at the border: a pixel within 2r of a set pixel inside the image
  // has a neighbour within r of both inside the image (the box is convex).
  if (r <= 0) return;
  const BitScratch s = carve(mask, scratch);
  if (!s.ok) {
    to_binary(mask);
    filter<false>(mask, scratch, r);
    filter<true>(mask, scratch, 2 * r);
    filter<false>(mask, scratch, r);
    return;
  }
  // One pack and one unpack for the three passes.
  const int nw = s.a.words_per_row;
  const int w = mask.width;
  const int h = mask.height;
  Word* a = s.a.words;
  Word* b = s.b.words;
  pack(mask, s.a);
  box<false>(a, b, nw, w, h, r);
  box<true>(a, b, nw, w, h, 2 * r);
  box<false>(a, b, nw, w, h, r);
  unpack(BitPlane{a, nw, h}, mask);
}

}  // namespace ge::vision
