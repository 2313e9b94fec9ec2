#pragma once
// A pseudo-terminal for serial tests: the driver opens path() (a symlink to the slave, so
// the "device" can vanish and come back under one name); the test plays the device on
// master().

#include <fcntl.h>
#include <pty.h>
#include <stdlib.h>
#include <termios.h>
#include <unistd.h>

#include <filesystem>
#include <span>
#include <string>

namespace ge::test {

class PtyDevice {
 public:
  PtyDevice() {
    char templ[] = "/tmp/ge-pty-XXXXXX";
    if (::mkdtemp(templ) != nullptr) dir_ = templ;
    path_ = dir_ + "/ttyTEST";
    plug();
  }
  ~PtyDevice() {
    unplug();
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  PtyDevice(const PtyDevice&) = delete;
  PtyDevice& operator=(const PtyDevice&) = delete;

  [[nodiscard]] const std::string& path() const { return path_; }
  [[nodiscard]] int master() const { return master_; }
  [[nodiscard]] bool ok() const { return master_ >= 0; }

  bool write(std::span<const std::uint8_t> bytes) {
    return ::write(master_, bytes.data(), bytes.size()) == static_cast<ssize_t>(bytes.size());
  }
  void unplug() {
    if (master_ >= 0) ::close(master_);
    if (slave_ >= 0) ::close(slave_);
    master_ = slave_ = -1;
    std::error_code ec;
    std::filesystem::remove(path_, ec);
  }
  void plug() {
    char name[128] = {};
    if (::openpty(&master_, &slave_, name, nullptr, nullptr) != 0) return;
    termios t{};
    ::tcgetattr(slave_, &t);
    ::cfmakeraw(&t);
    ::tcsetattr(slave_, TCSANOW, &t);
    // Closed at once: the driver's open keeps the slave alive; reads on the master before
    // that would fail, and a second holder would hide the hang-up from the driver.
    ::close(slave_);
    slave_ = -1;
    std::error_code ec;
    std::filesystem::create_symlink(name, path_, ec);
  }

 private:
  std::string dir_;
  std::string path_;
  int master_ = -1;
  int slave_ = -1;
};

}  // namespace ge::test
