#pragma once
// Runs pipeline stages on threads: one thread per group of stages (one stage per group is
// the usual choice; several small stages can share a core). Each group can be pinned to a
// CPU and given a SCHED_FIFO priority; when the OS refuses (no CAP_SYS_NICE / rtprio), the
// runner logs one line saying so and runs at normal priority.
//
// Stop and drain: stages are numbered in the order they were added, which must be pipeline
// order. request_stop() stops the sources; every other stage keeps running until all the
// stages before it are done and it has nothing left to do, so every frame already in flight
// is finished. A source that returns kFinished starts the same drain on its own.

#include <atomic>
#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "host/core/clock.hpp"
#include "host/core/result.hpp"
#include "host/core/stage.hpp"

namespace ge::core {

struct ThreadSpec {
  std::string name;  // shown in logs and as the thread name (first 15 characters)
  int cpu = -1;      // pin to this CPU; -1: let the OS choose
  int priority = 0;  // 1..99: SCHED_FIFO at this priority; 0: normal scheduling
};

struct ThreadSetupReport {
  std::string name;
  bool pinned = false;    // affinity applied
  bool realtime = false;  // SCHED_FIFO applied
};

class StageRunner {
 public:
  using LogFn = std::function<void(std::string_view)>;

  // timing_clock measures step latencies (the monotonic clock in production; tests can
  // pass a manual clock). log receives start-up and shutdown messages (stderr by default).
  explicit StageRunner(const Clock& timing_clock, LogFn log = {});
  ~StageRunner();
  StageRunner(const StageRunner&) = delete;
  StageRunner& operator=(const StageRunner&) = delete;

  // Start-up: add groups in pipeline order. Stages must outlive the runner's threads.
  void add_group(ThreadSpec spec, std::vector<Stage*> stages);

  [[nodiscard]] Status start();
  // Asks the sources to stop; the rest drain. Returns at once; join() waits.
  void request_stop() noexcept;
  // Stops every stage after its current step, leaving frames in flight (shutdown on fault).
  void abort() noexcept;
  // Waits until every thread has finished (after request_stop(), abort(), or when all
  // sources finished by themselves).
  void join();
  [[nodiscard]] bool finished() const noexcept;

  [[nodiscard]] const std::vector<ThreadSetupReport>& thread_reports() const noexcept {
    return reports_;
  }
  [[nodiscard]] std::vector<const Stage*> stages() const;

 private:
  struct Slot {
    Stage* stage;
    std::size_t order;              // position in the pipeline
    std::atomic<bool> done{false};  // no more work will ever come out of this stage
  };
  struct Group {
    ThreadSpec spec;
    std::vector<Slot*> slots;
    std::thread thread;
  };

  void run_group(Group& g, std::size_t report_index) noexcept;
  [[nodiscard]] bool upstream_done(std::size_t order) const noexcept;
  void log(std::string_view msg) const;

  const Clock& clock_;
  LogFn log_;
  std::vector<std::unique_ptr<Slot>> slots_;
  std::vector<std::unique_ptr<Group>> groups_;
  std::vector<ThreadSetupReport> reports_;
  std::atomic<bool> stop_sources_{false};
  std::atomic<bool> abort_{false};
  std::atomic<std::size_t> running_threads_{0};
  bool started_ = false;
};

}  // namespace ge::core
