#pragma once
// FakeZlacServer: a real libmodbus RTU server (slave 1) with a ZLAC8015D-like register map,
// reached through a byte relay between two pseudo-terminals:
//
//   driver (libmodbus master) -> pty A slave | A master <-relay-> B master | pty B slave <- server
//
// The driver opens device_path(), a symlink to pty A's slave, so unplug()/replug() can make
// the port vanish and come back under the same name. The relay injects line faults: lost
// replies (time-outs) and corrupt replies (CRC errors); the server injects Modbus exceptions
// and ZLAC fault codes. Model: control word 0x08 enables, 0x07 stops, 0x05 e-stops (zero
// targets), 0x06 clears faults; in velocity mode while enabled and fault-free the actual
// speed (0.1 rpm) is 10 x the target rpm, else 0.

#include <atomic>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>

namespace ge::test {

class FakeZlacServer {
 public:
  FakeZlacServer();
  ~FakeZlacServer();
  FakeZlacServer(const FakeZlacServer&) = delete;
  FakeZlacServer& operator=(const FakeZlacServer&) = delete;

  [[nodiscard]] const std::string& device_path() const { return link_path_; }
  [[nodiscard]] bool ok() const { return ok_; }

  [[nodiscard]] std::uint16_t reg(std::uint16_t address);
  void set_reg(std::uint16_t address, std::uint16_t value);
  void set_fault(int channel, std::uint16_t code);  // 0 left, 1 right; disables the motors
  void fail_next(int exception_code, int count = 1);
  void drop_replies(int count);     // the next count replies never reach the driver
  void corrupt_replies(int count);  // the next count replies arrive with a bad CRC
  void unplug();                    // pty A vanishes: the port is gone
  void replug();                    // a new pty A under the same device_path()
  [[nodiscard]] bool enabled();
  [[nodiscard]] int requests();

 private:
  void serve();
  void relay();
  void apply_model(const std::uint8_t* query, int length);
  bool open_client_pty();

  std::string dir_;
  std::string link_path_;
  std::mutex mutex_;
  int client_master_ = -1;
  int client_slave_ = -1;  // kept open so the master never reads EIO while the driver reopens
  int server_master_ = -1;
  int server_slave_ = -1;
  std::string server_path_;
  void* mapping_ = nullptr;  // modbus_mapping_t
  bool enabled_ = false;
  int fail_count_ = 0;
  int fail_code_ = 0;
  int drop_count_ = 0;
  int corrupt_count_ = 0;
  int requests_ = 0;
  bool ok_ = false;
  std::atomic<bool> stop_{false};
  std::atomic<bool> server_ready_{false};
  std::thread server_thread_;
  std::thread relay_thread_;
};

}  // namespace ge::test
