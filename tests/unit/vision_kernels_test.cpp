// The segmentation's mask kernels (bit-packed morphology, run-based connectivity, the
// similar-colour fill) against brute-force or byte-per-pixel references, exactly (tolerance: none,
// the outputs are binary), on odd shapes and layouts, and with no allocation in steady state.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <deque>
#include <random>
#include <utility>
#include <vector>

#include "host/vision/floor_seeds.hpp"
#include "host/vision/morphology.hpp"
#include "host/vision/region_fill.hpp"
#include "tests/support/alloc_guard.hpp"

namespace ge::vision {
namespace {

// A plane inside a larger buffer: stride >= width, and the data pointer offset by `shift`
// bytes from the buffer's start, so the kernels see unaligned and padded layouts too.
struct Plane {
  Plane(int w_, int h_, int pad = 0, int shift = 0)
      : w(w_),
        h(h_),
        stride(w_ + pad),
        off(shift),
        px(static_cast<std::size_t>(stride * h_ + shift), 0) {}
  PlaneView view() { return PlaneView{px.data() + off, w, h, stride}; }
  ConstPlaneView cview() const { return ConstPlaneView(px.data() + off, w, h, stride); }
  std::uint8_t& at(int x, int y) { return px[static_cast<std::size_t>(off + y * stride + x)]; }
  std::uint8_t at(int x, int y) const { return px[static_cast<std::size_t>(off + y * stride + x)]; }
  // The image's pixels only (not the padding), row by row.
  std::vector<std::uint8_t> pixels() const {
    std::vector<std::uint8_t> out;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) out.push_back(at(x, y));
    return out;
  }
  int w, h, stride, off;
  std::vector<std::uint8_t> px;
};

// Square (2r+1) box, outside the image "not set" for dilation and "set" for erosion
// (morphology.hpp), one pixel at a time.
Plane brute_box(const Plane& in, int r, bool dilate) {
  Plane out(in.w, in.h);
  for (int y = 0; y < in.h; ++y)
    for (int x = 0; x < in.w; ++x) {
      bool acc = !dilate;
      for (int dy = -r; dy <= r; ++dy)
        for (int dx = -r; dx <= r; ++dx) {
          const int xx = x + dx, yy = y + dy;
          const bool s =
              (xx < 0 || yy < 0 || xx >= in.w || yy >= in.h) ? !dilate : in.at(xx, yy) != 0;
          acc = dilate ? (acc || s) : (acc && s);
        }
      out.at(x, y) = acc ? 255 : 0;
    }
  return out;
}

// Opening then closing (Yu et al. eqs. 8-9) the long way: four boxes.
Plane brute_open_close(const Plane& in, int r) {
  return brute_box(brute_box(brute_box(brute_box(in, r, false), r, true), r, true), r, false);
}

// Random 0/255 masks: salt-and-pepper (many short runs) or blobs (long runs, as after
// classification).
void fill_random(Plane& m, std::mt19937& rng, bool blobs) {
  for (int y = 0; y < m.h; ++y)
    for (int x = 0; x < m.w; ++x) m.at(x, y) = rng() % 3 == 0 ? 0 : 255;
  if (!blobs) return;
  for (int y = 0; y < m.h; ++y)
    for (int x = 0; x < m.w; ++x) m.at(x, y) = ((x / 7 + y / 5) % 3 == 0) ? 0 : 255;
  for (int k = 0; k < m.w * m.h / 20; ++k)
    m.at(static_cast<int>(rng() % static_cast<unsigned>(m.w)),
         static_cast<int>(rng() % static_cast<unsigned>(m.h))) ^= 255;
}

// 31 and 32 pixels wide: the narrowest planes around the bit path's threshold (a word and a
// guard word per row in each of two bit planes must fit the scratch bytes).
const std::pair<int, int> kShapes[] = {{1, 1},   {1, 9},   {9, 1},    {2, 3},    {15, 4},  {16, 7},
                                       {17, 33}, {31, 6},  {32, 5},   {63, 5},   {64, 4},  {65, 9},
                                       {127, 3}, {128, 6}, {129, 17}, {200, 11}, {321, 13}};

TEST(BitMorphology, ErodeAndDilateEqualBruteForceOnOddShapes) {
  std::mt19937 rng(41);
  for (const auto& [w, h] : kShapes) {
    for (int r = 0; r <= 3; ++r) {
      for (const bool blobs : {false, true}) {
        Plane m(w, h);
        fill_random(m, rng, blobs);
        Plane e = m, d = m, scratch(w, h);
        erode(e.view(), scratch.view(), r);
        dilate(d.view(), scratch.view(), r);
        ASSERT_EQ(e.px, brute_box(m, r, false).px) << w << "x" << h << " r " << r;
        ASSERT_EQ(d.px, brute_box(m, r, true).px) << w << "x" << h << " r " << r;
      }
    }
  }
}

TEST(BitMorphology, OpenCloseEqualsFourBruteForceBoxes) {
  std::mt19937 rng(43);
  for (const auto& [w, h] : kShapes) {
    for (int r = 0; r <= 3; ++r) {
      for (const bool blobs : {false, true}) {
        Plane m(w, h), scratch(w, h);
        fill_random(m, rng, blobs);
        const Plane ref = brute_open_close(m, r);
        morph_open_close(m.view(), scratch.view(), r);
        ASSERT_EQ(m.px, ref.px) << w << "x" << h << " r " << r;
      }
    }
  }
}

TEST(BitMorphology, WholeRowsOfZeroOrSetPixelsEqualBruteForce) {
  // The packing takes rows that are all 0 or all 255 in one step (a classified mask's rows
  // above and inside the floor): bands of such rows between random rows, at every shape,
  // and rows of other non-zero values (set, but not all 255), which must not take it.
  std::mt19937 rng(47);
  for (const auto& [w, h] : kShapes) {
    for (int r = 1; r <= 2; ++r) {
      Plane m(w, h), scratch(w, h);
      fill_random(m, rng, true);
      for (int y = 0; y < h; ++y) {
        const int kind = (y / 3) % 4;  // random, all 0, all 255, all set with one 7
        if (kind == 0) continue;
        for (int x = 0; x < w; ++x) m.at(x, y) = kind == 1 ? 0 : 255;
        if (kind == 3) m.at(static_cast<int>(rng() % static_cast<unsigned>(w)), y) = 7;
      }
      const Plane ref = brute_open_close(m, r);
      Plane e = m, d = m;
      erode(e.view(), scratch.view(), r);
      dilate(d.view(), scratch.view(), r);
      ASSERT_EQ(e.px, brute_box(m, r, false).px) << w << "x" << h << " r " << r;
      ASSERT_EQ(d.px, brute_box(m, r, true).px) << w << "x" << h << " r " << r;
      morph_open_close(m.view(), scratch.view(), r);
      ASSERT_EQ(m.px, ref.px) << w << "x" << h << " r " << r;
    }
  }
}

TEST(BitMorphology, PaddedAndUnalignedPlanesGiveTheSameResult) {
  // Masks with row padding, scratch planes with and without it (the bit path needs one
  // without), data pointers off by 0..7 bytes: the same pixels out, and the padding bytes of
  // both planes untouched.
  std::mt19937 rng(47);
  for (const auto& [w, h] : {std::pair{20, 19}, {65, 12}, {130, 9}}) {
    for (int shift = 0; shift < 8; shift += 3) {
      for (const int scratch_pad : {0, 3}) {
        for (int r = 1; r <= 2; ++r) {
          Plane m(w, h, 5, shift), scratch(w, h, scratch_pad, 7 - shift);
          std::fill(m.px.begin(), m.px.end(), std::uint8_t{77});  // padding marker
          std::fill(scratch.px.begin(), scratch.px.end(), std::uint8_t{77});
          Plane dense(w, h);
          fill_random(dense, rng, true);
          for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) m.at(x, y) = dense.at(x, y);
          morph_open_close(m.view(), scratch.view(), r);
          ASSERT_EQ(m.pixels(), brute_open_close(dense, r).px) << w << "x" << h << " r " << r;
          for (int y = 0; y < h; ++y) {
            for (int x = w; x < m.stride; ++x) ASSERT_EQ(m.at(x, y), 77) << x << "," << y;
            for (int x = w; x < scratch.stride; ++x)
              ASSERT_EQ(scratch.at(x, y), 77) << "scratch " << x << "," << y;
          }
        }
      }
    }
  }
}

// ---- connectivity ------------------------------------------------------------------------

// 4-connected components of the mask (any non-zero byte) that hold a pixel with
// seed >= min_seed, by breadth-first search.
Plane bfs_connected(const Plane& mask, const Plane& seeds, std::uint8_t min_seed) {
  Plane out(mask.w, mask.h);
  std::deque<std::pair<int, int>> q;
  for (int y = 0; y < mask.h; ++y)
    for (int x = 0; x < mask.w; ++x) {
      if (seeds.at(x, y) < min_seed || mask.at(x, y) == 0 || out.at(x, y) != 0) continue;
      out.at(x, y) = 255;
      q.emplace_back(x, y);
      while (!q.empty()) {
        const auto [cx, cy] = q.front();
        q.pop_front();
        const int nb[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
        for (const auto& n : nb) {
          const int nx = cx + n[0], ny = cy + n[1];
          if (nx < 0 || ny < 0 || nx >= mask.w || ny >= mask.h) continue;
          if (mask.at(nx, ny) != 0 && out.at(nx, ny) == 0) {
            out.at(nx, ny) = 255;
            q.emplace_back(nx, ny);
          }
        }
      }
    }
  return out;
}

TEST(RunConnectivity, KeepConnectedEqualsBreadthFirstSearchOnOddShapes) {
  // One filler sized for the largest shape, reused across calls (no state carried over);
  // masks with any non-zero value as floor; seeds just below and at the threshold.
  std::mt19937 rng(53);
  RegionFiller f(321, 33);
  for (const auto& [w, h] : kShapes) {
    for (const bool blobs : {false, true}) {
      Plane mask(w, h), seeds(w, h), out(w, h);
      fill_random(mask, rng, blobs);
      for (int k = 0; k < 5; ++k) {
        const int x = static_cast<int>(rng() % static_cast<unsigned>(w));
        const int y = static_cast<int>(rng() % static_cast<unsigned>(h));
        if (mask.at(x, y) != 0) mask.at(x, y) = static_cast<std::uint8_t>(1 + rng() % 254);
        seeds.at(static_cast<int>(rng() % static_cast<unsigned>(w)),
                 static_cast<int>(rng() % static_cast<unsigned>(h))) =
            static_cast<std::uint8_t>(k % 2 == 0 ? 128 : 127);
      }
      std::fill(out.px.begin(), out.px.end(), std::uint8_t{9});  // stale output
      const std::uint32_t kept = f.keep_connected(mask.cview(), seeds.cview(), 128, out.view());
      const Plane ref = bfs_connected(mask, seeds, 128);
      ASSERT_EQ(out.px, ref.px) << w << "x" << h;
      EXPECT_EQ(kept, static_cast<std::uint32_t>(std::count(ref.px.begin(), ref.px.end(), 255)));
      EXPECT_FALSE(f.overflowed());
    }
  }
}

TEST(RunConnectivity, KeepConnectedReadsSeedsOnlyInTheRowsItIsGiven) {
  // seed_rows: the rows that hold every seed give the breadth-first search's result; seeds
  // outside the rows given are not seen (the caller promised zeros there).
  std::mt19937 rng(61);
  RegionFiller f(97, 41);
  for (int trial = 0; trial < 6; ++trial) {
    Plane mask(97, 41), seeds(97, 41), out(97, 41), inside(97, 41);
    fill_random(mask, rng, trial % 2 == 0);
    const int lo = static_cast<int>(rng() % 30);
    const int hi = lo + 1 + static_cast<int>(rng() % 11);
    for (int k = 0; k < 4; ++k) {
      const int x = static_cast<int>(rng() % 97);
      const int y = lo + static_cast<int>(rng() % static_cast<unsigned>(hi - lo));
      seeds.at(x, y) = 255;
      inside.at(x, y) = 255;
    }
    const std::uint32_t kept =
        f.keep_connected(mask.cview(), seeds.cview(), 128, out.view(), {lo, hi});
    const Plane ref = bfs_connected(mask, inside, 128);
    ASSERT_EQ(out.px, ref.px) << "trial " << trial;
    EXPECT_EQ(kept, static_cast<std::uint32_t>(std::count(ref.px.begin(), ref.px.end(), 255)));
    // A seed outside the rows given is not read.
    if (hi < 41) seeds.at(50, hi) = 255;
    if (lo > 0) seeds.at(20, lo - 1) = 255;
    f.keep_connected(mask.cview(), seeds.cview(), 128, out.view(), {lo, hi});
    ASSERT_EQ(out.px, ref.px) << "trial " << trial << " with seeds outside the rows";
  }
}

TEST(RunConnectivity, KeepConnectedOnAPaddedPlane) {
  std::mt19937 rng(59);
  Plane mask(70, 20, 6, 3), seeds(70, 20, 2, 1), out(70, 20, 4, 5);
  Plane dense(70, 20), dense_seeds(70, 20);
  fill_random(dense, rng, true);
  dense_seeds.at(3, 17) = 255;
  dense_seeds.at(60, 2) = 255;
  for (int y = 0; y < 20; ++y)
    for (int x = 0; x < 70; ++x) {
      mask.at(x, y) = dense.at(x, y);
      seeds.at(x, y) = dense_seeds.at(x, y);
    }
  RegionFiller f(70, 20);
  f.keep_connected(mask.cview(), seeds.cview(), 128, out.view());
  EXPECT_EQ(out.pixels(), bfs_connected(dense, dense_seeds, 128).px);
}

TEST(RunConnectivity, AMaskLargerThanTheFillerWasSizedForIsRefused) {
  // The run tables are sized at start-up; a larger image is reported, never overrun.
  RegionFiller f(16, 8);
  Plane mask(17, 8), seeds(17, 8), out(17, 8);
  std::fill(mask.px.begin(), mask.px.end(), std::uint8_t{255});
  std::fill(seeds.px.begin(), seeds.px.end(), std::uint8_t{255});
  std::fill(out.px.begin(), out.px.end(), std::uint8_t{255});
  EXPECT_EQ(f.keep_connected(mask.cview(), seeds.cview(), 128, out.view()), 0u);
  EXPECT_TRUE(f.overflowed());
  EXPECT_EQ(std::count(out.px.begin(), out.px.end(), 0), 17 * 8);
}

// ---- similar-colour fill -----------------------------------------------------------------

// The byte-per-pixel span fill that grow_similar replaced (region_fill.cpp before the row
// flags), kept as the reference: the same spans in the same order, so even a fill cut short
// by its pixel budget must give the same pixels. Returns the pixels added; -1 if its stack
// (as large as RegionFiller's) ran out.
struct SpanRef {
  int x0, x1, y;
};
long reference_grow(const Plane& y, const Plane& u, const Plane& v, int sx, int sy,
                    ColourTolerance tol, std::uint32_t max_pixels, Plane& visited, Plane& out) {
  const int w = y.w, h = y.h;
  if (sx < 0 || sy < 0 || sx >= w || sy >= h) return 0;
  const int ys = y.at(sx, sy), us = u.at(sx, sy), vs = v.at(sx, sy);
  auto inside = [&](int x, int row) {
    if (visited.at(x, row) != 0) return false;
    return std::abs(y.at(x, row) - ys) <= tol.luma && std::abs(u.at(x, row) - us) <= tol.chroma &&
           std::abs(v.at(x, row) - vs) <= tol.chroma;
  };
  auto mark = [&](int x0, int x1, int row) {
    for (int x = x0; x <= x1; ++x) {
      visited.at(x, row) = 1;
      out.at(x, row) = 255;
    }
  };
  if (!inside(sx, sy)) return 0;
  std::vector<SpanRef> stack{{sx, sx, sy}};
  const std::size_t cap = static_cast<std::size_t>(w) * static_cast<std::size_t>(h) / 2 +
                          static_cast<std::size_t>(h) + 16;
  std::uint32_t added = 0;
  while (!stack.empty()) {
    const SpanRef s = stack.back();
    stack.pop_back();
    int x0 = s.x0;
    const int x1 = s.x1, yy = s.y;
    while (x0 <= x1 && !inside(x0, yy)) ++x0;
    if (x0 > x1) continue;
    int l = x0;
    while (l > 0 && inside(l - 1, yy)) --l;
    int r = x0;
    while (r + 1 < w && inside(r + 1, yy)) ++r;
    const auto n = static_cast<std::uint32_t>(r - l + 1);
    if (added + n > max_pixels) return added;
    mark(l, r, yy);
    added += n;
    if (x1 > r + 1) {
      if (stack.size() == cap) return -1;
      stack.push_back({r + 2, x1, yy});
    }
    for (int ny : {yy - 1, yy + 1}) {
      if (ny < 0 || ny >= h) continue;
      int x = l;
      while (x <= r) {
        while (x <= r && !inside(x, ny)) ++x;
        if (x > r) break;
        const int run0 = x;
        while (x <= r && inside(x, ny)) ++x;
        if (stack.size() == cap) return -1;
        stack.push_back({run0, x - 1, ny});
      }
    }
  }
  return added;
}

// Smooth colour gradients with noise, so fills are irregular and stop part-way.
void fill_colour(Plane& p, std::mt19937& rng, int base, int gx, int gy) {
  for (int y = 0; y < p.h; ++y)
    for (int x = 0; x < p.w; ++x) {
      const int val = base + (gx * x) / 16 + (gy * y) / 16 + static_cast<int>(rng() % 9) - 4;
      p.at(x, y) = static_cast<std::uint8_t>(std::clamp(val, 0, 255));
    }
}

TEST(SimilarColourFill, GrowSimilarEqualsTheBytePerPixelFill) {
  // Several fills into one visited plane per image (as the segmenter does, one per ground
  // point), with budgets from a few pixels (cut short) to unlimited.
  std::mt19937 rng(67);
  RegionFiller f(321, 33);
  long total = 0;
  for (const auto& [w, h] : kShapes) {
    for (const std::uint32_t budget : {5u, 60u, 1000000u}) {
      Plane y(w, h), u(w, h), v(w, h);
      fill_colour(y, rng, 120, 9, -7);
      fill_colour(u, rng, 120, -3, 4);
      fill_colour(v, rng, 130, 2, 2);
      Plane visited(w, h), out(w, h), ref_visited(w, h), ref_out(w, h);
      for (int k = 0; k < 4; ++k) {
        const int sx = static_cast<int>(rng() % static_cast<unsigned>(w));
        const int sy = static_cast<int>(rng() % static_cast<unsigned>(h));
        const ColourTolerance tol{static_cast<std::uint8_t>(10 + 6 * k),
                                  static_cast<std::uint8_t>(6 + 2 * k)};
        const long want = reference_grow(y, u, v, sx, sy, tol, budget, ref_visited, ref_out);
        ASSERT_GE(want, 0);
        total += want;
        const std::uint32_t got = f.grow_similar(y.cview(), u.cview(), v.cview(), {sx, sy}, tol,
                                                 budget, visited.view(), out.view());
        ASSERT_EQ(got, static_cast<std::uint32_t>(want)) << w << "x" << h << " fill " << k;
        ASSERT_EQ(out.px, ref_out.px) << w << "x" << h << " fill " << k;
        ASSERT_EQ(visited.px, ref_visited.px) << w << "x" << h << " fill " << k;
        EXPECT_FALSE(f.overflowed());
      }
    }
  }
  EXPECT_GT(total, 5000);  // the fills do cover ground
}

TEST(SimilarColourFill, AnImageLargerThanTheFillerWasSizedForIsRefused) {
  RegionFiller f(16, 8);
  Plane y(16, 9), u(16, 9), v(16, 9), visited(16, 9), out(16, 9);
  EXPECT_EQ(f.grow_similar(y.cview(), u.cview(), v.cview(), {2, 2}, ColourTolerance{}, 1000,
                           visited.view(), out.view()),
            0u);
  EXPECT_TRUE(f.overflowed());
  EXPECT_EQ(std::count(out.px.begin(), out.px.end(), 0), 16 * 9);
}

// ---- plane fill --------------------------------------------------------------------------

TEST(ClearPlane, FillsEveryPixelAndLeavesRowPaddingAlone) {
  for (const int pad : {0, 3}) {
    Plane p(13, 5, pad, 1);
    std::fill(p.px.begin(), p.px.end(), std::uint8_t{77});
    clear_plane(p.view(), 9);
    EXPECT_EQ(p.pixels(), std::vector<std::uint8_t>(13 * 5, 9));
    EXPECT_EQ(p.px[0], 77);  // before the view
    for (int y = 0; y < 5; ++y)
      for (int x = 13; x < p.stride; ++x) EXPECT_EQ(p.at(x, y), 77);
  }
}

// ---- steady state ------------------------------------------------------------------------

TEST(MaskKernels, AllocateNothingInSteadyState) {
  const int w = 96, h = 72;
  std::mt19937 rng(61);
  Plane mask(w, h), work(w, h), scratch(w, h), seeds(w, h), out(w, h), colour(w, h), visited(w, h);
  fill_random(mask, rng, true);
  fill_colour(colour, rng, 100, 20, 0);
  for (int x = 20; x < 70; ++x) seeds.at(x, h - 1) = 255;
  RegionFiller f(w, h);
  std::uint32_t total = 0;
  ge::test::expect_no_allocations(
      [&] {
        for (int i = 0; i < ge::test::steady_state_frames(1000); ++i) {
          std::copy(mask.px.begin(), mask.px.end(), work.px.begin());
          std::fill(visited.px.begin(), visited.px.end(), std::uint8_t{0});
          f.grow_similar(colour.cview(), colour.cview(), colour.cview(), {w / 2, h / 2},
                         ColourTolerance{}, 1000, visited.view(), work.view());
          morph_open_close(work.view(), scratch.view(), 1);
          total += f.keep_connected(work.cview(), seeds.cview(), 128, out.view());
        }
      },
      "grow_similar + morph_open_close + keep_connected");
  EXPECT_GT(total, 0u);
}

}  // namespace
}  // namespace ge::vision
