#pragma once
// Range sensor array: a set of rangers (ultrasonic HC-SR04-like, ToF...) read together.

#include <cstddef>
#include <cstdint>
#include <span>

#include "host/core/clock.hpp"
#include "host/core/result.hpp"

namespace ge::hal {

enum class RangeStatus : std::uint8_t {
  kValid,     // range_mm is a measured distance
  kNoEcho,    // nothing within the sensor's maximum range (HC-SR04: no echo in ~38 ms)
  kTooClose,  // below the minimum range
  kFault,     // the sensor misbehaves (stuck line, impossible timing)
  kNotYet,    // no measurement since start
};

[[nodiscard]] constexpr const char* to_string(RangeStatus s) noexcept {
  switch (s) {
    case RangeStatus::kValid: return "valid";
    case RangeStatus::kNoEcho: return "no echo";
    case RangeStatus::kTooClose: return "too close";
    case RangeStatus::kFault: return "fault";
    case RangeStatus::kNotYet: return "not yet";
  }
  return "unknown";
}

struct RangeReading {
  std::uint32_t range_mm = 0;
  RangeStatus status = RangeStatus::kNotYet;
  core::Nanos stamp_ns = 0;  // when the measurement was taken
};

class RangeSensorArray {
 public:
  virtual ~RangeSensorArray() = default;
  [[nodiscard]] virtual std::size_t count() const noexcept = 0;
  // Writes the latest reading of each sensor into out[0..count()). out.size() must be
  // >= count(). Errors: kInvalidArgument, kDisconnected, kIo.
  [[nodiscard]] virtual core::Status read(std::span<RangeReading> out) noexcept = 0;
};

}  // namespace ge::hal
