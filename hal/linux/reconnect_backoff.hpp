#pragma once
// ReconnectBackoff: when a device that went away may be tried again. Each failed attempt
// doubles the wait (initial .. max), a success resets it, so an unplugged camera is retried
// quickly at first and then about every max_ns, instead of being hammered in the frame loop.
// Time comes from the injected clock, so tests step it instead of sleeping.

#include <algorithm>
#include <cstdint>

#include "host/core/clock.hpp"

namespace ge::hal::linux_hal {

struct BackoffConfig {
  core::Nanos initial_ns = 100 * core::kNanosPerMilli;
  core::Nanos max_ns = 5 * core::kNanosPerSecond;
};

class ReconnectBackoff {
 public:
  ReconnectBackoff(const core::Clock& clock, BackoffConfig config) noexcept
      : clock_(clock), config_(config), delay_ns_(config.initial_ns) {}

  // True when no attempt failed yet, or the wait after the last failure is over.
  [[nodiscard]] bool may_attempt() const noexcept {
    return failures_ == 0 || clock_.now_ns() >= next_attempt_ns_;
  }
  void failed() noexcept {
    next_attempt_ns_ = clock_.now_ns() + delay_ns_;
    delay_ns_ = std::min(delay_ns_ * 2, config_.max_ns);
    ++failures_;
  }
  void succeeded() noexcept {
    delay_ns_ = config_.initial_ns;
    failures_ = 0;
  }

  // Failed attempts since the last success.
  [[nodiscard]] std::uint64_t failures() const noexcept { return failures_; }
  [[nodiscard]] core::Nanos next_attempt_ns() const noexcept { return next_attempt_ns_; }
  // The wait the next failure will impose.
  [[nodiscard]] core::Nanos next_delay_ns() const noexcept { return delay_ns_; }

 private:
  const core::Clock& clock_;
  BackoffConfig config_;
  core::Nanos delay_ns_;
  core::Nanos next_attempt_ns_ = 0;
  std::uint64_t failures_ = 0;
};

}  // namespace ge::hal::linux_hal
