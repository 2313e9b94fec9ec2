#include "tests/firmware/qemu_machine.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <sstream>

namespace ge::test {

namespace {

void nap_ms(int ms) {
  timespec t{0, static_cast<long>(ms) * 1'000'000L};
  nanosleep(&t, nullptr);
}

}  // namespace

std::string find_on_path(const std::string& name) {
  const char* path = std::getenv("PATH");
  if (path == nullptr) return "";
  std::stringstream dirs(path);
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    if (dir.empty()) continue;
    const std::string full = dir + "/" + name;
    if (::access(full.c_str(), X_OK) == 0) return full;
  }
  return "";
}

QemuMachine::~QemuMachine() {
  stop();
}

bool QemuMachine::start(core::Nanos timeout_ns) {
  const int log_fd =
      ::open(options_.log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (log_fd < 0) {
    error_ = "cannot create the QEMU log " + options_.log_path + ": " + std::strerror(errno);
    return false;
  }
  std::vector<std::string> args{options_.qemu, "-M",           options_.machine, "-nographic",
                                "-monitor",    "none",         "-serial",        "pty",
                                "-kernel",     options_.kernel};
  args.insert(args.end(), options_.extra.begin(), options_.extra.end());
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);

  pid_ = ::fork();
  if (pid_ < 0) {
    error_ = std::string("fork failed: ") + std::strerror(errno);
    ::close(log_fd);
    return false;
  }
  if (pid_ == 0) {
    ::dup2(log_fd, STDOUT_FILENO);
    ::dup2(log_fd, STDERR_FILENO);
    const int null_fd = ::open("/dev/null", O_RDONLY);
    if (null_fd >= 0) ::dup2(null_fd, STDIN_FILENO);
    ::execv(argv[0], argv.data());
    _exit(127);
  }
  ::close(log_fd);

  // QEMU prints "char device redirected to /dev/pts/N (label serial0)". Plain string search:
  // GCC 12's std::regex trips -Wmaybe-uninitialized in optimised sanitizer builds.
  const std::string marker = "char device redirected to ";
  const core::MonotonicClock clock;
  const core::Nanos deadline = clock.now_ns() + timeout_ns;
  while (clock.now_ns() < deadline) {
    const std::string text = log();
    if (const std::size_t at = text.find(marker); at != std::string::npos) {
      const std::size_t start = at + marker.size();
      std::size_t end = start;
      while (end < text.size() && text[end] != ' ' && text[end] != '\n') ++end;
      // Only a complete path: the line may still be arriving.
      if (end < text.size() && text.compare(start, 9, "/dev/pts/") == 0) {
        pty_ = text.substr(start, end - start);
        return true;
      }
    }
    if (!running()) {
      error_ = "QEMU exited before naming its pty; its output:\n" + text;
      return false;
    }
    nap_ms(10);
  }
  error_ = "QEMU named no pty within the time-out; its output:\n" + log();
  return false;
}

bool QemuMachine::running() noexcept {
  if (pid_ <= 0) return false;
  int status = 0;
  if (::waitpid(pid_, &status, WNOHANG) == pid_) {
    pid_ = -1;
    return false;
  }
  return true;
}

std::string QemuMachine::log() const {
  std::ifstream in(options_.log_path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void QemuMachine::stop() noexcept {
  if (pid_ <= 0) return;
  ::kill(pid_, SIGTERM);
  for (int i = 0; i < 200; ++i) {  // 2 s for QEMU to exit on its own
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      return;
    }
    nap_ms(10);
  }
  ::kill(pid_, SIGKILL);
  int status = 0;
  ::waitpid(pid_, &status, 0);
  pid_ = -1;
}

}  // namespace ge::test
