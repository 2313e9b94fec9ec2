#pragma once
// MockImu: returns, noise-free, the sample the test set, stamped with the injected clock.
// Behaviour and knobs: README.md.

#include <optional>

#include "hal/imu.hpp"
#include "hal/mock/fault_script.hpp"

namespace ge::hal::mock {

class MockImu final : public Imu {
 public:
  explicit MockImu(const core::Clock& clock) noexcept : clock_(clock) {}

  [[nodiscard]] core::Result<ImuSample> read() noexcept override;

  // What read() returns from now on. sample.stamp_ns is ignored: read() stamps.
  void set_sample(const ImuSample& sample) noexcept { current_ = sample; }

  // Script for read(): every read() call counts.
  [[nodiscard]] FaultScript& faults() noexcept { return faults_; }

 private:
  const core::Clock& clock_;
  std::optional<ImuSample> current_;
  std::optional<ImuSample> delivered_;  // replayed while stuck
  FaultScript faults_;
};

}  // namespace ge::hal::mock
