#include "hal/linux/modbus_rtu_link.hpp"

#include <modbus.h>

#include <cerrno>
#include <cstdio>

namespace ge::hal::linux_hal {

namespace {
using core::ErrorCode;
using core::make_error;

const char* exception_name(int err) noexcept {
  switch (err) {
    case EMBXILFUN: return "illegal function";
    case EMBXILADD: return "illegal data address";
    case EMBXILVAL: return "illegal data value";
    case EMBXSFAIL: return "slave device failure";
    case EMBXACK: return "acknowledge (busy with a long command)";
    case EMBXSBUSY: return "slave device busy";
    case EMBXNACK: return "negative acknowledge";
    case EMBXMEMPAR: return "memory parity error";
    case EMBXGPATH: return "gateway path unavailable";
    case EMBXGTAR: return "gateway target failed to respond";
    default: return nullptr;
  }
}
}  // namespace

struct ModbusRtuLink::Context {
  modbus_t* ctx = nullptr;
  bool connected = false;
  ~Context() {
    if (ctx != nullptr) {
      if (connected) modbus_close(ctx);
      modbus_free(ctx);
    }
  }
};

ModbusRtuLink::ModbusRtuLink(const core::Clock& clock, ModbusRtuConfig config)
    : clock_(clock), config_(std::move(config)) {}

ModbusRtuLink::~ModbusRtuLink() = default;

void ModbusRtuLink::close() noexcept {
  ctx_.reset();
}

core::Status ModbusRtuLink::open() noexcept {
  if (ctx_ && ctx_->connected) return {};
  const core::Nanos now = clock_.now_ns();
  if (opened_once_ && now - last_open_attempt_ns_ < config_.reopen_interval_ns) {
    return make_error(ErrorCode::kDisconnected, "Modbus port closed: waiting before reopening");
  }
  last_open_attempt_ns_ = now;
  const bool reopening = opened_once_;
  opened_once_ = true;
  auto c = std::make_unique<Context>();
  c->ctx = modbus_new_rtu(config_.device.c_str(), static_cast<int>(config_.baud), config_.parity,
                          config_.data_bits, config_.stop_bits);
  if (c->ctx == nullptr) {
    return make_error(ErrorCode::kInvalidArgument,
                      "modbus_new_rtu rejected the serial settings (baud, parity, bits)", errno);
  }
  modbus_set_slave(c->ctx, config_.slave_id);
  const auto to = config_.response_timeout_ns;
  modbus_set_response_timeout(c->ctx, static_cast<std::uint32_t>(to / core::kNanosPerSecond),
                              static_cast<std::uint32_t>((to % core::kNanosPerSecond) / 1000));
  if (modbus_connect(c->ctx) != 0) {
    const int err = errno;
    std::snprintf(message_, sizeof message_,
                  "cannot open Modbus port %s: %s (check motors.serial_port and permissions)",
                  config_.device.c_str(), modbus_strerror(err));
    return make_error(ErrorCode::kDisconnected, message_, err);
  }
  c->connected = true;
  ctx_ = std::move(c);
  if (reopening) ++counters_.reconnects;
  return {};
}

core::Status ModbusRtuLink::map_error(int err) noexcept {
  if (err == ETIMEDOUT) {
    ++counters_.timeouts;
    std::snprintf(message_, sizeof message_,
                  "Modbus slave %d on %s did not answer in time (check wiring, baud, slave id)",
                  config_.slave_id, config_.device.c_str());
    return make_error(ErrorCode::kTimeout, message_, err);
  }
  if (err == EMBBADCRC || err == EMBBADDATA || err == EMBBADSLAVE || err == EMBMDATA ||
      err == EMBBADEXC || err == EMBUNKEXC) {
    ++counters_.crc_errors;
    std::snprintf(message_, sizeof message_,
                  "Modbus reply from slave %d corrupt: %s (noise, "
                  "termination or two masters on the bus)",
                  config_.slave_id, modbus_strerror(err));
    return make_error(ErrorCode::kBadData, message_, err);
  }
  if (const char* name = exception_name(err)) {
    ++counters_.exceptions;
    std::snprintf(message_, sizeof message_, "Modbus slave %d answered with exception: %s",
                  config_.slave_id, name);
    return make_error(ErrorCode::kDeviceFault, message_, err);
  }
  // EBADF, EIO, ENXIO...: the adapter is gone. Close; the next call reopens it.
  close();
  std::snprintf(message_, sizeof message_, "Modbus port %s failed: %s (unplugged?)",
                config_.device.c_str(), modbus_strerror(err));
  return make_error(ErrorCode::kDisconnected, message_, err);
}

core::Status ModbusRtuLink::transact(Op op, std::uint16_t address, std::uint16_t* regs,
                                     int count) noexcept {
  if (count < 1 || count > 123) {
    return make_error(ErrorCode::kInvalidArgument, "Modbus register count out of 1..123");
  }
  if (const core::Status s = open(); !s.ok()) return s;
  core::Status last{};
  for (int attempt = 0; attempt <= config_.retries; ++attempt) {
    if (attempt > 0) {
      ++counters_.retries;
      modbus_flush(ctx_->ctx);  // drop the rest of a corrupt reply before asking again
    }
    ++counters_.requests;
    int rc = -1;
    switch (op) {
      case Op::kRead: rc = modbus_read_registers(ctx_->ctx, address, count, regs); break;
      case Op::kWriteOne: rc = modbus_write_register(ctx_->ctx, address, regs[0]); break;
      case Op::kWriteMany: rc = modbus_write_registers(ctx_->ctx, address, count, regs); break;
    }
    if (rc >= 0) return {};
    last = map_error(errno);
    // A slave that answers with an exception will answer the same again; a lost port is gone.
    if (last.error().code != ErrorCode::kTimeout && last.error().code != ErrorCode::kBadData) break;
  }
  return last;
}

core::Status ModbusRtuLink::read_registers(std::uint16_t address,
                                           std::span<std::uint16_t> out) noexcept {
  return transact(Op::kRead, address, out.data(), static_cast<int>(out.size()));
}

core::Status ModbusRtuLink::write_register(std::uint16_t address, std::uint16_t value) noexcept {
  return transact(Op::kWriteOne, address, &value, 1);
}

core::Status ModbusRtuLink::write_registers(std::uint16_t address,
                                            std::span<const std::uint16_t> values) noexcept {
  std::uint16_t copy[123];
  const std::size_t n = values.size() < 123 ? values.size() : 123;
  for (std::size_t i = 0; i < n; ++i) copy[i] = values[i];
  return transact(Op::kWriteMany, address, copy, static_cast<int>(values.size()));
}

}  // namespace ge::hal::linux_hal
