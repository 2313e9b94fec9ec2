// The second class of the floor model (host/vision/negative_model.hpp): the sample above a
// band against clear_above_band() (the same pixels), the veto against a double-precision
// likelihood ratio, and the segmenter's use of it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <random>
#include <vector>

#include "host/vision/floor_model.hpp"
#include "host/vision/floor_seeds.hpp"
#include "host/vision/floor_segmenter.hpp"
#include "host/vision/negative_model.hpp"

namespace ge::vision {
namespace {

ObstacleBand random_band(std::mt19937& rng, int w, int h) {
  std::uniform_int_distribution<int> col(-40 * 16, (w + 40) * 16), row(-10 * 16, (h + 10) * 16);
  ObstacleBand b;
  b.line = BaseLine{{col(rng), row(rng)}, {col(rng), row(rng)}};
  b.x0_q4 = col(rng);
  b.x1_q4 = col(rng);
  if (b.x0_q4 > b.x1_q4) std::swap(b.x0_q4, b.x1_q4);
  return b;
}

TEST(NegativeModel, TheRowLimitIsTheRowsClearAboveBandClears) {
  constexpr int w = 64, h = 48;
  std::mt19937 rng(5);
  std::vector<std::uint8_t> m(w * h);
  for (int trial = 0; trial < 300; ++trial) {
    const ObstacleBand b = random_band(rng, w, h);
    const int margin = trial % 5;
    std::fill(m.begin(), m.end(), std::uint8_t{255});
    clear_above_band(PlaneView{m.data(), w, h, w}, b, margin);
    const int x0 = std::max(0, b.x0_q4 >> 4), x1 = std::min(w - 1, -((-b.x1_q4) >> 4));
    for (int x = 0; x < w; ++x) {
      int cleared = 0;
      while (cleared < h && m[static_cast<std::size_t>(cleared * w + x)] == 0) ++cleared;
      const int expect = x >= x0 && x <= x1 ? band_row_limit(b, x, margin, h) : 0;
      ASSERT_EQ(cleared, expect) << "trial " << trial << " column " << x;
    }
  }
}

TEST(NegativeModel, TheSampleAboveABandIsTheClearedPixelsOnTheStepGrid) {
  constexpr int w = 64, h = 48;
  std::mt19937 rng(9);
  std::vector<std::uint16_t> codes(w * h);
  std::uniform_int_distribution<int> y(0, 255), c(0, 255);
  for (auto& k : codes) k = static_cast<std::uint16_t>(colour_code(y(rng), c(rng), c(rng)));
  const CodePlaneView view{codes.data(), w, h, w};
  std::vector<std::uint8_t> m(w * h);
  for (int trial = 0; trial < 100; ++trial) {
    const ObstacleBand b = random_band(rng, w, h);
    const int step = 1 + trial % 3;
    FloorHistogram got;
    accumulate_above_band(view, b, 2, got, step);
    std::fill(m.begin(), m.end(), std::uint8_t{255});
    clear_above_band(PlaneView{m.data(), w, h, w}, b, 2);
    FloorHistogram ref;
    for (int yy = 0; yy < h; yy += step)
      for (int x = 0; x < w; x += step) {
        const std::size_t i = static_cast<std::size_t>(yy * w + x);
        if (m[i] != 0) continue;
        ref.chroma[static_cast<std::size_t>(code_chroma_bin(codes[i]))] += 255;
        ref.luma[static_cast<std::size_t>(code_luma_bin(codes[i]))] += 255;
        ref.total += 255;
      }
    ASSERT_EQ(got.total, ref.total) << "trial " << trial;
    ASSERT_EQ(got.chroma, ref.chroma);
    ASSERT_EQ(got.luma, ref.luma);
  }
}

// A histogram of a few colours with the given weights.
FloorHistogram histogram(const std::vector<std::pair<int, std::uint32_t>>& code_weights) {
  FloorHistogram h;
  for (const auto& [code, wt] : code_weights) {
    h.chroma[static_cast<std::size_t>(code_chroma_bin(code))] += wt;
    h.luma[static_cast<std::size_t>(code_luma_bin(code))] += wt;
    h.total += wt;
  }
  return h;
}

TEST(NegativeModel, TheVetoIsTheLikelihoodRatioOfTheMarginals) {
  // Double-precision reference: veto when Nc Nl >= 1/16 and Nc Nl >= 8 Fc Fl (and the sample
  // holds at least rule.min_total), shares of the
  // model's Q16 distributions and of the negative sample. Tolerance: codes within 2% of a
  // threshold are not compared (the kernel's shares are Q16, truncated).
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> y(40, 230), c(60, 200);
  std::uniform_int_distribution<std::uint32_t> wt(255, 255 * 40);
  int vetoed_total = 0, compared = 0;
  for (int trial = 0; trial < 40; ++trial) {
    std::vector<std::pair<int, std::uint32_t>> floor, neg;
    for (int k = 0; k < 6; ++k) floor.push_back({colour_code(y(rng), c(rng), c(rng)), wt(rng)});
    for (int k = 0; k < 4; ++k) {
      // Some of the negative sample in the floor's colours, some in its own.
      const int code = k < 1 && trial % 2 == 0 ? floor[static_cast<std::size_t>(k)].first
                                               : colour_code(y(rng), c(rng), c(rng));
      neg.push_back({code, wt(rng)});
    }
    const FloorHistogram fh = histogram(floor), nh = histogram(neg);
    FloorModel model;
    ASSERT_TRUE(model.update(fh, nullptr, FloorModelParams{}));
    std::vector<std::uint8_t> before(model.code_scores(), model.code_scores() + kCodes);
    const NegativeRule rule;
    const std::uint32_t n = veto_codes(model, nh, rule);
    std::uint32_t changed = 0;
    for (int code = 0; code < kCodes; ++code) {
      const std::size_t ch = static_cast<std::size_t>(code_chroma_bin(code));
      const std::size_t lu = static_cast<std::size_t>(code_luma_bin(code));
      if (ch >= kChromaBins) continue;
      const double nn = static_cast<double>(nh.chroma[ch]) / static_cast<double>(nh.total) *
                        (static_cast<double>(nh.luma[lu]) / static_cast<double>(nh.total));
      const double ff = static_cast<double>(model.chroma_q16()[ch]) / 65536.0 *
                        (static_cast<double>(model.luma_q16()[lu]) / 65536.0);
      const double a = nn / (1.0 / 16), r = ff > 0 ? nn / (8 * ff) : 1e9;
      const bool veto = a >= 1 && r >= 1 && nh.total >= rule.min_total;
      const std::uint8_t now = model.score(code), was = before[static_cast<std::size_t>(code)];
      if (now != was) ++changed;
      if (std::abs(a - 1) < 0.02 || std::abs(r - 1) < 0.02) continue;
      ++compared;
      if (veto) {
        EXPECT_EQ(now, 0) << "trial " << trial << " code " << code;
        vetoed_total += was != 0 ? 1 : 0;
      } else {
        EXPECT_EQ(now, was) << "trial " << trial << " code " << code;
      }
    }
    EXPECT_EQ(n, changed);
  }
  EXPECT_GT(vetoed_total, 20) << "the trials must veto some scored codes";
  EXPECT_GT(compared, 1000);
}

// The veto as it was computed before the shares skipped empty chunks of bins (segspeed8):
// every bin's share, then the same products and comparisons. The kernel must agree exactly.
std::vector<std::uint8_t> veto_per_bin(const FloorModel& model, const FloorHistogram& neg,
                                       const NegativeRule& rule) {
  std::vector<std::uint8_t> scores(model.code_scores(), model.code_scores() + kCodes);
  if (!model.valid() || neg.total < rule.min_total || neg.total == 0) return scores;
  const std::uint64_t inv = (std::uint64_t{1} << 47) / neg.total;
  auto share = [&](std::uint64_t c) {
    return c == 0 ? 0U
                  : static_cast<std::uint32_t>(
                        std::min<std::uint64_t>(((c << 16) * inv) >> 47, 65535));
  };
  for (int l = 0; l < kLumaBins; ++l) {
    const std::uint32_t nl = share(neg.luma[static_cast<std::size_t>(l)]);
    if (static_cast<std::uint64_t>(nl) * 65535 < rule.min_joint_q32) continue;
    const std::uint32_t fl = std::min(model.luma_q16()[static_cast<std::size_t>(l)], 65535U);
    for (int j = 0; j < kChromaBins; ++j) {
      const std::uint32_t n = nl * share(neg.chroma[static_cast<std::size_t>(j)]);
      const std::uint32_t f =
          fl * std::min(model.chroma_q16()[static_cast<std::size_t>(j)], 65535U);
      if (n >= rule.min_joint_q32 && (n >> rule.ratio_shift) >= f)
        scores[static_cast<std::size_t>((l << kCodeChromaBits) | j)] = 0;
    }
  }
  return scores;
}

TEST(NegativeModel, TheVetoEqualsThePerBinArithmetic) {
  // Negative samples of a few colours (most 128-bin chunks empty) and of many (none empty).
  std::mt19937 rng(9);
  std::uint32_t vetoed = 0;
  for (int trial = 0; trial < 24; ++trial) {
    std::uniform_int_distribution<int> y(30, 230),
        c(trial % 3 == 0 ? 0 : 100, trial % 3 == 0 ? 255 : 150);
    std::vector<std::pair<int, std::uint32_t>> floor, neg;
    for (int k = 0; k < 6; ++k) floor.push_back({colour_code(y(rng), c(rng), c(rng)), 255 * 20});
    const int colours = trial % 3 == 0 ? 400 : 3;
    for (int k = 0; k < colours; ++k) {
      const int code = k == 0 ? floor[0].first : colour_code(y(rng), c(rng), c(rng));
      neg.push_back({code, 255 * (1 + static_cast<std::uint32_t>(rng() % 40))});
    }
    FloorModel model;
    ASSERT_TRUE(model.update(histogram(floor), nullptr, FloorModelParams{}));
    const FloorHistogram nh = histogram(neg);
    const NegativeRule rule;
    const std::vector<std::uint8_t> want = veto_per_bin(model, nh, rule);
    vetoed += veto_codes(model, nh, rule);
    ASSERT_TRUE(std::equal(want.begin(), want.end(), model.code_scores())) << "trial " << trial;
  }
  EXPECT_GT(vetoed, 0u) << "the trials must veto some scored codes";
}

TEST(NegativeModel, AFloorColouredObstacleVetoesNothing) {
  // The obstacle shows the floor's colours in the floor's proportions: ratio 1 everywhere.
  const std::vector<std::pair<int, std::uint32_t>> floor = {
      {colour_code(120, 110, 140), 255 * 300}, {colour_code(100, 112, 138), 255 * 200}};
  FloorModel model;
  ASSERT_TRUE(model.update(histogram(floor), nullptr, FloorModelParams{}));
  EXPECT_EQ(veto_codes(model, histogram(floor), NegativeRule{}), 0u);
  // A sample too small to trust vetoes nothing either.
  EXPECT_EQ(veto_codes(model, histogram({{colour_code(200, 60, 200), 255 * 10}}), NegativeRule{}),
            0u);
}

TEST(FloorSegmenter, TheNegativeModelTakesAFloorLikeWallOffTheFloor) {
  // Floor: grey-blue with a rarer second tone in stripes (the second tone is 1 pixel row in
  // 8, so the floor model scores it). The wall above row 40 is that second tone: appearance
  // alone calls it floor. Above the horizon band (row 20) it is known obstacle, and its
  // colour is far likelier there than on the floor: vetoed, the wall below the band too.
  constexpr int w = 160, h = 120;
  std::vector<std::uint8_t> y(w * h), u(w * h), v(w * h), mask(w * h), conf(w * h);
  for (int r = 0; r < h; ++r)
    for (int x = 0; x < w; ++x) {
      const bool second = r < 40 || r % 8 == 0;
      const std::size_t i = static_cast<std::size_t>(r * w + x);
      y[i] = second ? 150 : 110;
      u[i] = second ? 150 : 140;
      v[i] = second ? 110 : 118;
    }
  const ConstPlaneView yv(y.data(), w, h, w), uv(u.data(), w, h, w), vv(v.data(), w, h, w);
  const PlaneView mv{mask.data(), w, h, w}, cv{conf.data(), w, h, w};
  const ObstacleBand horizon[] = {ObstacleBand{{{0, 20 * 16}, {159 * 16, 20 * 16}}, 0, 159 * 16}};
  SeedInputs in;
  in.bands = horizon;
  SegmenterParams off;
  off.negative_model = false;
  FloorSegmenter without(w, h, off), with(w, h);
  without.segment(yv, uv, vv, in, mv, cv);
  EXPECT_EQ(mask[30 * w + 80], 255) << "without the veto the wall below the band is floor";
  EXPECT_EQ(mask[10 * w + 80], 0) << "the band itself clears above its line";
  with.segment(yv, uv, vv, in, mv, cv);
  EXPECT_EQ(mask[30 * w + 80], 0);
  EXPECT_EQ(mask[100 * w + 80], 255) << "the floor's main tone stays floor";
}

}  // namespace
}  // namespace ge::vision
