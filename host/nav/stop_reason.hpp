#pragma once
// Why the planner commands zero speed this cycle (kNone: it is driving), or, for kNoPath and
// kGoalBlocked in autonomous mode, why it drives a partial plan instead of one to the goal:
// the reason stays the same while it drives the partial path and when it stands at its end.

#include <cstddef>
#include <cstdint>

namespace ge::nav {

enum class StopReason : std::uint8_t {
  kNone,                  // driving
  kNoGoal,                // autonomous mode without a goal
  kGoalReached,           // within goal_tolerance_mm of the goal
  kJoystickReleased,      // joystick mode, stick at rest (0, 0): HMMR semi-autonomous stop
  kJoystickDisconnected,  // joystick mode, the device went away
  kNoMap,                 // no map given yet
  kBadMap,                // map cell size differs from the config, or it exceeds the capacity
  kStalePerception,       // newest map older than stale_perception_ms
  kSensorFault,           // a sensor reports a fault
  kMotorFault,            // the motor controller reports a fault
  kPoseNotFinite,         // pose or joystick holds NaN/inf
  kStartBlocked,          // the robot's own cell is inside an inflated obstacle
  kNoPath,                // A* found no path to the goal (driving to the reachable cell nearest it)
  kGoalBlocked,           // the goal is in an obstacle on the map (driving to the nearest cell)
  kNoSafeMove,            // every move it may make would touch an obstacle (footprint sweep)
  kStalled,               // a track does not turn though commanded (PlannerConfig::stall_*)
};
inline constexpr std::size_t kStopReasons = static_cast<std::size_t>(StopReason::kStalled) + 1;

[[nodiscard]] constexpr const char* to_string(StopReason r) noexcept {
  switch (r) {
    case StopReason::kNone: return "none";
    case StopReason::kNoGoal: return "no goal";
    case StopReason::kGoalReached: return "goal reached";
    case StopReason::kJoystickReleased: return "joystick released";
    case StopReason::kJoystickDisconnected: return "joystick disconnected";
    case StopReason::kNoMap: return "no map";
    case StopReason::kBadMap: return "map does not fit the planner (cell size or capacity)";
    case StopReason::kStalePerception: return "perception stale";
    case StopReason::kSensorFault: return "sensor fault";
    case StopReason::kMotorFault: return "motor fault";
    case StopReason::kPoseNotFinite: return "pose not finite";
    case StopReason::kStartBlocked: return "robot inside an inflated obstacle";
    case StopReason::kNoPath: return "no path to the goal";
    case StopReason::kGoalBlocked: return "goal inside an obstacle (stopped before it)";
    case StopReason::kNoSafeMove: return "no move clear of obstacles (boxed in)";
    case StopReason::kStalled:
      return "tracks stalled: commanded but not turning (blocked or jammed; a new goal or "
             "joystick input resumes)";
  }
  return "unknown";
}

}  // namespace ge::nav
