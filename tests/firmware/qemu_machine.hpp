#pragma once
// QemuMachine: one qemu-system-arm process running a firmware image, its first USART on a
// pseudo-terminal. Owns the process: the destructor stops it (SIGTERM, then SIGKILL).
// QEMU's own output goes to a log file, printed by the tests when they fail.

#include <sys/types.h>

#include <string>
#include <utility>
#include <vector>

#include "host/core/clock.hpp"

namespace ge::test {

// The executable's full path, or "" when it is on no PATH directory.
[[nodiscard]] std::string find_on_path(const std::string& name);

struct QemuOptions {
  std::string qemu = "qemu-system-arm";  // full path (find_on_path)
  std::string machine = "netduinoplus2";
  std::string kernel;  // the ELF
  std::string log_path;
  // Extra arguments, e.g. {"-icount", "shift=3,sleep=off"}.
  std::vector<std::string> extra;
};

class QemuMachine {
 public:
  explicit QemuMachine(QemuOptions options) noexcept : options_(std::move(options)) {}
  ~QemuMachine();
  QemuMachine(const QemuMachine&) = delete;
  QemuMachine& operator=(const QemuMachine&) = delete;

  // Starts QEMU and waits (up to timeout_ns of wall time) for it to name its pty in the
  // log ("char device redirected to /dev/pts/N"). False with error() filled otherwise.
  [[nodiscard]] bool start(core::Nanos timeout_ns);
  [[nodiscard]] const std::string& pty() const noexcept { return pty_; }
  [[nodiscard]] const std::string& error() const noexcept { return error_; }
  [[nodiscard]] bool running() noexcept;
  [[nodiscard]] std::string log() const;
  void stop() noexcept;

 private:
  QemuOptions options_;
  pid_t pid_ = -1;
  std::string pty_;
  std::string error_;
};

}  // namespace ge::test
