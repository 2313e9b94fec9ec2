// The floor segmentation kernels against float or brute-force references, and the composed
// segmenter on synthetic scenes. Tolerances are stated per test.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <deque>
#include <initializer_list>
#include <map>
#include <memory>
#include <random>
#include <span>
#include <tuple>
#include <utility>
#include <vector>

#include "host/vision/decal_fill.hpp"
#include "host/vision/floor_model.hpp"
#include "host/vision/floor_seeds.hpp"
#include "host/vision/floor_segmenter.hpp"
#include "host/vision/ground_projection.hpp"
#include "host/vision/morphology.hpp"
#include "host/vision/region_fill.hpp"
#include "tests/support/alloc_guard.hpp"

namespace ge::vision {
namespace {

struct Plane {
  Plane(int w_, int h_, std::uint8_t fill = 0)
      : w(w_), h(h_), px(static_cast<std::size_t>(w_ * h_), fill) {}
  PlaneView view() { return PlaneView{px.data(), w, h, w}; }
  ConstPlaneView cview() const { return ConstPlaneView(px.data(), w, h, w); }
  std::uint8_t& at(int x, int y) { return px[static_cast<std::size_t>(y * w + x)]; }
  std::uint8_t at(int x, int y) const { return px[static_cast<std::size_t>(y * w + x)]; }
  int w, h;
  std::vector<std::uint8_t> px;
};

// ---- colour bins -------------------------------------------------------------------------

TEST(ChromaBin, GreyAndDarkPixelsAreColourless) {
  EXPECT_EQ(chroma_bin(200, 128, 128), kColourlessBin);  // grey
  EXPECT_EQ(chroma_bin(200, 132, 126), kColourlessBin);  // saturation ~ 0.06
  EXPECT_EQ(chroma_bin(20, 90, 170), kColourlessBin);    // intensity <= 0.1
}

TEST(ChromaBin, ColouredPixelsGetTheirUVCell) {
  EXPECT_EQ(chroma_bin(120, 100, 160), (100 >> 3) * 32 + (160 >> 3));
  EXPECT_NE(chroma_bin(180, 112, 143), kColourlessBin);  // beige: saturation ~ 0.25
}

// ---- model vs float reference ------------------------------------------------------------

// Float model: the same steps (normalise, eq. 5 blend, smoothing, peak-relative score) in
// double precision. Tolerance: 2 Q8 steps per score (Q16 truncation in normalisation).
struct FloatModel {
  std::vector<double> cs, ls;
  void build(const FloorHistogram& cur, const FloorHistogram* prev, double alpha) {
    std::vector<double> c(kChromaBins), l(kLumaBins);
    for (int i = 0; i < kChromaBins; ++i) {
      c[i] = static_cast<double>(cur.chroma[i]) / static_cast<double>(cur.total);
      if (prev)
        c[i] = alpha * c[i] + (1 - alpha) * static_cast<double>(prev->chroma[i]) /
                                  static_cast<double>(prev->total);
    }
    for (int i = 0; i < kLumaBins; ++i) {
      l[i] = static_cast<double>(cur.luma[i]) / static_cast<double>(cur.total);
      if (prev)
        l[i] = alpha * l[i] +
               (1 - alpha) * static_cast<double>(prev->luma[i]) / static_cast<double>(prev->total);
    }
    cs.assign(kChromaBins, 0);
    for (int a = 0; a < 32; ++a)
      for (int b = 0; b < 32; ++b) {
        double s = 8 * c[a * 32 + b];
        for (int da = -1; da <= 1; ++da)
          for (int db = -1; db <= 1; ++db)
            if (a + da >= 0 && a + da < 32 && b + db >= 0 && b + db < 32)
              s += c[(a + da) * 32 + b + db];
        cs[a * 32 + b] = s;
      }
    cs[kColourlessBin] = 17 * c[kColourlessBin];
    ls.assign(kLumaBins, 0);
    for (int i = 0; i < kLumaBins; ++i)
      ls[i] = (i > 0 ? l[i - 1] : 0) + 2 * l[i] + (i + 1 < kLumaBins ? l[i + 1] : 0);
    const double pc = *std::max_element(cs.begin(), cs.end());
    const double pl = *std::max_element(ls.begin(), ls.end());
    for (auto& x : cs) x = 255.0 * x / pc;
    for (auto& x : ls) x = 255.0 * x / pl;
  }
};

FloorHistogram random_histogram(unsigned seed) {
  std::mt19937 rng(seed);
  FloorHistogram h;
  std::normal_distribution<double> u(120, 6), v(140, 5), y(150, 20);
  for (int i = 0; i < 5000; ++i) {
    const int yy = std::clamp(static_cast<int>(y(rng)), 0, 255);
    const int uu = std::clamp(static_cast<int>(u(rng)), 0, 255);
    const int vv = std::clamp(static_cast<int>(v(rng)), 0, 255);
    const std::uint32_t w = 128 + static_cast<std::uint32_t>(rng() % 128);
    h.chroma[chroma_bin(yy, uu, vv)] += w;
    h.luma[luma_bin(yy)] += w;
    h.total += w;
  }
  return h;
}

// The per-code score by its definition (FloorModel::score(), FloorModelParams): the smaller
// of the chroma bin's score and the luma bin's, the luma taken as the best within
// luma_widen_bins bins where the chroma score reaches luma_widen_gate (never the colourless
// bin).
template <class Chroma, class Luma>
int code_score_ref(const Chroma& chroma, const Luma& luma, int yq, int j,
                   const FloorModelParams& p) {
  int l = luma(yq);
  if (p.luma_widen_bins > 0 && j < kColourlessBin && chroma(j) >= p.luma_widen_gate) {
    for (int k = std::max(0, yq - p.luma_widen_bins);
         k <= std::min(kLumaBins - 1, yq + p.luma_widen_bins); ++k)
      l = std::max(l, static_cast<int>(luma(k)));
  }
  return std::min(static_cast<int>(chroma(j)), l);
}
// With the ground points' mode, the better of the two modes' scores (FloorModel::update()).
int model_score_ref(const FloorModel& m, int yq, int j, const FloorModelParams& p) {
  const int first = code_score_ref([&](int i) { return m.chroma_score(i); },
                                   [&](int i) { return m.luma_score(i); }, yq, j, p);
  if (!m.point_mode()) return first;
  return std::max(first, code_score_ref([&](int i) { return m.point_chroma_score(i); },
                                        [&](int i) { return m.point_luma_score(i); }, yq, j, p));
}

TEST(FloorModel, ScoresMatchTheFloatReferenceWithinTwoSteps) {
  const FloorHistogram cur = random_histogram(1);
  const FloorHistogram prev = random_histogram(2);
  FloorModel m;
  const FloorModelParams p;
  ASSERT_TRUE(m.update(cur, &prev, p));
  FloatModel ref;
  ref.build(cur, &prev, 0.75);
  int worst = 0;
  for (int i = 0; i < kChromaBins; ++i)
    worst = std::max(worst, static_cast<int>(std::lround(std::abs(ref.cs[i] - m.chroma_score(i)))));
  for (int i = 0; i < kLumaBins; ++i)
    worst = std::max(worst, static_cast<int>(std::lround(std::abs(ref.ls[i] - m.luma_score(i)))));
  EXPECT_LE(worst, 2);
}

// ---- session 4 kernels, kept as the references of later pure-speed changes ----------------
// Copies of the code as it was before the segspeed5 changes (branchy reciprocal divisions in
// the model, eight look-ups per eight pixels, the decal fill testing every pixel as it
// went); the current kernels must give bit-identical results.
namespace session4 {

template <std::size_t N>
void normalise_q16(const std::array<std::uint32_t, N>& counts, std::uint64_t total,
                   std::array<std::uint32_t, N>& out) {
  const std::uint64_t d = std::max<std::uint64_t>(total, 1);
  const std::uint64_t inv = (std::uint64_t{1} << 47) / d;
  for (std::size_t i = 0; i < N; ++i)
    out[i] = reciprocal_div(static_cast<std::uint64_t>(counts[i]) << 16, d, inv, 47);
}

template <std::size_t N>
void scores_q8(const std::array<std::uint32_t, N>& smoothed, std::array<std::uint8_t, N>& out) {
  const std::uint32_t peak = *std::max_element(smoothed.begin(), smoothed.end());
  if (peak == 0) {
    out.fill(0);
    return;
  }
  const std::uint64_t inv = (std::uint64_t{1} << 40) / peak;
  for (std::size_t i = 0; i < N; ++i) {
    const std::uint64_t n = static_cast<std::uint64_t>(smoothed[i]) * 255 + peak / 2;
    out[i] = static_cast<std::uint8_t>(reciprocal_div(n, peak, inv, 40));
  }
}

struct Model {
  std::array<std::uint32_t, kChromaBins> chroma_q16{};
  std::array<std::uint32_t, kLumaBins> luma_q16{};
  std::array<std::uint8_t, kChromaBins> chroma_score{};
  std::array<std::uint8_t, kLumaBins> luma_score{};
};

// FloorModel::update() and rebuild_scores() of session 4, both histograms valid.
Model update(const FloorHistogram& cur, const FloorHistogram* prev, std::uint32_t a) {
  Model m;
  normalise_q16(cur.chroma, cur.total, m.chroma_q16);
  normalise_q16(cur.luma, cur.total, m.luma_q16);
  if (prev != nullptr) {
    std::array<std::uint32_t, kChromaBins> cp;
    std::array<std::uint32_t, kLumaBins> lp;
    normalise_q16(prev->chroma, prev->total, cp);
    normalise_q16(prev->luma, prev->total, lp);
    for (std::size_t i = 0; i < cp.size(); ++i)
      m.chroma_q16[i] = (a * m.chroma_q16[i] + (256 - a) * cp[i] + 128) >> 8;
    for (std::size_t i = 0; i < lp.size(); ++i)
      m.luma_q16[i] = (a * m.luma_q16[i] + (256 - a) * lp[i] + 128) >> 8;
  }
  std::array<std::uint32_t, kChromaBins> cs{};
  for (int uq = 0; uq < kChromaLevels; ++uq)
    for (int vq = 0; vq < kChromaLevels; ++vq) {
      std::uint32_t sum = 0;
      for (int du = -1; du <= 1; ++du)
        for (int dv = -1; dv <= 1; ++dv) {
          const int a2 = uq + du, b2 = vq + dv;
          if (a2 >= 0 && a2 < kChromaLevels && b2 >= 0 && b2 < kChromaLevels)
            sum += m.chroma_q16[static_cast<std::size_t>(a2 * kChromaLevels + b2)];
        }
      const std::size_t i = static_cast<std::size_t>(uq * kChromaLevels + vq);
      cs[i] = sum + 8 * m.chroma_q16[i];
    }
  cs[kColourlessBin] = 17 * m.chroma_q16[kColourlessBin];
  std::array<std::uint32_t, kLumaBins> ls{};
  for (int i = 0; i < kLumaBins; ++i) {
    const std::uint32_t l = i > 0 ? m.luma_q16[static_cast<std::size_t>(i - 1)] : 0;
    const std::uint32_t r = i + 1 < kLumaBins ? m.luma_q16[static_cast<std::size_t>(i + 1)] : 0;
    ls[static_cast<std::size_t>(i)] = l + 2 * m.luma_q16[static_cast<std::size_t>(i)] + r;
  }
  scores_q8(cs, m.chroma_score);
  scores_q8(ls, m.luma_score);
  return m;
}

// classify_floor()'s look-up of session 4: eight table look-ups packed into one store.
void look_up_row(const std::uint8_t* table, const std::uint16_t* codes, std::uint8_t* out, int n) {
  int i = 0;
  for (; i + 8 <= n; i += 8) {
    std::uint64_t w = 0;
    for (int k = 0; k < 8; ++k) w |= std::uint64_t{table[codes[i + k]]} << (8 * k);
    std::memcpy(out + i, &w, sizeof w);
  }
  for (; i < n; ++i) out[i] = table[codes[i]];
}

}  // namespace session4

TEST(FloorModel, DistributionsAndScoresEqualTheSession4Arithmetic) {
  // Exact: the vectorised reciprocal divisions against reciprocal_div()'s loop, over
  // histograms of every scale (a few samples to weights near 2^32, where the estimate is
  // furthest off), with and without the previous floor, and the per-code table.
  std::mt19937_64 rng(77);
  for (int trial = 0; trial < 40; ++trial) {
    FloorHistogram h[2];
    for (FloorHistogram& hh : h) {
      const int samples = 1 + static_cast<int>(rng() % 4000);
      const std::uint64_t big = trial % 4 == 3 ? 1000000 : 255;  // totals up to ~2^32
      for (int i = 0; i < samples && hh.total + big < 0xFFFFFFFFull; ++i) {
        const std::uint32_t w = static_cast<std::uint32_t>(1 + rng() % big);
        const int code =
            colour_code(static_cast<int>(rng() % 256), 100 + static_cast<int>(rng() % 60),
                        110 + static_cast<int>(rng() % 60));
        hh.chroma[static_cast<std::size_t>(code_chroma_bin(code))] += w;
        hh.luma[static_cast<std::size_t>(code_luma_bin(code))] += w;
        hh.total += w;
      }
    }
    FloorModelParams p;
    p.min_seed_weight = 1;
    p.alpha_q8 = static_cast<std::uint32_t>(rng() % 257);
    const bool with_prev = trial % 2 == 0;
    FloorModel m;
    ASSERT_TRUE(m.update(h[0], with_prev ? &h[1] : nullptr, p));
    const session4::Model ref = session4::update(h[0], with_prev ? &h[1] : nullptr, p.alpha_q8);
    ASSERT_EQ(m.chroma_q16(), ref.chroma_q16) << "trial " << trial;
    ASSERT_EQ(m.luma_q16(), ref.luma_q16) << "trial " << trial;
    for (int i = 0; i < kChromaBins; ++i)
      ASSERT_EQ(m.chroma_score(i), ref.chroma_score[static_cast<std::size_t>(i)]) << i;
    for (int i = 0; i < kLumaBins; ++i)
      ASSERT_EQ(m.luma_score(i), ref.luma_score[static_cast<std::size_t>(i)]) << i;
    for (int yq = 0; yq < kLumaBins; ++yq)
      for (int j = 0; j < kChromaBins; ++j)
        ASSERT_EQ(
            m.score((yq << kCodeChromaBits) | j),
            code_score_ref([&](int i) { return ref.chroma_score[static_cast<std::size_t>(i)]; },
                           [&](int i) { return ref.luma_score[static_cast<std::size_t>(i)]; }, yq,
                           j, p));
  }
}

TEST(FloorModel, ThePointModeScoresEachCodeByTheBetterOfTwoModes) {
  // Exact: with the points' histogram, the distributions are the seeds' alone, the points'
  // scores those of a model made from the points alone, and each code's score the larger of
  // the two models' (widened luma included). Below point_min_weight there is no such mode.
  FloorHistogram pts;
  {
    std::mt19937 rng(3);
    std::normal_distribution<double> u(150, 4), v(110, 4), y(90, 15);
    for (int i = 0; i < 300; ++i) {
      const int yy = std::clamp(static_cast<int>(y(rng)), 0, 255);
      const int c = chroma_bin(yy, std::clamp(static_cast<int>(u(rng)), 0, 255),
                               std::clamp(static_cast<int>(v(rng)), 0, 255));
      pts.chroma[static_cast<std::size_t>(c)] += 255;
      pts.luma[static_cast<std::size_t>(luma_bin(yy))] += 255;
      pts.total += 255;
    }
  }
  const FloorHistogram cur = random_histogram(5), prev = random_histogram(6);
  const FloorModelParams p;
  FloorModel both, seeds, points;
  ASSERT_TRUE(both.update(cur, &prev, p, nullptr, &pts));
  ASSERT_TRUE(seeds.update(cur, &prev, p));
  ASSERT_TRUE(points.update(pts, nullptr, p));
  EXPECT_TRUE(both.point_mode());
  EXPECT_FALSE(seeds.point_mode());
  EXPECT_EQ(both.chroma_q16(), seeds.chroma_q16());
  EXPECT_EQ(both.luma_q16(), seeds.luma_q16());
  int raised = 0;
  for (int i = 0; i < kChromaBins; ++i) {
    ASSERT_EQ(both.chroma_score(i), seeds.chroma_score(i)) << i;
    ASSERT_EQ(both.point_chroma_score(i), points.chroma_score(i)) << i;
  }
  for (int i = 0; i < kLumaBins; ++i) {
    ASSERT_EQ(both.luma_score(i), seeds.luma_score(i)) << i;
    ASSERT_EQ(both.point_luma_score(i), points.luma_score(i)) << i;
  }
  for (int yq = 0; yq < kLumaBins; ++yq)
    for (int j = 0; j < kChromaBins; ++j) {
      const int code = (yq << kCodeChromaBits) | j;
      ASSERT_EQ(both.score(code), std::max(seeds.score(code), points.score(code))) << code;
      ASSERT_EQ(both.score(code), model_score_ref(both, yq, j, p)) << code;
      raised += both.score(code) >= p.score_threshold && seeds.score(code) < p.score_threshold;
    }
  EXPECT_GT(raised, 0) << "the points' colour is floor through their mode only";
  // Too little weight: no mode, the seeds' table.
  FloorHistogram few;
  few.chroma[static_cast<std::size_t>(chroma_bin(90, 150, 110))] = p.point_min_weight - 1;
  few.luma[static_cast<std::size_t>(luma_bin(90))] = p.point_min_weight - 1;
  few.total = p.point_min_weight - 1;
  ASSERT_TRUE(both.update(cur, &prev, p, nullptr, &few));
  EXPECT_FALSE(both.point_mode());
  for (int code = 0; code < kCodes; ++code) ASSERT_EQ(both.score(code), seeds.score(code));
}

TEST(FloorModel, ThePointModeEqualsADenseModelOfThePointsOverRandomHistograms) {
  // Exact: the points' mode is scored only around the bins it holds (floor_model.cpp); over
  // random few-bin histograms (bins on the (U, V) grid's edges and corners and the
  // colourless bin included, weights up to 2^24 a bin), its scores and the table must be
  // those of a model made densely from the same histogram.
  std::mt19937 rng(8);
  const FloorHistogram cur = random_histogram(11);
  for (int trial = 0; trial < 60; ++trial) {
    FloorHistogram pts;
    const int bins = 1 + static_cast<int>(rng() % 12);
    for (int k = 0; k < bins; ++k) {
      int c = static_cast<int>(rng() % kChromaBins);
      if (k == 0 && trial % 4 == 0) c = kColourlessBin;
      if (k == 1 && trial % 4 == 1) c = 0;                   // corner (0, 0)
      if (k == 1 && trial % 4 == 2) c = kColourlessBin - 1;  // corner (31, 31)
      if (k == 1 && trial % 4 == 3) c = 31 * kChromaLevels;  // corner (31, 0)
      const std::uint32_t w = 1 + static_cast<std::uint32_t>(rng() % (1u << (trial % 24 + 1)));
      pts.chroma[static_cast<std::size_t>(c)] += w;
      pts.luma[static_cast<std::size_t>(rng() % kLumaBins)] += w;
      pts.total += w;
    }
    FloorModelParams p;
    p.point_min_weight = 1;
    p.min_seed_weight = 1;  // the dense model of the points alone
    p.luma_widen_bins = static_cast<int>(rng() % 3);
    FloorModel both, seeds, points;
    ASSERT_TRUE(both.update(cur, nullptr, p, nullptr, &pts));
    ASSERT_TRUE(seeds.update(cur, nullptr, p));
    ASSERT_TRUE(points.update(pts, nullptr, p));
    ASSERT_TRUE(both.point_mode());
    for (int i = 0; i < kChromaBins; ++i)
      ASSERT_EQ(both.point_chroma_score(i), points.chroma_score(i))
          << "trial " << trial << " bin " << i;
    for (int i = 0; i < kLumaBins; ++i)
      ASSERT_EQ(both.point_luma_score(i), points.luma_score(i)) << "trial " << trial;
    for (int code = 0; code < kCodes; ++code)
      ASSERT_EQ(both.score(code), std::max(seeds.score(code), points.score(code)))
          << "trial " << trial << " code " << code;
  }
}

TEST(ClassifyFloor, RunsOfEqualCodesEqualTheSession4LookUp) {
  // Runs of equal codes (one look-up per eight pixels) mixed with random codes, runs that
  // start anywhere, at widths leaving every tail; exact.
  const FloorHistogram h = random_histogram(4);
  FloorModel m;
  const FloorModelParams p;
  ASSERT_TRUE(m.update(h, nullptr, p));
  std::mt19937 rng(9);
  for (const int w : {1, 7, 8, 9, 15, 16, 17, 63, 161}) {
    const int rows = 12;
    std::vector<std::uint16_t> codes(static_cast<std::size_t>(w * rows));
    for (int yy = 0; yy < rows; ++yy) {
      std::uint16_t run = 0;
      for (int x = 0; x < w; ++x) {
        if (x % 5 == 0 || rng() % 6 == 0) {
          run = static_cast<std::uint16_t>(colour_code(static_cast<int>(rng() % 256),
                                                       100 + static_cast<int>(rng() % 40),
                                                       120 + static_cast<int>(rng() % 40)));
        }
        // Row kinds: random codes, long runs, all equal.
        const int kind = yy % 3;
        const std::uint16_t random_code = static_cast<std::uint16_t>(
            colour_code(static_cast<int>(rng() % 256), static_cast<int>(rng() % 256),
                        static_cast<int>(rng() % 256)));
        codes[static_cast<std::size_t>(yy * w + x)] = kind == 0 ? random_code
                                                      : kind == 1
                                                          ? run
                                                          : codes[static_cast<std::size_t>(yy * w)];
        if (kind == 2 && x == 0) codes[static_cast<std::size_t>(yy * w)] = run;
      }
    }
    Plane mask(w, rows), conf(w, rows), rconf(w, rows);
    classify_floor(CodePlaneView{codes.data(), w, rows, w}, m, p, mask.view(), conf.view());
    for (int yy = 0; yy < rows; ++yy)
      session4::look_up_row(m.code_scores(), codes.data() + yy * w, rconf.px.data() + yy * w, w);
    ASSERT_EQ(conf.px, rconf.px) << "width " << w;
    // floor_scores() writes the same confidence without the mask.
    Plane sconf(w, rows);
    floor_scores(CodePlaneView{codes.data(), w, rows, w}, m, sconf.view());
    ASSERT_EQ(sconf.px, rconf.px) << "width " << w;
    for (std::size_t i = 0; i < mask.px.size(); ++i)
      ASSERT_EQ(mask.px[i], rconf.px[i] >= p.score_threshold ? 255 : 0) << "width " << w;
  }
}

TEST(FloorModel, BlendGivesTheCurrentFrameThreeQuarters) {
  // Two single-bin histograms of 1000 full-weight seeds each.
  constexpr std::uint32_t kWeight = 1000 * 255;
  FloorHistogram a, b;
  a.total = kWeight;
  a.luma[4] = kWeight;
  a.chroma[kColourlessBin] = kWeight;
  b.total = kWeight;
  b.luma[20] = kWeight;
  b.chroma[kColourlessBin] = kWeight;
  FloorModel m;
  ASSERT_TRUE(m.update(a, &b, FloorModelParams{}));
  EXPECT_NEAR(m.luma_q16()[4], 0.75 * 65536, 2);
  EXPECT_NEAR(m.luma_q16()[20], 0.25 * 65536, 2);
}

TEST(ClassifyFloor, RowsOfOneCodeButOneEqualTheSession4LookUp) {
  // A row of one code is one look-up and a fill; a single other code anywhere (in the first
  // block, a later one, the tail) must take the per-pixel look-up. Exact.
  const FloorHistogram h = random_histogram(6);
  FloorModel m;
  const FloorModelParams p;
  ASSERT_TRUE(m.update(h, nullptr, p));
  std::mt19937 rng(13);
  auto random_code = [&] {
    return static_cast<std::uint16_t>(colour_code(static_cast<int>(rng() % 256),
                                                  static_cast<int>(rng() % 256),
                                                  static_cast<int>(rng() % 256)));
  };
  for (const int w : {1, 2, 63, 64, 65, 130, 321}) {
    const int rows = std::min(w + 1, 40);
    std::vector<std::uint16_t> codes(static_cast<std::size_t>(w * rows));
    for (int yy = 0; yy < rows; ++yy) {
      const std::uint16_t c = random_code();
      std::uint16_t other = random_code();
      for (int k = 0; k < 10000 && m.score(other) == m.score(c); ++k) other = random_code();
      ASSERT_NE(m.score(other), m.score(c)) << "no code of another score";
      for (int x = 0; x < w; ++x) codes[static_cast<std::size_t>(yy * w + x)] = c;
      // Row 0 all one code; row yy > 0 differs at x = (yy * 37) % w.
      if (yy > 0) codes[static_cast<std::size_t>(yy * w + (yy * 37) % w)] = other;
    }
    Plane conf(w, rows), rconf(w, rows);
    floor_scores(CodePlaneView{codes.data(), w, rows, w}, m, conf.view());
    for (int yy = 0; yy < rows; ++yy)
      session4::look_up_row(m.code_scores(), codes.data() + yy * w, rconf.px.data() + yy * w, w);
    ASSERT_EQ(conf.px, rconf.px) << "width " << w;
  }
}

TEST(ClassifyFloor, FloorScoresOfAnInvalidModelAreZero) {
  const FloorModel m;  // never updated: not valid
  std::vector<std::uint16_t> codes(20 * 3, 5);
  Plane conf(20, 3);
  std::fill(conf.px.begin(), conf.px.end(), std::uint8_t{9});
  floor_scores(CodePlaneView{codes.data(), 20, 3, 20}, m, conf.view());
  EXPECT_TRUE(std::all_of(conf.px.begin(), conf.px.end(), [](std::uint8_t b) { return b == 0; }));
}

TEST(FloorModel, TooFewSeedsFallBackToThePreviousFloorOrInvalid) {
  FloorHistogram few;
  few.luma[3] = 10;
  few.total = 10;
  FloorModel m;
  EXPECT_FALSE(m.update(few, nullptr, FloorModelParams{}));
  EXPECT_FALSE(m.valid());
  const FloorHistogram prev = random_histogram(3);
  EXPECT_TRUE(m.update(few, &prev, FloorModelParams{}));
}

TEST(ClassifyFloor, MatchesTheRuleOnEveryPixel) {
  const FloorHistogram h = random_histogram(4);
  FloorModel m;
  const FloorModelParams p;
  ASSERT_TRUE(m.update(h, nullptr, p));
  std::mt19937 rng(5);
  Plane y(64, 48), u(64, 48), v(64, 48), mask(64, 48), conf(64, 48);
  for (auto* pl : {&y, &u, &v})
    for (auto& b : pl->px) b = static_cast<std::uint8_t>(rng());
  // Both entry points: from (Y, U, V), and from the frame's colour codes (the segmenter's);
  // the width leaves a tail after the 8-pixel packed look-ups.
  std::vector<std::uint16_t> codes(64 * 48);
  colour_codes(y.cview(), u.cview(), v.cview(), CodePlaneView{codes.data(), 63, 48, 64});
  Plane mask2(64, 48), conf2(64, 48, 7);
  classify_floor(CodePlaneView{codes.data(), 63, 48, 64}, m, p,
                 PlaneView{mask2.px.data(), 63, 48, 64}, PlaneView{conf2.px.data(), 63, 48, 64});
  classify_floor(y.cview(), u.cview(), v.cview(), m, p, mask.view(), conf.view());
  for (int yy = 0; yy < 48; ++yy)
    for (int x = 0; x < 64; ++x) {
      const int s = model_score_ref(m, luma_bin(y.at(x, yy)),
                                    chroma_bin(y.at(x, yy), u.at(x, yy), v.at(x, yy)), p);
      ASSERT_EQ(mask.at(x, yy) == 255, s >= p.score_threshold);
      ASSERT_EQ(conf.at(x, yy), s);
      if (x < 63) {
        ASSERT_EQ(mask2.at(x, yy), mask.at(x, yy)) << x << "," << yy;
        ASSERT_EQ(conf2.at(x, yy), conf.at(x, yy)) << x << "," << yy;
      } else {
        ASSERT_EQ(conf2.at(x, yy), 7) << "wrote past the width";
      }
    }
}

TEST(ColourCode, TheVectorisedCodesEqualTheRuleForEveryColour) {
  // Exhaustive over all 2^24 (Y, U, V), exact: colour_codes() evaluates the colourless rule
  // in byte arithmetic, colour_code() by its definition (chroma_bin(), colourless_cell()).
  Plane y(256, 256), u(256, 256), v(256, 256);
  for (int yy = 0; yy < 256; ++yy)
    for (int x = 0; x < 256; ++x) {
      y.at(x, yy) = static_cast<std::uint8_t>(yy);
      u.at(x, yy) = static_cast<std::uint8_t>(x);
    }
  std::vector<std::uint16_t> codes(256 * 256);
  std::vector<std::uint16_t> ref(256 * 256);
  for (int vv = 0; vv < 256; ++vv) {
    std::fill(v.px.begin(), v.px.end(), static_cast<std::uint8_t>(vv));
    colour_codes(y.cview(), u.cview(), v.cview(), CodePlaneView{codes.data(), 256, 256, 256});
    for (int yy = 0; yy < 256; ++yy)
      for (int x = 0; x < 256; ++x)
        ref[static_cast<std::size_t>(yy * 256 + x)] =
            static_cast<std::uint16_t>(colour_code(yy, x, vv));
    ASSERT_EQ(codes, ref) << "V = " << vv;
  }
  EXPECT_EQ(code_chroma_bin(colour_code(200, 128, 128)), kColourlessBin);
  EXPECT_EQ(code_luma_bin(colour_code(200, 128, 128)), 200 >> 3);
  EXPECT_EQ(code_chroma_bin(colour_code(120, 100, 160)), (100 >> 3) * 32 + (160 >> 3));
}

TEST(ReciprocalDiv, EqualsIntegerDivisionOverTheModelsRanges) {
  // Exact, no tolerance: normalise_q16 (n = counts << 16 with counts <= total, shift 47) and
  // scores_q8 (n = s * 255 + peak / 2 with s <= peak, shift 40), including the edges where
  // counts == total and d is a power of two.
  std::mt19937_64 rng(21);
  for (int i = 0; i < 20000; ++i) {
    const std::uint64_t d = 1 + rng() % (i % 2 == 0 ? 4000000 : 0xFFFFFFFFull);
    const std::uint64_t c = i % 7 == 0 ? d : rng() % (d + 1);
    const std::uint64_t n = c << 16;
    ASSERT_EQ(reciprocal_div(n, d, (std::uint64_t{1} << 47) / d, 47), n / d) << n << " / " << d;
    const std::uint64_t peak = 1 + rng() % 0xFFFFFFFFull;
    const std::uint64_t s = i % 5 == 0 ? peak : rng() % (peak + 1);
    const std::uint64_t m = s * 255 + peak / 2;
    ASSERT_EQ(reciprocal_div(m, peak, (std::uint64_t{1} << 40) / peak, 40), m / peak);
  }
  for (int k = 0; k < 32; ++k) {
    const std::uint64_t d = std::uint64_t{1} << k;
    ASSERT_EQ(reciprocal_div(d << 16, d, (std::uint64_t{1} << 47) / d, 47), 65536u);
  }
}

TEST(FloorHistogram, AccumulateMatchesADirectSumOverTheWeights) {
  // Exact: the copies and the skipping of zero-weight blocks must not change any bin. The
  // caller-kept copies (the segmenter's) serve every pass here and must be left all zero.
  std::mt19937 rng(22);
  auto kept = std::make_unique<HistogramCopies>();
  for (const int w : {1, 7, 64, 129, 300}) {
    for (const int step : {1, 2, 3, 4}) {
      const int h = 9;
      Plane y(w, h), u(w, h), v(w, h), wt(w, h);
      for (auto* pl : {&y, &u, &v})
        for (auto& b : pl->px) b = static_cast<std::uint8_t>(rng());
      // Sparse weights with whole zero stretches, and a dense uniform patch.
      for (int yy = 0; yy < h; ++yy)
        for (int x = 0; x < w; ++x)
          if (yy == 6 || yy == 8)
            wt.at(x, yy) = 255;  // whole rows of weight, as in a final floor mask
          else if (rng() % 5 == 0 || (yy > 5 && x < w / 3))
            wt.at(x, yy) = static_cast<std::uint8_t>(rng());
      FloorHistogram got;
      got.chroma[3] = 11;  // accumulate adds to what is there
      got.total = 11;
      accumulate_floor_histogram(y.cview(), u.cview(), v.cview(), wt.cview(), got, step);
      FloorHistogram from_codes;
      from_codes.chroma[3] = 11;
      from_codes.total = 11;
      std::vector<std::uint16_t> codes(static_cast<std::size_t>(w * h));
      const CodePlaneView cp{codes.data(), w, h, w};
      colour_codes(y.cview(), u.cview(), v.cview(), cp);
      accumulate_floor_histogram(cp, wt.cview(), from_codes, step);
      FloorHistogram ref;
      ref.chroma[3] = 11;
      ref.total = 11;
      for (int yy = 0; yy < h; yy += step)
        for (int x = 0; x < w; x += step) {
          const std::uint32_t k = wt.at(x, yy);
          ref.chroma[chroma_bin(y.at(x, yy), u.at(x, yy), v.at(x, yy))] += k;
          ref.luma[luma_bin(y.at(x, yy))] += k;
          ref.total += k;
        }
      ASSERT_EQ(got.chroma, ref.chroma) << w << " step " << step;
      ASSERT_EQ(got.luma, ref.luma) << w << " step " << step;
      ASSERT_EQ(got.total, ref.total) << w << " step " << step;
      ASSERT_EQ(from_codes.chroma, ref.chroma) << w << " step " << step;
      ASSERT_EQ(from_codes.luma, ref.luma) << w << " step " << step;
      ASSERT_EQ(from_codes.total, ref.total) << w << " step " << step;
      FloorHistogram with_kept;
      with_kept.chroma[3] = 11;
      with_kept.total = 11;
      accumulate_floor_histogram(cp, wt.cview(), with_kept, step, *kept);
      ASSERT_EQ(with_kept.chroma, ref.chroma) << w << " step " << step;
      ASSERT_EQ(with_kept.luma, ref.luma) << w << " step " << step;
      ASSERT_EQ(with_kept.total, ref.total) << w << " step " << step;
      for (int c = 0; c < kHistogramCopies; ++c) {
        ASSERT_TRUE(std::all_of(std::begin(kept->chroma[c]), std::end(kept->chroma[c]),
                                [](std::uint32_t b) { return b == 0; }))
            << w << " step " << step;
        ASSERT_TRUE(std::all_of(std::begin(kept->luma[c]), std::end(kept->luma[c]),
                                [](std::uint32_t b) { return b == 0; }))
            << w << " step " << step;
      }
    }
  }
}

// ---- seeds -------------------------------------------------------------------------------

// accumulate_point_histogram() by its definition (floor_model.hpp): each point's disc
// pixels in the image, its most common chroma bin (ties: the lowest), the support of the
// 3 x 3 bins around it (the colourless bin alone), then the disc pixels of supported bins.
FloorHistogram point_histogram_ref(const Plane& y, const Plane& u, const Plane& v,
                                   std::span<const ImagePoint> points, int radius,
                                   int min_support) {
  auto disc = [&](const ImagePoint& p) {
    std::vector<std::pair<int, int>> px;
    for (int yy = 0; yy < y.h; ++yy)
      for (int x = 0; x < y.w; ++x)
        if ((x - p.x) * (x - p.x) + (yy - p.y) * (yy - p.y) <= radius * radius)
          px.emplace_back(x, yy);
    return px;
  };
  auto bin = [&](int x, int yy) { return chroma_bin(y.at(x, yy), u.at(x, yy), v.at(x, yy)); };
  std::map<int, int> support;
  for (const ImagePoint& p : points) {
    std::map<int, int> counts;
    for (auto [x, yy] : disc(p)) ++counts[bin(x, yy)];
    if (counts.empty()) continue;
    int mode = counts.begin()->first;
    for (auto [b, c] : counts)
      if (c > counts[mode]) mode = b;
    if (mode == kColourlessBin) {
      ++support[mode];
      continue;
    }
    for (int du = -1; du <= 1; ++du)
      for (int dv = -1; dv <= 1; ++dv) {
        const int a = (mode >> 5) + du, b = (mode & 31) + dv;
        if (a >= 0 && a < 32 && b >= 0 && b < 32) ++support[a * 32 + b];
      }
  }
  FloorHistogram h;
  for (const ImagePoint& p : points)
    for (auto [x, yy] : disc(p))
      if (min_support == 0 || support[bin(x, yy)] >= min_support) {
        h.chroma[bin(x, yy)] += 255;
        h.luma[luma_bin(y.at(x, yy))] += 255;
        h.total += 255;
      }
  return h;
}

TEST(FloorHistogram, ThePointHistogramEqualsItsDefinition) {
  // Exact, over images of few colours (so that points agree) and of random ones, points
  // inside, at the edges, off the image and overlapping, radii 0 to 4, support 0 to 5.
  std::mt19937 rng(41);
  for (int trial = 0; trial < 60; ++trial) {
    const int w = 20 + static_cast<int>(rng() % 60), h = 10 + static_cast<int>(rng() % 40);
    Plane y(w, h), u(w, h), v(w, h);
    const bool few = trial % 3 != 0;
    for (int yy = 0; yy < h; ++yy)
      for (int x = 0; x < w; ++x) {
        const int tone = few ? static_cast<int>(rng() % 3) : static_cast<int>(rng() % 256);
        y.at(x, yy) = static_cast<std::uint8_t>(few ? 60 + 50 * tone + rng() % 20 : rng());
        u.at(x, yy) = static_cast<std::uint8_t>(few ? 100 + 20 * tone + rng() % 6 : rng());
        v.at(x, yy) = static_cast<std::uint8_t>(few ? 150 - 15 * tone + rng() % 6 : rng());
      }
    std::vector<std::uint16_t> codes(static_cast<std::size_t>(w * h));
    const CodePlaneView cp{codes.data(), w, h, w};
    colour_codes(y.cview(), u.cview(), v.cview(), cp);
    std::vector<ImagePoint> pts(1 + rng() % 20);
    for (ImagePoint& p : pts)
      p = ImagePoint{static_cast<int>(rng() % (w + 10)) - 5,
                     static_cast<int>(rng() % (h + 10)) - 5};
    if (trial % 5 == 0) pts.push_back(ImagePoint{-100, 3});  // its disc lies off the image
    const int radius = static_cast<int>(rng() % 5);
    const int support = static_cast<int>(rng() % 6);  // 0: every disc pixel
    FloorHistogram got;
    accumulate_point_histogram(cp, pts, radius, support, got);
    const FloorHistogram ref = point_histogram_ref(y, u, v, pts, radius, support);
    ASSERT_EQ(got.chroma, ref.chroma) << "trial " << trial;
    ASSERT_EQ(got.luma, ref.luma) << "trial " << trial;
    ASSERT_EQ(got.total, ref.total) << "trial " << trial;
  }
}

TEST(FloorHistogram, APointHistogramNeedsPointsThatAgree) {
  // Three points on one colour, one on another: support 3 keeps the three discs only,
  // support 4 none, support 1 all four.
  const int w = 40, h = 20;
  Plane y(w, h), u(w, h), v(w, h);
  for (int yy = 0; yy < h; ++yy)
    for (int x = 0; x < w; ++x) {
      const bool red = x >= 30;
      y.at(x, yy) = red ? 90 : 150;
      u.at(x, yy) = red ? 110 : 120;
      v.at(x, yy) = red ? 190 : 140;
    }
  std::vector<std::uint16_t> codes(static_cast<std::size_t>(w * h));
  const CodePlaneView cp{codes.data(), w, h, w};
  colour_codes(y.cview(), u.cview(), v.cview(), cp);
  const ImagePoint pts[] = {{5, 10}, {13, 10}, {21, 10}, {35, 10}};
  const std::uint64_t disc = 13 * 255;  // radius 2: 13 pixels
  for (const auto& [support, total] :
       std::initializer_list<std::pair<int, std::uint64_t>>{{1, 4 * disc}, {3, 3 * disc}, {4, 0}}) {
    FloorHistogram hist;
    accumulate_point_histogram(cp, pts, 2, support, hist);
    EXPECT_EQ(hist.total, total) << "support " << support;
  }
}

TEST(SeedBelowLine, FollowsEquationTwoWithinFourSteps) {
  // HMMR eq. 2 in float: C = max(0, tanh(t)), t = signed distance below the line / scale.
  Plane w(160, 120);
  const BaseLine line{{10 * 16, 60 * 16}, {150 * 16, 40 * 16}};
  const int scale = 5;
  seed_below_line(w.view(), line, scale);
  const double ax = 10, ay = 60, bx = 150, by = 40;
  const double len = std::hypot(bx - ax, by - ay);
  int worst = 0;
  for (int y = 0; y < 120; ++y)
    for (int x = 0; x < 160; ++x) {
      const double d = ((y - ay) * (bx - ax) - (x - ax) * (by - ay)) / len;
      const double c = std::max(0.0, std::tanh(d / scale));
      worst = std::max(worst, static_cast<int>(std::abs(std::lround(255 * c) - w.at(x, y))));
    }
  EXPECT_LE(worst, 4);
  EXPECT_EQ(w.at(80, 0), 0);      // above the line: no information
  EXPECT_EQ(w.at(80, 119), 255);  // far below: certainly floor
}

TEST(SeedSafeRegion, CoversTheBottomCentreOnly) {
  Plane w(100, 100);
  seed_safe_region(w.view(), SafeRegion{});
  EXPECT_EQ(w.at(50, 99), 255);
  EXPECT_EQ(w.at(50, 81), 255);
  EXPECT_EQ(w.at(50, 70), 0);  // above 20%
  EXPECT_EQ(w.at(5, 99), 0);   // outside 60% width
  EXPECT_EQ(w.at(25, 99), 255);
  EXPECT_EQ(w.at(25, 81), 0);  // the trapezoid narrows to 40% at its top
}

TEST(SeedPoints, MarksDiscsClippedToTheImage) {
  Plane w(20, 20);
  const ImagePoint pts[] = {{0, 0}, {10, 10}};
  seed_points(w.view(), pts, 2);
  EXPECT_EQ(w.at(0, 0), 255);
  EXPECT_EQ(w.at(2, 0), 255);
  EXPECT_EQ(w.at(2, 2), 0);  // outside radius 2
  EXPECT_EQ(w.at(10, 12), 255);
}

// ---- morphology vs brute force -----------------------------------------------------------

Plane brute(const Plane& in, int r, bool dilate) {
  Plane out(in.w, in.h);
  for (int y = 0; y < in.h; ++y)
    for (int x = 0; x < in.w; ++x) {
      std::uint8_t acc = dilate ? 0 : 255;
      for (int dy = -r; dy <= r; ++dy)
        for (int dx = -r; dx <= r; ++dx) {
          const int xx = x + dx, yy = y + dy;
          const std::uint8_t s =
              (xx < 0 || yy < 0 || xx >= in.w || yy >= in.h) ? (dilate ? 0 : 255) : in.at(xx, yy);
          acc = dilate ? std::max(acc, s) : std::min(acc, s);
        }
      out.at(x, y) = acc;
    }
  return out;
}

class MorphologyVsBruteForce : public ::testing::TestWithParam<int> {};

TEST_P(MorphologyVsBruteForce, ErodeAndDilateAreExact) {
  const int r = GetParam();
  std::mt19937 rng(7);
  Plane m(37, 23), scratch(37, 23);
  for (auto& b : m.px) b = (rng() % 3 == 0) ? 0 : 255;
  Plane e = m, d = m;
  erode(e.view(), scratch.view(), r);
  dilate(d.view(), scratch.view(), r);
  EXPECT_EQ(e.px, brute(m, r, false).px);
  EXPECT_EQ(d.px, brute(m, r, true).px);
}

INSTANTIATE_TEST_SUITE_P(Radii, MorphologyVsBruteForce, ::testing::Values(1, 2, 3));

TEST(Morphology, ErodeAndDilateAreExactOnEveryShapeAndLayout) {
  // Exact against brute force on contiguous planes (one loop over bands of 16 rows) of
  // heights around the band size, on tiny ones, and on a padded plane (row by row).
  std::mt19937 rng(25);
  for (const auto& [w, h] :
       {std::pair{1, 1}, {2, 3}, {5, 1}, {7, 16}, {9, 17}, {33, 31}, {40, 50}}) {
    for (int r = 1; r <= 3; ++r) {
      Plane m(w, h), scratch(w, h);
      for (auto& b : m.px) b = (rng() % 3 == 0) ? 0 : 255;
      Plane e = m, d = m;
      erode(e.view(), scratch.view(), r);
      dilate(d.view(), scratch.view(), r);
      ASSERT_EQ(e.px, brute(m, r, false).px) << w << "x" << h << " r " << r;
      ASSERT_EQ(d.px, brute(m, r, true).px) << w << "x" << h << " r " << r;
    }
  }
  // Padded: a 20 x 19 view with stride 24 inside a larger buffer.
  Plane big(24, 19), scratch(24, 19), in(20, 19);
  for (int y = 0; y < 19; ++y)
    for (int x = 0; x < 20; ++x) in.at(x, y) = big.at(x, y) = (rng() % 3 == 0) ? 0 : 255;
  const PlaneView view{big.px.data(), 20, 19, 24}, sview{scratch.px.data(), 20, 19, 24};
  erode(view, sview, 1);
  const Plane ref = brute(in, 1, false);
  for (int y = 0; y < 19; ++y)
    for (int x = 0; x < 20; ++x) ASSERT_EQ(big.at(x, y), ref.at(x, y)) << x << "," << y;
}

TEST(Morphology, OpeningRemovesSpecksAndClosingFillsHoles) {
  Plane m(20, 20, 0), scratch(20, 20);
  for (int y = 5; y < 15; ++y)
    for (int x = 5; x < 15; ++x) m.at(x, y) = 255;
  m.at(1, 1) = 255;  // speck
  m.at(10, 10) = 0;  // hole
  morph_open(m.view(), scratch.view(), 1);
  morph_close(m.view(), scratch.view(), 1);
  EXPECT_EQ(m.at(1, 1), 0);
  EXPECT_EQ(m.at(10, 10), 255);
  EXPECT_EQ(m.at(5, 5), 255);
}

TEST(Morphology, OpenCloseInThreePassesEqualsOpeningThenClosing) {
  // Exact: erode r, dilate 2r, erode r is the same as erode, dilate, dilate, erode, also at
  // the borders and on images narrower or lower than the element.
  std::mt19937 rng(23);
  for (const auto& [w, h] : {std::pair{1, 1}, {3, 2}, {2, 9}, {37, 23}, {64, 5}}) {
    for (int r = 1; r <= 3; ++r) {
      Plane m(w, h), scratch(w, h);
      for (auto& b : m.px) b = (rng() % 3 == 0) ? 0 : 255;
      Plane four = m;
      morph_open(four.view(), scratch.view(), r);
      morph_close(four.view(), scratch.view(), r);
      morph_open_close(m.view(), scratch.view(), r);
      ASSERT_EQ(m.px, four.px) << w << "x" << h << " r " << r;
    }
  }
}

// ---- region filling vs BFS ---------------------------------------------------------------

Plane bfs_connected(const Plane& mask, const Plane& seeds, std::uint8_t min_seed) {
  Plane out(mask.w, mask.h);
  std::deque<std::pair<int, int>> q;
  for (int y = 0; y < mask.h; ++y)
    for (int x = 0; x < mask.w; ++x)
      if (seeds.at(x, y) >= min_seed && mask.at(x, y) && !out.at(x, y)) {
        out.at(x, y) = 255;
        q.emplace_back(x, y);
        while (!q.empty()) {
          auto [cx, cy] = q.front();
          q.pop_front();
          const int nb[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
          for (auto& n : nb) {
            const int nx = cx + n[0], ny = cy + n[1];
            if (nx < 0 || ny < 0 || nx >= mask.w || ny >= mask.h) continue;
            if (mask.at(nx, ny) && !out.at(nx, ny)) {
              out.at(nx, ny) = 255;
              q.emplace_back(nx, ny);
            }
          }
        }
      }
  return out;
}

TEST(RegionFiller, KeepConnectedMatchesBreadthFirstSearch) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    Plane mask(53, 41), seeds(53, 41), out(53, 41);
    for (auto& b : mask.px) b = (rng() % 100 < 55) ? 255 : 0;
    for (int k = 0; k < 3; ++k)
      seeds.at(static_cast<int>(rng() % 53), static_cast<int>(rng() % 41)) = 255;
    RegionFiller f(53, 41);
    const std::uint32_t kept = f.keep_connected(mask.cview(), seeds.cview(), 128, out.view());
    const Plane ref = bfs_connected(mask, seeds, 128);
    ASSERT_EQ(out.px, ref.px) << "trial " << trial;
    EXPECT_EQ(kept, static_cast<std::uint32_t>(std::count(ref.px.begin(), ref.px.end(), 255)));
    EXPECT_FALSE(f.overflowed());
  }
}

TEST(RegionFiller, GrowSimilarAbsorbsATapeStripOnly) {
  // Grey floor with a dark tape strip; the fill seeded on the tape covers the tape exactly.
  Plane y(40, 30, 150), u(40, 30, 128), v(40, 30, 128), visited(40, 30), out(40, 30);
  for (int yy = 0; yy < 30; ++yy)
    for (int x = 18; x < 22; ++x) y.at(x, yy) = 30;
  RegionFiller f(40, 30);
  const std::uint32_t n = f.grow_similar(y.cview(), u.cview(), v.cview(), {19, 15},
                                         ColourTolerance{}, 100000, visited.view(), out.view());
  EXPECT_EQ(n, 4u * 30u);
  EXPECT_EQ(out.at(19, 0), 255);
  EXPECT_EQ(out.at(17, 15), 0);
}

TEST(RegionFiller, GrowSimilarStopsAtItsPixelBudget) {
  Plane y(40, 30, 150), u(40, 30, 128), v(40, 30, 128), visited(40, 30), out(40, 30);
  RegionFiller f(40, 30);
  const std::uint32_t n = f.grow_similar(y.cview(), u.cview(), v.cview(), {5, 5}, ColourTolerance{},
                                         100, visited.view(), out.view());
  EXPECT_LE(n, 100u);
}

// ---- decal fill vs brute force ------------------------------------------------------------

// The rule of decal_fill.hpp by breadth-first search: the candidate (4-connected to the seed,
// not floor in the mask, not judged earlier this frame, Y/U/V within tol of the seed's), its
// border counted pixel by pixel (every 4-neighbour outside it and inside the image, once per
// adjacency), then the shares compared in double.
struct DecalRef {
  DecalResult res;
  std::vector<std::pair<int, int>> region;
};
// colour: the reference colour of a carried decal (DecalFiller::refill()); none: the seed's.
// The kept point (DecalResult::kept) by brute force over the region's pixels, the centroid
// in double rounded down.
DecalRef decal_ref(const Plane& y, const Plane& u, const Plane& v, const Plane& mask,
                   const Plane& judged, ImagePoint seed, const DecalRule& rule,
                   const DecalColour* colour = nullptr) {
  DecalRef out;
  const int w = y.w, h = y.h;
  if (seed.x < 0 || seed.y < 0 || seed.x >= w || seed.y >= h) return out;
  if (mask.at(seed.x, seed.y) != 0 || judged.at(seed.x, seed.y) != 0) return out;
  const int ys = colour ? colour->y : y.at(seed.x, seed.y);
  const int us = colour ? colour->u : u.at(seed.x, seed.y);
  const int vs = colour ? colour->v : v.at(seed.x, seed.y);
  auto member_ok = [&](int x, int yy) {
    return mask.at(x, yy) == 0 && judged.at(x, yy) == 0 &&
           std::abs(y.at(x, yy) - ys) <= rule.tol.luma &&
           std::abs(u.at(x, yy) - us) <= rule.tol.chroma &&
           std::abs(v.at(x, yy) - vs) <= rule.tol.chroma;
  };
  Plane in(w, h);
  std::deque<std::pair<int, int>> q{{seed.x, seed.y}};
  in.at(seed.x, seed.y) = 1;
  while (!q.empty()) {
    auto [x, yy] = q.front();
    q.pop_front();
    out.region.emplace_back(x, yy);
    const int nb[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
    for (auto& n : nb) {
      const int nx = x + n[0], ny = yy + n[1];
      if (nx < 0 || ny < 0 || nx >= w || ny >= h || in.at(nx, ny) || !member_ok(nx, ny)) continue;
      in.at(nx, ny) = 1;
      q.emplace_back(nx, ny);
    }
  }
  out.res.pixels = static_cast<std::uint32_t>(out.region.size());
  if (out.res.pixels > rule.max_pixels) {
    out.res.too_large = true;
    return out;
  }
  for (auto [x, yy] : out.region)
    if (yy < rule.min_row) {
      out.res.too_high = true;
      return out;
    }
  if (rule.band_depth_q8 > 0) {
    // Thin in every column: per column, the region's top and bottom row.
    std::map<int, std::pair<int, int>> col;
    for (auto [x, yy] : out.region) {
      auto it = col.try_emplace(x, yy, yy).first;
      it->second.first = std::min(it->second.first, yy);
      it->second.second = std::max(it->second.second, yy);
    }
    for (auto& [x, tb] : col) {
      const double rows = tb.second - tb.first + 1;
      if (rows > rule.band_depth_q8 / 256.0 * (double(tb.first) - rule.band_horizon_row)) {
        out.res.too_thick = true;
        return out;
      }
    }
  }
  for (auto [x, yy] : out.region) {
    const int nb[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
    for (auto& n : nb) {
      const int nx = x + n[0], ny = yy + n[1];
      if (nx < 0 || ny < 0 || nx >= w || ny >= h || in.at(nx, ny)) continue;
      const bool floor = mask.at(nx, ny) != 0;
      ++out.res.border;
      out.res.border_floor += floor ? 1 : 0;
      if (n[1] == -1) {
        ++out.res.top;
        out.res.top_floor += floor ? 1 : 0;
      }
    }
  }
  // The foot test (decal_fill.hpp) from the region's pixels in the seed's column.
  out.res.foot = true;
  if (rule.foot_q8 > 0 && rule.horizon_row != DecalRule::kNoHorizon) {
    int lo = seed.y, hi = seed.y;
    for (auto [x, yy] : out.region)
      if (x == seed.x) {
        lo = std::min(lo, yy);
        hi = std::max(hi, yy);
      }
    const double rows = std::max(0.0, double(hi) - double(rule.horizon_row));
    out.res.foot = hi - seed.y <= rule.foot_q8 / 256.0 * rows && seed.y - lo > hi - seed.y;
  }
  const double min_all = (out.res.foot ? rule.min_enclosed_q8 : rule.open_enclosed_q8) / 256.0;
  const double min_top =
      (out.res.foot ? rule.min_top_enclosed_q8 : rule.open_top_enclosed_q8) / 256.0;
  const double all = out.res.border == 0 ? 0.0 : double(out.res.border_floor) / out.res.border;
  const double top = out.res.top == 0 ? 1.0 : double(out.res.top_floor) / out.res.top;
  out.res.accepted = out.res.border > 0 && all >= min_all && top >= min_top;
  if (out.res.accepted) {
    double sx = 0, sy = 0;
    for (auto [x, yy] : out.region) {
      sx += x;
      sy += yy;
    }
    const int cx = static_cast<int>(std::floor(sx / static_cast<double>(out.region.size())));
    const int cy = static_cast<int>(std::floor(sy / static_cast<double>(out.region.size())));
    auto key = [&](std::pair<int, int> px) {
      const long long dx = px.first - cx, dy = px.second - cy;
      return std::tuple(dx * dx + dy * dy, px.second, px.first);
    };
    const auto best = *std::min_element(out.region.begin(), out.region.end(),
                                        [&](auto a, auto b) { return key(a) < key(b); });
    out.res.kept = ImagePoint{best.first, best.second};
    out.res.colour = DecalColour{static_cast<std::uint8_t>(ys), static_cast<std::uint8_t>(us),
                                 static_cast<std::uint8_t>(vs)};
  }
  return out;
}

// DecalFiller::refill() by its definition: the first member pixel of the probed rows of the
// point's column (0, +1, -1, ...), then the fill from there with the carried colour.
DecalRef refill_ref(const Plane& y, const Plane& u, const Plane& v, const Plane& mask,
                    const Plane& judged, ImagePoint point, DecalColour c, int probe,
                    const DecalRule& rule) {
  if (point.x < 0 || point.x >= y.w) return {};
  const int rows[] = {0, 1, -1, 2, -2, 3, -3, 4, -4, 5, -5, 6, -6};
  for (int k = 0; k <= 2 * probe && k < 13; ++k) {
    const int yy = point.y + rows[k];
    if (yy < 0 || yy >= y.h) continue;
    if (mask.at(point.x, yy) == 0 && judged.at(point.x, yy) == 0 &&
        std::abs(y.at(point.x, yy) - c.y) <= rule.tol.luma &&
        std::abs(u.at(point.x, yy) - c.u) <= rule.tol.chroma &&
        std::abs(v.at(point.x, yy) - c.v) <= rule.tol.chroma)
      return decal_ref(y, u, v, mask, judged, ImagePoint{point.x, yy}, rule, &c);
  }
  return {};
}

TEST(DecalFiller, MatchesTheBreadthFirstRuleOverManyFramesAndSeeds) {
  // Exact, no tolerance: the same candidate, the same border counts, the same decision, the
  // same mask, over 120 frames of 5 seeds (600 candidates: the label ids wrap twice).
  std::mt19937 rng(31);
  const int w = 41, h = 29;
  DecalFiller f(w, h);
  DecalRule rule;
  rule.max_pixels = w * h;  // no early stop here: the next test covers it
  int accepted = 0, rejected = 0, refilled = 0, feet = 0, open = 0, too_high = 0, too_thick = 0,
      thin = 0;
  for (int frame = 0; frame < 120; ++frame) {
    Plane y(w, h), u(w, h, 128), v(w, h, 128), mask(w, h), judged(w, h);
    // Blobs of a few colours on a floor mask with holes, so candidates of every shape occur.
    for (int yy = 0; yy < h; ++yy)
      for (int x = 0; x < w; ++x) {
        y.at(x, yy) = static_cast<std::uint8_t>(
            40 * (((x / 5) ^ (yy / 4) ^ static_cast<int>(rng() % 2)) % 4));
        mask.at(x, yy) = rng() % 100 < 45 ? 255 : 0;
      }
    rule.min_enclosed_q8 = static_cast<std::uint32_t>(rng() % 257);
    rule.min_top_enclosed_q8 = static_cast<std::uint32_t>(rng() % 257);
    // The foot test: off in a quarter of the frames, the horizon above, in or below the view.
    rule.foot_q8 = rng() % 4 == 0 ? 0 : static_cast<std::uint32_t>(1 + rng() % 256);
    rule.horizon_row =
        rng() % 8 == 0 ? DecalRule::kNoHorizon : static_cast<std::int32_t>(rng() % 60) - 20;
    rule.open_enclosed_q8 = static_cast<std::uint32_t>(rng() % 257);
    rule.open_top_enclosed_q8 = static_cast<std::uint32_t>(rng() % 257);
    // The candidate's highest row allowed (DecalRule::min_row): none in half the frames.
    rule.min_row = rng() % 2 == 0 ? 0 : static_cast<std::int32_t>(rng() % (h + 4)) - 2;
    // Thin in every column (DecalRule::band_depth_q8): off in half the frames, else up to
    // twice the rows below a horizon above, in or below the view.
    rule.band_depth_q8 = rng() % 2 == 0 ? 0 : static_cast<std::uint32_t>(1 + rng() % 512);
    rule.band_horizon_row = static_cast<std::int32_t>(rng() % 60) - 40;
    f.begin_frame();
    Plane got = mask;
    for (int k = 0; k < 5; ++k) {
      const ImagePoint p{static_cast<int>(rng() % (w + 2)) - 1, static_cast<int>(rng() % h)};
      const DecalRef ref = decal_ref(y, u, v, mask, judged, p, rule);
      const DecalResult r = f.fill(y.cview(), u.cview(), v.cview(), p, rule, got.view());
      ASSERT_EQ(r.pixels, ref.res.pixels) << "frame " << frame << " seed " << k;
      ASSERT_EQ(r.border, ref.res.border) << "frame " << frame << " seed " << k;
      ASSERT_EQ(r.border_floor, ref.res.border_floor);
      ASSERT_EQ(r.top, ref.res.top);
      ASSERT_EQ(r.top_floor, ref.res.top_floor);
      ASSERT_EQ(r.accepted, ref.res.accepted) << "frame " << frame << " seed " << k;
      ASSERT_EQ(r.too_high, ref.res.too_high) << "frame " << frame << " seed " << k;
      ASSERT_EQ(r.too_thick, ref.res.too_thick) << "frame " << frame << " seed " << k;
      too_high += r.too_high ? 1 : 0;
      too_thick += r.too_thick ? 1 : 0;
      thin += rule.band_depth_q8 > 0 && r.pixels > 0 && !r.too_large && !r.too_high && !r.too_thick
                  ? 1
                  : 0;
      if (r.pixels > 0 && !r.too_large && !r.too_high && !r.too_thick) {
        ASSERT_EQ(r.foot, ref.res.foot) << "frame " << frame << " seed " << k;
        (r.foot ? feet : open) += 1;
      }
      if (r.accepted) {
        ASSERT_EQ(r.kept.x, ref.res.kept.x) << "frame " << frame << " seed " << k;
        ASSERT_EQ(r.kept.y, ref.res.kept.y) << "frame " << frame << " seed " << k;
        ASSERT_EQ(r.colour.y, ref.res.colour.y);
      }
      for (auto [x, yy] : ref.region) {
        judged.at(x, yy) = 1;
        if (ref.res.accepted) mask.at(x, yy) = 255;
      }
      ASSERT_EQ(got.px, mask.px) << "frame " << frame << " seed " << k;
      accepted += r.accepted ? 1 : 0;
      rejected += r.pixels > 0 && !r.accepted ? 1 : 0;
    }
    // Carried decals: a point and a colour of one of the blobs, probed up to 3 rows.
    for (int k = 0; k < 3; ++k) {
      const ImagePoint p{static_cast<int>(rng() % (w + 2)) - 1, static_cast<int>(rng() % h)};
      const DecalColour c{static_cast<std::uint8_t>(40 * (rng() % 4)), 128, 128};
      const int probe = static_cast<int>(rng() % 4);
      const DecalRef ref = refill_ref(y, u, v, mask, judged, p, c, probe, rule);
      const DecalResult r =
          f.refill(y.cview(), u.cview(), v.cview(), p, c, probe, rule, got.view());
      ASSERT_EQ(r.pixels, ref.res.pixels) << "frame " << frame << " carried " << k;
      ASSERT_EQ(r.border, ref.res.border);
      ASSERT_EQ(r.border_floor, ref.res.border_floor);
      ASSERT_EQ(r.accepted, ref.res.accepted) << "frame " << frame << " carried " << k;
      if (r.accepted) {
        ASSERT_EQ(r.kept.x, ref.res.kept.x);
        ASSERT_EQ(r.kept.y, ref.res.kept.y);
        ASSERT_EQ(r.colour.y, c.y);
      }
      for (auto [x, yy] : ref.region) {
        judged.at(x, yy) = 1;
        if (ref.res.accepted) mask.at(x, yy) = 255;
      }
      ASSERT_EQ(got.px, mask.px) << "frame " << frame << " carried " << k;
      refilled += r.pixels > 0 ? 1 : 0;
    }
  }
  EXPECT_GT(accepted, 50);  // both outcomes are exercised
  EXPECT_GT(rejected, 50);
  EXPECT_GT(refilled, 50);
  EXPECT_GT(too_high, 50);   // refused for reaching above DecalRule::min_row
  EXPECT_GT(too_thick, 20);  // refused for a column failing DecalRule::band_depth_q8
  EXPECT_GT(thin, 20);       // or passing it in every column
  EXPECT_GT(feet, 50);       // both sides of the foot test too
  EXPECT_GT(open, 50);
}

// Grey floor (mask set) with a dark strip lying on it and a dark box standing against a
// white wall: the scene both behaviour tests below use.
struct DecalScene {
  DecalScene() : y(60, 40, 150), u(60, 40, 128), v(60, 40, 128), mask(60, 40, 255) {
    for (int yy = 0; yy < 10; ++yy)
      for (int x = 0; x < 60; ++x) {
        y.at(x, yy) = 230;  // wall
        mask.at(x, yy) = 0;
      }
    for (int yy = 10; yy < 25; ++yy)
      for (int x = 35; x < 50; ++x) {
        y.at(x, yy) = 40;  // box from the wall's foot down to row 24
        mask.at(x, yy) = 0;
      }
    for (int yy = 28; yy < 31; ++yy)
      for (int x = 5; x < 45; ++x) {
        y.at(x, yy) = 40;  // strip on the floor, as dark as the box
        mask.at(x, yy) = 0;
      }
  }
  Plane y, u, v, mask;
};

TEST(DecalFiller, AcceptsAStripOnTheFloorAndRejectsABoxAgainstTheWall) {
  DecalScene s;
  DecalFiller f(60, 40);
  DecalRule rule;
  rule.max_pixels = 600;
  f.begin_frame();
  const DecalResult strip =
      f.fill(s.y.cview(), s.u.cview(), s.v.cview(), {20, 29}, rule, s.mask.view());
  EXPECT_TRUE(strip.accepted);
  EXPECT_EQ(strip.pixels, 40u * 3u);
  EXPECT_EQ(s.mask.at(5, 28), 255);
  EXPECT_EQ(s.mask.at(44, 30), 255);
  // The box: floor below and beside it, the wall above.
  const DecalResult box =
      f.fill(s.y.cview(), s.u.cview(), s.v.cview(), {40, 20}, rule, s.mask.view());
  EXPECT_FALSE(box.accepted);
  EXPECT_EQ(box.pixels, 15u * 15u);
  EXPECT_EQ(box.top_floor, 0u);
  EXPECT_EQ(s.mask.at(40, 20), 0);
  // Judged once per frame: a second point on the box grows nothing.
  EXPECT_EQ(f.fill(s.y.cview(), s.u.cview(), s.v.cview(), {36, 12}, rule, s.mask.view()).pixels,
            0u);
}

TEST(DecalFiller, DropsACandidateLargerThanItsBudgetWhole) {
  DecalScene s;
  const Plane before = s.mask;
  DecalFiller f(60, 40);
  DecalRule rule;
  rule.max_pixels = 100;  // the strip has 120 pixels
  f.begin_frame();
  const DecalResult r =
      f.fill(s.y.cview(), s.u.cview(), s.v.cview(), {20, 29}, rule, s.mask.view());
  EXPECT_TRUE(r.too_large);
  EXPECT_FALSE(r.accepted);
  EXPECT_EQ(s.mask.px, before.px);
}

// The foot test (decal_fill.hpp) on the box against the wall (rows 10..24, the horizon at
// row 0): the ground test passes a wrong point only near an obstacle's foot, within 43 / 256
// of the 24 rows from the horizon to the box's bottom (4 rows). A point there is judged by
// the enclosure (the wall above: rejected); one higher up cannot be a wrong point, and the
// open shares (none) take the candidate.
TEST(DecalFiller, APointNearTheFootOfItsCandidateIsJudgedByTheEnclosureOneHigherUpIsNot) {
  DecalRule rule;
  rule.max_pixels = 600;
  rule.foot_q8 = 43;
  rule.horizon_row = 0;
  struct Case {
    int row;
    bool foot;
  };
  for (const Case c :
       {Case{24, true}, Case{22, true}, Case{20, true}, Case{19, false}, Case{15, false}}) {
    DecalScene s;
    DecalFiller f(60, 40);
    f.begin_frame();
    const DecalResult r =
        f.fill(s.y.cview(), s.u.cview(), s.v.cview(), {40, c.row}, rule, s.mask.view());
    EXPECT_EQ(r.pixels, 15u * 15u) << "row " << c.row;
    EXPECT_EQ(r.foot, c.foot) << "row " << c.row << ": " << 24 - c.row << " rows below";
    EXPECT_EQ(r.accepted, !c.foot) << "row " << c.row;
    EXPECT_EQ(s.mask.at(40, 12), c.foot ? 0 : 255) << "row " << c.row;
  }
  // Without a horizon (no calibration), or with the test off, every point is a possible
  // foot: the middle of the box is rejected as before.
  for (const bool no_horizon : {true, false}) {
    DecalRule strict = rule;
    if (no_horizon)
      strict.horizon_row = DecalRule::kNoHorizon;
    else
      strict.foot_q8 = 0;
    DecalScene s;
    DecalFiller f(60, 40);
    f.begin_frame();
    const DecalResult r =
        f.fill(s.y.cview(), s.u.cview(), s.v.cview(), {40, 15}, strict, s.mask.view());
    EXPECT_TRUE(r.foot);
    EXPECT_FALSE(r.accepted);
  }
  // The horizon farther above (the box nearer) allows more rows: 43 / 256 of 64 is 10.75,
  // so row 18 (6 below, 8 above) is a possible foot there and not with the horizon at 0.
  DecalRule far = rule;
  far.horizon_row = -40;
  for (const bool is_far : {false, true}) {
    DecalScene s;
    DecalFiller f(60, 40);
    f.begin_frame();
    EXPECT_EQ(
        f.fill(s.y.cview(), s.u.cview(), s.v.cview(), {40, 18}, is_far ? far : rule, s.mask.view())
            .foot,
        is_far);
  }
}

// A floor covering that runs under the box and out of the view (rows 25..39, columns
// 30..59, lighter than the box): half the floor above it is the box, so the enclosure
// rejects it; a point inside it, with as many of its rows below as above, is not a foot.
TEST(DecalFiller, ACoveringThatRunsUnderAnObstacleIsKeptFromAPointInsideIt) {
  for (const bool with_test : {false, true}) {
    DecalScene s;
    for (int yy = 25; yy < 40; ++yy)
      for (int x = 30; x < 60; ++x) {
        s.y.at(x, yy) = 90;
        s.mask.at(x, yy) = 0;
      }
    DecalRule rule;
    rule.max_pixels = 600;
    if (with_test) {
      rule.foot_q8 = 43;
      rule.horizon_row = 0;
    }
    DecalFiller f(60, 40);
    f.begin_frame();
    const DecalResult r =
        f.fill(s.y.cview(), s.u.cview(), s.v.cview(), {45, 32}, rule, s.mask.view());
    EXPECT_EQ(r.pixels, 15u * 30u);
    EXPECT_LT(r.top_floor * 4, r.top * 3) << "the box covers half its top";
    EXPECT_EQ(r.foot, !with_test);
    EXPECT_EQ(r.accepted, with_test);
    EXPECT_EQ(s.mask.at(59, 39), with_test ? 255 : 0);
  }
}

// The thin bands' scan (decal_fill.hpp) against its statement, on static masks: each
// column's runs of non-floor rows listed first, then walked from the bottom up.
std::vector<ImagePoint> thin_bands_ref(const Plane& m, const BaseLine& horizon,
                                       std::uint32_t depth_q8, int step, int max_points) {
  struct Found {
    int made_out, x, b;
  };
  std::vector<Found> found;
  if (step <= 0 || max_points <= 0) return {};
  for (int x = step / 2; x < m.w; x += step) {
    double yq4 = horizon.a.y_q4;
    if (horizon.b.x_q4 != horizon.a.x_q4)
      yq4 += (16.0 * x - horizon.a.x_q4) * (horizon.b.y_q4 - horizon.a.y_q4) /
             double(horizon.b.x_q4 - horizon.a.x_q4);
    const int rh = std::clamp(static_cast<int>(std::floor(yq4 / 16.0)), -1, m.h);
    auto fl = [&](int r) { return m.at(x, r) != 0; };
    std::vector<std::pair<int, int>> runs;  // (t, b), bottom first
    for (int r = m.h - 1; r >= 0;) {
      if (fl(r)) {
        --r;
        continue;
      }
      const int b = r;
      while (r >= 0 && !fl(r)) --r;
      runs.emplace_back(r + 1, b);
    }
    for (auto [t, b] : runs) {
      if (b <= rh + 2 || b >= m.h - 2) break;  // the horizon's rows; no floor below the first
      if (t - 1 <= rh + 2) break;              // the run reaches the horizon's rows
      if (!(fl(b + 1) && fl(b + 2))) continue;
      if (!fl(t - 2)) break;  // a single floor row above: the column ends
      if ((b - t + 1) * 256 <= static_cast<int>(depth_q8) * (t - rh))
        found.push_back({t - 2, x, b});
    }
  }
  std::vector<ImagePoint> out;  // columns left to right, each bottom up
  for (const Found& f : found) {
    if (static_cast<int>(out.size()) == max_points) break;
    out.push_back({f.x, (f.made_out + 2 + f.b) / 2});
  }
  return out;
}

TEST(ScanThinBands, MatchesItsStatementOnRandomMasks) {
  std::mt19937 rng(5);
  int total = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const int w = 8 + static_cast<int>(rng() % 100), h = 6 + static_cast<int>(rng() % 90);
    Plane m(w, h);
    for (int x = 0; x < w; ++x) {
      bool floor = rng() % 2 == 0;
      for (int r = h - 1; r >= 0;) {
        const int len = 1 + static_cast<int>(rng() % (floor ? 12 : 6));
        for (int k = 0; k < len && r >= 0; ++k, --r) m.at(x, r) = floor ? 255 : 0;
        floor = !floor;
      }
    }
    // Rows floor or obstacle across a block of kThinBandBlock columns, or all across, which
    // the scan jumps over with its scratch (blocks cut at random: whole ones and parts).
    for (int r = 0; r < h; ++r) {
      const auto pick = rng() % 6;
      const bool whole = rng() % 2 == 0;
      const int x0 = whole ? 0 : static_cast<int>(rng() % static_cast<unsigned>(w));
      const int x1 = whole ? w : std::min(w, x0 + static_cast<int>(rng() % (2 * kThinBandBlock)));
      if (pick < 2)
        for (int x = x0; x < x1; ++x) m.at(x, r) = 255;
      else if (pick == 2)
        for (int x = x0; x < x1; ++x) m.at(x, r) = 0;
    }
    const int a = static_cast<int>(rng() % (h + 20)) - 10;
    const int tilt = static_cast<int>(rng() % 41) - 20;
    const BaseLine horizon{{0, a * 16 + static_cast<int>(rng() % 16)},
                           {(w - 1) * 16, (a + tilt) * 16 + static_cast<int>(rng() % 16)}};
    const std::uint32_t depth = static_cast<std::uint32_t>(rng() % 300);
    const int step = 1 + static_cast<int>(rng() % 5);
    const int max_points = trial % 3 == 0 ? 3 : 1000;
    std::vector<ImagePoint> got;
    // Half the trials without the scratch (no jumps): the same points either way.
    std::vector<std::int16_t> scratch(trial % 2 == 0 ? thin_band_scratch_size(w, h) : 0);
    scan_thin_bands(m.cview(), horizon, depth, step, max_points, scratch,
                    [&](ImagePoint p) { got.push_back(p); });
    const std::vector<ImagePoint> want = thin_bands_ref(m, horizon, depth, step, max_points);
    ASSERT_EQ(got.size(), want.size()) << "trial " << trial;
    for (std::size_t k = 0; k < got.size(); ++k) {
      EXPECT_EQ(got[k].x, want[k].x) << "trial " << trial << " point " << k;
      EXPECT_EQ(got[k].y, want[k].y) << "trial " << trial << " point " << k;
    }
    total += static_cast<int>(got.size());
    // A caller that makes floor as bands are handed out (a 5 x 5 square and the rows of a
    // random column above the point, as an accepted fill might): the jumps must not skip
    // what it changed, so with and without the scratch the same points come out.
    std::vector<std::int16_t> jumps(thin_band_scratch_size(w, h));
    Plane m1 = m, m2 = m;
    std::vector<ImagePoint> p1, p2;
    std::mt19937 paint(static_cast<unsigned>(trial));
    auto make_floor = [&](Plane& pm, std::mt19937& g, ImagePoint p) {
      for (int yy = p.y - 2; yy <= p.y + 2; ++yy)
        for (int x = p.x - 2; x <= p.x + 2; ++x)
          if (x >= 0 && yy >= 0 && x < w && yy < h) pm.at(x, yy) = 255;
      const int cx = static_cast<int>(g() % static_cast<unsigned>(w));
      for (int yy = 0; yy < p.y; ++yy) pm.at(cx, yy) = g() % 2 == 0 ? 255 : pm.at(cx, yy);
    };
    std::mt19937 g1 = paint, g2 = paint;
    scan_thin_bands(m1.cview(), horizon, depth, step, 1000, jumps, [&](ImagePoint p) {
      p1.push_back(p);
      make_floor(m1, g1, p);
    });
    scan_thin_bands(m2.cview(), horizon, depth, step, 1000, std::span<std::int16_t>{},
                    [&](ImagePoint p) {
                      p2.push_back(p);
                      make_floor(m2, g2, p);
                    });
    ASSERT_EQ(p1.size(), p2.size()) << "trial " << trial;
    for (std::size_t k = 0; k < p1.size(); ++k) {
      EXPECT_EQ(p1[k].x, p2[k].x) << "trial " << trial << " point " << k;
      EXPECT_EQ(p1[k].y, p2[k].y) << "trial " << trial << " point " << k;
    }
  }
  EXPECT_GT(total, 100) << "the random masks must hold thin bands";
}

TEST(ScanThinBands, FindsAFlatStripButNotAFaceOrAStripWithoutFloorAround) {
  // Horizon at row 40; column 2: a 3-row strip at rows 80-82 (3 / 40 of the rows below the
  // horizon: flat); column 6: a 30-row face at rows 60-89 (30 / 20: standing); column 10: a
  // strip at the image's bottom rows (no floor below); column 14: a strip with one floor row
  // above it, then obstacle up to the horizon.
  Plane m(16, 100);
  for (int x = 0; x < 16; ++x)
    for (int r = 0; r < 100; ++r) m.at(x, r) = 255;
  for (int r = 80; r <= 82; ++r) m.at(2, r) = 0;
  for (int r = 60; r <= 89; ++r) m.at(6, r) = 0;
  for (int r = 97; r <= 99; ++r) m.at(10, r) = 0;
  for (int r = 80; r <= 82; ++r) m.at(14, r) = 0;
  for (int r = 0; r <= 78; ++r) m.at(14, r) = 0;
  const BaseLine horizon{{0, 40 * 16}, {15 * 16, 40 * 16}};
  std::vector<ImagePoint> got;
  std::vector<std::int16_t> scratch(thin_band_scratch_size(16, 100));
  scan_thin_bands(m.cview(), horizon, 38, 4, 100, scratch, [&](ImagePoint p) { got.push_back(p); });
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].x, 2);
  EXPECT_EQ(got[0].y, 81);
  got.clear();
  scan_thin_bands(m.cview(), horizon, 0, 4, 100, scratch, [&](ImagePoint p) { got.push_back(p); });
  EXPECT_TRUE(got.empty()) << "depth 0 admits no band";
}

TEST(DecalFiller, SteadyStateFramesMakeNoAllocation) {
  DecalScene s;
  DecalFiller f(60, 40);
  DecalRule rule;
  rule.max_pixels = 600;
  ge::test::expect_no_allocations(
      [&] {
        for (int i = 0; i < ge::test::steady_state_frames(1000); ++i) {
          Plane& m = s.mask;
          for (int yy = 28; yy < 31; ++yy)
            for (int x = 5; x < 45; ++x) m.at(x, yy) = 0;
          f.begin_frame();
          (void)f.fill(s.y.cview(), s.u.cview(), s.v.cview(), {20, 29}, rule, m.view());
          (void)f.fill(s.y.cview(), s.u.cview(), s.v.cview(), {40, 20}, rule, m.view());
        }
      },
      "DecalFiller::fill over 1000 frames");
}

TEST(LevelBaseLine, RunsThroughTheLowerPointOfTheTwo) {
  const BaseLine l{{10 * 16, 60 * 16}, {150 * 16, 40 * 16}};
  const BaseLine level = level_base_line(l);
  EXPECT_EQ(level.a.y_q4, 60 * 16);
  EXPECT_EQ(level.b.y_q4, 60 * 16);
  EXPECT_EQ(level.a.x_q4, 10 * 16);
  EXPECT_EQ(level.b.x_q4, 150 * 16);
}

// ---- the composed segmenter on a synthetic scene ------------------------------------------

struct Scene {
  Scene(int w_, int h_) : w(w_), h(h_), y(w_, h_), u(w_, h_), v(w_, h_), truth(w_, h_) {}
  int w, h;
  Plane y, u, v, truth;
};

// A textured brownish floor below the horizon, a white wall above, a blue box on the floor,
// and a black tape strip across the floor.
Scene make_scene(int w, int h, unsigned seed, bool tape) {
  Scene s(w, h);
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> n(-8, 8);
  const int horizon = h * 2 / 5;
  for (int yy = 0; yy < h; ++yy)
    for (int x = 0; x < w; ++x) {
      const bool box = x > w / 2 && x < w * 3 / 4 && yy > h / 2 && yy < h * 3 / 4;
      const bool strip = tape && yy > h * 3 / 5 && yy < h * 3 / 5 + 6 && !box;
      if (yy < horizon) {
        s.y.at(x, yy) = static_cast<std::uint8_t>(215 + n(rng) / 2);
        s.u.at(x, yy) = 128;
        s.v.at(x, yy) = 128;
      } else if (box) {
        s.y.at(x, yy) = static_cast<std::uint8_t>(80 + n(rng));
        s.u.at(x, yy) = 170;
        s.v.at(x, yy) = 110;
      } else if (strip) {
        s.y.at(x, yy) = static_cast<std::uint8_t>(22 + n(rng) / 4);
        s.u.at(x, yy) = 128;
        s.v.at(x, yy) = 128;
        s.truth.at(x, yy) = 255;
      } else {
        s.y.at(x, yy) = static_cast<std::uint8_t>(130 + n(rng));
        s.u.at(x, yy) = static_cast<std::uint8_t>(112 + n(rng) / 4);
        s.v.at(x, yy) = static_cast<std::uint8_t>(146 + n(rng) / 4);
        s.truth.at(x, yy) = 255;
      }
    }
  return s;
}

double iou(const Plane& a, const Plane& b) {
  std::size_t inter = 0, uni = 0;
  for (std::size_t i = 0; i < a.px.size(); ++i) {
    inter += (a.px[i] && b.px[i]);
    uni += (a.px[i] || b.px[i]);
  }
  return uni == 0 ? 1.0 : static_cast<double>(inter) / static_cast<double>(uni);
}

TEST(FloorSegmenter, FindsTheFloorAroundABoxFromTheSafeRegion) {
  Scene s = make_scene(160, 120, 1, false);
  FloorSegmenter seg(160, 120);
  Plane mask(160, 120), conf(160, 120);
  const SegmentResult r =
      seg.segment(s.y.cview(), s.u.cview(), s.v.cview(), SeedInputs{}, mask.view(), conf.view());
  EXPECT_TRUE(r.model_valid);
  EXPECT_GE(iou(mask, s.truth), 0.95);
  EXPECT_EQ(mask.at(130, 100), 255);  // floor right of the box
  EXPECT_EQ(mask.at(100, 75), 0);     // the box
  EXPECT_EQ(mask.at(80, 10), 0);      // the wall
}

TEST(FloorSegmenter, TapeIsFloorOnlyWithAGroundPointOnIt) {
  Scene s = make_scene(160, 120, 2, true);
  Plane mask(160, 120), conf(160, 120);
  {
    FloorSegmenter seg(160, 120);
    seg.segment(s.y.cview(), s.u.cview(), s.v.cview(), SeedInputs{}, mask.view(), conf.view());
    EXPECT_EQ(mask.at(20, 75), 0)
        << "without a ground point (nor a horizon for the thin bands) the tape looks like an "
           "obstacle";
  }
  FloorSegmenter seg(160, 120);
  const ImagePoint on_tape[] = {{20, 75}};
  SeedInputs in;
  in.ground_points = on_tape;
  seg.segment(s.y.cview(), s.u.cview(), s.v.cview(), in, mask.view(), conf.view());
  EXPECT_EQ(mask.at(20, 75), 255);
  EXPECT_EQ(mask.at(70, 75), 255);  // the fill followed the strip up to the box
  EXPECT_GE(iou(mask, s.truth), 0.95);
}

// A dark strip 3 rows deep across the view (rows 92-94) below the box, cut short to rows
// 61-80 so that floor lies between them, and above the safe region (rows 96 on): 44 rows
// below the horizon (row 48), its rows span 3 / 44 of the rows below the horizon, a strip
// lying flat (SegmenterParams::thin_band_depth_q8 = 38 admits up to 38 / 256 = 0.148).
// One frame's mask of a fresh segmenter with params.
Plane segment_once(const Scene& s, const SeedInputs& in, const SegmenterParams& params = {}) {
  FloorSegmenter seg(s.y.w, s.y.h, params);
  Plane mask(s.y.w, s.y.h), conf(s.y.w, s.y.h);
  seg.segment(s.y.cview(), s.u.cview(), s.v.cview(), in, mask.view(), conf.view());
  return mask;
}

Scene thin_strip_scene(unsigned seed) {
  Scene s = make_scene(160, 120, seed, false);
  for (int yy = 81; yy < 90; ++yy)
    for (int x = 81; x < 120; ++x) {
      s.y.at(x, yy) = 130;
      s.u.at(x, yy) = 112;
      s.v.at(x, yy) = 146;
    }
  for (int yy = 92; yy <= 94; ++yy)
    for (int x = 0; x < 160; ++x) {
      s.y.at(x, yy) = 22;
      s.u.at(x, yy) = 128;
      s.v.at(x, yy) = 128;
    }
  return s;
}

TEST(FloorSegmenter, AThinStripAcrossTheViewIsFloorWithoutAGroundPointGivenTheHorizon) {
  const Scene s = thin_strip_scene(11);
  Plane mask(160, 120), conf(160, 120);
  SeedInputs in;
  {
    FloorSegmenter seg(160, 120);
    seg.segment(s.y.cview(), s.u.cview(), s.v.cview(), in, mask.view(), conf.view());
    EXPECT_EQ(mask.at(20, 93), 0) << "without the horizon (uncalibrated) the strip stays obstacle";
  }
  in.horizon = BaseLine{{0, 48 * 16}, {159 * 16, 48 * 16}};
  FloorSegmenter seg(160, 120);
  seg.segment(s.y.cview(), s.u.cview(), s.v.cview(), in, mask.view(), conf.view());
  for (int x : {2, 20, 80, 100, 157}) EXPECT_EQ(mask.at(x, 93), 255) << "column " << x;
  EXPECT_EQ(mask.at(100, 75), 0) << "the box (29 rows from 20 below the horizon) is no thin band";
  EXPECT_EQ(mask.at(80, 10), 0);
  SegmenterParams off;
  off.thin_band_depth_q8 = 0;
  EXPECT_EQ(segment_once(s, in, off).at(20, 93), 0) << "thin_band_depth_q8 = 0 turns the rule off";
}

TEST(FloorSegmenter, AThinBandWithTheWallAboveItIsNotFloor) {
  // The same strip with a post of the wall's colour standing on it from the wall down
  // (columns 20-40): above the strip there, the post, not floor; the strip's border is
  // then less than 3/4 floor above, and the enclosure rule keeps it an obstacle.
  Scene s = thin_strip_scene(12);
  for (int yy = 40; yy < 92; ++yy)
    for (int x = 20; x <= 40; ++x) {
      s.y.at(x, yy) = 215;
      s.u.at(x, yy) = 128;
      s.v.at(x, yy) = 128;
    }
  // The strip is cut at columns 60-62 (floor there), so the post's part (columns 0-59) is a
  // candidate of its own.
  for (int yy = 92; yy <= 94; ++yy)
    for (int x = 60; x <= 62; ++x) {
      s.y.at(x, yy) = 130;
      s.u.at(x, yy) = 112;
      s.v.at(x, yy) = 146;
    }
  SeedInputs in;
  in.horizon = BaseLine{{0, 48 * 16}, {159 * 16, 48 * 16}};
  FloorSegmenter seg(160, 120);
  Plane mask(160, 120), conf(160, 120);
  seg.segment(s.y.cview(), s.u.cview(), s.v.cview(), in, mask.view(), conf.view());
  EXPECT_EQ(mask.at(10, 93), 0) << "the strip's part under the post";
  EXPECT_EQ(mask.at(100, 93), 255) << "the part beyond the cut, floor all round";
}

TEST(FloorSegmenter, AThinBandGrowingUpToTheHorizonIsNotFloor) {
  // A dark strip 5 rows thick (the clean-up's closing fills a thinner diagonal) rising at 45
  // degrees from the bottom left corner (clear of the safe region, whose seeds would make it
  // floor): its columns low in the view pass the scan's depth rule, and floor lies all round
  // it. Ending at row 59 it lies flat on the floor. Rising on past the horizon (row 48) into
  // the wall, it is what the unlit face of a leaning leg looks like when its lit face reads as
  // floor: its fill reaches above row 51 and is refused (DecalRule::min_row), though floor
  // still lies above nearly all of it. Seed 1 trial 0 of `scripts/trials` read a table leg as
  // floor up to the top of the view this way.
  auto strip = [](int top) {
    Scene s = make_scene(160, 120, 13, false);
    for (int x = 0; 119 - x >= top + 2; ++x)
      for (int yy = 119 - x - 2; yy <= std::min(119, 119 - x + 2); ++yy) {
        s.y.at(x, yy) = 22;
        s.u.at(x, yy) = 128;
        s.v.at(x, yy) = 128;
      }
    return s;
  };
  SeedInputs in;
  in.horizon = BaseLine{{0, 48 * 16}, {159 * 16, 48 * 16}};
  {
    const Scene s = strip(59);
    const Plane mask = segment_once(s, in);
    EXPECT_EQ(mask.at(20, 99), 255) << "the strip up to row 59 lies flat: floor";
    EXPECT_EQ(mask.at(55, 64), 255);
    SegmenterParams off;
    off.thin_band_depth_q8 = 0;
    EXPECT_EQ(segment_once(s, in, off).at(20, 99), 0)
        << "without the thin bands the strip is an obstacle";
  }
  const Plane mask = segment_once(strip(40), in);
  EXPECT_EQ(mask.at(20, 99), 0) << "the strip rising into the wall is not floor";
  EXPECT_EQ(mask.at(60, 59), 0);
}

TEST(FloorSegmenter, AThinBandThatIsPartOfATallerBlobIsNotFloor) {
  // An L of one dark colour, floor all round it: a 3-row arm (rows 92-94, columns 5-45),
  // which the scan finds a thin band, and a block 25 rows tall at its left end (columns
  // 5-15, rows 70-94), which no column of a flat strip spans at that depth: what a
  // floor-coloured box looks like whose face reads as floor but for its lower edge and a
  // patch. The fill from the arm grows the whole L and is refused
  // (SegmenterParams::thin_band_region_depth_q8); without that rule it would be floor.
  Scene s = make_scene(160, 120, 14, false);
  auto dark = [&s](int x0, int x1, int y0, int y1) {
    for (int yy = y0; yy <= y1; ++yy)
      for (int x = x0; x <= x1; ++x) {
        s.y.at(x, yy) = 22;
        s.u.at(x, yy) = 128;
        s.v.at(x, yy) = 128;
      }
  };
  dark(5, 45, 92, 94);
  dark(5, 15, 70, 94);
  SeedInputs in;
  in.horizon = BaseLine{{0, 48 * 16}, {159 * 16, 48 * 16}};
  const Plane mask = segment_once(s, in);
  EXPECT_EQ(mask.at(30, 93), 0) << "the arm of the L";
  EXPECT_EQ(mask.at(10, 80), 0) << "the block of the L";
  SegmenterParams loose;
  loose.thin_band_region_depth_q8 = 0;
  const Plane loose_mask = segment_once(s, in, loose);
  EXPECT_EQ(loose_mask.at(30, 93), 255) << "without the rule the L is taken for a tape";
  EXPECT_EQ(loose_mask.at(10, 80), 255);
}

TEST(FloorSegmenter, AWrongGroundPointOnABoxAgainstTheWallAddsNoFloor) {
  // The box reaches up to the wall's foot, so the wall, not floor, is above it; a ground
  // point on its face (a stale or mistracked feature) must not paint it as floor.
  Scene s = make_scene(160, 120, 7, false);
  const int horizon = 120 * 2 / 5;
  for (int yy = horizon; yy < 90; ++yy)
    for (int x = 80; x < 120; ++x) {
      s.y.at(x, yy) = 80;
      s.u.at(x, yy) = 170;
      s.v.at(x, yy) = 110;
      s.truth.at(x, yy) = 0;
    }
  FloorSegmenter seg(160, 120);
  Plane mask(160, 120), conf(160, 120);
  const ImagePoint on_box[] = {{100, 85}};
  SeedInputs in;
  in.ground_points = on_box;
  seg.segment(s.y.cview(), s.u.cview(), s.v.cview(), in, mask.view(), conf.view());
  EXPECT_EQ(mask.at(100, 85), 0);
  EXPECT_EQ(mask.at(100, 60), 0);
  EXPECT_GE(iou(mask, s.truth), 0.95);
}

TEST(FloorSegmenter, ATiltedBaseLineSeedsOnlyBelowItsLowerPoint) {
  // The echoes' floor points are at rows 50 (left) and 100 (right); the line through them
  // runs across the box on the right half, whose foot is at row 100, so a third of the
  // seeds would be box. Used level through the lower point, the seeds stay below the box.
  Scene s = make_scene(160, 120, 8, false);
  for (int yy = 40; yy < 100; ++yy)
    for (int x = 60; x < 160; ++x) {
      s.y.at(x, yy) = 60;
      s.u.at(x, yy) = 100;
      s.v.at(x, yy) = 100;
      s.truth.at(x, yy) = 0;
    }
  FloorSegmenter seg(160, 120);
  Plane mask(160, 120), conf(160, 120);
  SeedInputs in;
  in.safe_region = false;  // an obstacle is close: the base line is the only seed
  in.sonar_base_line = BaseLine{{20 * 16, 50 * 16}, {140 * 16, 100 * 16}};
  seg.segment(s.y.cview(), s.u.cview(), s.v.cview(), in, mask.view(), conf.view());
  EXPECT_EQ(mask.at(110, 95), 0) << "the box below the tilted line is not floor";
  EXPECT_EQ(mask.at(40, 110), 255);
  EXPECT_GE(iou(mask, s.truth), 0.9);
}

TEST(FloorSegmenter, NoSeedsAndNoHistoryMarksNothing) {
  Scene s = make_scene(80, 60, 3, false);
  FloorSegmenter seg(80, 60);
  Plane mask(80, 60, 7), conf(80, 60);
  SeedInputs in;
  in.safe_region = false;
  const SegmentResult r =
      seg.segment(s.y.cview(), s.u.cview(), s.v.cview(), in, mask.view(), conf.view());
  EXPECT_FALSE(r.model_valid);
  EXPECT_EQ(std::count(mask.px.begin(), mask.px.end(), 0), 80 * 60);
}

// make_scene() moved down by rows (the robot driving towards it): row r shows row r - rows,
// the top rows repeat the wall.
Scene shifted(const Scene& s, int rows) {
  Scene out = s;
  for (int yy = 0; yy < s.h; ++yy)
    for (int x = 0; x < s.w; ++x) {
      const int from = std::max(0, yy - rows);
      out.y.at(x, yy) = s.y.at(x, from);
      out.u.at(x, yy) = s.u.at(x, from);
      out.v.at(x, yy) = s.v.at(x, from);
      out.truth.at(x, yy) = s.truth.at(x, from);
    }
  return out;
}

TEST(FloorSegmenter, ATapeWithAGroundPointEveryFourthFrameStaysFloorInBetween) {
  // The tape (rows 73-77 at first) moves down a row a frame; a ground point lands on it only
  // every fourth frame, the other frames have a point on the floor elsewhere or none. Carried
  // (floor_segmenter.hpp), it is floor on every frame; not carried, only under the point.
  const Scene base = make_scene(160, 120, 12, true);
  for (const int carry : {0, 15}) {
    SegmenterParams p;
    p.decal_carry_frames = carry;
    FloorSegmenter seg(160, 120, p);
    Plane mask(160, 120), conf(160, 120);
    int tape_floor = 0;
    for (int frame = 0; frame < 12; ++frame) {
      const Scene s = shifted(base, frame);
      const ImagePoint on_tape[] = {{20, 75 + frame}, {140, 110}};
      const ImagePoint elsewhere[] = {{140, 110}};
      SeedInputs in;
      if (frame % 4 == 0) in.ground_points = on_tape;
      if (frame % 4 == 1) in.ground_points = elsewhere;
      seg.segment(s.y.cview(), s.u.cview(), s.v.cview(), in, mask.view(), conf.view());
      const bool floor = mask.at(20, 75 + frame) == 255 && mask.at(60, 73 + frame) == 255 &&
                         mask.at(5, 77 + frame) == 255;
      tape_floor += floor ? 1 : 0;
      if (carry > 0) {
        EXPECT_TRUE(floor) << "frame " << frame;
        EXPECT_GE(iou(mask, s.truth), 0.95) << "frame " << frame;
      }
    }
    if (carry == 0) {
      EXPECT_EQ(tape_floor, 3) << "not carried: floor only under the points";
    }
  }
}

TEST(FloorSegmenter, ACarriedDecalLapsesAfterItsFramesWithoutAGroundPoint) {
  // decal_carry_frames = 3: a ground point on the tape in frame 0 only; frames 1-3 carry it,
  // from frame 4 on it is an obstacle again. reset() forgets it at once.
  const Scene s = make_scene(160, 120, 13, true);
  SegmenterParams p;
  p.decal_carry_frames = 3;
  FloorSegmenter seg(160, 120, p);
  Plane mask(160, 120), conf(160, 120);
  const ImagePoint on_tape[] = {{20, 75}};
  for (int frame = 0; frame < 6; ++frame) {
    SeedInputs in;
    if (frame == 0) in.ground_points = on_tape;
    seg.segment(s.y.cview(), s.u.cview(), s.v.cview(), in, mask.view(), conf.view());
    EXPECT_EQ(mask.at(20, 75), frame <= 3 ? 255 : 0) << "frame " << frame;
  }
  SeedInputs in;
  in.ground_points = on_tape;
  seg.segment(s.y.cview(), s.u.cview(), s.v.cview(), in, mask.view(), conf.view());
  seg.reset();
  seg.segment(s.y.cview(), s.u.cview(), s.v.cview(), SeedInputs{}, mask.view(), conf.view());
  EXPECT_EQ(mask.at(20, 75), 0) << "reset() forgets the carried decal";
}

TEST(FloorSegmenter, ACarriedDecalOntoAnObstacleFaceFailingTheRuleAddsNoFloor) {
  // Frame 0: the tape accepted under a ground point (its kept point near (40, 75)). Frame 1:
  // the tape is gone and a face of the tape's colour stands from the wall's foot (row 48)
  // down to row 80 over columns 20-60, under the kept point. Its candidate has the wall
  // above it: with the rule it stays obstacle; without the enclosure rule the carried point
  // paints it, so the carry does reach it.
  const Scene first = make_scene(160, 120, 14, true);
  Scene second = make_scene(160, 120, 14, false);
  for (int yy = 48; yy <= 80; ++yy)
    for (int x = 20; x <= 60; ++x) {
      second.y.at(x, yy) = 22;
      second.u.at(x, yy) = 128;
      second.v.at(x, yy) = 128;
      second.truth.at(x, yy) = 0;
    }
  for (const bool rule : {true, false}) {
    SegmenterParams p;
    if (!rule) {
      p.decal_min_enclosed_q8 = 0;
      p.decal_min_top_enclosed_q8 = 0;
    }
    FloorSegmenter seg(160, 120, p);
    Plane mask(160, 120), conf(160, 120);
    const ImagePoint on_tape[] = {{20, 75}};
    SeedInputs in;
    in.ground_points = on_tape;
    seg.segment(first.y.cview(), first.u.cview(), first.v.cview(), in, mask.view(), conf.view());
    ASSERT_EQ(mask.at(40, 75), 255);
    seg.segment(second.y.cview(), second.u.cview(), second.v.cview(), SeedInputs{}, mask.view(),
                conf.view());
    if (rule) {
      EXPECT_EQ(mask.at(40, 75), 0);
      EXPECT_EQ(mask.at(40, 55), 0);
      EXPECT_GE(iou(mask, second.truth), 0.95);
    } else {
      EXPECT_EQ(mask.at(40, 75), 255) << "the carried point reached the face";
    }
  }
}

TEST(FloorSegmenter, SteadyStateFramesMakeNoAllocation) {
  Scene s = make_scene(320, 240, 4, true);
  FloorSegmenter seg(320, 240);
  Plane mask(320, 240), conf(320, 240);
  // The first point is on the tape (rows 145-149) every fourth frame: the decal is carried
  // in between (floor_segmenter.hpp). The other three agree on the floor (the points' mode),
  // and two obstacle features on the box join the negative sample.
  const ImagePoint pts[] = {{40, 147}, {200, 200}, {60, 210}, {280, 220}};
  const ImagePoint on_box[] = {{190, 150}, {210, 160}};
  SeedInputs in;
  in.ground_points = pts;
  in.obstacle_points = on_box;
  in.sonar_base_line = BaseLine{{0, 120 * 16}, {319 * 16, 110 * 16}};
  // A horizon band: the negative model's sample and veto run too (negative_model.hpp).
  const ObstacleBand horizon[] = {ObstacleBand{{{0, 40 * 16}, {319 * 16, 36 * 16}}, 0, 319 * 16}};
  in.bands = horizon;
  in.horizon = horizon[0].line;  // the thin bands' scan runs too
  seg.segment(s.y.cview(), s.u.cview(), s.v.cview(), in, mask.view(), conf.view());
  ge::test::expect_no_allocations(
      [&] {
        for (int i = 0; i < ge::test::steady_state_frames(1000); ++i) {
          in.ground_points = std::span<const ImagePoint>(pts).subspan(i % 4 == 0 ? 0 : 1);
          seg.segment(s.y.cview(), s.u.cview(), s.v.cview(), in, mask.view(), conf.view());
        }
      },
      "FloorSegmenter::segment over 1000 frames");
  EXPECT_EQ(mask.at(100, 147), 255) << "the tape, carried";
  EXPECT_TRUE(seg.model().point_mode());
}

}  // namespace
}  // namespace ge::vision

namespace ge::vision {
namespace {

// ---- ground projection (HMMR eq. 1) against hand-worked pinhole geometry ------------------

// The hand-worked camera: f = 200 px, centre (160, 120), 300 mm up, pitched 0.2 rad down.
CameraGeometry worked_camera() {
  CameraGeometry g;
  g.fx = g.fy = 200;
  g.cx = 160;
  g.cy = 120;
  g.height_mm = 300;
  g.pitch_rad = 0.2;
  return g;
}

TEST(GroundProjection, PointStraightAheadLandsOnTheCentreColumnBelowTheHorizon) {
  const CameraGeometry g = worked_camera();
  const auto p = project_floor_point(g, 1000, 0);
  ASSERT_TRUE(p.has_value());
  EXPECT_NEAR(p->x, 160, 1e-9);
  // The ray to the point is atan(300/1000) below level, i.e. that minus the pitch below the
  // optical axis: y = cy + fy tan(atan(0.3) - 0.2).
  EXPECT_NEAR(p->y, 120 + 200 * std::tan(std::atan(0.3) - 0.2), 1e-9);
}

TEST(GroundProjection, APointAboveTheFloorIsSeenAtItsOwnAngle) {
  // 200 mm up at 1 m: the ray is atan(100 / 1000) below level; level with the camera it is
  // on the horizon (minus the pitch: y = cy - fy tan 0.2); z = 0 is the floor point's pixel.
  const CameraGeometry g = worked_camera();
  const auto up = project_point(g, 1000, 0, 200);
  ASSERT_TRUE(up.has_value());
  EXPECT_NEAR(up->x, 160, 1e-9);
  EXPECT_NEAR(up->y, 120 + 200 * std::tan(std::atan(0.1) - 0.2), 1e-9);
  const auto level = project_point(g, 1000, 0, 300);
  ASSERT_TRUE(level.has_value());
  EXPECT_NEAR(level->y, 120 - 200 * std::tan(0.2), 1e-9);
  const auto floor = project_point(g, 1000, 0, 0);
  const auto floor2 = project_floor_point(g, 1000, 0);
  ASSERT_TRUE(floor && floor2);
  EXPECT_EQ(floor->y, floor2->y);
  EXPECT_FALSE(project_point(g, -500, 0, 100).has_value()) << "behind the camera";
}

TEST(GroundProjection, PointToTheLeftAppearsLeftOfCentre) {
  CameraGeometry g;
  g.fx = g.fy = 200;
  g.cx = 160;
  g.cy = 120;
  g.pitch_rad = 0.3;
  const auto p = project_floor_point(g, 1500, 400);
  ASSERT_TRUE(p.has_value());
  EXPECT_LT(p->x, 160);
}

TEST(GroundProjection, PointsBehindTheCameraDoNotProject) {
  CameraGeometry g;
  g.fx = g.fy = 200;
  g.pitch_rad = 0.0;
  EXPECT_FALSE(project_floor_point(g, -500, 0).has_value());
}

TEST(GroundProjection, FartherPointsAreHigherInTheImage) {
  CameraGeometry g;
  g.fx = g.fy = 200;
  g.cx = 160;
  g.cy = 120;
  g.pitch_rad = 0.25;
  const auto near = project_floor_point(g, 800, 0);
  const auto far = project_floor_point(g, 3000, 0);
  ASSERT_TRUE(near && far);
  EXPECT_LT(far->y, near->y);
}

}  // namespace
}  // namespace ge::vision

namespace ge::vision {
namespace {

TEST(ObstacleBand, ClearsOnlyAboveTheLineWithinItsColumns) {
  Plane m(40, 30, 255);
  // A level line at row 20 over columns 10..20.
  const ObstacleBand band{{{10 * 16, 20 * 16}, {20 * 16, 20 * 16}}, 10 * 16, 20 * 16};
  clear_above_band(m.view(), band, 2);
  EXPECT_EQ(m.at(15, 0), 0);
  EXPECT_EQ(m.at(15, 17), 0);    // more than 2 px above the line
  EXPECT_EQ(m.at(15, 18), 255);  // within the margin
  EXPECT_EQ(m.at(15, 25), 255);  // below the line
  EXPECT_EQ(m.at(5, 0), 255);    // outside the band's columns
  EXPECT_EQ(m.at(25, 0), 255);
}

// The former double-precision column rule, the float reference of clear_above_band.
void clear_above_band_ref(Plane& m, const ObstacleBand& band, int margin_px) {
  const double ax = band.line.a.x_q4 / 16.0, ay = band.line.a.y_q4 / 16.0;
  const double bx = band.line.b.x_q4 / 16.0, by = band.line.b.y_q4 / 16.0;
  const double slope = std::abs(bx - ax) < 1e-9 ? 0.0 : (by - ay) / (bx - ax);
  const int x0 = std::max(0, static_cast<int>(std::floor(band.x0_q4 / 16.0)));
  const int x1 = std::min(m.w - 1, static_cast<int>(std::ceil(band.x1_q4 / 16.0)));
  for (int x = x0; x <= x1; ++x) {
    const double line_y = ay + (x - ax) * slope;
    const int rows = std::clamp(static_cast<int>(std::floor(line_y)) - margin_px, 0, m.h);
    for (int y = 0; y < rows; ++y) m.at(x, y) = 0;
  }
}

// A random band for the double-reference tests: both line points within [x_lo, x_hi) x
// [y_lo, y_hi) (Q4), columns from x0 in [x0_lo, x0_hi) up to width_max on. coord(lo, hi)
// draws in [lo, hi); the draws are made in this order.
template <typename Coord>
ObstacleBand random_band(Coord& coord, int x_lo, int x_hi, int y_lo, int y_hi, int x0_lo, int x0_hi,
                         int width_max) {
  ObstacleBand band{
      {{coord(x_lo, x_hi), coord(y_lo, y_hi)}, {coord(x_lo, x_hi), coord(y_lo, y_hi)}},
      coord(x0_lo, x0_hi),
      0};
  band.x1_q4 = band.x0_q4 + coord(0, width_max);
  return band;
}

// The band line's y at column x in double (a vertical line: level through a).
double line_y_ref(const BaseLine& l, int x) {
  const double ax = l.a.x_q4 / 16.0, ay = l.a.y_q4 / 16.0;
  const double dx = (l.b.x_q4 - l.a.x_q4) / 16.0;
  const double slope = std::abs(dx) < 1e-9 ? 0.0 : (l.b.y_q4 - l.a.y_q4) / 16.0 / dx;
  return ay + (x - ax) * slope;
}

TEST(ObstacleBand, FixedPointRowsMatchTheFloatReference) {
  // Tolerance: the integer rule is exact; the double reference may round a line row that is
  // an exact integer (or within 1e-9 of one) to the row above, so there its column may
  // differ by one row. Everywhere else the masks are equal.
  std::mt19937 rng(24);
  const int w = 90, h = 70;
  for (int trial = 0; trial < 300; ++trial) {
    auto coord = [&](int lo, int hi) { return lo + static_cast<int>(rng() % (hi - lo)); };
    ObstacleBand band = random_band(coord, -400, 1800, -300, 1400, -200, 1500, 1200);
    if (trial % 10 == 0) band.line.b.x_q4 = band.line.a.x_q4;  // vertical: level through a
    if (trial % 10 == 1) band.line.b.y_q4 = band.line.a.y_q4;  // level
    const int margin = coord(0, 4);
    Plane got(w, h, 255), ref(w, h, 255);
    clear_above_band(got.view(), band, margin);
    clear_above_band_ref(ref, band, margin);
    for (int x = 0; x < w; ++x) {
      int rows_got = 0, rows_ref = 0;
      while (rows_got < h && got.at(x, rows_got) == 0) ++rows_got;
      while (rows_ref < h && ref.at(x, rows_ref) == 0) ++rows_ref;
      const double line_y = line_y_ref(band.line, x);
      const bool on_a_row = std::abs(line_y - std::round(line_y)) < 1e-9;
      ASSERT_LE(std::abs(rows_got - rows_ref), on_a_row ? 1 : 0)
          << "trial " << trial << " column " << x << " line row " << line_y;
      for (int y = rows_got; y < h; ++y) ASSERT_EQ(got.at(x, y), 255);
    }
  }
}

TEST(ObstacleBand, AnObstacleStandingAtTheEchoRangeExplainsTheBand) {
  // Line at row 20 over columns 10..30, margin 2, window 8 rows above and 2 below: rows
  // 10..22 of each column are looked at.
  const ObstacleBand band{{{10 * 16, 20 * 16}, {30 * 16, 20 * 16}}, 10 * 16, 30 * 16};
  auto explains = [&](const Plane& m, int min_columns = 2) {
    return mask_explains_band(m.cview(), band, 2, 8, 2, min_columns);
  };
  Plane m(40, 30, 255);
  EXPECT_FALSE(explains(m)) << "all floor: the echo came from something the camera misses";
  for (int y = 4; y < 19; ++y) m.at(12, y) = m.at(13, y) = 0;  // a post, base at row 18
  EXPECT_TRUE(explains(m));
  EXPECT_FALSE(explains(m, 3)) << "two columns are not three";
  Plane one(40, 30, 255);
  for (int y = 4; y < 19; ++y) one.at(12, y) = 0;
  EXPECT_FALSE(explains(one)) << "one column of non-floor is speckle, not an obstacle";
  Plane beside(40, 30, 255);
  for (int y = 4; y < 19; ++y) beside.at(5, y) = beside.at(6, y) = beside.at(35, y) = 0;
  EXPECT_FALSE(explains(beside)) << "outside the cone's columns";
  Plane far(40, 30, 255);
  for (int y = 0; y < 10; ++y) far.at(12, y) = far.at(13, y) = 0;  // base at row 9
  EXPECT_FALSE(explains(far)) << "beyond the echo range: not what echoed";
  for (int y = 0; y < 11; ++y) far.at(12, y) = far.at(13, y) = 0;  // base at row 10
  EXPECT_TRUE(explains(far)) << "row 10 is the window's top";
  Plane near(40, 30, 255);
  for (int y = 23; y < 30; ++y) near.at(12, y) = near.at(13, y) = 0;
  EXPECT_FALSE(explains(near)) << "nearer than the echo: the mask's own (the cone saw floor)";
  near.at(12, 22) = near.at(13, 22) = 0;
  EXPECT_TRUE(explains(near)) << "row 22 is the window's bottom";
}

TEST(ObstacleBand, BandsOutsideTheImageExplainNothing) {
  Plane m(40, 30, 0);  // nothing is floor
  const ObstacleBand below{{{0, 60 * 16}, {39 * 16, 60 * 16}}, 0, 39 * 16};
  EXPECT_FALSE(mask_explains_band(m.cview(), below, 2, 8, 2, 1)) << "window below the image";
  const ObstacleBand above{{{0, -20 * 16}, {39 * 16, -20 * 16}}, 0, 39 * 16};
  EXPECT_FALSE(mask_explains_band(m.cview(), above, 2, 8, 2, 1)) << "window above the image";
  const ObstacleBand left{{{0, 20 * 16}, {39 * 16, 20 * 16}}, -30 * 16, -5 * 16};
  EXPECT_FALSE(mask_explains_band(m.cview(), left, 2, 8, 2, 1)) << "columns left of the image";
  const ObstacleBand empty{{{0, 20 * 16}, {39 * 16, 20 * 16}}, 20 * 16, 10 * 16};
  EXPECT_FALSE(mask_explains_band(m.cview(), empty, 2, 8, 2, 1)) << "x1 < x0";
}

TEST(ObstacleBand, ExplainedMatchesADoubleReferenceOnRandomMasks) {
  // The reference: the line's row per column in double, the window and the count as
  // documented. Trials where a line row lies within 1e-6 of an integer are skipped (the
  // double may round it to the row above; the integer rule is exact).
  std::mt19937 rng(57);
  const int w = 64, h = 48;
  int compared = 0, explained = 0;
  for (int trial = 0; trial < 400; ++trial) {
    auto coord = [&](int lo, int hi) { return lo + static_cast<int>(rng() % (hi - lo)); };
    const ObstacleBand band = random_band(coord, -200, 1200, -100, 900, -100, 1000, 800);
    if (band.line.b.x_q4 == band.line.a.x_q4) continue;
    Plane m(w, h, 255);
    const int blobs = coord(0, 5);
    for (int k = 0; k < blobs; ++k) {
      const int bx = coord(0, w), by = coord(0, h), bw = coord(1, 5), bh = coord(1, 12);
      for (int y = by; y < std::min(h, by + bh); ++y)
        for (int x = bx; x < std::min(w, bx + bw); ++x) m.at(x, y) = 0;
    }
    const int margin = coord(0, 4), above = coord(0, 12), below = coord(0, 5),
              min_cols = coord(1, 4);
    const int x0 = std::max(0, static_cast<int>(std::floor(band.x0_q4 / 16.0)));
    const int x1 = std::min(w - 1, static_cast<int>(std::ceil(band.x1_q4 / 16.0)));
    bool ambiguous = false;
    int columns = 0;
    for (int x = x0; x <= x1; ++x) {
      const double line_y = line_y_ref(band.line, x);
      if (std::abs(line_y - std::round(line_y)) < 1e-6) ambiguous = true;
      const int row = static_cast<int>(std::floor(line_y));
      bool hit = false;
      for (int y = std::max(0, row - margin - above); y <= std::min(h - 1, row + below); ++y)
        hit = hit || m.at(x, y) == 0;
      columns += hit ? 1 : 0;
    }
    if (ambiguous) continue;
    const bool want = columns >= min_cols;
    ASSERT_EQ(mask_explains_band(m.cview(), band, margin, above, below, min_cols), want)
        << "trial " << trial;
    ++compared;
    explained += want ? 1 : 0;
  }
  EXPECT_GT(compared, 200);
  EXPECT_GT(explained, 20) << "both outcomes must be exercised";
  EXPECT_LT(explained, compared - 20);
}

namespace session4 {

// DecalFiller of session 4: every member test made pixel by pixel as the fill goes.
class DecalFiller {
 public:
  DecalFiller(int width, int height)
      : width_(width),
        height_(height),
        label_(static_cast<std::size_t>(width) * static_cast<std::size_t>(height)),
        stack_(static_cast<std::size_t>(width) * static_cast<std::size_t>(height) / 2 +
               static_cast<std::size_t>(height) + 16),
        region_(stack_.size()) {}
  void begin_frame() { frame_first_ = next_; }
  DecalResult fill(const ConstPlaneView& y, const ConstPlaneView& u, const ConstPlaneView& v,
                   ImagePoint seed, const DecalRule& rule, const PlaneView& mask) {
    DecalResult res;
    const int w = width_;
    const int h = height_;
    if (seed.x < 0 || seed.y < 0 || seed.x >= w || seed.y >= h) return res;
    if (mask.row(seed.y)[seed.x] != 0) return res;
    // A seed inside a candidate judged earlier this frame: already decided.
    if (label_row(seed.y)[seed.x] >= frame_first_) return res;
    if (next_ == 255) {
      // Ids are used up: forget every label (accepted candidates are in the mask already; a
      // rejected one seeded again is judged again, with the same outcome).
      std::fill(label_.begin(), label_.end(), std::uint8_t{0});
      frame_first_ = 1;
      next_ = 1;
    }
    const std::uint8_t id = next_++;
    const std::uint8_t first = frame_first_;
    const int ys = y.row(seed.y)[seed.x];
    const int us = u.row(seed.y)[seed.x];
    const int vs = v.row(seed.y)[seed.x];
    auto inside = [&](int x, int row) {
      if (mask.row(row)[x] != 0 || label_row(row)[x] >= first) return false;
      return std::abs(y.row(row)[x] - ys) <= rule.tol.luma &&
             std::abs(u.row(row)[x] - us) <= rule.tol.chroma &&
             std::abs(v.row(row)[x] - vs) <= rule.tol.chroma;
    };

    // Span fill, as RegionFiller: extend a span along its row, label it, queue the runs of
    // member pixels above and below. Every labelled span is recorded for the test.
    std::size_t top = 0;
    std::size_t spans = 0;
    std::uint32_t added = 0;
    stack_[top++] = Span{static_cast<std::int16_t>(seed.x), static_cast<std::int16_t>(seed.x),
                         static_cast<std::int16_t>(seed.y)};
    while (top > 0) {
      const Span s = stack_[--top];
      int x0 = s.x0;
      const int x1 = s.x1;
      const int row = s.y;
      while (x0 <= x1 && !inside(x0, row)) ++x0;
      if (x0 > x1) continue;
      int l = x0;
      while (l > 0 && inside(l - 1, row)) --l;
      int r = x0;
      while (r + 1 < w && inside(r + 1, row)) ++r;
      added += static_cast<std::uint32_t>(r - l + 1);
      std::fill(label_row(row) + l, label_row(row) + r + 1, id);
      if (added > rule.max_pixels || spans == region_.size() || top + 3 > stack_.size()) {
        // Not a decal (or, impossibly with the bounds above, out of room): judged, dropped.
        res.pixels = added;
        res.too_large = true;
        return res;
      }
      region_[spans++] = Span{static_cast<std::int16_t>(l), static_cast<std::int16_t>(r),
                              static_cast<std::int16_t>(row)};
      if (x1 > r + 1) {
        stack_[top++] = Span{static_cast<std::int16_t>(r + 2), static_cast<std::int16_t>(x1),
                             static_cast<std::int16_t>(row)};
      }
      for (const int ny : {row - 1, row + 1}) {
        if (ny < 0 || ny >= h) continue;
        int x = l;
        while (x <= r) {
          while (x <= r && !inside(x, ny)) ++x;
          if (x > r) break;
          const int run0 = x;
          while (x <= r && inside(x, ny)) ++x;
          if (top == stack_.size()) {
            res.pixels = added;
            res.too_large = true;
            return res;
          }
          stack_[top++] = Span{static_cast<std::int16_t>(run0), static_cast<std::int16_t>(x - 1),
                               static_cast<std::int16_t>(ny)};
        }
      }
    }
    res.pixels = added;

    // The border: left and right of each span (never members: a span is a maximal run), and
    // the non-member pixels above and below it.
    std::uint32_t border = 0, border_floor = 0, above = 0, above_floor = 0;
    for (std::size_t k = 0; k < spans; ++k) {
      const Span s = region_[k];
      const std::uint8_t* m = mask.row(s.y);
      if (s.x0 > 0) {
        ++border;
        border_floor += m[s.x0 - 1] != 0 ? 1U : 0U;
      }
      if (s.x1 + 1 < w) {
        ++border;
        border_floor += m[s.x1 + 1] != 0 ? 1U : 0U;
      }
      for (const int ny : {s.y - 1, s.y + 1}) {
        if (ny < 0 || ny >= h) continue;
        const std::uint8_t* lr = label_row(ny);
        const std::uint8_t* mr = mask.row(ny);
        std::uint32_t n = 0, f = 0;
        for (int x = s.x0; x <= s.x1; ++x) {
          const bool member = lr[x] == id;
          n += member ? 0U : 1U;
          f += !member && mr[x] != 0 ? 1U : 0U;
        }
        border += n;
        border_floor += f;
        if (ny < s.y) {
          above += n;
          above_floor += f;
        }
      }
    }
    res.border = border;
    res.border_floor = border_floor;
    res.top = above;
    res.top_floor = above_floor;
    // Both shares in Q8, by cross-multiplication (no division). Nothing counted (the region
    // fills the view's edge): no evidence of floor around it, so not a decal.
    const bool enclosed = border > 0 && border_floor * 256 >= rule.min_enclosed_q8 * border;
    const bool top_enclosed = above == 0 || above_floor * 256 >= rule.min_top_enclosed_q8 * above;
    if (!enclosed || !top_enclosed) return res;
    for (std::size_t k = 0; k < spans; ++k) {
      const Span s = region_[k];
      std::fill(mask.row(s.y) + s.x0, mask.row(s.y) + s.x1 + 1, std::uint8_t{255});
    }
    res.accepted = true;
    return res;
  }

 private:
  struct Span {
    std::int16_t x0, x1, y;
  };
  std::uint8_t* label_row(int row) {
    return label_.data() + static_cast<std::size_t>(row) * static_cast<std::size_t>(width_);
  }
  int width_;
  int height_;
  std::vector<std::uint8_t> label_;
  std::vector<Span> stack_;
  std::vector<Span> region_;
  std::uint8_t frame_first_ = 1;
  std::uint8_t next_ = 1;
};

}  // namespace session4

// The segmenter as it was before the colour codes (floor_model.hpp), composed from the
// public kernels with brute-force histograms (chroma_bin(), luma_bin() per sample), a
// brute-force classification (min of the chroma and luma scores) and breadth-first decal
// fills with the carried decals: the reference for the speed changes, which must give
// bit-identical masks, confidences and counts.
class ReferenceSegmenter {
 public:
  ReferenceSegmenter(int w, int h, const SegmenterParams& p)
      : w_(w),
        h_(h),
        p_(p),
        seeds_(w, h),
        model_seeds_(w, h),
        raw_(w, h),
        scratch_(w, h),
        filler_(w, h) {}

  SegmentResult segment(const Plane& y, const Plane& u, const Plane& v, const SeedInputs& in,
                        Plane& mask, Plane& conf) {
    SegmentResult r;
    clear_plane(model_seeds_.view());
    if (in.safe_region) seed_safe_region(model_seeds_.view(), p_.safe_region);
    const bool line = in.sonar_base_line.has_value();
    const std::int32_t scale = std::max<std::int32_t>(1, h_ / p_.line_scale_div);
    const BaseLine base = line ? level_base_line(*in.sonar_base_line) : BaseLine{};
    if (line)
      seed_below_line(model_seeds_.view(), base, scale, std::min(p_.line_model_gain_q8, 256u));
    seeds_.px = model_seeds_.px;
    seed_points(seeds_.view(), in.ground_points, p_.point_radius_px);
    if (line && p_.line_model_gain_q8 < 256) seed_below_line(seeds_.view(), base, scale);
    FloorHistogram cur = histogram(y, u, v, model_seeds_, p_.seed_step);
    const FloorHistogram geometric_hist = cur;
    const std::uint64_t geometric_total = cur.total;
    if (cur.total < p_.model.min_seed_weight && !in.ground_points.empty()) {
      seed_points(model_seeds_.view(), in.ground_points, p_.point_radius_px);
      cur = histogram(y, u, v, model_seeds_, p_.seed_step);
    }
    // The seed memory (floor_model.hpp SeedMemory) of the geometric seeds, written out
    // per bin with session 4's normalisation.
    const bool geometric = geometric_total >= p_.model.min_seed_weight;
    if (geometric && p_.seed_memory_shift > 0) {
      const int sh = p_.seed_memory_shift;
      std::array<std::uint32_t, kChromaBins> c;
      std::array<std::uint32_t, kLumaBins> l;
      session4::normalise_q16(geometric_hist.chroma, geometric_hist.total, c);
      session4::normalise_q16(geometric_hist.luma, geometric_hist.total, l);
      for (std::size_t i = 0; i < c.size(); ++i)
        mem_.chroma[i] =
            mem_.valid ? static_cast<std::uint32_t>(
                             (((1u << sh) - 1) * mem_.chroma[i] + c[i] + (1u << (sh - 1))) >> sh)
                       : c[i];
      for (std::size_t i = 0; i < l.size(); ++i)
        mem_.luma[i] = mem_.valid
                           ? static_cast<std::uint32_t>(
                                 (((1u << sh) - 1) * mem_.luma[i] + l[i] + (1u << (sh - 1))) >> sh)
                           : l[i];
      mem_.valid = true;
    }
    // The ground points' mode.
    const bool point_mode = p_.point_mode_min_support > 0 && geometric &&
                            in.ground_points.size() >= std::size_t(p_.point_mode_min_support);
    const FloorHistogram pts =
        point_mode ? point_histogram_ref(y, u, v, in.ground_points, p_.point_radius_px,
                                         p_.point_mode_min_support)
                   : FloorHistogram{};
    r.model_valid = model_.update(cur, have_prev_ ? &prev_ : nullptr, p_.model,
                                  geometric && p_.seed_memory_shift > 0 ? &mem_ : nullptr,
                                  point_mode ? &pts : nullptr);
    for (int yy = 0; yy < h_; ++yy)
      for (int x = 0; x < w_; ++x) {
        int sc = 0;
        if (model_.valid()) {
          sc = model_score_ref(model_, luma_bin(y.at(x, yy)),
                               chroma_bin(y.at(x, yy), u.at(x, yy), v.at(x, yy)), p_.model);
        }
        conf.at(x, yy) = static_cast<std::uint8_t>(sc);
        raw_.at(x, yy) = model_.valid() && sc >= p_.model.score_threshold ? 255 : 0;
      }
    // The threshold on the mean score of the clamped (2r + 1)^2 window, in double.
    if (p_.score_box_radius > 0 && model_.valid()) {
      const int rb = p_.score_box_radius;
      const double side = 2.0 * rb + 1.0;
      for (int yy = 0; yy < h_; ++yy)
        for (int x = 0; x < w_; ++x) {
          double sum = 0;
          for (int dy = -rb; dy <= rb; ++dy)
            for (int dx = -rb; dx <= rb; ++dx)
              sum += conf.at(std::clamp(x + dx, 0, w_ - 1), std::clamp(yy + dy, 0, h_ - 1));
          raw_.at(x, yy) =
              sum / (side * side) >= p_.model.score_threshold && conf.at(x, yy) >= p_.min_own_score
                  ? 255
                  : 0;
        }
    }
    if (!r.model_valid) {
      std::fill(mask.px.begin(), mask.px.end(), std::uint8_t{0});
      have_prev_ = false;
      carried_.clear();
      return r;
    }
    if (p_.morph_radius > 0) morph_open_close(raw_.view(), scratch_.view(), p_.morph_radius);
    // The rows above every line of the bands over all columns (by more than the margin),
    // which the bands clear in the end, are not floor from here on and have confidence 0:
    // found pixel by pixel on the line in double.
    int cleared = 0;
    for (const ObstacleBand& b : in.bands) {
      if (std::floor(b.x0_q4 / 16.0) > 0 || std::ceil(b.x1_q4 / 16.0) < w_ - 1) continue;
      int rows = h_;
      for (int x = 0; x < w_; ++x)
        rows = std::min(rows, static_cast<int>(std::floor(line_y_ref(b.line, x))) -
                                  static_cast<int>(p_.band_margin_px));
      cleared = std::max(cleared, std::clamp(rows, 0, h_));
    }
    for (int yy = 0; yy < cleared; ++yy)
      for (int x = 0; x < w_; ++x) {
        conf.at(x, yy) = 0;
        raw_.at(x, yy) = 0;
      }
    const bool thin = p_.thin_band_depth_q8 > 0 && in.horizon.has_value();
    if (!in.ground_points.empty() || !carried_.empty() || thin) {
      // The decal fills by the breadth-first definition (decal_ref(); DecalFiller equals
      // session 4's fill, DecalFiller.EqualsTheSession4Fill...), fresh points first, then
      // the carried decals (floor_segmenter.hpp), each kept while younger than
      // decal_carry_frames, at most kMaxCarriedDecals in all.
      DecalRule rule;
      rule.tol = p_.fill_tolerance;
      rule.max_pixels = (static_cast<std::uint32_t>(w_ * h_) * p_.fill_max_q8) >> 8;
      rule.min_enclosed_q8 = p_.decal_min_enclosed_q8;
      rule.min_top_enclosed_q8 = p_.decal_min_top_enclosed_q8;
      rule.foot_q8 = p_.decal_foot_q8;
      rule.open_enclosed_q8 = p_.decal_open_enclosed_q8;
      rule.open_top_enclosed_q8 = p_.decal_open_top_enclosed_q8;
      // The horizon's row at a column: floor of the line's y there, in double.
      auto horizon_at = [&in](int x) {
        if (!in.horizon) return DecalRule::kNoHorizon;
        const BaseLine& l = *in.horizon;
        if (l.b.x_q4 == l.a.x_q4) return static_cast<std::int32_t>(std::floor(l.a.y_q4 / 16.0));
        const double yq4 =
            l.a.y_q4 + (16.0 * x - l.a.x_q4) * (l.b.y_q4 - l.a.y_q4) / double(l.b.x_q4 - l.a.x_q4);
        return static_cast<std::int32_t>(std::floor(yq4 / 16.0));
      };
      Plane judged(w_, h_);
      std::vector<Carried> next;
      auto apply = [&](const DecalRef& d) {
        for (auto [x, yy] : d.region) {
          judged.at(x, yy) = 1;
          if (d.res.accepted) raw_.at(x, yy) = 255;
        }
      };
      for (const ImagePoint& pt : in.ground_points) {
        rule.horizon_row = horizon_at(pt.x);
        const DecalRef d = decal_ref(y, u, v, raw_, judged, pt, rule);
        apply(d);
        if (p_.decal_carry_frames > 0 && d.res.accepted && next.size() < kMaxCarriedDecals)
          next.push_back({d.res.kept, d.res.colour, 0});
      }
      for (const Carried& c : carried_) {
        if (c.age >= p_.decal_carry_frames) continue;
        rule.horizon_row = horizon_at(c.point.x);
        const DecalRef d =
            refill_ref(y, u, v, raw_, judged, c.point, c.colour, p_.decal_carry_probe_rows, rule);
        apply(d);
        if (d.res.accepted && next.size() < kMaxCarriedDecals)
          next.push_back({d.res.kept, c.colour, c.age + 1});
      }
      carried_ = next;
      // The thin bands' fills (the scan is tested on its own, ScanThinBands.*), judged by
      // the enclosure shares, none reaching the horizon's rows or the view's top row.
      if (thin) {
        DecalRule flat = rule;
        flat.horizon_row = DecalRule::kNoHorizon;
        std::vector<std::int16_t> rows(thin_band_scratch_size(w_, h_));
        scan_thin_bands(raw_.cview(), *in.horizon, p_.thin_band_depth_q8, p_.thin_band_column_step,
                        p_.thin_band_max_points, rows, [&](ImagePoint pt) {
                          flat.min_row = std::max(1, horizon_at(pt.x) + 3);
                          flat.band_depth_q8 = p_.thin_band_region_depth_q8;
                          flat.band_horizon_row = horizon_at(pt.x);
                          apply(decal_ref(y, u, v, raw_, judged, pt, flat));
                        });
      }
    }
    std::vector<bool> apply;
    for (const ObstacleBand& b : in.echo_bands)
      apply.push_back(p_.echo_explain_min_columns <= 0 ||
                      !mask_explains_band(raw_.cview(), b, p_.band_margin_px,
                                          p_.echo_explain_rows_above, p_.echo_explain_rows_below,
                                          p_.echo_explain_min_columns));
    for (std::size_t k = 0; k < in.echo_bands.size(); ++k)
      if (apply[k]) clear_above_band(raw_.view(), in.echo_bands[k], p_.band_margin_px);
    for (const ObstacleBand& b : in.bands) clear_above_band(raw_.view(), b, p_.band_margin_px);
    for (const ObstacleBand& b : in.feature_bands)
      clear_above_band(raw_.view(), b, p_.band_margin_px);
    r.floor_pixels =
        filler_.keep_connected(raw_.cview(), seeds_.cview(), p_.connect_min_seed, mask.view());
    r.seed_pixels = static_cast<std::uint32_t>(
        std::count_if(seeds_.px.begin(), seeds_.px.end(),
                      [&](std::uint8_t b) { return b >= p_.connect_min_seed; }));
    prev_ = histogram(y, u, v, mask, p_.recall_step);
    have_prev_ = true;
    return r;
  }

 private:
  static FloorHistogram histogram(const Plane& y, const Plane& u, const Plane& v, const Plane& wt,
                                  int step) {
    FloorHistogram hh;
    for (int yy = 0; yy < y.h; yy += step)
      for (int x = 0; x < y.w; x += step) {
        const std::uint32_t k = wt.at(x, yy);
        hh.chroma[chroma_bin(y.at(x, yy), u.at(x, yy), v.at(x, yy))] += k;
        hh.luma[luma_bin(y.at(x, yy))] += k;
        hh.total += k;
      }
    return hh;
  }
  int w_, h_;
  SegmenterParams p_;
  Plane seeds_, model_seeds_, raw_, scratch_;
  FloorHistogram prev_;
  bool have_prev_ = false;
  SeedMemory mem_;
  FloorModel model_;
  RegionFiller filler_;
  struct Carried {
    ImagePoint point;
    DecalColour colour;
    int age;
  };
  std::vector<Carried> carried_;
};

TEST(FloorSegmenter, IsBitIdenticalToTheReferenceCompositionOverFrames) {
  // Exact, no tolerance, at both recall steps (2: the step before it became 4) and over frames
  // that exercise recall (eq. 5), the ground-point fallback, the base line and the band;
  // with the threshold on each pixel's own score (box 0), on the 3 x 3 and the 5 x 5 mean.
  for (const auto& [recall_step, box] :
       std::initializer_list<std::pair<int, int>>{{2, 0}, {2, 1}, {4, 0}, {4, 1}, {4, 2}}) {
    SegmenterParams p;
    p.recall_step = recall_step;
    p.score_box_radius = box;
    FloorSegmenter seg(160, 120, p);
    ReferenceSegmenter ref(160, 120, p);
    Plane mask(160, 120), conf(160, 120), rmask(160, 120), rconf(160, 120);
    const ImagePoint pts[] = {{20, 75}, {100, 110}};
    // Frame 7 has the tape but no ground point: the decal of frame 6 is carried.
    for (int frame = 0; frame < 8; ++frame) {
      Scene s =
          make_scene(160, 120, 30 + static_cast<unsigned>(frame), frame % 2 == 0 || frame == 7);
      // Frames 5 and 6: a post of the box's colour from the wall down to the box (columns
      // 95..105, rows 40..60), so the box's candidate has wall above it and fails the
      // enclosure; the point in its middle is no possible foot and the open rule takes it.
      if (frame == 5 || frame == 6)
        for (int yy = 40; yy <= 60; ++yy)
          for (int x = 95; x <= 105; ++x) {
            s.y.at(x, yy) = 80;
            s.u.at(x, yy) = 170;
            s.v.at(x, yy) = 110;
          }
      SeedInputs in;
      if (frame >= 1 && frame != 7) in.ground_points = pts;
      if (frame == 2) in.safe_region = false;  // seeds from the ground points alone
      if (frame >= 3) in.sonar_base_line = BaseLine{{0, 70 * 16}, {159 * 16, 64 * 16}};
      // Two cones: the left one sees floor up to its line (it clears), the right one's
      // window holds the box's base (rows 61..89): explained, it clears nothing.
      const ObstacleBand echoes[] = {
          ObstacleBand{{{0, 100 * 16}, {159 * 16, 100 * 16}}, 0, 60 * 16},
          ObstacleBand{{{0, 95 * 16}, {159 * 16, 95 * 16}}, 85 * 16, 115 * 16}};
      if (frame == 4) in.echo_bands = echoes;
      // The foot test's horizon, tilted (rows 30 to 50 across), from frame 5 on, with a
      // point in the middle of the box (rows 61..89) on frames 5 and 6.
      const ImagePoint with_box[] = {{20, 75}, {100, 110}, {100, 70}};
      if (frame >= 5) in.horizon = BaseLine{{-40 * 16, 30 * 16 + 5}, {200 * 16, 50 * 16 + 3}};
      if (frame == 5 || frame == 6) in.ground_points = with_box;
      // The horizon's band over every column from frame 5 on (rows 0..30 are cleared whole,
      // and the segmenter classifies only the rows of them that the rows below read; the
      // negative sample above it, which the reference does not model, holds only the wall,
      // whose colours the floor never shows, and so vetoes nothing of the floor); on
      // frame 6 with a band over part of the columns higher up (it clears no row whole) and a
      // feature's band over the box's right half.
      const ObstacleBand bands[] = {
          ObstacleBand{*in.horizon, 0, 159 * 16},
          ObstacleBand{{{0, 12 * 16 + 3}, {159 * 16, 12 * 16 + 3}}, 0, 100 * 16}};
      const ObstacleBand feature[] = {
          ObstacleBand{{{0, 88 * 16 + 7}, {159 * 16, 88 * 16 + 7}}, 101 * 16, 115 * 16}};
      if (frame >= 5) in.bands = std::span(bands).first(frame == 6 ? 2 : 1);
      if (frame == 6) in.feature_bands = feature;
      const SegmentResult a =
          seg.segment(s.y.cview(), s.u.cview(), s.v.cview(), in, mask.view(), conf.view());
      const SegmentResult b = ref.segment(s.y, s.u, s.v, in, rmask, rconf);
      ASSERT_TRUE(b.model_valid) << "frame " << frame;
      EXPECT_EQ(a.model_valid, b.model_valid) << "frame " << frame;
      EXPECT_EQ(a.floor_pixels, b.floor_pixels) << "frame " << frame;
      EXPECT_EQ(a.seed_pixels, b.seed_pixels) << "frame " << frame;
      ASSERT_EQ(mask.px, rmask.px)
          << "recall step " << recall_step << " box " << box << " frame " << frame;
      ASSERT_EQ(conf.px, rconf.px)
          << "recall step " << recall_step << " box " << box << " frame " << frame;
      if (frame == 7) {
        EXPECT_EQ(mask.at(40, 75), 255)
            << "the carried tape, recall step " << recall_step << " box " << box;
      }
      if (frame == 5) {
        EXPECT_EQ(mask.at(100, 75), 255)
            << "the box taken by the open rule, recall step " << recall_step << " box " << box;
      }
    }
  }
}

TEST(FloorSegmenter, LeavesTheRowsABandClearsWholeUnclassifiedAndTheRowsBelowExact) {
  // The rows above a band over every column (the horizon's) are classified only as far as
  // the box mean and the clean-up of the rows below read (floor_segmenter.cpp, step 3). With
  // the band's line across the floor and speckle of the wall's colour around it (right half),
  // which the box mean and the opening and closing work on, the mask and the confidence must
  // still be the reference's, which classifies every row: at several box and clean-up radii,
  // with the line level, tilted, off the image's ends and below its bottom. Starting the
  // classification two rows lower fails (one row lower does not: the speckle does not make
  // the clean-up's worst case), as does leaving the cut rows as classified for the decal
  // fill (frame 3: the tape is then taken).
  const int w = 96, h = 72;
  for (const auto& [box, morph] :
       std::initializer_list<std::pair<int, int>>{{1, 1}, {0, 1}, {2, 1}, {1, 2}, {1, 0}}) {
    SegmenterParams p;
    p.score_box_radius = box;
    p.morph_radius = morph;
    // The reference has no sample of what is not floor (negative_model.hpp), which the
    // segmenter takes above the bands: here they cross the floor.
    p.negative_model = false;
    FloorSegmenter seg(w, h, p);
    ReferenceSegmenter ref(w, h, p);
    Plane mask(w, h), conf(w, h), rmask(w, h), rconf(w, h);
    // The last point is on the tape (rows 44..48), which the fourth band's rows cut: its
    // decal candidate sees the rows above the cut as not floor, as the reference's does.
    const ImagePoint pts[] = {{10, 60}, {80, 66}, {30, 47}};
    const ObstacleBand lines[] = {
        ObstacleBand{{{0, 40 * 16 + 5}, {95 * 16, 40 * 16 + 5}}, 0, 95 * 16},
        ObstacleBand{{{-20 * 16, 36 * 16 + 3}, {120 * 16, 46 * 16 + 11}}, -16, 100 * 16},
        ObstacleBand{{{0, 90 * 16 + 3}, {95 * 16, 80 * 16 + 1}}, 0, 95 * 16},
        ObstacleBand{{{0, 48 * 16 + 5}, {95 * 16, 48 * 16 + 9}}, 0, 95 * 16}};
    std::mt19937 rng(7);
    for (int frame = 0; frame < 8; ++frame) {
      Scene s = make_scene(w, h, 90 + static_cast<unsigned>(frame), true);
      for (int yy = 30; yy < 56; ++yy)
        for (int x = w / 2; x < w; ++x)
          if (rng() % 4 == 0) {
            s.y.at(x, yy) = 215;
            s.u.at(x, yy) = 128;
            s.v.at(x, yy) = 128;
          }
      SeedInputs in;
      in.ground_points = pts;
      in.bands = std::span(lines).subspan(static_cast<std::size_t>(frame % 4), 1);
      const SegmentResult a =
          seg.segment(s.y.cview(), s.u.cview(), s.v.cview(), in, mask.view(), conf.view());
      const SegmentResult b = ref.segment(s.y, s.u, s.v, in, rmask, rconf);
      ASSERT_TRUE(b.model_valid) << "frame " << frame;
      EXPECT_EQ(a.floor_pixels, b.floor_pixels) << "box " << box << " morph " << morph;
      ASSERT_EQ(mask.px, rmask.px) << "box " << box << " morph " << morph << " frame " << frame;
      ASSERT_EQ(conf.px, rconf.px) << "box " << box << " morph " << morph << " frame " << frame;
    }
  }
}

TEST(FloorSegmenter, IsBitIdenticalToTheSession4KernelsAtSeveralSizes) {
  // Exact: the reference composition (session 4's decal fill, brute-force histograms and
  // classification) at odd and even sizes, over frames with recall, ground points (decal
  // fills), the base line and the band; every other frame has its luma quantised to the
  // luma bins, so that runs of equal colour codes (one look-up per eight pixels) occur.
  const std::pair<int, int> sizes[] = {{320, 240}, {161, 97}, {77, 53}, {33, 21}};
  for (const auto& [w, h] : sizes) {
    const SegmenterParams p;
    FloorSegmenter seg(w, h, p);
    ReferenceSegmenter ref(w, h, p);
    Plane mask(w, h), conf(w, h), rmask(w, h), rconf(w, h);
    const ImagePoint pts[] = {{w / 8, h * 3 / 5 + 2}, {w * 5 / 8, h * 5 / 8}, {w - 1, h - 1}};
    for (int frame = 0; frame < 4; ++frame) {
      Scene s = make_scene(w, h, 50 + static_cast<unsigned>(frame), frame != 2);
      if (frame % 2 == 1)
        for (auto& b : s.y.px) b = static_cast<std::uint8_t>(b & 0xF8);
      SeedInputs in;
      in.ground_points = pts;
      if (frame == 2) in.sonar_base_line = BaseLine{{0, (h * 3 / 4) * 16}, {(w - 1) * 16, h * 15}};
      // A cone over floor (clears) and one whose window holds the box's base (explained).
      const ObstacleBand echoes[] = {
          ObstacleBand{{{0, (h / 2) * 16}, {(w - 1) * 16, (h / 2) * 16}}, 0, (w / 2) * 16},
          ObstacleBand{{{0, (h * 3 / 4 + 3) * 16}, {(w - 1) * 16, (h * 3 / 4 + 3) * 16}},
                       (w / 2 + 1) * 16,
                       (w * 3 / 4 - 1) * 16}};
      if (frame == 3) in.echo_bands = echoes;
      // From frame 1 on, a slightly tilted horizon band over every column about a sixth of
      // the way down.
      const ObstacleBand horizon[] = {ObstacleBand{
          {{0, (h / 6) * 16 + 5}, {(w - 1) * 16, (h / 6) * 16 + 13}}, 0, (w - 1) * 16}};
      if (frame >= 1) in.bands = horizon;
      const SegmentResult a =
          seg.segment(s.y.cview(), s.u.cview(), s.v.cview(), in, mask.view(), conf.view());
      const SegmentResult b = ref.segment(s.y, s.u, s.v, in, rmask, rconf);
      ASSERT_TRUE(b.model_valid) << w << "x" << h << " frame " << frame;
      EXPECT_EQ(a.model_valid, b.model_valid) << w << "x" << h << " frame " << frame;
      EXPECT_EQ(a.floor_pixels, b.floor_pixels) << w << "x" << h << " frame " << frame;
      EXPECT_EQ(a.seed_pixels, b.seed_pixels) << w << "x" << h << " frame " << frame;
      ASSERT_EQ(mask.px, rmask.px) << w << "x" << h << " frame " << frame;
      ASSERT_EQ(conf.px, rconf.px) << w << "x" << h << " frame " << frame;
    }
  }
}

TEST(FloorSegmenter, SeedPlanesFollowSeedsThatMoveAppearAndVanish) {
  // The segmenter clears, copies and counts only the seed rows the last frame wrote
  // (floor_segmenter.hpp): over frames whose seeds move, grow (the base line), shrink, fall
  // back to the ground points and go, its seed plane must be the one composed from scratch
  // with the public kernels, and its results the reference's.
  const int w = 96, h = 72;
  const SegmenterParams p;
  FloorSegmenter seg(w, h, p);
  ReferenceSegmenter ref(w, h, p);
  Plane mask(w, h), conf(w, h), rmask(w, h), rconf(w, h), expected(w, h);
  const ImagePoint high[] = {{20, 30}, {70, 36}};
  const ImagePoint low[] = {{48, 60}};
  const ImagePoint outside[] = {{-40, 500}, {10, 2}, {200, 40}};
  const BaseLine line{{0, 50 * 16}, {95 * 16, 46 * 16}};
  struct Frame {
    bool safe;
    std::span<const ImagePoint> points;
    bool line;
  };
  const Frame frames[] = {{true, high, false}, {true, low, false},   {true, high, true},
                          {true, {}, false},   {false, high, false}, {true, outside, false},
                          {false, {}, false},  {true, low, false},   {false, low, true},
                          {true, high, false}};
  int i = 0;
  for (const Frame& f : frames) {
    const Scene s = make_scene(w, h, 70 + static_cast<unsigned>(i), i % 2 == 0);
    SeedInputs in;
    in.safe_region = f.safe;
    in.ground_points = f.points;
    if (f.line) in.sonar_base_line = line;
    const SegmentResult a =
        seg.segment(s.y.cview(), s.u.cview(), s.v.cview(), in, mask.view(), conf.view());
    const SegmentResult b = ref.segment(s.y, s.u, s.v, in, rmask, rconf);
    clear_plane(expected.view());
    if (f.safe) seed_safe_region(expected.view(), p.safe_region);
    const std::int32_t scale = std::max<std::int32_t>(1, h / p.line_scale_div);
    if (f.line) {
      seed_below_line(expected.view(), level_base_line(line), scale,
                      std::min(p.line_model_gain_q8, 256u));
    }
    seed_points(expected.view(), f.points, p.point_radius_px);
    if (f.line && p.line_model_gain_q8 < 256)
      seed_below_line(expected.view(), level_base_line(line), scale);
    const ConstPlaneView got = seg.seed_weights();
    for (int yy = 0; yy < h; ++yy)
      for (int x = 0; x < w; ++x)
        ASSERT_EQ(got.row(yy)[x], expected.at(x, yy)) << "frame " << i << " at " << x << "," << yy;
    EXPECT_EQ(a.model_valid, b.model_valid) << "frame " << i;
    EXPECT_EQ(a.floor_pixels, b.floor_pixels) << "frame " << i;
    EXPECT_EQ(a.seed_pixels, b.seed_pixels) << "frame " << i;
    ASSERT_EQ(mask.px, rmask.px) << "frame " << i;
    ASSERT_EQ(conf.px, rconf.px) << "frame " << i;
    ++i;
  }
}

TEST(DecalFiller, EqualsTheSession4FillOverFramesSizesAndSeeds) {
  // Exact: every field of the result and the mask, against session 4's pixel-by-pixel fill,
  // including oversized candidates (a small budget on some frames) and wrapping label ids.
  std::mt19937 rng(35);
  for (const auto& [w, h] : {std::pair{41, 29}, std::pair{64, 16}, std::pair{97, 33}}) {
    DecalFiller f(w, h);
    session4::DecalFiller g(w, h);
    for (int frame = 0; frame < 60; ++frame) {
      Plane y(w, h), u(w, h, 128), v(w, h, 128), mask(w, h);
      for (int yy = 0; yy < h; ++yy)
        for (int x = 0; x < w; ++x) {
          y.at(x, yy) = static_cast<std::uint8_t>(
              40 * (((x / 5) ^ (yy / 4) ^ static_cast<int>(rng() % 2)) % 4));
          u.at(x, yy) = static_cast<std::uint8_t>(120 + rng() % 24);
          mask.at(x, yy) = rng() % 100 < 45 ? 255 : 0;
        }
      DecalRule rule;
      rule.max_pixels = frame % 3 == 0 ? 20 : static_cast<std::uint32_t>(w * h);
      rule.min_enclosed_q8 = static_cast<std::uint32_t>(rng() % 257);
      rule.min_top_enclosed_q8 = static_cast<std::uint32_t>(rng() % 257);
      f.begin_frame();
      g.begin_frame();
      Plane got = mask, want = mask;
      for (int k = 0; k < 6; ++k) {
        const ImagePoint p{static_cast<int>(rng() % (w + 2)) - 1, static_cast<int>(rng() % h)};
        const DecalResult a = f.fill(y.cview(), u.cview(), v.cview(), p, rule, got.view());
        const DecalResult b = g.fill(y.cview(), u.cview(), v.cview(), p, rule, want.view());
        ASSERT_EQ(a.pixels, b.pixels) << "frame " << frame << " seed " << k;
        ASSERT_EQ(a.border, b.border);
        ASSERT_EQ(a.border_floor, b.border_floor);
        ASSERT_EQ(a.top, b.top);
        ASSERT_EQ(a.top_floor, b.top_floor);
        ASSERT_EQ(a.too_large, b.too_large);
        ASSERT_EQ(a.accepted, b.accepted);
        ASSERT_EQ(got.px, want.px) << "frame " << frame << " seed " << k;
      }
    }
  }
}

TEST(FloorSegmenter, TheMeanScoreRuleKeepsAGrainyFloorWhole) {
  // A floor with grain: a second, darker tone in 2 x 2 flecks over a fifth of it (Y 100
  // against 130, four luma bins away), rarer in the safe region (3%) than elsewhere, so its
  // own score is above zero (the seeds saw it) but under the threshold. Per pixel, the flecks that
  // touch make holes the 3 x 3 closing cannot mend; on the 3 x 3 mean of the scores they are floor.
  // The box above the floor (another colour) stays out either way.
  const int w = 160, h = 120;
  Scene s = make_scene(w, h, 11, false);
  std::mt19937 rng(4);
  std::bernoulli_distribution fleck(0.2), rare(0.03);
  for (int yy = h * 2 / 5; yy + 1 < h; yy += 2)
    for (int x = 0; x + 1 < w; x += 2) {
      if (!(yy < h * 3 / 4 ? fleck(rng) : rare(rng)) || s.truth.at(x, yy) == 0) continue;
      for (int dy = 0; dy < 2; ++dy)
        for (int dx = 0; dx < 2; ++dx)
          s.y.at(x + dx, yy + dy) = static_cast<std::uint8_t>(s.y.at(x + dx, yy + dy) - 30);
    }
  double got[2] = {0, 0};
  for (const int box : {0, 1}) {
    SegmenterParams p;
    p.score_box_radius = box;
    p.model.luma_widen_bins = 0;  // the box rule alone (the widened luma mends flecks too)
    FloorSegmenter seg(w, h, p);
    Plane mask(w, h), conf(w, h);
    const SegmentResult r =
        seg.segment(s.y.cview(), s.u.cview(), s.v.cview(), SeedInputs{}, mask.view(), conf.view());
    ASSERT_TRUE(r.model_valid);
    got[box] = iou(mask, s.truth);
    for (int yy = h / 2 + 2; yy < h * 3 / 4 - 2; ++yy)
      for (int x = w / 2 + 2; x < w * 3 / 4 - 2; ++x)
        ASSERT_EQ(mask.at(x, yy), 0) << "box " << box << " at " << x << "," << yy;
  }
  EXPECT_GT(got[1], 0.96) << "per pixel " << got[0];
  EXPECT_GT(got[1], got[0] + 0.05);
}

TEST(FloorSegmenter, TheMeanScoreRuleLeavesAnObstaclesBaseWhereItIs) {
  // The distance to an obstacle is measured from its lowest row in the mask (the visual
  // sonar): the 3 x 3 mean must not move it. Without the own-score rule the blue box lost
  // its bottom row (3 of 9 neighbours floor: mean 85 >= 48), one row nearer the horizon,
  // 190 mm too far at 4 m.
  const int w = 160, h = 120;
  const Scene s = make_scene(w, h, 12, false);
  SegmenterParams p;
  FloorSegmenter seg(w, h, p);
  Plane mask(w, h), conf(w, h);
  const SegmentResult r =
      seg.segment(s.y.cview(), s.u.cview(), s.v.cview(), SeedInputs{}, mask.view(), conf.view());
  ASSERT_TRUE(r.model_valid);
  int checked = 0;
  for (int x = w / 2 + 3; x < w * 3 / 4 - 3; ++x) {
    int truth_base = -1, mask_base = -1;
    for (int yy = h - 1; yy >= h / 2 && (truth_base < 0 || mask_base < 0); --yy) {
      if (truth_base < 0 && s.truth.at(x, yy) == 0) truth_base = yy;
      if (mask_base < 0 && mask.at(x, yy) == 0) mask_base = yy;
    }
    EXPECT_EQ(mask_base, truth_base) << "column " << x;
    ++checked;
  }
  EXPECT_GT(checked, 30);
}

// A 160 x 120 scene whose wall (rows 0 .. 47) has the floor's colour.
Scene floor_coloured_wall_scene() {
  Scene s = make_scene(160, 120, 6, false);
  for (int yy = 0; yy < 48; ++yy)
    for (int x = 0; x < 160; ++x) {
      s.y.at(x, yy) = s.y.at(x, 100);
      s.u.at(x, yy) = s.u.at(x, 100);
      s.v.at(x, yy) = s.v.at(x, 100);
    }
  return s;
}

TEST(FloorSegmenter, AnObstacleBandRemovesFloorColouredObstacleAboveItsBase) {
  // The wall is floor-coloured here: appearance alone calls it floor, the echo does not.
  Scene s = floor_coloured_wall_scene();
  Plane mask(160, 120), conf(160, 120);
  FloorSegmenter seg(160, 120);
  seg.segment(s.y.cview(), s.u.cview(), s.v.cview(), SeedInputs{}, mask.view(), conf.view());
  EXPECT_EQ(mask.at(20, 20), 255) << "without the band the floor-coloured wall reads as floor";
  SeedInputs in;
  const ObstacleBand echoes[] = {ObstacleBand{{{0, 48 * 16}, {159 * 16, 48 * 16}}, 0, 159 * 16}};
  in.echo_bands = echoes;
  seg.reset();
  seg.segment(s.y.cview(), s.u.cview(), s.v.cview(), in, mask.view(), conf.view());
  EXPECT_EQ(mask.at(20, 20), 0);
  EXPECT_EQ(mask.at(20, 100), 255);
}

TEST(FloorSegmenter, AnEchoBandTheMaskExplainsLeavesTheFloorBesideTheObstacle) {
  // make_scene's box (columns 81..119, rows 61..89) stands in a cone over columns 60..140
  // whose echo puts the obstacle's base at row 92: the mask shows it, so the floor beside it
  // in the cone stays floor. The same cone over a floor-coloured box clears (the band is
  // all the robot knows of it).
  const ObstacleBand echoes[] = {
      ObstacleBand{{{0, 92 * 16}, {159 * 16, 92 * 16}}, 60 * 16, 140 * 16}};
  SeedInputs in;
  in.echo_bands = echoes;
  Plane mask(160, 120), conf(160, 120);
  {
    const Scene s = make_scene(160, 120, 6, false);
    FloorSegmenter seg(160, 120);
    seg.segment(s.y.cview(), s.u.cview(), s.v.cview(), in, mask.view(), conf.view());
    EXPECT_EQ(mask.at(100, 75), 0) << "the box";
    EXPECT_EQ(mask.at(66, 75), 255) << "floor beside the box, above the echo's line";
    EXPECT_EQ(mask.at(132, 75), 255);
    SegmenterParams always;
    always.echo_explain_min_columns = 0;  // the old rule: every echo band clears
    FloorSegmenter old(160, 120, always);
    old.segment(s.y.cview(), s.u.cview(), s.v.cview(), in, mask.view(), conf.view());
    EXPECT_EQ(mask.at(66, 75), 0) << "the test must tell the rules apart";
  }
  {
    Scene s = make_scene(160, 120, 6, false);
    for (int yy = 61; yy < 90; ++yy)
      for (int x = 81; x < 120; ++x) {
        s.y.at(x, yy) = s.y.at(x, 100);
        s.u.at(x, yy) = s.u.at(x, 100);
        s.v.at(x, yy) = s.v.at(x, 100);
      }
    FloorSegmenter seg(160, 120);
    seg.segment(s.y.cview(), s.u.cview(), s.v.cview(), SeedInputs{}, mask.view(), conf.view());
    ASSERT_EQ(mask.at(100, 75), 255) << "without the band the floor-coloured box reads as floor";
    seg.reset();
    seg.segment(s.y.cview(), s.u.cview(), s.v.cview(), in, mask.view(), conf.view());
    EXPECT_EQ(mask.at(100, 75), 0) << "unexplained echo: the band clears the cone";
    EXPECT_EQ(mask.at(66, 75), 0);
    EXPECT_EQ(mask.at(30, 75), 255) << "outside the cone";
    EXPECT_EQ(mask.at(100, 100), 255) << "below the line";
  }
}

TEST(FloorSegmenter, ExtraBandsClearAboveTheirLinesLikeTheObstacleBand) {
  // The seed lane's horizon band (SeedInputs::bands): over every column, nothing above it.
  Scene s = floor_coloured_wall_scene();
  Plane mask(160, 120), conf(160, 120);
  FloorSegmenter seg(160, 120);
  seg.segment(s.y.cview(), s.u.cview(), s.v.cview(), SeedInputs{}, mask.view(), conf.view());
  ASSERT_EQ(mask.at(150, 20), 255) << "without a band the floor-coloured wall reads as floor";
  const ObstacleBand bands[] = {
      ObstacleBand{{{-100 * 16, 30 * 16}, {300 * 16, 30 * 16}}, -4096 * 16, 8192 * 16}};
  SeedInputs in;
  in.bands = bands;
  seg.reset();
  seg.segment(s.y.cview(), s.u.cview(), s.v.cview(), in, mask.view(), conf.view());
  const int margin = seg.params().band_margin_px;
  for (int x = 0; x < 160; ++x) {
    for (int yy = 0; yy < 30 - margin; ++yy) ASSERT_EQ(mask.at(x, yy), 0) << x << "," << yy;
  }
  EXPECT_EQ(mask.at(150, 40), 255);  // below the band the wall still reads as floor
  EXPECT_EQ(mask.at(20, 100), 255);
}

TEST(FloorSegmenter, FeatureBandsClearAboveTheirLinesInTheirColumnsOnly) {
  // The motion lane's obstacle features (SeedInputs::feature_bands): a floor-coloured wall
  // reads as floor, but a feature on it clears its columns above the floor under it.
  Scene s = floor_coloured_wall_scene();
  Plane mask(160, 120), conf(160, 120);
  FloorSegmenter seg(160, 120);
  seg.segment(s.y.cview(), s.u.cview(), s.v.cview(), SeedInputs{}, mask.view(), conf.view());
  ASSERT_EQ(mask.at(150, 20), 255) << "without a band the floor-coloured wall reads as floor";
  ASSERT_EQ(mask.at(60, 20), 255);
  const ObstacleBand feature[] = {
      ObstacleBand{{{147 * 16, 30 * 16}, {153 * 16, 30 * 16}}, 147 * 16, 153 * 16}};
  SeedInputs in;
  in.feature_bands = feature;
  seg.reset();
  seg.segment(s.y.cview(), s.u.cview(), s.v.cview(), in, mask.view(), conf.view());
  const int margin = seg.params().band_margin_px;
  for (int x = 147; x <= 153; ++x) {
    for (int yy = 0; yy < 30 - margin; ++yy) ASSERT_EQ(mask.at(x, yy), 0) << x << "," << yy;
  }
  EXPECT_EQ(mask.at(145, 20), 255) << "beside the band's columns";
  EXPECT_EQ(mask.at(60, 20), 255);
  EXPECT_EQ(mask.at(150, 40), 255) << "below its line";
}

// ---- the slow seed memory (floor_model.hpp SeedMemory) --------------------------------

TEST(SeedMemory, IsTheDecayingMeanOfTheSeedDistributionsWithinFiveQ16Steps) {
  // M = (1 - beta) M + beta F per frame, beta = 1/8, against the same in double. Each step
  // adds F's flooring (normalise_q16, < 1) times beta and the blend's rounding (<= 1/2), and
  // the older error decays by 7/8 a frame: |error| < (1/8 + 1/2) * 8 = 5 Q16 steps.
  SeedMemory mem;
  std::vector<double> ref_c(kChromaBins), ref_l(kLumaBins);
  for (unsigned frame = 0; frame < 40; ++frame) {
    const FloorHistogram h = random_histogram(100 + frame);
    update_seed_memory(mem, h, 3);
    for (std::size_t i = 0; i < ref_c.size(); ++i) {
      const double f = 65536.0 * h.chroma[i] / static_cast<double>(h.total);
      ref_c[i] = frame == 0 ? f : ref_c[i] + (f - ref_c[i]) / 8;
    }
    for (std::size_t i = 0; i < ref_l.size(); ++i) {
      const double f = 65536.0 * h.luma[i] / static_cast<double>(h.total);
      ref_l[i] = frame == 0 ? f : ref_l[i] + (f - ref_l[i]) / 8;
    }
    ASSERT_TRUE(mem.valid);
    for (std::size_t i = 0; i < ref_c.size(); ++i)
      ASSERT_NEAR(mem.chroma[i], ref_c[i], 5.0) << "frame " << frame << " chroma bin " << i;
    for (std::size_t i = 0; i < ref_l.size(); ++i)
      ASSERT_NEAR(mem.luma[i], ref_l[i], 5.0) << "frame " << frame << " luma bin " << i;
  }
  mem.clear();
  EXPECT_FALSE(mem.valid);
}

TEST(SeedMemory, RaisesEachBinOfTheBlendToItsWeightedMemory) {
  // F_n = max(alpha F_c + (1 - alpha) F_p, g M) bin by bin; the memory never stands in for
  // untrusted seeds (recall alone then).
  const FloorHistogram cur = random_histogram(7), prev = random_histogram(8);
  SeedMemory mem;
  update_seed_memory(mem, random_histogram(9), 3);
  FloorModelParams p;
  FloorModel plain, with;
  ASSERT_TRUE(plain.update(cur, &prev, p));
  ASSERT_TRUE(with.update(cur, &prev, p, &mem));
  int raised = 0;
  for (std::size_t i = 0; i < kChromaBins; ++i) {
    const std::uint32_t gm = (p.memory_gain_q8 * mem.chroma[i] + 128) >> 8;
    ASSERT_EQ(with.chroma_q16()[i], std::max(plain.chroma_q16()[i], gm)) << i;
    raised += gm > plain.chroma_q16()[i] ? 1 : 0;
  }
  for (std::size_t i = 0; i < kLumaBins; ++i) {
    const std::uint32_t gm = (p.memory_gain_q8 * mem.luma[i] + 128) >> 8;
    ASSERT_EQ(with.luma_q16()[i], std::max(plain.luma_q16()[i], gm)) << i;
  }
  EXPECT_GT(raised, 0) << "the test histograms must differ somewhere";
  FloorHistogram few;
  few.total = 1;
  ASSERT_TRUE(plain.update(few, &prev, p));
  ASSERT_TRUE(with.update(few, &prev, p, &mem));
  EXPECT_EQ(with.luma_q16(), plain.luma_q16());
  EXPECT_EQ(with.chroma_q16(), plain.chroma_q16());
}

// A floor of square tiles of one hue in two tones (the second darker, as the simulator's
// tiles floor: the first scaled by 0.55-0.85), whole image; with full_a_bottom the rows of
// the safe region are tone A only (the robot drove onto a run of A tiles).
Scene two_tone_floor(int w, int h, int shift, bool full_a_bottom) {
  Scene s(w, h);
  std::mt19937 rng(static_cast<unsigned>(shift) + 1);
  std::uniform_int_distribution<int> n(-3, 3);
  const int bottom = h - safe_region_rows(h, SafeRegion{});
  for (int yy = 0; yy < h; ++yy)
    for (int x = 0; x < w; ++x) {
      const bool b =
          !(full_a_bottom && yy >= bottom - 2) && (((x + shift) / 16 + yy / 16) % 2 == 1);
      s.y.at(x, yy) = static_cast<std::uint8_t>((b ? 96 : 160) + n(rng));
      s.u.at(x, yy) = static_cast<std::uint8_t>(104 + n(rng) / 3);
      s.v.at(x, yy) = static_cast<std::uint8_t>(150 + n(rng) / 3);
      s.truth.at(x, yy) = b ? 255 : 0;  // here: the B tiles
    }
  return s;
}

// Share of the B tiles above the safe region marked floor.
double b_tiles_floor(const Scene& s, const Plane& mask) {
  const int bottom = s.h - safe_region_rows(s.h, SafeRegion{}) - 2;
  std::size_t n = 0, f = 0;
  for (int yy = 0; yy < bottom; ++yy)
    for (int x = 0; x < s.w; ++x)
      if (s.truth.at(x, yy)) {
        ++n;
        f += mask.at(x, yy) ? 1 : 0;
      }
  return n == 0 ? 0.0 : static_cast<double>(f) / static_cast<double>(n);
}

TEST(FloorSegmenter, ASecondFloorToneTheSafeRegionSawAFewFramesAgoStaysFloor) {
  // Four frames with both tones in the safe region, then two with tone A alone in it.
  // The recall term alone (eq. 5's F_p, the previous final floor) drops tone B at once and
  // never gets it back (what is left, ~22%, is the box mean's rim next to the A tiles); the
  // seed memory keeps it (at beta 1/8 and gain 1/2, for two frames here: tone B's memory
  // halves in five). After reset() the memory is gone too.
  constexpr int kW = 160, kH = 120;
  Plane mask(kW, kH), conf(kW, kH);
  for (const int shift : {3, 0}) {
    SegmenterParams p;
    p.seed_memory_shift = shift;
    // At the threshold the memory was made at (48), where the recall alone loses tone B here
    // (at 32 its recall share keeps it even without the memory; the default is 40 since).
    p.model.score_threshold = 48;
    FloorSegmenter seg(kW, kH, p);
    for (int frame = 0; frame < 6; ++frame) {
      const Scene s = two_tone_floor(kW, kH, frame * 4, frame >= 4);
      const SegmentResult r = seg.segment(s.y.cview(), s.u.cview(), s.v.cview(), SeedInputs{},
                                          mask.view(), conf.view());
      ASSERT_TRUE(r.model_valid);
      const double share = b_tiles_floor(s, mask);
      if (frame < 4 || shift > 0) {
        EXPECT_GE(share, 0.9) << "memory shift " << shift << " frame " << frame;
      } else {
        EXPECT_LE(share, 0.4) << "without the memory tone B should be lost, frame " << frame;
      }
    }
    if (shift == 0) continue;
    seg.reset();
    const Scene s = two_tone_floor(kW, kH, 0, true);
    seg.segment(s.y.cview(), s.u.cview(), s.v.cview(), SeedInputs{}, mask.view(), conf.view());
    EXPECT_LE(b_tiles_floor(s, mask), 0.4) << "reset() forgets the memory";
  }
}

// ---- wrong ground points over many frames -------------------------------------------------

// The wall above the horizon (row 48), a far floor tone (rows 48-77: greenish grey, little
// noise, never in the safe region) and the near textured floor of make_scene() below it.
// With box, a uniform blue box face from the horizon to row 90, columns 80-119, against the
// wall (what a wrong ground point would be tracked onto).
Scene far_tone_scene(int w, int h, unsigned seed, bool box) {
  Scene s = make_scene(w, h, seed, false);
  std::mt19937 rng(seed + 100);
  std::uniform_int_distribution<int> n(-2, 2);
  const int horizon = h * 2 / 5;
  for (int yy = horizon; yy < h; ++yy)
    for (int x = 0; x < w; ++x) {
      if (box && yy < 90 && x >= 80 && x < 120) {
        s.y.at(x, yy) = static_cast<std::uint8_t>(80 + n(rng) / 2);
        s.u.at(x, yy) = 170;
        s.v.at(x, yy) = 110;
        s.truth.at(x, yy) = 0;
      } else if (yy < 78) {
        s.y.at(x, yy) = static_cast<std::uint8_t>(100 + n(rng));
        s.u.at(x, yy) = static_cast<std::uint8_t>(140 + n(rng) / 2);
        s.v.at(x, yy) = static_cast<std::uint8_t>(116 + n(rng) / 2);
        s.truth.at(x, yy) = 255;
      }
    }
  return s;
}

double share_floor(const Plane& mask, int x0, int x1, int y0, int y1) {
  int n = 0, f = 0;
  for (int yy = y0; yy < y1; ++yy)
    for (int x = x0; x < x1; ++x) {
      ++n;
      f += mask.at(x, yy) != 0 ? 1 : 0;
    }
  return n == 0 ? 0.0 : static_cast<double>(f) / n;
}

// The make_scene() floor at the bottom and, from the horizon down to row 70, a covering of
// another colour over the whole width: planks 6 columns wide whose luma steps by 12 from one
// to the next (a texture the decal fill's tolerance cannot follow), and too large for it
// (3520 pixels, 18% of the image, against fill_max_q8's 10%).
Scene covering_scene(unsigned seed) {
  Scene s = make_scene(160, 120, seed, false);
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> n(-3, 3);
  for (int yy = 120 * 2 / 5; yy < 70; ++yy)
    for (int x = 0; x < 160; ++x) {
      s.y.at(x, yy) = static_cast<std::uint8_t>(170 + 12 * ((x / 6) % 3) + n(rng));
      s.u.at(x, yy) = static_cast<std::uint8_t>(138 + n(rng));
      s.v.at(x, yy) = static_cast<std::uint8_t>(112 + n(rng));
      s.truth.at(x, yy) = 255;
    }
  return s;
}

TEST(FloorSegmenter, ACoveringOfAnotherColourIsFloorWhereThreeGroundPointsAgree) {
  // Gittoes & Green III.B-C: the regions around the ground features are the reference
  // area. Three points on the covering make it floor; two (below the support), or the
  // mode switched off, leave it obstacle; the brown floor is floor throughout.
  const ImagePoint three[] = {{30, 55}, {80, 60}, {131, 52}};
  for (const auto& [points, min_support, floor] : std::initializer_list<std::tuple<int, int, bool>>{
           {3, 3, true}, {2, 3, false}, {3, 0, false}, {2, 2, true}}) {
    SegmenterParams p;
    p.point_mode_min_support = min_support;
    FloorSegmenter seg(160, 120, p);
    Plane mask(160, 120), conf(160, 120);
    const Scene s = covering_scene(9);
    SeedInputs in;
    in.ground_points = std::span<const ImagePoint>(three, static_cast<std::size_t>(points));
    ASSERT_TRUE(seg.segment(s.y.cview(), s.u.cview(), s.v.cview(), in, mask.view(), conf.view())
                    .model_valid);
    const double covering = share_floor(mask, 0, 160, 50, 68);
    if (floor) {
      EXPECT_GE(covering, 0.9) << points << " points, support " << min_support;
      EXPECT_TRUE(seg.model().point_mode());
    } else {
      EXPECT_LE(covering, 0.1) << points << " points, support " << min_support;
    }
    EXPECT_GE(share_floor(mask, 0, 160, 72, 120) - share_floor(s.truth, 0, 160, 72, 120), -0.02)
        << points << " points, support " << min_support;
  }
}

TEST(FloorSegmenter, ObstacleFeaturesVetoTheirColourUnlessTheFloorShowsIt) {
  // The covering's colour is floor through three ground points (the test above). Obstacle
  // features on a colour the geometric seeds never show join the negative sample
  // (negative_model.hpp) and veto it, the points' mode notwithstanding; on the floor's own
  // colour (a floor-coloured obstacle) they veto nothing (likelihood ratio near 1).
  const ImagePoint three[] = {{30, 55}, {80, 60}, {131, 52}};
  const ImagePoint on_covering[] = {{20, 52}, {60, 58}, {100, 54}, {140, 60}};
  const ImagePoint on_floor[] = {{20, 100}, {60, 104}, {100, 98}, {140, 108}};
  for (const auto& [obstacles, option, covering_floor] :
       std::initializer_list<std::tuple<std::span<const ImagePoint>, bool, bool>>{
           {{}, true, true},
           {on_covering, true, false},
           {on_covering, false, true},
           {on_floor, true, true}}) {
    SegmenterParams p;
    p.negative_obstacle_points = option;
    FloorSegmenter seg(160, 120, p);
    Plane mask(160, 120), conf(160, 120);
    const Scene s = covering_scene(9);
    SeedInputs in;
    in.ground_points = three;
    in.obstacle_points = obstacles;
    ASSERT_TRUE(seg.segment(s.y.cview(), s.u.cview(), s.v.cview(), in, mask.view(), conf.view())
                    .model_valid);
    const double covering = share_floor(mask, 0, 160, 50, 68);
    if (covering_floor)
      EXPECT_GE(covering, 0.9) << obstacles.size() << " obstacle points, option " << option;
    else
      EXPECT_LE(covering, 0.1) << obstacles.size() << " obstacle points";
    EXPECT_GE(share_floor(mask, 0, 80, 92, 120), 0.95) << "the floor beside the box";
  }
}

TEST(FloorSegmenter, ThePointModeIsBitIdenticalToTheReferenceOverFrames) {
  // Exact against the reference composition over frames whose points agree on the
  // covering, on the box, and not at all; the covering is floor when three agree.
  const SegmenterParams p;
  FloorSegmenter seg(160, 120, p);
  ReferenceSegmenter ref(160, 120, p);
  Plane mask(160, 120), conf(160, 120), rmask(160, 120), rconf(160, 120);
  const ImagePoint on_covering[] = {{30, 55}, {80, 60}, {131, 52}, {100, 100}};
  const ImagePoint on_box[] = {{90, 70}, {100, 75}, {110, 80}};
  const ImagePoint apart[] = {{30, 55}, {100, 75}, {20, 110}};
  const std::span<const ImagePoint> frames[] = {on_covering, on_box, apart, on_covering, {}};
  for (int frame = 0; frame < 5; ++frame) {
    const Scene s = covering_scene(20 + static_cast<unsigned>(frame));
    SeedInputs in;
    in.ground_points = frames[frame];
    const SegmentResult a =
        seg.segment(s.y.cview(), s.u.cview(), s.v.cview(), in, mask.view(), conf.view());
    const SegmentResult b = ref.segment(s.y, s.u, s.v, in, rmask, rconf);
    EXPECT_EQ(a.floor_pixels, b.floor_pixels) << "frame " << frame;
    ASSERT_EQ(mask.px, rmask.px) << "frame " << frame;
    ASSERT_EQ(conf.px, rconf.px) << "frame " << frame;
    EXPECT_EQ(seg.model().point_mode(), frame <= 1 || frame == 3) << "frame " << frame;
  }
}

TEST(FloorSegmenter, TwoWrongGroundPointsAFrameOnABoxFaceNeverMakeItFloor) {
  // Two points a frame on the box's face (inside it, where its colour is uniform: a stale
  // or mistracked feature) for 40 frames. The decal rule rejects the face (the wall is
  // above it) and the points weigh the first mode of the model only when the geometric
  // seeds cannot make one (floor_segmenter.cpp step 1); their own mode needs three that
  // agree (SegmenterParams::point_mode_min_support), so nothing they say builds up over the
  // frames. Any rule
  // that lets the points' colours into the model over time must keep this: session 6
  // tried one (three agreeing points a frame for two frames, decay 1/2) that did, and with
  // its threshold at 48 instead of 80 the box became floor from the fifth frame.
  constexpr int kW = 160, kH = 120;
  FloorSegmenter seg(kW, kH);
  Plane mask(kW, kH), conf(kW, kH);
  for (int frame = 0; frame < 40; ++frame) {
    const Scene s = far_tone_scene(kW, kH, 300 + static_cast<unsigned>(frame), true);
    const ImagePoint on_box[] = {{84 + (frame * 7) % 32, 52 + (frame * 5) % 34},
                                 {115 - (frame * 3) % 30, 86 - (frame * 11) % 30}};
    SeedInputs in;
    in.ground_points = on_box;
    ASSERT_TRUE(seg.segment(s.y.cview(), s.u.cview(), s.v.cview(), in, mask.view(), conf.view())
                    .model_valid);
    EXPECT_EQ(share_floor(mask, 80, 120, 48, 90), 0.0) << "frame " << frame;
  }
}

}  // namespace
}  // namespace ge::vision
