#include "hal/mock/mock_range_sensor_array.hpp"

#include <algorithm>

namespace ge::hal::mock {

using core::ErrorCode;
using core::make_error;

MockRangeSensorArray::MockRangeSensorArray(const core::Clock& clock, std::size_t count)
    : clock_(clock), current_(count), delivered_(count) {}

core::Status MockRangeSensorArray::set_range(std::size_t index, std::uint32_t range_mm,
                                             RangeStatus status) noexcept {
  if (index >= current_.size()) {
    return make_error(ErrorCode::kInvalidArgument,
                      "MockRangeSensorArray::set_range: index >= count()");
  }
  current_[index].range_mm = range_mm;
  current_[index].status = status;
  return core::Status::ok_status();
}

core::Status MockRangeSensorArray::read(std::span<RangeReading> out) noexcept {
  const FaultAction fault = faults_.on_call();
  if (fault.disconnected) return injected_disconnect();
  if (out.size() < current_.size()) {
    return make_error(ErrorCode::kInvalidArgument,
                      "MockRangeSensorArray::read: out.size() < count(); pass a span of "
                      "count() readings");
  }
  if (fault.error != ErrorCode::kOk) return injected_error(fault.error);
  if (fault.drop) {
    return make_error(ErrorCode::kWouldBlock,
                      "MockRangeSensorArray::read: sample dropped (injected)");
  }

  if (!(fault.stuck && has_delivered_)) {
    std::copy(current_.begin(), current_.end(), delivered_.begin());
    has_delivered_ = true;
  }
  const core::Nanos stamp_ns = clock_.now_ns() - fault.lag_ns;
  for (std::size_t i = 0; i < delivered_.size(); ++i) {
    out[i] = delivered_[i];
    // A sensor that never measured has no measurement time.
    out[i].stamp_ns = delivered_[i].status == RangeStatus::kNotYet ? 0 : stamp_ns;
  }
  return core::Status::ok_status();
}

}  // namespace ge::hal::mock
