#include "hal/mock/mock_imu.hpp"

namespace ge::hal::mock {

using core::ErrorCode;
using core::make_error;

core::Result<ImuSample> MockImu::read() noexcept {
  const FaultAction fault = faults_.on_call();
  if (fault.disconnected) return injected_disconnect();
  if (!current_) {
    return make_error(ErrorCode::kWouldBlock, "MockImu::read: no sample yet; call set_sample()");
  }
  if (fault.error != ErrorCode::kOk) return injected_error(fault.error);
  if (fault.drop) {
    return make_error(ErrorCode::kWouldBlock, "MockImu::read: sample dropped (injected)");
  }

  if (!(fault.stuck && delivered_)) delivered_ = current_;
  ImuSample sample = *delivered_;
  sample.stamp_ns = clock_.now_ns() - fault.lag_ns;
  return sample;
}

}  // namespace ge::hal::mock
