#include "host/core/stage_runner.hpp"

#include <pthread.h>
#include <sched.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <string>

namespace ge::core {

namespace {

// Idle back-off: spin briefly (a frame usually arrives within microseconds at full rate),
// then yield, then sleep a little so an idle pipeline does not burn a core. Sleeping is not
// waiting on another stage: no stage ever holds anything this thread needs.
class Backoff {
 public:
  void idle() noexcept {
    ++idle_passes_;
    if (idle_passes_ < 64) return;
    if (idle_passes_ < 256) {
      sched_yield();
      return;
    }
    timespec ts{0, 50'000};  // 50 us
    nanosleep(&ts, nullptr);
  }
  void worked() noexcept { idle_passes_ = 0; }

 private:
  unsigned idle_passes_ = 0;
};

}  // namespace

StageRunner::StageRunner(const Clock& timing_clock, LogFn log)
    : clock_(timing_clock), log_(std::move(log)) {}

StageRunner::~StageRunner() {
  abort();
  join();
}

void StageRunner::log(std::string_view msg) const {
  if (log_) {
    log_(msg);
  } else {
    std::fprintf(stderr, "groundeye: %.*s\n", static_cast<int>(msg.size()), msg.data());
  }
}

void StageRunner::add_group(ThreadSpec spec, std::vector<Stage*> stages) {
  auto g = std::make_unique<Group>();
  g->spec = std::move(spec);
  for (Stage* s : stages) {
    auto slot = std::make_unique<Slot>();
    slot->stage = s;
    slot->order = slots_.size();
    g->slots.push_back(slot.get());
    slots_.push_back(std::move(slot));
  }
  groups_.push_back(std::move(g));
}

std::vector<const Stage*> StageRunner::stages() const {
  std::vector<const Stage*> out;
  for (const auto& s : slots_) out.push_back(s->stage);
  return out;
}

Status StageRunner::start() {
  if (started_) return make_error(ErrorCode::kInvalidArgument, "stage runner already started");
  if (groups_.empty()) return make_error(ErrorCode::kInvalidArgument, "no stages to run");
  started_ = true;
  reports_.resize(groups_.size());
  running_threads_.store(groups_.size(), std::memory_order_relaxed);
  for (std::size_t i = 0; i < groups_.size(); ++i) {
    Group& g = *groups_[i];
    reports_[i].name = g.spec.name;
    g.thread = std::thread([this, &g, i] { run_group(g, i); });
  }
  return Status::ok_status();
}

void StageRunner::request_stop() noexcept {
  stop_sources_.store(true, std::memory_order_release);
}

void StageRunner::abort() noexcept {
  stop_sources_.store(true, std::memory_order_release);
  abort_.store(true, std::memory_order_release);
}

void StageRunner::join() {
  for (auto& g : groups_) {
    if (g->thread.joinable()) g->thread.join();
  }
}

bool StageRunner::finished() const noexcept {
  return started_ && running_threads_.load(std::memory_order_acquire) == 0;
}

bool StageRunner::upstream_done(std::size_t order) const noexcept {
  for (std::size_t i = 0; i < order; ++i) {
    // Acquire pairs with the release that marked the upstream stage done: everything it
    // pushed before that is visible, so an empty input now means empty forever.
    if (!slots_[i]->done.load(std::memory_order_acquire)) return false;
  }
  return true;
}

void StageRunner::run_group(Group& g, std::size_t report_index) noexcept {
  ThreadSetupReport& report = reports_[report_index];
  pthread_t self = pthread_self();
  {
    char tname[16] = {};
    std::snprintf(tname, sizeof tname, "%s", g.spec.name.c_str());
    pthread_setname_np(self, tname);
  }
  if (g.spec.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(g.spec.cpu, &set);
    const int rc = pthread_setaffinity_np(self, sizeof set, &set);
    report.pinned = rc == 0;
    if (rc != 0) {
      log("stage thread '" + g.spec.name + "': cannot pin to CPU " + std::to_string(g.spec.cpu) +
          " (" + std::strerror(rc) +
          "); check pipeline.*.cpu in the robot file. Running unpinned.");
    }
  }
  if (g.spec.priority > 0) {
    sched_param param{};
    param.sched_priority = g.spec.priority;
    const int rc = pthread_setschedparam(self, SCHED_FIFO, &param);
    report.realtime = rc == 0;
    if (rc != 0) {
      log("stage thread '" + g.spec.name + "': SCHED_FIFO priority " +
          std::to_string(g.spec.priority) + " not permitted (" + std::strerror(rc) +
          "); running at normal priority. Grant it with CAP_SYS_NICE or an rtprio limit.");
    }
  }

  Backoff backoff;
  for (;;) {
    if (abort_.load(std::memory_order_acquire)) break;
    const bool stopping = stop_sources_.load(std::memory_order_acquire);
    bool any_worked = false;
    bool all_done = true;
    for (Slot* slot : g.slots) {
      if (slot->done.load(std::memory_order_relaxed)) continue;
      Stage& stage = *slot->stage;
      if (stopping && stage.is_source()) {
        slot->done.store(true, std::memory_order_release);
        continue;
      }
      // Read before stepping: if upstream was already done, an idle step below proves
      // this stage's input is drained for good.
      const bool upstream_was_done = upstream_done(slot->order);
      const Nanos t0 = clock_.now_ns();
      const StepResult r = stage.step();
      if (r == StepResult::kWorked) {
        stage.stats().record_latency(clock_.now_ns() - t0);
        any_worked = true;
        all_done = false;
      } else if (r == StepResult::kFinished) {
        slot->done.store(true, std::memory_order_release);
      } else if (r == StepResult::kIdle && !stage.is_source() && upstream_was_done) {
        slot->done.store(true, std::memory_order_release);
      } else {
        all_done = false;
      }
    }
    if (all_done) break;
    if (any_worked)
      backoff.worked();
    else
      backoff.idle();
  }
  running_threads_.fetch_sub(1, std::memory_order_acq_rel);
}

}  // namespace ge::core
