#pragma once
// MockSerialPort: one end of a byte pipe. Two ends connected with connect() (or built as a
// MockSerialPortPair) carry bytes to each other through fixed-capacity rings; an unconnected
// end keeps what it writes for the test to take. Behaviour and knobs: README.md.

#include <cstddef>
#include <cstdint>
#include <span>

#include "hal/mock/fault_script.hpp"
#include "hal/mock/fixed_ring.hpp"
#include "hal/serial_port.hpp"

namespace ge::hal::mock {

struct MockSerialPortPair;

class MockSerialPort final : public SerialPort {
 public:
  static constexpr std::size_t kDefaultCapacity = 4096;

  // Allocates both rings (input, and written-while-unconnected) here only.
  explicit MockSerialPort(std::size_t capacity = kDefaultCapacity);
  ~MockSerialPort() override;
  // The peer holds a pointer to this end: an end cannot be copied or moved.
  MockSerialPort(const MockSerialPort&) = delete;
  MockSerialPort& operator=(const MockSerialPort&) = delete;

  [[nodiscard]] static MockSerialPortPair make_pair(std::size_t capacity = kDefaultCapacity);
  // Connects this end and peer both ways, replacing any earlier peer of either.
  void connect(MockSerialPort& peer) noexcept;
  void disconnect_peer() noexcept;
  [[nodiscard]] bool connected() const noexcept { return peer_ != nullptr; }

  [[nodiscard]] core::Status write(std::span<const std::uint8_t> data) noexcept override;
  [[nodiscard]] core::Result<std::size_t> read(std::span<std::uint8_t> buf,
                                               core::Nanos timeout_ns) noexcept override;
  void flush_input() noexcept override { rx_.clear(); }

  // Puts bytes into this end's input, as if the far device sent them. All or nothing:
  // kExhausted, and nothing queued, when they do not fit.
  [[nodiscard]] core::Status inject(std::span<const std::uint8_t> bytes) noexcept;
  // Injects count pseudo-random bytes (xorshift32 from seed, so a test can repeat it).
  [[nodiscard]] core::Status inject_garbage(std::size_t count, std::uint32_t seed = 1) noexcept;
  // Unconnected end: moves up to out.size() of the bytes written so far into out, oldest
  // first; returns how many.
  [[nodiscard]] std::size_t take_written(std::span<std::uint8_t> out) noexcept;
  // At most this many bytes per read(), to feed a parser fragmented input. 0: no limit.
  void set_max_read_chunk(std::size_t bytes) noexcept { max_read_chunk_ = bytes; }
  [[nodiscard]] std::size_t available() const noexcept { return rx_.size(); }

  [[nodiscard]] FaultScript& rx_faults() noexcept { return rx_faults_; }  // read() calls
  [[nodiscard]] FaultScript& tx_faults() noexcept { return tx_faults_; }  // write() calls
  // The cable: disconnect / reconnect both scripts at once.
  void unplug() noexcept;
  void replug() noexcept;

 private:
  MockSerialPort* peer_ = nullptr;
  FixedRing<std::uint8_t> rx_;
  FixedRing<std::uint8_t> written_;
  std::size_t max_read_chunk_ = 0;
  FaultScript rx_faults_;
  FaultScript tx_faults_;
};

struct MockSerialPortPair {
  explicit MockSerialPortPair(std::size_t capacity) : a(capacity), b(capacity) { a.connect(b); }
  MockSerialPort a;
  MockSerialPort b;
};

}  // namespace ge::hal::mock
