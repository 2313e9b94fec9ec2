#include "tests/linux/fake_zlac_server.hpp"

#include <fcntl.h>
#include <modbus.h>
#include <poll.h>
#include <pty.h>
#include <stdlib.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "hal/linux/zlac8015d_registers.hpp"

namespace ge::test {

namespace {
constexpr std::uint16_t kMapStart = 0x2000;
constexpr std::uint16_t kMapCount = 0xB0;
constexpr int kSlaveId = 1;
modbus_mapping_t* as_map(void* p) {
  return static_cast<modbus_mapping_t*>(p);
}

// The length of the Modbus RTU reply that starts at b (n bytes so far), or 0 while it
// cannot be told yet: exception 5, read registers 5 + byte count, write register(s) 8.
std::size_t reply_length(const std::uint8_t* b, std::size_t n) {
  if (n < 2) return 0;
  const std::uint8_t function = b[1];
  if ((function & 0x80) != 0) return 5;
  if (function == 0x03 || function == 0x04) return n < 3 ? 0 : 5 + std::size_t{b[2]};
  if (function == 0x06 || function == 0x10) return 8;
  return n;  // not a reply this server sends: pass on what there is
}

bool make_pty(int& master, int& slave, std::string& path) {
  char name[128] = {};
  if (::openpty(&master, &slave, name, nullptr, nullptr) != 0) return false;
  termios t{};
  ::tcgetattr(slave, &t);
  ::cfmakeraw(&t);  // no echo, no line editing before libmodbus sets its own mode
  ::tcsetattr(slave, TCSANOW, &t);
  ::fcntl(master, F_SETFL, ::fcntl(master, F_GETFL) | O_NONBLOCK);
  path = name;
  return true;
}
}  // namespace

FakeZlacServer::FakeZlacServer() {
  char templ[] = "/tmp/ge-zlac-XXXXXX";
  if (::mkdtemp(templ) == nullptr) return;
  dir_ = templ;
  link_path_ = dir_ + "/ttyZLAC";
  if (!open_client_pty()) return;
  if (!make_pty(server_master_, server_slave_, server_path_)) return;
  mapping_ = modbus_mapping_new_start_address(0, 0, 0, 0, kMapStart, kMapCount, 0, 0);
  if (mapping_ == nullptr) return;
  server_thread_ = std::thread([this] { serve(); });
  relay_thread_ = std::thread([this] { relay(); });
  // Returns as soon as the server thread is up; the bound only matters when it never is.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (!server_ready_.load() && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ok_ = server_ready_.load();
}

FakeZlacServer::~FakeZlacServer() {
  stop_.store(true);
  if (server_thread_.joinable()) server_thread_.join();
  if (relay_thread_.joinable()) relay_thread_.join();
  for (int fd : {client_master_, client_slave_, server_master_, server_slave_}) {
    if (fd >= 0) ::close(fd);
  }
  if (mapping_ != nullptr) modbus_mapping_free(as_map(mapping_));
  std::error_code ec;
  if (!dir_.empty()) std::filesystem::remove_all(dir_, ec);
}

bool FakeZlacServer::open_client_pty() {
  int m = -1;
  int s = -1;
  std::string path;
  if (!make_pty(m, s, path)) return false;
  std::error_code ec;
  std::filesystem::remove(link_path_, ec);
  std::filesystem::create_symlink(path, link_path_, ec);
  if (ec) return false;
  client_master_ = m;
  client_slave_ = s;
  return true;
}

void FakeZlacServer::unplug() {
  std::lock_guard lock(mutex_);
  ::close(client_master_);
  ::close(client_slave_);
  client_master_ = -1;
  client_slave_ = -1;
  std::error_code ec;
  std::filesystem::remove(link_path_, ec);
}

void FakeZlacServer::replug() {
  std::lock_guard lock(mutex_);
  (void)open_client_pty();
}

std::uint16_t FakeZlacServer::reg(std::uint16_t address) {
  std::lock_guard lock(mutex_);
  return as_map(mapping_)->tab_registers[address - kMapStart];
}

void FakeZlacServer::set_reg(std::uint16_t address, std::uint16_t value) {
  std::lock_guard lock(mutex_);
  as_map(mapping_)->tab_registers[address - kMapStart] = value;
}

void FakeZlacServer::set_fault(int channel, std::uint16_t code) {
  std::lock_guard lock(mutex_);
  as_map(mapping_)->tab_registers[hal::zlac::kRegFaultLeft + channel - kMapStart] = code;
  if (code != 0) enabled_ = false;
  apply_model(nullptr, 0);
}

void FakeZlacServer::fail_next(int exception_code, int count) {
  std::lock_guard lock(mutex_);
  fail_code_ = exception_code;
  fail_count_ = count;
}

void FakeZlacServer::drop_replies(int count) {
  std::lock_guard lock(mutex_);
  drop_count_ = count;
}

void FakeZlacServer::corrupt_replies(int count) {
  std::lock_guard lock(mutex_);
  corrupt_count_ = count;
}

bool FakeZlacServer::enabled() {
  std::lock_guard lock(mutex_);
  return enabled_;
}

int FakeZlacServer::requests() {
  std::lock_guard lock(mutex_);
  return requests_;
}

void FakeZlacServer::apply_model(const std::uint8_t* q, int length) {
  namespace z = hal::zlac;
  std::uint16_t* r = as_map(mapping_)->tab_registers;
  auto at = [&](std::uint16_t address) -> std::uint16_t& { return r[address - kMapStart]; };
  if (q != nullptr && length >= 6) {
    const int function = q[1];
    const int address = q[2] << 8 | q[3];
    const bool writes_control = (function == 0x06 && address == z::kRegControlWord) ||
                                (function == 0x10 && address <= z::kRegControlWord &&
                                 address + (q[4] << 8 | q[5]) > z::kRegControlWord);
    if (writes_control) {
      switch (at(z::kRegControlWord)) {
        case z::kCmdEnable:
          enabled_ = at(z::kRegFaultLeft) == 0 && at(z::kRegFaultLeft + 1) == 0;
          break;
        case z::kCmdStop: enabled_ = false; break;
        case z::kCmdEstop:
          enabled_ = false;
          at(z::kRegTargetSpeedLeft) = 0;
          at(z::kRegTargetSpeedLeft + 1) = 0;
          break;
        case z::kCmdClearFault:
          at(z::kRegFaultLeft) = 0;
          at(z::kRegFaultLeft + 1) = 0;
          break;
        default: break;
      }
    }
  }
  const bool driving = enabled_ && at(z::kRegControlMode) == z::kModeVelocity;
  for (int i = 0; i < 2; ++i) {
    const int target = z::as_signed(at(static_cast<std::uint16_t>(z::kRegTargetSpeedLeft + i)));
    at(static_cast<std::uint16_t>(0x20AB + i)) =
        static_cast<std::uint16_t>(static_cast<std::int16_t>(driving ? target * 10 : 0));
  }
}

void FakeZlacServer::serve() {
  modbus_t* ctx = modbus_new_rtu(server_path_.c_str(), 115200, 'N', 8, 1);
  if (ctx == nullptr) return;
  modbus_set_slave(ctx, kSlaveId);
  if (modbus_connect(ctx) != 0) {
    modbus_free(ctx);
    return;
  }
  modbus_set_indication_timeout(ctx, 0, 20000);
  server_ready_.store(true);
  std::uint8_t query[MODBUS_RTU_MAX_ADU_LENGTH];
  while (!stop_.load()) {
    const int rc = modbus_receive(ctx, query);
    if (rc <= 0) continue;  // time-out, a corrupt request, or one for another slave
    std::lock_guard lock(mutex_);
    ++requests_;
    if (fail_count_ > 0) {
      --fail_count_;
      modbus_reply_exception(ctx, query, static_cast<unsigned>(fail_code_));
      continue;
    }
    modbus_reply(ctx, query, rc, as_map(mapping_));
    apply_model(query, rc);
  }
  modbus_close(ctx);
  modbus_free(ctx);
}

void FakeZlacServer::relay() {
  std::uint8_t buf[512];
  // A reply is dropped or corrupted whole. The server writes each reply at once, but the pty
  // may hand it to this end in pieces (a loaded machine delays the kernel's flush worker);
  // acting on a piece would drop half a reply and pass the rest on as the next one.
  std::uint8_t reply[512];
  std::size_t have = 0;
  while (!stop_.load()) {
    int client = -1;
    {
      std::lock_guard lock(mutex_);
      client = client_master_;
    }
    pollfd fds[2] = {{server_master_, POLLIN, 0}, {client, POLLIN, 0}};
    if (::poll(fds, client >= 0 ? 2 : 1, 5) <= 0) continue;
    std::lock_guard lock(mutex_);
    if (client != client_master_) continue;  // unplugged meanwhile
    if (client >= 0 && (fds[1].revents & POLLIN) != 0) {
      const ssize_t n = ::read(client, buf, sizeof buf);
      if (n > 0) (void)!::write(server_master_, buf, static_cast<std::size_t>(n));
    }
    if ((fds[0].revents & POLLIN) != 0) {
      const ssize_t n = ::read(server_master_, reply + have, sizeof reply - have);
      if (n <= 0) continue;
      have += static_cast<std::size_t>(n);
      if (client < 0) {  // unplugged: the reply goes nowhere
        have = 0;
        continue;
      }
      for (std::size_t len = reply_length(reply, have); len > 0 && len <= have;
           len = reply_length(reply, have)) {
        if (drop_count_ > 0) {
          --drop_count_;
        } else {
          if (corrupt_count_ > 0) {
            --corrupt_count_;
            reply[len - 1] ^= 0x5A;  // a CRC byte
          }
          (void)!::write(client, reply, len);
        }
        std::memmove(reply, reply + len, have - len);
        have -= len;
      }
      if (have == sizeof reply) have = 0;  // no reply is this long: resynchronise
    }
  }
}

}  // namespace ge::test
