#pragma once
// SimWorld: the simulated world in motion. Owns the scene and the robot base, and steps
// physics in lockstep with an injected ManualClock: step(dt) integrates the base in 1 ms
// substeps, moves the ball, detects collisions and only then advances the clock (by each
// substep after its physics), so every sensor read after step() sees the world at the
// clock's time. Nothing here reads real
// time, so a run is a pure function of the world, the robot and the commands.
//
// The base follows HMMR eq. 11: the ground speed of each side is its track speed times
// (1 - slip); forward speed (V_r' + V_l') / 2 and yaw rate (V_r' - V_l') / (2b), with 2b
// the track width. Track speeds follow the commands within the acceleration limits.
// Encoders measure track travel (so slip shows as odometry drift), with a per-side scale
// error drawn from the seed. Collisions: the footprint rectangle against every obstacle's
// floor footprint lower than the robot; a move that would overlap is refused and the
// tracks stall, and each new contact is recorded.
//
// Not thread-safe: one thread steps the world and reads the sensors (groundeye sim does both
// on its main thread, with the pipeline stepped in between).
//
// Devices that run on their own clock inside a step (the virtual MCU, firmware/virtual/
// world_mcu.hpp: its 1 kHz loop reads encoders and writes track commands every 1 ms) attach
// a SubstepObserver: it runs after every substep, with the clock already advanced to the
// substep's end, and may call command_tracks() for the next substep.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "hal/sim/scene.hpp"
#include "hal/sim/world.hpp"
#include "host/core/clock.hpp"

namespace ge::hal::sim {

enum class BaseKind : std::uint8_t { kTracked, kDifferential };

// The robot as physics sees it (from the robot file: base, limits; height from the camera).
struct BaseModel {
  BaseKind kind = BaseKind::kTracked;
  double track_width_mm = 300.0;
  double length_mm = 400.0;
  double width_mm = 350.0;
  double height_mm = 350.0;  // obstacle parts starting higher than this pass over the robot
  double max_speed_mm_s = 500.0;
  double max_accel_mm_s2 = 1000.0;
  double max_decel_mm_s2 = 2000.0;
};

struct BaseState {
  double x_mm = 0.0;
  double y_mm = 0.0;
  double yaw_rad = 0.0;
  std::array<double, 2> track_mm_s{};   // left, right: track surface speed
  std::array<double, 2> target_mm_s{};  // the commanded speed
  double forward_mm_s = 0.0;            // ground truth body velocity (eq. 11)
  double yaw_rate_rad_s = 0.0;
  double forward_accel_mm_s2 = 0.0;
  std::array<double, 2> measured_travel_mm{};  // what the encoders saw
  std::array<std::int64_t, 2> encoder_counts{};
  bool in_contact = false;
};

struct CollisionEvent {
  core::Nanos stamp_ns = 0;
  std::uint16_t obstacle = 0;  // index into World::obstacles
  double x_mm = 0.0;           // robot position at contact
  double y_mm = 0.0;
};

struct OdometryPose {
  double x_mm = 0.0;
  double y_mm = 0.0;
  double yaw_rad = 0.0;
};

class SimWorld;

class SubstepObserver {
 public:
  virtual ~SubstepObserver() = default;
  // Real-time path: no allocation, no I/O.
  virtual void after_substep(SimWorld& world) noexcept = 0;
};

class SimWorld {
 public:
  static constexpr core::Nanos kPhysicsStepNs = core::kNanosPerMilli;
  static constexpr std::size_t kMaxCollisionEvents = 256;

  // The world's time 0 is the clock's time now. Start-up: allocates.
  SimWorld(const World& world, const BaseModel& base, core::ManualClock& clock);
  SimWorld(const SimWorld&) = delete;
  SimWorld& operator=(const SimWorld&) = delete;

  // Advances physics by dt_ns in kPhysicsStepNs substeps, the clock with each substep (so
  // after step() the clock has advanced by dt_ns). No allocation.
  void step(core::Nanos dt_ns) noexcept;

  // At most one observer (nullptr detaches); it must detach before it is destroyed.
  void set_substep_observer(SubstepObserver* observer) noexcept { observer_ = observer; }
  [[nodiscard]] SubstepObserver* substep_observer() const noexcept { return observer_; }

  // Track speed commands (the motor controller's targets), clamped to max_speed.
  void command_tracks(double left_mm_s, double right_mm_s) noexcept;

  [[nodiscard]] const World& world() const noexcept { return scene_.world(); }
  [[nodiscard]] const Scene& scene() const noexcept { return scene_; }
  [[nodiscard]] const BaseModel& base_model() const noexcept { return model_; }
  [[nodiscard]] const BaseState& base() const noexcept { return base_; }
  [[nodiscard]] const OdometryPose& odometry() const noexcept { return odometry_; }
  [[nodiscard]] const core::Clock& clock() const noexcept { return clock_; }
  [[nodiscard]] core::Nanos now_ns() const noexcept { return clock_.now_ns(); }
  [[nodiscard]] double time_s() const noexcept;  // since construction

  // Global brightness at time t_s: the base brightness, replaced by each change once due.
  [[nodiscard]] double brightness_at(double t_s) const noexcept;

  [[nodiscard]] std::uint64_t collision_count() const noexcept { return collisions_; }
  [[nodiscard]] std::span<const CollisionEvent> collision_events() const noexcept {
    return {events_.data(), events_.size()};
  }
  // True when the robot's footprint at (x, y, yaw), grown by margin_mm on every side,
  // overlaps an obstacle it cannot pass.
  [[nodiscard]] bool collides(double x_mm, double y_mm, double yaw_rad,
                              std::uint16_t* obstacle = nullptr,
                              double margin_mm = 0.0) const noexcept;
  // A contact lasts until the robot is this far from the obstacle, so pushing against it
  // (stall, creep, stall) counts as one collision.
  static constexpr double kContactReleaseMm = 5.0;

 private:
  void substep(double dt_s) noexcept;

  Scene scene_;
  BaseModel model_;
  core::ManualClock& clock_;
  core::Nanos t0_ns_;
  BaseState base_;
  OdometryPose odometry_;
  std::array<double, 2> encoder_scale_{1.0, 1.0};
  std::uint64_t collisions_ = 0;
  std::vector<CollisionEvent> events_;  // capacity kMaxCollisionEvents, reserved
  core::Nanos sim_ns_ = 0;              // physics time since construction
  SubstepObserver* observer_ = nullptr;
};

// The scripted path's track commands at time t_s (0, 0 after its end).
void path_command(std::span<const PathSegment> path, double t_s, double& left_mm_s,
                  double& right_mm_s) noexcept;
[[nodiscard]] double path_duration_s(std::span<const PathSegment> path) noexcept;

}  // namespace ge::hal::sim
