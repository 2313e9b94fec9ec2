#include "proto/frame.hpp"

namespace ge::proto {

const char* to_string(FrameError e) noexcept {
  switch (e) {
    case FrameError::kNone: return "ok";
    case FrameError::kCobs: return "COBS stuffing broken";
    case FrameError::kCrc: return "CRC mismatch";
    case FrameError::kWrongVersion: return "wrong protocol version";
    case FrameError::kUnknownType: return "unknown message type";
    case FrameError::kBadLength: return "payload length does not match the type";
    case FrameError::kOversized: return "frame longer than the largest message";
  }
  return "unknown";
}

void FrameDecoder::count(FrameError e) noexcept {
  switch (e) {
    case FrameError::kNone: ++stats_.frames_ok; break;
    case FrameError::kCobs: ++stats_.cobs_errors; break;
    case FrameError::kCrc: ++stats_.crc_errors; break;
    case FrameError::kWrongVersion: ++stats_.wrong_version; break;
    case FrameError::kUnknownType: ++stats_.unknown_type; break;
    case FrameError::kBadLength: ++stats_.bad_length; break;
    case FrameError::kOversized: ++stats_.oversized_frames; break;
  }
}

void FrameDecoder::track_sequence(std::uint8_t seq) noexcept {
  // The sender numbers every frame; a jump means frames were lost (or corrupted and
  // dropped). Counted, never acted on: the frame that shows the gap is itself valid.
  if (have_seq_ && seq != next_seq_) ++stats_.sequence_gaps;
  have_seq_ = true;
  next_seq_ = static_cast<std::uint8_t>(seq + 1);
}

FrameDecoder::Step FrameDecoder::feed(std::span<const std::uint8_t> in, Frame& out) noexcept {
  Step step;
  for (const std::uint8_t b : in) {
    ++step.consumed;
    if (b != kFrameDelimiter) {
      if (size_ < buf_.size()) {
        buf_[size_++] = b;
      } else {
        overflow_ = true;  // keep discarding until the delimiter; counted once there
      }
      continue;
    }
    if (overflow_) {
      step.frame_ended = true;
      step.error = FrameError::kOversized;
    } else if (size_ > 0) {
      step.frame_ended = true;
      step.error = parse_frame(std::span<const std::uint8_t>(buf_.data(), size_), out);
    }
    size_ = 0;
    overflow_ = false;
    if (step.frame_ended) {
      count(step.error);
      if (step.error == FrameError::kNone) track_sequence(out.seq);
      return step;
    }
  }
  return step;
}

}  // namespace ge::proto
