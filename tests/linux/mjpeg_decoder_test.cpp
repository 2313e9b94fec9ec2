// LibjpegMjpegDecoder: MJPEG frames encoded here with libjpeg, decoded into YUYV without
// allocating, against libjpeg's own decode; corrupt input as values, never a crash. vivid
// offers no MJPEG format (its module has no MJPG fourcc), so V4l2Camera's MJPEG path is
// tested here at the byte level through unpack_frame(), the function capture() runs on each
// dequeued buffer.

#include "hal/linux/libjpeg_mjpeg_decoder.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <memory>
#include <ostream>
#include <vector>

#include "hal/linux/v4l2_camera.hpp"
#include "tests/linux/jpeg_test_codec.hpp"
#include "tests/support/alloc_guard.hpp"

namespace ge::hal::linux_hal {
namespace {

using core::ErrorCode;
using test::JpegEncodeOptions;
using ::testing::HasSubstr;

constexpr std::uint32_t kW = 160;
constexpr std::uint32_t kH = 120;

std::vector<std::uint8_t> jpeg_of(std::uint32_t w, std::uint32_t h, JpegEncodeOptions o = {},
                                  std::uint32_t seed = 0) {
  const std::vector<std::uint8_t> yuyv = test::test_yuyv(w, h, seed);
  return test::encode_yuyv_jpeg(yuyv, w, h, o);
}

struct Sampling {
  const char* name;
  JpegEncodeOptions options;
};

void PrintTo(const Sampling& s, std::ostream* os) {
  *os << s.name;
}

class MjpegSampling : public ::testing::TestWithParam<Sampling> {};

TEST_P(MjpegSampling, DecodesExactlyWhatLibjpegItselfDecodes) {
  const std::vector<std::uint8_t> jpeg = jpeg_of(kW, kH, GetParam().options);
  LibjpegMjpegDecoder dec;
  ASSERT_TRUE(dec.prepare(kW, kH).ok());
  std::vector<std::uint8_t> out(kW * kH * 2);
  const core::Status s = dec.decode(jpeg, out);
  ASSERT_TRUE(s.ok()) << s.error().message;
  // Same library, same settings: the arena must not change a single byte.
  EXPECT_EQ(out, test::reference_decode_yuyv(jpeg));
  EXPECT_EQ(dec.counters().frames, 1u);
}

INSTANTIATE_TEST_SUITE_P(Samplings, MjpegSampling,
                         ::testing::Values(Sampling{"yuv422", {90, 2, 1, false, false}},
                                           Sampling{"yuv420", {90, 2, 2, false, false}},
                                           Sampling{"yuv444", {90, 1, 1, false, false}},
                                           Sampling{"grey", {90, 1, 1, true, false}}),
                         [](const ::testing::TestParamInfo<Sampling>& i) {
                           return std::string(i.param.name);
                         });

TEST(LibjpegMjpegDecoder, DecodesCloseToTheSourcePicture) {
  // Tolerance: quality 95, 4:2:2 as encoded from the YUYV source (no chroma loss beyond the
  // DCT's), so only quantisation error is left: mean |error| <= 1.5 and max <= 16 levels.
  const std::vector<std::uint8_t> src = test::test_yuyv(kW, kH, 3);
  const std::vector<std::uint8_t> jpeg = test::encode_yuyv_jpeg(src, kW, kH, {95, 2, 1});
  LibjpegMjpegDecoder dec;
  ASSERT_TRUE(dec.prepare(kW, kH).ok());
  std::vector<std::uint8_t> out(src.size());
  ASSERT_TRUE(dec.decode(jpeg, out).ok());
  long total = 0;
  int worst = 0;
  for (std::size_t i = 0; i < src.size(); ++i) {
    const int d = std::abs(int{src[i]} - int{out[i]});
    total += d;
    worst = std::max(worst, d);
  }
  const double mean = static_cast<double>(total) / static_cast<double>(src.size());
  EXPECT_LE(mean, 1.5);
  EXPECT_LE(worst, 16);
}

TEST(LibjpegMjpegDecoder, AllocatesNothingOverManyFramesGoodOrCorrupt) {
  std::vector<std::vector<std::uint8_t>> frames;
  for (std::uint32_t k = 0; k < 4; ++k) frames.push_back(jpeg_of(kW, kH, {}, k));
  std::vector<std::uint8_t> truncated(frames[0].begin(), frames[0].begin() + 600);
  std::vector<std::uint8_t> garbage(900);
  for (std::size_t i = 0; i < garbage.size(); ++i) garbage[i] = static_cast<std::uint8_t>(i * 37);
  garbage[0] = 0xFF;  // a JPEG's SOI, then nonsense
  garbage[1] = 0xD8;
  LibjpegMjpegDecoder dec;
  ASSERT_TRUE(dec.prepare(kW, kH).ok());
  std::vector<std::uint8_t> out(kW * kH * 2);
  ASSERT_TRUE(dec.decode(frames[0], out).ok());  // first frame fills libjpeg's tables
  int bad = 0;
  test::expect_no_allocations(
      [&] {
        for (int n = 0; n < 200; ++n) {
          if (!dec.decode(frames[static_cast<std::size_t>(n) % frames.size()], out).ok()) ++bad;
          if (n % 50 == 0) {
            if (dec.decode(truncated, out).ok()) ++bad;
            if (dec.decode(garbage, out).ok()) ++bad;
          }
        }
      },
      "MJPEG decode");
  EXPECT_EQ(bad, 0);
  EXPECT_EQ(dec.counters().frames, 201u);
  EXPECT_EQ(dec.counters().corrupt, 8u);
}

TEST(LibjpegMjpegDecoder, ATruncatedFrameIsCorruptAndTheNextFrameDecodes) {
  const std::vector<std::uint8_t> jpeg = jpeg_of(kW, kH);
  LibjpegMjpegDecoder dec;
  ASSERT_TRUE(dec.prepare(kW, kH).ok());
  std::vector<std::uint8_t> out(kW * kH * 2);
  const std::vector<std::uint8_t> half(jpeg.begin(), jpeg.begin() + jpeg.size() / 2);
  const core::Status s = dec.decode(half, out);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, ErrorCode::kBadData);
  EXPECT_THAT(s.error().message, HasSubstr("corrupt MJPEG frame"));
  EXPECT_THAT(s.error().message, HasSubstr("Premature end of JPEG file"));
  ASSERT_TRUE(dec.decode(jpeg, out).ok());
  EXPECT_EQ(out, test::reference_decode_yuyv(jpeg));
  EXPECT_EQ(dec.counters().corrupt, 1u);
}

TEST(LibjpegMjpegDecoder, GarbageIsCorruptWithLibjpegsReason) {
  LibjpegMjpegDecoder dec;
  ASSERT_TRUE(dec.prepare(kW, kH).ok());
  std::vector<std::uint8_t> out(kW * kH * 2);
  const std::vector<std::uint8_t> garbage{1, 2, 3, 4, 5, 6, 7, 8};
  const core::Status s = dec.decode(garbage, out);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, ErrorCode::kBadData);
  EXPECT_THAT(s.error().message, HasSubstr("Not a JPEG file"));
  const core::Status empty = dec.decode({}, out);
  EXPECT_EQ(empty.error().code, ErrorCode::kBadData);
}

TEST(LibjpegMjpegDecoder, FlippedEntropyBytesNeverCrashAndAreReportedOrDecoded) {
  const std::vector<std::uint8_t> jpeg = jpeg_of(kW, kH);
  LibjpegMjpegDecoder dec;
  ASSERT_TRUE(dec.prepare(kW, kH).ok());
  std::vector<std::uint8_t> out(kW * kH * 2);
  int rejected = 0;
  for (std::size_t pos = 0; pos < jpeg.size(); pos += 7) {
    std::vector<std::uint8_t> bad = jpeg;
    bad[pos] ^= 0x5A;
    const core::Status s = dec.decode(bad, out);
    if (!s.ok()) {
      ++rejected;
      EXPECT_TRUE(s.error().code == ErrorCode::kBadData || s.error().code == ErrorCode::kExhausted)
          << s.error().message;
    }
  }
  EXPECT_GT(rejected, 0);
  ASSERT_TRUE(dec.decode(jpeg, out).ok());  // still usable
}

TEST(LibjpegMjpegDecoder, AFrameOfAnotherSizeIsBadDataNamingBoth) {
  LibjpegMjpegDecoder dec;
  ASSERT_TRUE(dec.prepare(kW, kH).ok());
  std::vector<std::uint8_t> out(kW * kH * 2);
  const core::Status s = dec.decode(jpeg_of(64, 48), out);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, ErrorCode::kBadData);
  EXPECT_THAT(s.error().message, HasSubstr("64 x 48"));
  EXPECT_THAT(s.error().message, HasSubstr("160 x 120"));
}

TEST(LibjpegMjpegDecoder, AProgressiveFrameIsRefusedAsNotAnMjpegFrame) {
  LibjpegMjpegDecoder dec;
  ASSERT_TRUE(dec.prepare(kW, kH).ok());
  std::vector<std::uint8_t> out(kW * kH * 2);
  const core::Status s = dec.decode(jpeg_of(kW, kH, {90, 2, 1, false, true}), out);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, ErrorCode::kBadData);
  EXPECT_THAT(s.error().message, HasSubstr("progressive or multi-scan"));
  EXPECT_TRUE(dec.decode(jpeg_of(kW, kH), out).ok());
}

TEST(LibjpegMjpegDecoder, ImageArenaPeakIsWellBelowItsSize) {
  for (const auto& [w, h] : {std::pair{640u, 480u}, std::pair{1280u, 720u}}) {
    LibjpegMjpegDecoder dec;
    ASSERT_TRUE(dec.prepare(w, h).ok());
    std::vector<std::uint8_t> out(std::size_t{w} * h * 2);
    for (const JpegEncodeOptions& o :
         {JpegEncodeOptions{80, 2, 1}, JpegEncodeOptions{80, 2, 2}, JpegEncodeOptions{80, 1, 1},
          JpegEncodeOptions{80, 1, 1, true}}) {
      const core::Status s = dec.decode(jpeg_of(w, h, o), out);
      ASSERT_TRUE(s.ok()) << s.error().message;
    }
    EXPECT_LT(dec.image_arena_peak_bytes() * 2, dec.image_arena_bytes()) << w << " x " << h;
    EXPECT_LT(dec.permanent_arena_peak_bytes() * 2, dec.permanent_arena_bytes());
    RecordProperty("peak_" + std::to_string(w), std::to_string(dec.image_arena_peak_bytes()));
  }
}

TEST(LibjpegMjpegDecoder, DecodeBeforePrepareIsStoppedAndOddWidthsAreRefused) {
  LibjpegMjpegDecoder dec;
  std::vector<std::uint8_t> out(kW * kH * 2);
  EXPECT_EQ(dec.decode(jpeg_of(kW, kH), out).error().code, ErrorCode::kStopped);
  EXPECT_EQ(dec.prepare(161, 120).error().code, ErrorCode::kInvalidArgument);
  ASSERT_TRUE(dec.prepare(kW, kH).ok());
  std::vector<std::uint8_t> small(10);
  EXPECT_EQ(dec.decode(jpeg_of(kW, kH), small).error().code, ErrorCode::kInvalidArgument);
}

TEST(LibjpegMjpegDecoder, PrepareAgainForAnotherSize) {
  LibjpegMjpegDecoder dec;
  ASSERT_TRUE(dec.prepare(kW, kH).ok());
  std::vector<std::uint8_t> out(kW * kH * 2);
  ASSERT_TRUE(dec.decode(jpeg_of(kW, kH), out).ok());
  ASSERT_TRUE(dec.prepare(64, 48).ok());
  const std::vector<std::uint8_t> small = jpeg_of(64, 48);
  std::vector<std::uint8_t> out2(64 * 48 * 2);
  ASSERT_TRUE(dec.decode(small, out2).ok());
  EXPECT_EQ(out2, test::reference_decode_yuyv(small));
}

// --- the capture path's per-buffer step ------------------------------------------------------

TEST(V4l2UnpackFrame, AnMjpegBufferIsDecodedToYuyv) {
  auto dec = std::make_unique<LibjpegMjpegDecoder>();
  ASSERT_TRUE(dec->prepare(kW, kH).ok());
  const std::vector<std::uint8_t> jpeg = jpeg_of(kW, kH);
  std::vector<std::uint8_t> buffer = jpeg;  // a kernel buffer holds more than bytesused
  buffer.resize(jpeg.size() + 4096, 0xAB);
  std::vector<std::uint8_t> out(kW * kH * 2);
  const V4l2FrameLayout layout{PixelFormat::kMjpeg, kW, kH, 0};
  ASSERT_TRUE(unpack_frame(layout, std::span(buffer).first(jpeg.size()), dec.get(), out).ok());
  EXPECT_EQ(out, test::reference_decode_yuyv(jpeg));
  const core::Status empty = unpack_frame(layout, {}, dec.get(), out);
  EXPECT_EQ(empty.error().code, ErrorCode::kBadData);
  const core::Status none = unpack_frame(layout, jpeg, nullptr, out);
  EXPECT_EQ(none.error().code, ErrorCode::kNotSupported);
}

}  // namespace
}  // namespace ge::hal::linux_hal
