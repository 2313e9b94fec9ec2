#pragma once
// MockRangeSensorArray: N rangers whose readings the test sets; read() stamps them with the
// injected clock. One FaultScript for the whole array. Behaviour and knobs: README.md.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "hal/mock/fault_script.hpp"
#include "hal/range_sensor.hpp"

namespace ge::hal::mock {

class MockRangeSensorArray final : public RangeSensorArray {
 public:
  // Every sensor starts as {0 mm, kNotYet}. Allocates its reading buffers here only.
  MockRangeSensorArray(const core::Clock& clock, std::size_t count);

  [[nodiscard]] std::size_t count() const noexcept override { return current_.size(); }
  [[nodiscard]] core::Status read(std::span<RangeReading> out) noexcept override;

  // What sensor index reports from the next read() on. Errors: kInvalidArgument
  // (index >= count()).
  [[nodiscard]] core::Status set_range(std::size_t index, std::uint32_t range_mm,
                                       RangeStatus status = RangeStatus::kValid) noexcept;

  // Script for read(): every read() call counts.
  [[nodiscard]] FaultScript& faults() noexcept { return faults_; }

 private:
  const core::Clock& clock_;
  std::vector<RangeReading> current_;    // as set by the test
  std::vector<RangeReading> delivered_;  // last delivered, replayed while stuck
  bool has_delivered_ = false;
  FaultScript faults_;
};

}  // namespace ge::hal::mock
