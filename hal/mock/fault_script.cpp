#include "hal/mock/fault_script.hpp"

namespace ge::hal::mock {

using core::ErrorCode;
using core::make_error;
using core::Status;

Status FaultScript::drop(std::uint64_t count, std::uint64_t after) noexcept {
  if (count == 0) {
    return make_error(ErrorCode::kInvalidArgument, "FaultScript::drop: count is 0; pass >= 1");
  }
  return add(Entry{Kind::kDrop, first_call_after(after), count, 0, ErrorCode::kOk});
}

Status FaultScript::delay(core::Nanos lag_ns, std::uint64_t count, std::uint64_t after) noexcept {
  if (count == 0 || lag_ns < 0) {
    return make_error(ErrorCode::kInvalidArgument,
                      "FaultScript::delay: count is 0 or lag_ns < 0; pass count >= 1, lag >= 0");
  }
  return add(Entry{Kind::kDelay, first_call_after(after), count, lag_ns, ErrorCode::kOk});
}

Status FaultScript::fail(ErrorCode code, std::uint64_t count, std::uint64_t after) noexcept {
  if (count == 0 || code == ErrorCode::kOk) {
    return make_error(ErrorCode::kInvalidArgument,
                      "FaultScript::fail: count is 0 or code is kOk; pass an error code");
  }
  return add(Entry{Kind::kError, first_call_after(after), count, 0, code});
}

Status FaultScript::stick(std::uint64_t after) noexcept {
  if (after == 0) {
    stuck_ = true;
    return Status::ok_status();
  }
  return add(Entry{Kind::kStick, first_call_after(after), 1, 0, ErrorCode::kOk});
}

Status FaultScript::disconnect(std::uint64_t after) noexcept {
  if (after == 0) {
    disconnected_ = true;
    return Status::ok_status();
  }
  return add(Entry{Kind::kDisconnect, first_call_after(after), 1, 0, ErrorCode::kOk});
}

void FaultScript::clear() noexcept {
  size_ = 0;
  stuck_ = false;
  disconnected_ = false;
}

FaultAction FaultScript::on_call() noexcept {
  const std::uint64_t call = calls_++;
  FaultAction action;
  std::size_t kept = 0;
  for (std::size_t i = 0; i < size_; ++i) {
    const Entry& e = entries_[i];
    bool finished = false;
    if (call >= e.first_call) {
      // Written as an offset so a kForever window cannot overflow first_call + count.
      const std::uint64_t offset = call - e.first_call;
      switch (e.kind) {
        case Kind::kStick:
          stuck_ = true;
          finished = true;
          break;
        case Kind::kDisconnect:
          disconnected_ = true;
          finished = true;
          break;
        case Kind::kDrop:
          action.drop = true;
          finished = offset + 1 >= e.count;
          break;
        case Kind::kDelay:
          if (e.lag_ns > action.lag_ns) action.lag_ns = e.lag_ns;
          finished = offset + 1 >= e.count;
          break;
        case Kind::kError:
          if (action.error == ErrorCode::kOk) action.error = e.code;
          finished = offset + 1 >= e.count;
          break;
      }
    }
    if (!finished) entries_[kept++] = e;
  }
  size_ = kept;
  action.disconnected = disconnected_;
  action.stuck = stuck_;
  return action;
}

Status FaultScript::add(const Entry& e) noexcept {
  if (size_ == kCapacity) {
    return make_error(ErrorCode::kExhausted,
                      "FaultScript: kCapacity faults already pending; clear() or wait for "
                      "some to run");
  }
  entries_[size_++] = e;
  return Status::ok_status();
}

std::uint64_t FaultScript::first_call_after(std::uint64_t after) const noexcept {
  const std::uint64_t room = kForever - calls_;
  return after > room ? kForever : calls_ + after;
}

core::Error injected_error(ErrorCode code) noexcept {
  return make_error(code, "mock: error injected by FaultScript::fail()");
}

core::Error injected_disconnect() noexcept {
  return make_error(ErrorCode::kDisconnected,
                    "mock: disconnected by FaultScript::disconnect(); call reconnect()");
}

}  // namespace ge::hal::mock
