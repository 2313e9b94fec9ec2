#pragma once
// A pipeline stage: a unit of per-frame work that a runner thread calls repeatedly.
//
// step() does at most one unit of work (typically: take one frame from the input ring,
// process it, hand it on) and returns at once when there is nothing to do. It never blocks
// on another stage; a source stage may wait a bounded time on its device. step() is the
// real-time path: no allocation, no locks, no exceptions.

#include <string>
#include <string_view>

#include "host/core/stage_stats.hpp"

namespace ge::core {

enum class StepResult {
  kIdle,      // no input right now (input empty, device had no frame)
  kBlocked,   // has input but cannot hand on its output yet (downstream full); retried
  kWorked,    // did one unit of work; the runner records its latency
  kFinished,  // a source that will produce nothing more (end of replay, frame budget)
};

class Stage {
 public:
  explicit Stage(std::string name) : name_(std::move(name)) {}
  virtual ~Stage() = default;
  Stage(const Stage&) = delete;
  Stage& operator=(const Stage&) = delete;

  [[nodiscard]] virtual StepResult step() noexcept = 0;
  // Sources start the flow (camera capture); the runner stops them first when draining.
  [[nodiscard]] virtual bool is_source() const noexcept { return false; }

  [[nodiscard]] const std::string& name() const noexcept { return name_; }
  [[nodiscard]] StageStats& stats() noexcept { return stats_; }
  [[nodiscard]] const StageStats& stats() const noexcept { return stats_; }

 private:
  std::string name_;
  StageStats stats_;
};

}  // namespace ge::core
