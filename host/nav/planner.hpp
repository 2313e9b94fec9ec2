#pragma once
// The planner stage's facade: the app calls step() once per control cycle with the latest
// map, pose, rangers, goal or joystick, and gets the motor command. Per cycle:
//   1. safety supervisor (stop, reason named): pose not finite, motor or sensor fault,
//      tracks stalled (latched until the goal moves or the stick is released), joystick
//      disconnected (joystick mode), no map, stale perception;
//   2. goal: the autonomous goal, or HMMR eq. 8 from the joystick (each new input moves the
//      goal; released = stop);
//   3. deliberative: A* on the map inflated by robot radius + margin (Maier et al. VI.C),
//      every replan_period_ms and whenever the goal moves; no path (or a goal inside an
//      obstacle), autonomous mode: the partial path to the reachable cell nearest the goal,
//      reported as kNoPath (kGoalBlocked) while driving it and standing at its end (facing
//      the goal); joystick mode: no path = stop; a replan keeps the path being driven
//      unless it is blocked or the new one is cheaper by path_switch_ratio (hysteresis;
//      a path that turned the robot round is kept for path_commit_s);
//   4. look-ahead: the furthest path point within lookahead_mm that the straight segment
//      reaches through free cells of the inflated grid (the line-of-sight shortcut; also
//      HMMR's trajectory feasibility check against the floor map);
//   5. reactive: polar histogram of the map and rangers fused with goal seeking (Lin et al.
//      V.C), giving heading and speed;
//   6. speed governor (stop within the free distance ahead given decel and latency), heading
//      control (turn on the spot beyond turn_in_place_rad);
//   7. footprint sweep: the command's arc over the stopping time must not bring the
//      footprint onto an occupied cell (or an obstacle's unseen body, hidden_body_mm);
//      else, with the heading within turn_in_place_rad, a wider arc toward it (1/2, 1/4, 1/8
//      of the turn rate, at 100 mm/s or more where the governor allows), then straight on
//      (with a cell of corridor past the stop margin), then it turns on the spot, turns the
//      other way (and keeps turning that way until it drives again), backs out (for
//      reverse_time_s), or stops (kNoSafeMove), the first of these that is clear;
//   8. HMMR eq. 11 with the slips estimated online from the IMU's yaw rate.
// All buffers are sized at construction; step() does not allocate and does not throw.
// Doubles are used for the scalar control law and geometry (a handful of operations per
// cycle); the per-cell kernels (inflation, A*, histogram) are integer.

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "hal/motor_controller.hpp"
#include "hal/range_sensor.hpp"
#include "host/core/clock.hpp"
#include "host/nav/astar.hpp"
#include "host/nav/footprint_sweep.hpp"
#include "host/nav/inflation.hpp"
#include "host/nav/nav_types.hpp"
#include "host/nav/polar_histogram.hpp"
#include "host/nav/stop_reason.hpp"
#include "host/nav/track_kinematics.hpp"

namespace ge::nav {

enum class ControlMode : std::uint8_t { kAutonomous, kJoystick };

struct PlannerConfig {
  // Robot (robot file: base and limits).
  double robot_length_mm = 400, robot_width_mm = 350;
  double robot_radius_mm = 0;  // 0: half the footprint's diagonal (circumscribed)
  double track_width_mm = 300;
  double max_speed_mm_s = 500;
  double max_yaw_rate_rad_s = 1.5;
  double max_accel_mm_s2 = 1000, max_decel_mm_s2 = 2000;
  double slip_left = 0, slip_right = 0;  // initial slips (HMMR eq. 11)
  bool estimate_slip = true;
  // Goals.
  double goal_tolerance_mm = 150;
  // A reached goal stays reached (the robot stands) until the robot is further than
  // goal_tolerance_mm + this from it or the goal moves by more than a cell: stopping at the
  // tolerance circle's edge, the robot (or its pose estimate) coasting a few mm back out must
  // not set it driving again.
  double goal_hysteresis_mm = 100;
  // The final approach: within this of the goal, facing it, with the corridor toward it shut
  // (its inflation and stop margin reach an obstacle first: a goal by a wall) or at the end of
  // a partial plan (a goal inside the inflation), the robot creeps straight at the goal at
  // final_approach_speed_mm_s while the footprint sweep finds the way clear. 0: off.
  double final_approach_mm = 400;
  double final_approach_speed_mm_s = 100;
  double joystick_scale_mm = 1500;  // HMMR eq. 8's s
  double joystick_deadband = 0.05;
  // Map and planning.
  double cell_mm = 50;
  std::size_t max_map_cells = 200 * 200;
  std::int32_t occupied_percent = 90;
  double inflation_margin_mm = 60;
  // The caution band (inflation.hpp kCaution): cells this close to an obstacle cost
  // caution_weight to enter, and the look-ahead does not cut into them. 0: the
  // circumscribed radius plus the inflation margin (what turning on the spot sweeps);
  // at most the inflation radius: no band.
  double caution_radius_mm = 0;
  std::uint32_t caution_weight = 4;
  std::uint32_t unknown_weight = 2;
  double replan_period_ms = 500;
  // Path hysteresis: a replan keeps the path the robot is driving, re-costed on the new map
  // from the point nearest the robot, unless that path is no longer enterable or the new one
  // is cheaper by more than this share of the new one's cost (planner.cpp). 0: always the
  // new path.
  double path_switch_ratio = 0.25;
  // Commitment: after a replan left the kept path because it was blocked, for a path that
  // turns the robot round (its point half the look-ahead along lies over 90 degrees from the
  // old one's, seen from the robot), that path is kept for this long unless it is blocked in
  // turn, however much cheaper another becomes (planner.cpp). 0: the switch ratio alone.
  double path_commit_s = 8;
  double lookahead_mm = 800;
  // Safety and speed.
  double stale_perception_ms = 500;
  double latency_ms = 100;  // actuation latency; the map's age is added each cycle
  double stop_margin_mm = 50;
  // Reactive layer.
  std::size_t sectors = 72;
  double window_mm = 2000;
  double block_distance_mm = 100;
  double density_half_speed = 1e6;
  // Footprint sweep (footprint_sweep.hpp): the command is checked over the time to stop
  // (latency + v / max_decel) plus this; 0 turns the check off.
  double sweep_extra_s = 0.25;
  double sweep_margin_mm = 10;
  // How far an obstacle's hidden body reaches from a cell seen occupied into unknown cells,
  // for the sweep (footprint_sweep.hpp): 200 mm, seed 7 trial 13's unseen box flank.
  double hidden_body_mm = 200;
  // When neither the command, driving straight on nor turning either way is clear: back
  // out straight at this speed if that is clear (0: stop at once, kNoSafeMove).
  double reverse_speed_mm_s = 150;
  double reverse_time_s = 1.0;  // once it backs out, for this long while the rear is clear
  // Heading control.
  double heading_gain = 2.5;       // omega = gain * heading error
  double turn_in_place_rad = 0.8;  // beyond this heading error, turn on the spot
  // Stall, a motor fault the controller need not report: a track commanded at
  // stall_min_mm_s or more turns at less than stall_fraction of its command (measured_tracks,
  // the encoders) for stall_time_s. The robot is pushing against something its map does not
  // hold (a thin leg, a corner beside the camera's view) or a track is jammed: it stops
  // (kStalled) and stays stopped until the goal moves by more than a cell, the goal is taken
  // away, or the joystick is released. Without it a robot that met a floor-coloured box
  // pushed against it at 500 mm/s for the last 23 s of seed 1 trial 31 of `scripts/trials`.
  // 0: off; without measured_tracks nothing is detected.
  double stall_time_s = 0.5;
  double stall_min_mm_s = 50;
  double stall_fraction = 0.2;
};

struct PlannerInput {
  const LocalMap* map = nullptr;
  core::Nanos map_stamp_ns = 0;  // when the map's newest data was sensed
  Pose pose;
  std::span<const hal::RangeReading> ranges;
  std::span<const RangerPlacement> rangers;  // rangers[i] places ranges[i]
  ControlMode mode = ControlMode::kAutonomous;
  std::optional<Pose> goal;                       // autonomous goal (world)
  std::optional<std::array<double, 2>> joystick;  // (jx, jy) in [-1, 1], joystick mode
  bool joystick_connected = true;
  std::optional<double> imu_yaw_rate_rad_s;
  std::optional<TrackSpeeds> measured_tracks;  // encoder speeds; none: the last command
  bool sensor_fault = false, motor_fault = false;
  core::Nanos now_ns = 0;
};

struct PlannerOutput {
  hal::MotorCommand command;
  StopReason stop = StopReason::kNone;
  bool goal_reached = false;
  double heading_rad = 0;  // world frame, the fused heading
  double speed_mm_s = 0;   // the governed forward speed asked for
  double free_ahead_mm = 0;
  std::optional<Pose> goal;    // the goal in use
  std::span<const Pose> path;  // view into the planner's path buffer (world), for drawing
};

class Planner {
 public:
  // Start-up: allocates; throws std::invalid_argument naming a bad config field.
  explicit Planner(const PlannerConfig& config);

  [[nodiscard]] PlannerOutput step(const PlannerInput& in) noexcept;

  [[nodiscard]] const PlannerConfig& config() const noexcept { return config_; }
  [[nodiscard]] const SlipEstimator& slip() const noexcept { return slip_; }
  [[nodiscard]] const PolarHistogram& histogram() const noexcept { return histogram_; }
  // Cycles whose command the footprint sweep changed (or stopped).
  [[nodiscard]] std::size_t sweep_overrides() const noexcept { return sweep_overrides_; }
  [[nodiscard]] const CostGrid& inflated() const noexcept { return inflator_.grid(); }
  [[nodiscard]] std::size_t replans() const noexcept { return replans_; }
  // Replans that kept the path being driven (PlannerConfig::path_switch_ratio).
  [[nodiscard]] std::size_t paths_kept() const noexcept { return paths_kept_; }

 private:
  [[nodiscard]] PlannerOutput stop(StopReason why) noexcept;
  [[nodiscard]] bool replan(const LocalMap& map, const Pose& pose, core::Nanos now_ns,
                            bool pull_back_goal) noexcept;
  // Of the enterable cells within the goal tolerance (less half a cell) of goal_ (inflated
  // grid), the one nearest the robot at pose, if any.
  [[nodiscard]] std::optional<Pose> free_cell_near_goal(const Pose& pose) const noexcept;
  [[nodiscard]] bool line_of_sight(double x0, double y0, double x1, double y1) const noexcept;
  [[nodiscard]] Pose lookahead_point(const Pose& pose) noexcept;
  // The path kept_[0, n) re-costed on the inflated grid from start as A* counts it, up to
  // its last point inside the grid (how many points that is, and that cell); nullopt when
  // it takes a step A* would not (into an inflated or occupied cell, or cutting a corner) or
  // starts more than two cells from start.
  struct KeptCost {
    std::uint64_t cost = 0;
    std::size_t inside = 0;
    Cell last{};
  };
  [[nodiscard]] std::optional<KeptCost> kept_cost(std::size_t n, Cell start) const noexcept;
  void update_slip(const PlannerInput& in) noexcept;
  // Backs out straight for reverse_time_s from now_ns (while the rear stays clear).
  void start_backing_out(core::Nanos now_ns) noexcept;
  // PlannerConfig::stall_time_s: whether the tracks are stalled (latched), updated from the
  // last command and the measured tracks.
  [[nodiscard]] bool stalled(const PlannerInput& in) noexcept;

  PlannerConfig config_;
  double sweep_reach_mm_;  // what the footprint sweep gathers around the robot (fixed)
  Inflator inflator_;
  AStar astar_;
  PolarHistogram histogram_;
  FootprintSweep sweep_;
  SlipEstimator slip_;
  std::vector<Cell> path_cells_;
  std::vector<Pose> path_;
  std::vector<Pose> kept_;  // the path driven until a replan, from the point nearest the robot
  std::vector<Cell> rest_cells_;  // A*'s path from the kept path's end on
  std::size_t path_len_ = 0;
  std::size_t progress_ = 0;  // index of the path point nearest the robot
  bool have_plan_ = false;
  bool plan_failed_ = false;
  StopReason plan_failure_ = StopReason::kNoPath;
  core::Nanos last_plan_ns_ = 0;
  core::Nanos committed_until_ns_ = 0;  // PlannerConfig::path_commit_s
  std::optional<Pose> goal_;
  std::optional<Pose> planned_goal_;
  Pose target_;                      // what A* aims at: the goal, or the point before it
  bool target_beside_goal_ = false;  // aiming at a free cell within the goal tolerance instead
  // Autonomous mode, the goal cannot be reached: the plan is A*'s partial path to the
  // reachable cell nearest the goal (astar.hpp kPartial), reported as partial_reason_
  // (kNoPath or kGoalBlocked) while the robot drives it and when it stands at its end.
  bool partial_ = false;
  StopReason partial_reason_ = StopReason::kNoPath;
  std::optional<Pose> partial_target_;  // the last partial target (world), kept by a rule
  std::optional<Pose> reached_goal_;    // the goal reached (latched, goal_hysteresis_mm)
  std::optional<std::array<double, 2>> last_joystick_;
  core::Nanos last_joystick_goal_ns_ = 0;
  double joystick_yaw_rad_ = 0;  // the heading when the stick took its value (eq. 8's psi)
  hal::MotorCommand last_command_;
  core::Nanos last_step_ns_ = 0;
  double last_forward_mm_s_ = 0;      // the forward speed last asked for
  std::uint32_t steady_cycles_ = 0;   // cycles the command has been unchanged
  std::int8_t sweep_spin_ = 0;        // turning the long way round (+1 left), 0 not
  std::int8_t closed_turn_ = 0;       // turning off a shut corridor (+1 left), 0 not (step 5)
  core::Nanos backing_until_ns_ = 0;  // backing out until then
  std::optional<core::Nanos> stall_since_ns_;  // a track lagging its command since then
  bool stalled_ = false;                       // latched (PlannerConfig::stall_time_s)
  std::optional<Pose> stalled_goal_;           // the autonomous goal when it latched
  std::size_t replans_ = 0;
  std::size_t paths_kept_ = 0;
  std::size_t sweep_overrides_ = 0;
};

}  // namespace ge::nav
