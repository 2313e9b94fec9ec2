// proto/: CRC, COBS, frames, the streaming decoder under fragmentation and bad input,
// golden vectors, CAN mapping. Runs on the host; the golden vectors are also proven at
// compile time in every ge_proto build (proto/golden_check.cpp), the firmware's included.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <vector>

#include "proto/can_mapping.hpp"
#include "proto/cobs.hpp"
#include "proto/crc16.hpp"
#include "proto/frame.hpp"
#include "proto/golden_vectors.hpp"
#include "tests/support/alloc_guard.hpp"

namespace ge::proto {
namespace {

using Bytes = std::vector<std::uint8_t>;

Bytes wire_of(const auto& m, std::uint8_t seq) {
  std::array<std::uint8_t, kMaxWireFrameSize> out{};
  const std::size_t n = encode_message(m, seq, out);
  return Bytes(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(n));
}

struct Collected {
  std::vector<Frame> frames;
  std::vector<FrameError> errors;
};

// Feeds bytes in chunks of `chunk` (0: all at once) and collects frames and errors.
Collected feed_all(FrameDecoder& d, const Bytes& bytes, std::size_t chunk = 0) {
  Collected c;
  std::size_t pos = 0;
  while (pos < bytes.size()) {
    const std::size_t n = chunk == 0 ? bytes.size() - pos : std::min(chunk, bytes.size() - pos);
    std::span<const std::uint8_t> in(bytes.data() + pos, n);
    pos += n;
    while (!in.empty()) {
      Frame f;
      const auto step = d.feed(in, f);
      in = in.subspan(step.consumed);
      if (!step.frame_ended) continue;
      if (step.error == FrameError::kNone)
        c.frames.push_back(f);
      else
        c.errors.push_back(step.error);
    }
  }
  return c;
}

TEST(Crc16, MatchesTheCcittFalseCheckValue) {
  EXPECT_EQ(crc16_ccitt_false(golden::kCrcCheckInput), 0x29B1);
  EXPECT_EQ(crc16_ccitt_false({}), 0xFFFF);
}

TEST(Cobs, RoundTripsRunsOfZerosAndLongBlocks) {
  for (std::size_t len : {0u, 1u, 2u, 253u, 254u, 255u, 600u}) {
    for (int pattern = 0; pattern < 3; ++pattern) {
      Bytes raw(len);
      for (std::size_t i = 0; i < len; ++i)
        raw[i] = pattern == 0 ? 0
                              : (pattern == 1 ? static_cast<std::uint8_t>(i % 255 + 1)
                                              : static_cast<std::uint8_t>(i * 7));
      Bytes enc(cobs_max_encoded_size(len));
      const std::size_t n = cobs_encode(raw, enc);
      ASSERT_GT(n, 0u);
      for (std::size_t i = 0; i < n; ++i) ASSERT_NE(enc[i], 0) << "len " << len;
      Bytes dec(len + 1);
      const auto m = cobs_decode(std::span<const std::uint8_t>(enc.data(), n), dec);
      ASSERT_EQ(m, static_cast<std::ptrdiff_t>(len));
      EXPECT_TRUE(std::equal(raw.begin(), raw.end(), dec.begin()));
    }
  }
}

TEST(Cobs, RejectsACodeBytePointingPastTheEnd) {
  const Bytes bad{0x05, 0x01, 0x02};
  Bytes out(16);
  EXPECT_EQ(cobs_decode(bad, out), -1);
}

TEST(Golden, EncoderReproducesTheIndependentVectorsAndDecodesThemBack) {
  EXPECT_TRUE(golden::all_golden_vectors_hold());
  EXPECT_EQ(wire_of(golden::kHeartbeat, golden::kHeartbeatSeq),
            Bytes(golden::kHeartbeatWire.begin(), golden::kHeartbeatWire.end()));
  EXPECT_EQ(wire_of(golden::kMotorCommand, golden::kMotorCommandSeq),
            Bytes(golden::kMotorCommandWire.begin(), golden::kMotorCommandWire.end()));
  EXPECT_EQ(wire_of(golden::kHello, golden::kHelloSeq),
            Bytes(golden::kHelloWire.begin(), golden::kHelloWire.end()));
}

TEST(Golden, AFlippedBitInAGoldenVectorFailsTheCheck) {
  auto wire = golden::kHeartbeatWire;
  wire[5] ^= 0x10;
  EXPECT_FALSE(golden::decodes_to(wire, golden::kHeartbeatSeq, golden::kHeartbeat));
}

TEST(FrameDecoder, DecodesEveryMessageTypeFedOneByteAtATime) {
  Bytes stream;
  auto add = [&](const auto& m, std::uint8_t seq) {
    const Bytes w = wire_of(m, seq);
    stream.insert(stream.end(), w.begin(), w.end());
  };
  MotorState ms;
  ms.left_encoder_counts = -123456;
  ms.right_duty_q15 = -32767;
  RangeReport rr;
  rr.count = 6;
  rr.rangers[5].range_mm = 4000;
  rr.rangers[5].stamp_us = 0xFFFFFFFF;
  add(Hello{1, 1, 1, 4, 42}, 0);
  add(Heartbeat{9, 10}, 1);
  add(MotorCommand{1, -3000, 3000, 1, 0}, 2);
  add(ms, 3);
  add(rr, 4);
  add(ImuReport{}, 5);
  add(Status{}, 6);
  add(Config{}, 7);
  for (std::size_t chunk : {1u, 2u, 3u, 7u, 64u, 0u}) {
    FrameDecoder d;
    const Collected c = feed_all(d, stream, chunk);
    ASSERT_EQ(c.frames.size(), 8u) << "chunk " << chunk;
    EXPECT_TRUE(c.errors.empty());
    MotorState ms2;
    ASSERT_TRUE(decode_message(c.frames[3], ms2));
    EXPECT_EQ(ms2, ms);
    RangeReport rr2;
    ASSERT_TRUE(decode_message(c.frames[4], rr2));
    EXPECT_EQ(rr2, rr);
    EXPECT_EQ(d.stats().frames_ok, 8u);
    EXPECT_EQ(d.stats().sequence_gaps, 0u);
  }
}

TEST(FrameDecoder, ResynchronisesAfterGarbageAndCountsIt) {
  Bytes stream{0x13, 0x37, 0xFF, 0x01, 0x00, 0x42, 0x42, 0x00};  // two garbage "frames"
  const Bytes good = wire_of(Heartbeat{1, 2}, 0);
  stream.insert(stream.end(), good.begin(), good.end());
  FrameDecoder d;
  const Collected c = feed_all(d, stream, 3);
  ASSERT_EQ(c.frames.size(), 1u);
  EXPECT_EQ(c.frames[0].type, MessageType::kHeartbeat);
  EXPECT_EQ(c.errors.size(), 2u);
  EXPECT_EQ(d.stats().frame_errors(), 2u);
}

TEST(FrameDecoder, ACutFrameCostsOnlyItself) {
  const Bytes a = wire_of(MotorCommand{1, 100, 100, 1, 0}, 0);
  const Bytes b = wire_of(MotorCommand{2, 200, 200, 1, 0}, 1);
  Bytes stream(a.begin(), a.begin() + 6);  // cut mid-frame, no trailing delimiter
  stream.insert(stream.end(), b.begin(), b.end());
  FrameDecoder d;
  const Collected c = feed_all(d, stream, 1);
  ASSERT_EQ(c.frames.size(), 1u);
  MotorCommand m;
  ASSERT_TRUE(decode_message(c.frames[0], m));
  EXPECT_EQ(m.seq, 2);
  EXPECT_EQ(c.errors.size(), 1u);
}

TEST(FrameDecoder, CountsACrcErrorAndDoesNotDeliverTheFrame) {
  // No zero byte in header or payload: one COBS block, so byte 5 is payload data.
  Bytes w = wire_of(MotorCommand{0x0101, 0x0202, 0x0303, 1, 5}, 1);
  ASSERT_EQ(w[1], w.size() - 2);
  w[5] ^= 0x40;
  FrameDecoder d;
  const Collected c = feed_all(d, w);
  EXPECT_TRUE(c.frames.empty());
  EXPECT_EQ(d.stats().crc_errors, 1u);
}

TEST(FrameDecoder, CountsAnOversizedFrameOnceAndRecovers) {
  Bytes stream(500, 0x11);
  stream.push_back(0);
  const Bytes good = wire_of(Heartbeat{3, 4}, 0);
  stream.insert(stream.end(), good.begin(), good.end());
  FrameDecoder d;
  const Collected c = feed_all(d, stream, 17);
  EXPECT_EQ(d.stats().oversized_frames, 1u);
  ASSERT_EQ(c.frames.size(), 1u);
}

TEST(FrameDecoder, RejectsAWrongVersionButAcceptsHelloAtAnyVersion) {
  std::array<std::uint8_t, 8> payload{};
  encode(Heartbeat{1, 1}, std::span<std::uint8_t, 8>(payload));
  std::array<std::uint8_t, kMaxWireFrameSize> out{};
  Bytes stream;
  std::size_t n = encode_frame(MessageType::kHeartbeat, 0, payload, out, 2);
  stream.insert(stream.end(), out.begin(), out.begin() + static_cast<std::ptrdiff_t>(n));
  encode(Hello{2, 2, 1, 0, 0}, std::span<std::uint8_t, 8>(payload));
  n = encode_frame(MessageType::kHello, 1, payload, out, 2);
  stream.insert(stream.end(), out.begin(), out.begin() + static_cast<std::ptrdiff_t>(n));
  FrameDecoder d;
  const Collected c = feed_all(d, stream);
  EXPECT_EQ(d.stats().wrong_version, 1u);
  ASSERT_EQ(c.frames.size(), 1u);
  EXPECT_EQ(c.frames[0].type, MessageType::kHello);
}

TEST(FrameDecoder, CountsUnknownTypesAndWrongLengths) {
  std::array<std::uint8_t, kMaxWireFrameSize> out{};
  const std::array<std::uint8_t, 8> payload{};
  Bytes stream;
  std::size_t n = encode_frame(static_cast<MessageType>(0x77), 0, payload, out);
  stream.insert(stream.end(), out.begin(), out.begin() + static_cast<std::ptrdiff_t>(n));
  n = encode_frame(MessageType::kHeartbeat, 1, std::span<const std::uint8_t>(payload).first(7),
                   out);
  stream.insert(stream.end(), out.begin(), out.begin() + static_cast<std::ptrdiff_t>(n));
  FrameDecoder d;
  const Collected c = feed_all(d, stream);
  EXPECT_TRUE(c.frames.empty());
  EXPECT_EQ(d.stats().unknown_type, 1u);
  EXPECT_EQ(d.stats().bad_length, 1u);
}

TEST(FrameDecoder, CountsASequenceGapButDeliversTheFrame) {
  Bytes stream = wire_of(Heartbeat{1, 0}, 10);
  const Bytes later = wire_of(Heartbeat{2, 0}, 13);
  stream.insert(stream.end(), later.begin(), later.end());
  FrameDecoder d;
  const Collected c = feed_all(d, stream);
  EXPECT_EQ(c.frames.size(), 2u);
  EXPECT_EQ(d.stats().sequence_gaps, 1u);
}

TEST(FrameDecoder, DecodesWithoutAllocating) {
  const Bytes w = wire_of(Status{}, 0);
  FrameDecoder d;
  Frame f;
  test::expect_no_allocations([&] {
    for (int i = 0; i < 1000; ++i) {
      std::span<const std::uint8_t> in(w);
      while (!in.empty()) in = in.subspan(d.feed(in, f).consumed);
    }
  });
  EXPECT_EQ(d.stats().frames_ok, 1000u);
}

TEST(CanMapping, EveryMessageRoundTripsThroughItsFrames) {
  MotorState ms;
  ms.stamp_us = 0xA1B2C3D4;
  ms.right_encoder_counts = -7;
  ms.right_duty_q15 = 1234;
  std::array<CanPayloadFrame, kMaxCanFramesPerMessage> frames{};
  const std::size_t n = message_to_can(ms, frames);
  ASSERT_EQ(n, 4u);
  EXPECT_EQ(frames[0].id, 0x200);
  EXPECT_EQ(frames[3].id, 0x203);
  CanReassembler r;
  Frame out;
  for (std::size_t k = 0; k + 1 < n; ++k)
    EXPECT_FALSE(r.push(frames[k].id, frames[k].dlc, frames[k].data, out));
  ASSERT_TRUE(r.push(frames[3].id, frames[3].dlc, frames[3].data, out));
  MotorState back;
  ASSERT_TRUE(decode_message(out, back));
  EXPECT_EQ(back, ms);
}

TEST(CanMapping, ALostMiddleFrameDropsTheMessage) {
  std::array<CanPayloadFrame, kMaxCanFramesPerMessage> frames{};
  const std::size_t n = message_to_can(Status{}, frames);
  ASSERT_EQ(n, 5u);
  CanReassembler r;
  Frame out;
  EXPECT_FALSE(r.push(frames[0].id, frames[0].dlc, frames[0].data, out));
  for (std::size_t k = 2; k < n; ++k)
    EXPECT_FALSE(r.push(frames[k].id, frames[k].dlc, frames[k].data, out));
  EXPECT_GE(r.stats().out_of_order, 1u);
  EXPECT_EQ(r.stats().messages_ok, 0u);
  EXPECT_FALSE(r.push(0x7FF, 8, frames[0].data, out));
  EXPECT_EQ(r.stats().unknown_id, 1u);
}

TEST(CanMapping, TheTableHasNoOverlappingIds) {
  for (std::size_t a = 0; a < kMessageTable.size(); ++a)
    for (std::size_t b = a + 1; b < kMessageTable.size(); ++b) {
      const auto& x = kMessageTable[a];
      const auto& y = kMessageTable[b];
      EXPECT_TRUE(x.can_base_id + x.can_frames <= y.can_base_id ||
                  y.can_base_id + y.can_frames <= x.can_base_id)
          << x.name << " and " << y.name;
    }
}

}  // namespace
}  // namespace ge::proto
