#pragma once
// ModbusRtuLink: one libmodbus RTU master on a serial port (RS-485 adapter), talking to one
// slave. Every error comes back as a value with a named cause: kTimeout (no answer within
// the response time-out, after the retries), kBadData (CRC or framing error, after the
// retries), kDeviceFault (a Modbus exception from the slave: the message names it),
// kDisconnected (the port went away; the next call reopens it). The port opens lazily and
// reopens after kDisconnected, at most once per reopen_interval_ns (back-off).
// Not thread-safe. <modbus.h> stays inside modbus_rtu_link.cpp.

#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "host/core/clock.hpp"
#include "host/core/result.hpp"

namespace ge::hal::linux_hal {

struct ModbusRtuConfig {
  std::string device = "/dev/ttyUSB0";
  std::uint32_t baud = 115200;
  char parity = 'N';  // 'N', 'E' or 'O'
  int data_bits = 8;
  int stop_bits = 1;
  int slave_id = 1;
  core::Nanos response_timeout_ns = 50 * core::kNanosPerMilli;
  int retries = 2;  // extra attempts after a time-out or CRC error (not after an exception)
  core::Nanos reopen_interval_ns = 500 * core::kNanosPerMilli;
};

struct ModbusCounters {
  std::uint64_t requests = 0;
  std::uint64_t timeouts = 0;
  std::uint64_t crc_errors = 0;  // CRC and other framing errors
  std::uint64_t exceptions = 0;
  std::uint64_t retries = 0;
  std::uint64_t reconnects = 0;
};

class ModbusRtuLink {
 public:
  ModbusRtuLink(const core::Clock& clock, ModbusRtuConfig config);
  ~ModbusRtuLink();
  ModbusRtuLink(const ModbusRtuLink&) = delete;
  ModbusRtuLink& operator=(const ModbusRtuLink&) = delete;

  // Opens the port now (start-up); the other calls open it on demand.
  [[nodiscard]] core::Status open() noexcept;
  void close() noexcept;

  // Function 0x03 read holding registers into out (1..125 registers).
  [[nodiscard]] core::Status read_registers(std::uint16_t address,
                                            std::span<std::uint16_t> out) noexcept;
  // Function 0x06 write single register.
  [[nodiscard]] core::Status write_register(std::uint16_t address, std::uint16_t value) noexcept;
  // Function 0x10 write multiple registers (1..123).
  [[nodiscard]] core::Status write_registers(std::uint16_t address,
                                             std::span<const std::uint16_t> values) noexcept;

  [[nodiscard]] const ModbusCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] const ModbusRtuConfig& config() const noexcept { return config_; }

 private:
  struct Context;
  enum class Op : std::uint8_t { kRead, kWriteOne, kWriteMany };
  [[nodiscard]] core::Status transact(Op op, std::uint16_t address, std::uint16_t* regs,
                                      int count) noexcept;
  [[nodiscard]] core::Status map_error(int err) noexcept;

  const core::Clock& clock_;
  ModbusRtuConfig config_;
  std::unique_ptr<Context> ctx_;
  core::Nanos last_open_attempt_ns_ = 0;
  bool opened_once_ = false;
  ModbusCounters counters_;
  char message_[160] = {};
};

}  // namespace ge::hal::linux_hal
