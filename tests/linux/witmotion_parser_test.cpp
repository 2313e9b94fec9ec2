// The WitMotion parser fed whole, fragmented, corrupted and interleaved byte streams.

#include "hal/linux/witmotion_parser.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace ge::hal::witmotion {
namespace {

std::vector<std::uint8_t> stream(std::initializer_list<Packet> packets) {
  std::vector<std::uint8_t> out;
  for (const Packet& p : packets) {
    const auto b = encode(p);
    out.insert(out.end(), b.begin(), b.end());
  }
  return out;
}

std::vector<Packet> parse(Parser& parser, const std::vector<std::uint8_t>& bytes) {
  std::vector<Packet> out;
  for (std::uint8_t b : bytes) {
    if (auto p = parser.push(b)) out.push_back(*p);
  }
  return out;
}

const Packet kAccel{kTypeAccel, {2048, -2048, 0x0155, 2500}};  // 1 g, -1 g, data holding 0x55
const Packet kGyro{kTypeGyro, {100, -200, 300, 2500}};
const Packet kAngle{kTypeAngle, {16384, -8192, 0x5555, 0}};

TEST(WitmotionParser, ChecksumIsTheLowByteOfTheSumOfTheFirstTenBytes) {
  const auto b = encode({kTypeAccel, {1, 2, 3, 4}});
  EXPECT_EQ(b[0], 0x55);
  EXPECT_EQ(b[1], 0x51);
  EXPECT_EQ(b[2], 1);
  EXPECT_EQ(b[3], 0);
  EXPECT_EQ(b[10], (0x55 + 0x51 + 1 + 2 + 3 + 4) & 0xFF);
}

TEST(WitmotionParser, DecodesPacketsSplitAtEveryPossiblePoint) {
  const auto bytes = stream({kAccel, kGyro, kAngle});
  for (std::size_t split = 0; split <= bytes.size(); ++split) {
    Parser parser;
    auto first = parse(parser, {bytes.begin(), bytes.begin() + static_cast<long>(split)});
    const auto rest = parse(parser, {bytes.begin() + static_cast<long>(split), bytes.end()});
    first.insert(first.end(), rest.begin(), rest.end());
    ASSERT_EQ(first.size(), 3u) << "split at " << split;
    EXPECT_EQ(first[0], kAccel);
    EXPECT_EQ(first[2], kAngle);
  }
}

TEST(WitmotionParser, SkipsGarbageBeforeAHeader) {
  Parser parser;
  std::vector<std::uint8_t> bytes{0x00, 0xFF, 0x12};
  const auto packets = stream({kGyro});
  bytes.insert(bytes.end(), packets.begin(), packets.end());
  const auto out = parse(parser, bytes);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0], kGyro);
  EXPECT_EQ(parser.counters().skipped_bytes, 3u);
}

TEST(WitmotionParser, CountsABadChecksumAndResynchronisesOnTheNextPacket) {
  Parser parser;
  auto bytes = stream({kAccel, kGyro, kAngle});
  bytes[10] ^= 0xFF;  // the first packet's checksum
  const auto out = parse(parser, bytes);
  // kAccel carries 0x55 in its data: resynchronising there is a second (false) start.
  EXPECT_GE(parser.counters().checksum_errors, 1u);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0], kGyro);
  EXPECT_EQ(out[1], kAngle);
}

TEST(WitmotionParser, RecoversFromATruncatedPacket) {
  Parser parser;
  auto bytes = stream({kAccel});
  bytes.resize(6);  // lost the tail (overrun)
  const auto rest = stream({kGyro, kAngle, kAngle});
  bytes.insert(bytes.end(), rest.begin(), rest.end());
  const auto out = parse(parser, bytes);
  EXPECT_GE(parser.counters().checksum_errors, 1u);
  ASSERT_GE(out.size(), 2u);
  EXPECT_EQ(out.back(), kAngle);
}

TEST(WitmotionParser, ConvertsToSiDerivedUnits) {
  EXPECT_EQ(accel_mm_s2(2048), 9807);       // 1 g
  EXPECT_EQ(accel_mm_s2(-32768), -156906);  // -16 g
  EXPECT_EQ(gyro_mrad_s(16384), 17453);     // 1000 deg/s
  EXPECT_EQ(angle_mrad(16384), 1571);       // 90 deg
  EXPECT_EQ(angle_mrad(-32768), -3142);     // -180 deg
}

}  // namespace
}  // namespace ge::hal::witmotion
