#include "host/nav/planner.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "host/nav/joystick_goal.hpp"
#include "host/nav/speed_governor.hpp"

namespace ge::nav {

namespace {

// While a turn off a shut corridor is latched, the reactive layer aims just past the shut
// cone's edge on the latched side: the free sector nearest there (step 5).
constexpr double kClosedEdgeRad = 0.01;

void require(bool ok, const char* field, double value, const char* what) {
  if (!ok) {
    throw std::invalid_argument(std::string("nav planner config: ") + field + " = " +
                                std::to_string(value) + " is invalid: " + what);
  }
}

const PlannerConfig& validated(const PlannerConfig& c) {
  require(c.robot_length_mm > 0, "robot_length_mm", c.robot_length_mm, "must be > 0");
  require(c.robot_width_mm > 0, "robot_width_mm", c.robot_width_mm, "must be > 0");
  require(c.robot_radius_mm >= 0, "robot_radius_mm", c.robot_radius_mm,
          "must be >= 0 (0: derived from length and width)");
  require(c.track_width_mm > 0, "track_width_mm", c.track_width_mm, "must be > 0");
  require(c.max_speed_mm_s > 0, "max_speed_mm_s", c.max_speed_mm_s, "must be > 0");
  require(c.max_yaw_rate_rad_s > 0, "max_yaw_rate_rad_s", c.max_yaw_rate_rad_s, "must be > 0");
  require(c.max_accel_mm_s2 > 0, "max_accel_mm_s2", c.max_accel_mm_s2, "must be > 0");
  require(c.max_decel_mm_s2 > 0, "max_decel_mm_s2", c.max_decel_mm_s2, "must be > 0");
  require(c.slip_left >= 0 && c.slip_left < 0.9, "slip_left", c.slip_left, "must be in [0, 0.9)");
  require(c.slip_right >= 0 && c.slip_right < 0.9, "slip_right", c.slip_right,
          "must be in [0, 0.9)");
  require(c.goal_tolerance_mm > 0, "goal_tolerance_mm", c.goal_tolerance_mm, "must be > 0");
  require(c.goal_hysteresis_mm >= 0, "goal_hysteresis_mm", c.goal_hysteresis_mm, "must be >= 0");
  require(c.joystick_scale_mm > 0, "joystick_scale_mm", c.joystick_scale_mm, "must be > 0");
  require(c.joystick_deadband >= 0 && c.joystick_deadband < 1, "joystick_deadband",
          c.joystick_deadband, "must be in [0, 1)");
  require(c.replan_period_ms > 0, "replan_period_ms", c.replan_period_ms, "must be > 0");
  require(c.path_switch_ratio >= 0 && c.path_switch_ratio <= 10, "path_switch_ratio",
          c.path_switch_ratio, "must be in [0, 10]");
  require(c.path_commit_s >= 0 && c.path_commit_s <= 600, "path_commit_s", c.path_commit_s,
          "must be in [0, 600] s");
  require(c.lookahead_mm >= c.cell_mm, "lookahead_mm", c.lookahead_mm, "must be >= cell_mm");
  require(c.stale_perception_ms > 0, "stale_perception_ms", c.stale_perception_ms, "must be > 0");
  require(c.latency_ms >= 0, "latency_ms", c.latency_ms, "must be >= 0");
  require(c.stop_margin_mm >= 0, "stop_margin_mm", c.stop_margin_mm, "must be >= 0");
  require(c.inflation_margin_mm >= 0, "inflation_margin_mm", c.inflation_margin_mm, "must be >= 0");
  require(c.caution_radius_mm >= 0, "caution_radius_mm", c.caution_radius_mm,
          "must be >= 0 (0: circumscribed radius + inflation margin)");
  require(c.caution_weight >= 1, "caution_weight", c.caution_weight, "must be >= 1");
  require(c.sweep_extra_s >= 0, "sweep_extra_s", c.sweep_extra_s, "must be >= 0 (0: no sweep)");
  require(c.sweep_margin_mm >= 0, "sweep_margin_mm", c.sweep_margin_mm, "must be >= 0");
  require(c.stall_time_s >= 0, "stall_time_s", c.stall_time_s, "must be >= 0 (0: no stall check)");
  require(c.stall_min_mm_s > 0, "stall_min_mm_s", c.stall_min_mm_s, "must be > 0");
  require(c.stall_fraction >= 0 && c.stall_fraction < 1, "stall_fraction", c.stall_fraction,
          "must be 0 to below 1");
  require(c.hidden_body_mm >= 0 && c.hidden_body_mm <= 100 * c.cell_mm, "hidden_body_mm",
          c.hidden_body_mm, "must be 0 to 100 cells");
  require(c.reverse_speed_mm_s >= 0 && c.reverse_speed_mm_s <= c.max_speed_mm_s,
          "reverse_speed_mm_s", c.reverse_speed_mm_s, "must be in [0, max_speed_mm_s]");
  require(c.reverse_time_s >= 0, "reverse_time_s", c.reverse_time_s, "must be >= 0");
  require(c.final_approach_mm >= 0, "final_approach_mm", c.final_approach_mm, "must be >= 0");
  require(c.final_approach_speed_mm_s > 0, "final_approach_speed_mm_s", c.final_approach_speed_mm_s,
          "must be > 0");
  require(c.heading_gain > 0, "heading_gain", c.heading_gain, "must be > 0");
  require(c.turn_in_place_rad > 0 && c.turn_in_place_rad <= kPi, "turn_in_place_rad",
          c.turn_in_place_rad, "must be in (0, pi]");
  return c;
}

double radius_of(const PlannerConfig& c) {
  return c.robot_radius_mm > 0 ? c.robot_radius_mm
                               : std::hypot(c.robot_length_mm, c.robot_width_mm) / 2;
}

InflationConfig inflation_of(const PlannerConfig& c) {
  const double caution =
      c.caution_radius_mm > 0
          ? c.caution_radius_mm
          : std::hypot(c.robot_length_mm, c.robot_width_mm) / 2 + c.inflation_margin_mm;
  return {c.cell_mm, radius_of(c) + c.inflation_margin_mm, c.occupied_percent, c.max_map_cells,
          caution};
}

AStarConfig astar_of(const PlannerConfig& c) {
  return {c.max_map_cells, c.unknown_weight, 8, c.caution_weight};
}

ReactiveConfig reactive_of(const PlannerConfig& c) {
  ReactiveConfig r;
  r.sectors = c.sectors;
  r.window_mm = c.window_mm;
  r.robot_radius_mm = radius_of(c);
  r.half_length_mm = c.robot_length_mm / 2;
  r.half_width_mm = c.robot_width_mm / 2;
  r.corridor_margin_mm = c.inflation_margin_mm;  // the corridor matches the inflated map
  r.occupied_percent = c.occupied_percent;
  r.block_distance_mm = c.block_distance_mm;
  r.density_half_speed = c.density_half_speed;
  r.ranger_max_age_ms = c.stale_perception_ms;
  return r;
}

// The sweep's reach: the footprint's corners plus the longest stopping run at full speed.
double sweep_reach_mm(const PlannerConfig& c) {
  const double stop_s = c.latency_ms / 1e3 + c.max_speed_mm_s / c.max_decel_mm_s2 + c.sweep_extra_s;
  return std::hypot(c.robot_length_mm, c.robot_width_mm) / 2 + c.sweep_margin_mm + c.cell_mm +
         c.max_speed_mm_s * stop_s;
}

SweepConfig sweep_of(const PlannerConfig& c) {
  SweepConfig s;
  s.half_length_mm = c.robot_length_mm / 2;
  s.half_width_mm = c.robot_width_mm / 2;
  s.margin_mm = c.sweep_margin_mm;
  s.occupied_percent = c.occupied_percent;
  const double side = 2 * sweep_reach_mm(c) / c.cell_mm + 2;
  s.max_points = static_cast<std::size_t>(side * side);
  s.hidden_body_cells = static_cast<std::int32_t>(std::lround(c.hidden_body_mm / c.cell_mm));
  const double window = side + 2.0 * s.hidden_body_cells + 1;
  s.max_window_cells = static_cast<std::size_t>(window * window);
  return s;
}

SlipEstimatorConfig slip_of(const PlannerConfig& c) {
  SlipEstimatorConfig s;
  s.track_width_mm = c.track_width_mm;
  s.slip_left = c.slip_left;
  s.slip_right = c.slip_right;
  return s;
}

// Records the cycle's time when step() returns, on every return path.
struct Stamp {
  core::Nanos& last;
  core::Nanos now;
  ~Stamp() { last = now; }
};

bool finite(const Pose& p) noexcept {
  return std::isfinite(p.x_mm) && std::isfinite(p.y_mm) && std::isfinite(p.yaw_rad);
}

double distance(const Pose& a, const Pose& b) noexcept {
  return std::hypot(a.x_mm - b.x_mm, a.y_mm - b.y_mm);
}

}  // namespace

Planner::Planner(const PlannerConfig& config)
    : config_(validated(config)),
      sweep_reach_mm_(sweep_reach_mm(config_)),
      inflator_(inflation_of(config)),
      astar_(astar_of(config)),
      histogram_(reactive_of(config)),
      sweep_(sweep_of(config)),
      slip_(slip_of(config)) {
  path_cells_.assign(config.max_map_cells, Cell{});
  path_.assign(config.max_map_cells, Pose{});
  kept_.assign(config.max_map_cells, Pose{});
  rest_cells_.assign(config.max_map_cells, Cell{});
}

PlannerOutput Planner::stop(StopReason why) noexcept {
  PlannerOutput out;
  out.stop = why;
  out.goal_reached = why == StopReason::kGoalReached;
  out.goal = goal_;
  out.path = {path_.data(), path_len_};
  last_command_ = {};
  last_forward_mm_s_ = 0;
  steady_cycles_ = 0;
  sweep_spin_ = 0;
  closed_turn_ = 0;
  backing_until_ns_ = 0;
  return out;
}

void Planner::start_backing_out(core::Nanos now_ns) noexcept {
  // Backing out does not end a turn the long way round: it makes room for it. Ending it
  // there set the robot rocking: the short way for a few cycles, the long way once that
  // swung into the obstacle again, backing out, the short way again (seed 3 trial 17 of
  // `groundeye sim --trials 20`, 6 s of it).
  backing_until_ns_ = now_ns + static_cast<core::Nanos>(config_.reverse_time_s * 1e9);
}

bool Planner::stalled(const PlannerInput& in) noexcept {
  if (config_.stall_time_s <= 0) return false;
  if (stalled_) {
    // Released by the user: the stick at rest (or gone), a goal taken away or moved by more
    // than a cell.
    const bool released =
        in.mode == ControlMode::kJoystick
            ? !in.joystick || (std::fabs((*in.joystick)[0]) <= config_.joystick_deadband &&
                               std::fabs((*in.joystick)[1]) <= config_.joystick_deadband)
            : !in.goal || !stalled_goal_ || distance(*in.goal, *stalled_goal_) > config_.cell_mm;
    if (!released) return true;
    stalled_ = false;
    stall_since_ns_.reset();
  }
  const auto lags = [this](std::int32_t command, double measured) {
    const double c = std::fabs(static_cast<double>(command));
    return c >= config_.stall_min_mm_s && std::fabs(measured) < config_.stall_fraction * c;
  };
  if (!in.measured_tracks || !(lags(last_command_.left_mm_s, in.measured_tracks->left_mm_s) ||
                               lags(last_command_.right_mm_s, in.measured_tracks->right_mm_s))) {
    stall_since_ns_.reset();
    return false;
  }
  if (!stall_since_ns_) stall_since_ns_ = in.now_ns;
  if (static_cast<double>(in.now_ns - *stall_since_ns_) < config_.stall_time_s * 1e9) return false;
  stalled_ = true;
  stalled_goal_ = in.goal;
  return true;
}

void Planner::update_slip(const PlannerInput& in) noexcept {
  if (!config_.estimate_slip || !in.imu_yaw_rate_rad_s) return;
  if (in.measured_tracks) {
    slip_.update(*in.measured_tracks, *in.imu_yaw_rate_rad_s);
  } else if (steady_cycles_ >= 3) {
    // The tracks have had a few cycles to reach the command they were given.
    slip_.update({static_cast<double>(last_command_.left_mm_s),
                  static_cast<double>(last_command_.right_mm_s)},
                 *in.imu_yaw_rate_rad_s);
  }
}

bool Planner::line_of_sight(double x0, double y0, double x1, double y1) const noexcept {
  const CostGrid& g = inflator_.grid();
  const double len = std::hypot(x1 - x0, y1 - y0);
  const double step = g.cell_mm / 3;
  const auto n = static_cast<std::int32_t>(std::ceil(len / step));
  bool leaving = true;  // still inside the inflated or caution zone the robot stands in
  for (std::int32_t i = 0; i <= n; ++i) {
    const double t = n == 0 ? 0.0 : static_cast<double>(i) / n;
    const Cell c = g.cell_of(x0 + t * (x1 - x0), y0 + t * (y1 - y0));
    if (!g.inside(c)) {
      leaving = false;
      continue;
    }
    const std::uint8_t v = g.at(c);
    if (v == kOccupied) return false;
    if (v == kInflated || v == kCaution) {
      if (!leaving) return false;
    } else {
      leaving = false;
    }
  }
  return true;
}

bool Planner::replan(const LocalMap& map, const Pose& pose, core::Nanos now_ns,
                     bool pull_back_goal) noexcept {
  // Path hysteresis (PlannerConfig::path_switch_ratio): the path being driven, from the point
  // nearest the robot on, is kept aside with what it aimed at. On `scripts/trials --seed 1`
  // the robot of trial 3 turned back and forth on the spot for 14 s: every replan (500 ms)
  // chose the other way round a box, the two costing within a few cells of each other as the
  // camera map changed a cell here and there while it turned.
  std::size_t kept_n = 0;
  const bool had_path = have_plan_ && !partial_ && !pull_back_goal && goal_ && planned_goal_ &&
                        distance(*goal_, *planned_goal_) < 1e-6;
  const Pose kept_target = target_;
  if (config_.path_switch_ratio > 0 && had_path && progress_ < path_len_) {
    kept_n = path_len_ - progress_;
    std::copy_n(path_.begin() + static_cast<std::ptrdiff_t>(progress_), kept_n, kept_.begin());
  }
  last_plan_ns_ = now_ns;
  planned_goal_ = goal_;
  ++replans_;
  have_plan_ = false;
  path_len_ = 0;
  progress_ = 0;
  plan_failed_ = true;
  target_beside_goal_ = false;
  if (!inflator_.inflate(map)) {
    plan_failure_ = StopReason::kBadMap;
    return false;
  }
  const CostGrid& g = inflator_.grid();
  // A goal inside an inflated or occupied cell (a false obstacle of the camera map often
  // sits there; a real one might). Autonomous mode first looks for the cell a path may enter
  // (free, unknown or caution) nearest the robot whose centre lies within
  // goal_tolerance_mm - cell_mm / 2 of the goal: the plan aims there, the robot crosses the
  // tolerance circle on the way in, and the goal counts as reached by the one rule in step()
  // (a planner's goal tolerance, as ROS's navfn's `tolerance` has). When there is none, or
  // no path leads to it, the goal slides back along the ray to the robot to the first cell
  // the robot may stand in. Joystick mode: a stick pushed toward an obstacle means "go as
  // far as you can that way" (HMMR: the robot drives toward the goal avoiding obstacles), so
  // that becomes the goal. Autonomous mode: the goal stays, the plan aims at the point
  // before it, where the robot stands with kGoalBlocked: a goal seen behind a false obstacle
  // at the far end of the camera's range is approached, and looked at again from closer,
  // instead of the robot standing at the start.
  const Cell goal_cell = g.cell_of(goal_->x_mm, goal_->y_mm);
  const bool goal_blocked =
      g.inside(goal_cell) && (g.at(goal_cell) == kInflated || g.at(goal_cell) == kOccupied);
  const std::optional<Pose> beside =
      goal_blocked && !pull_back_goal ? free_cell_near_goal(pose) : std::nullopt;
  const bool near_goal = beside.has_value();
  const auto pull_back = [&] {
    target_ = *goal_;
    const double dx = pose.x_mm - goal_->x_mm, dy = pose.y_mm - goal_->y_mm;
    const double len = std::hypot(dx, dy);
    const auto n = static_cast<std::int32_t>(std::ceil(len / (g.cell_mm / 2)));
    for (std::int32_t i = 0; i < n; ++i) {
      const double t = static_cast<double>(i) / n;
      const Cell c = g.cell_of(goal_->x_mm + t * dx, goal_->y_mm + t * dy);
      if (!g.inside(c) || (g.at(c) != kInflated && g.at(c) != kOccupied)) {
        target_.x_mm += t * dx;
        target_.y_mm += t * dy;
        break;
      }
    }
  };
  const Cell start = g.cell_of(pose.x_mm, pose.y_mm);
  const bool was_partial = partial_;
  partial_ = false;
  PlanResult r;
  if (pull_back_goal) {
    pull_back();
    goal_ = target_;
    planned_goal_ = goal_;
    r = astar_.plan(g, start, g.cell_of(target_.x_mm, target_.y_mm), path_cells_);
  } else {
    // Autonomous: the goal itself, or the cell beside it within the tolerance (above); when
    // neither can be reached (no path, or a blocked goal with no free cell beside it, or one
    // in a pocket no path enters), A*'s partial path to the reachable cell nearest the goal
    // (astar.hpp kPartial; ROS navfn / Nav2's planner tolerance). The robot drives there and
    // looks again from closer: the camera map changes as it sees the region (a false
    // obstacle clears, a passage opens), and every replan tries the goal first again.
    target_ = beside ? *beside : *goal_;
    target_beside_goal_ = near_goal;
    r = astar_.plan(g, start, g.cell_of(target_.x_mm, target_.y_mm), path_cells_, !goal_blocked);
    if (goal_blocked && r.status == PlanStatus::kNoPath) {
      target_ = *goal_;
      target_beside_goal_ = false;
      r = astar_.plan(g, start, goal_cell, path_cells_, true);
    }
    if (r.status == PlanStatus::kPartial) {
      partial_ = true;
      partial_reason_ = goal_blocked ? StopReason::kGoalBlocked : StopReason::kNoPath;
      target_beside_goal_ = false;
      const Cell aim = g.cell_of(goal_->x_mm, goal_->y_mm);
      // No rocking between partial targets: the last one is kept while this search still
      // reaches it (a cell the robot may stand in) and no reachable cell is nearer the goal
      // by more than partial_switch_cells (octile, A*'s heuristic). Without the rule the
      // nearest cell hopped between the two sides of an obstacle as the camera map changed
      // by a cell here and there, and the robot turned back and forth between them.
      if (was_partial && partial_target_) {
        const Cell kept = g.cell_of(partial_target_->x_mm, partial_target_->y_mm);
        constexpr std::uint32_t kSwitchCells = 2;
        if (AStar::octile(kept, aim) <= r.end_h + kSwitchCells * AStar::kStraight) {
          const std::size_t len = astar_.path_to(kept, path_cells_);
          if (len > 0) {
            r.length = len;
            r.end = kept;
          }
        }
      }
      target_ = {g.centre_x_mm(r.end.x), g.centre_y_mm(r.end.y), 0.0};
      partial_target_ = target_;
    }
  }
  if (!partial_) partial_target_.reset();
  switch (r.status) {
    case PlanStatus::kFound:
    case PlanStatus::kPartial: break;
    case PlanStatus::kNoPath: plan_failure_ = StopReason::kNoPath; return false;
    case PlanStatus::kStartBlocked: plan_failure_ = StopReason::kStartBlocked; return false;
    case PlanStatus::kTooLarge: plan_failure_ = StopReason::kBadMap; return false;
  }
  // The kept path stays unless the new one is cheaper by more than path_switch_ratio of its
  // cost (both to the same target: the goal, or the same cell beside it). It is re-costed on
  // the new map up to its last cell inside the window, and continued from there by A* (the
  // window moves with the robot: a path that left it at the border then ends inside it).
  //
  // Commitment (PlannerConfig::path_commit_s): when the kept path is blocked and the new one
  // turns the robot round, the new one is kept for path_commit_s against any cheaper one,
  // until it is blocked in turn. The camera map flickers with the distance it sees a floor
  // covering from: tiles it calls floor from 2 m off become a false wall from close by. On
  // `scripts/trials` (seed 3 trial 7, seed 1 trial 74) the robot turned round each time the
  // way it had left opened again in the cells it had stopped looking at, drove back to it,
  // found it shut, and turned round again: four to ten times in 30 s.
  bool keep = false;
  const Cell aim = g.cell_of(target_.x_mm, target_.y_mm);
  if (kept_n > 0 && r.status == PlanStatus::kFound && !partial_ &&
      aim == g.cell_of(kept_target.x_mm, kept_target.y_mm)) {
    const std::optional<KeptCost> old = kept_cost(kept_n, start);
    PlanResult rest;
    if (old) rest = astar_.plan(g, old->last, aim, rest_cells_);
    const bool blocked = !old || rest.status != PlanStatus::kFound || rest.length == 0;
    if (blocked) {
      // Only a switch that turns the robot round: the two paths' points half the look-ahead
      // along them lie more than 90 degrees apart as seen from the robot. A path blocked
      // a cell here and there by the map's flicker is mostly replaced by a way round the
      // same side, and the cheaper way back is taken at once (seed 3 trial 52: committed to
      // such a detour, even for 4 s, it drove past a low box whose flank the map had lost,
      // and into it).
      const auto k = static_cast<std::size_t>(config_.lookahead_mm / 2 / g.cell_mm);
      const Pose& was = kept_[std::min(kept_n - 1, k)];
      const Cell now_at = path_cells_[std::min(r.length - 1, k)];
      const double turn = wrap_angle(
          std::atan2(g.centre_y_mm(now_at.y) - pose.y_mm, g.centre_x_mm(now_at.x) - pose.x_mm) -
          std::atan2(was.y_mm - pose.y_mm, was.x_mm - pose.x_mm));
      if (std::fabs(turn) > kPi / 2) {
        committed_until_ns_ =
            now_ns + static_cast<core::Nanos>(config_.path_commit_s * core::kNanosPerSecond);
      }
    } else {
      const std::size_t lead = g.cell_of(kept_[0].x_mm, kept_[0].y_mm) == start ? 0 : 1;
      const bool committed = now_ns < committed_until_ns_;
      keep = lead + old->inside + rest.length - 1 <= path_.size() &&
             (committed || static_cast<double>(old->cost + rest.cost) <=
                               static_cast<double>(r.cost) * (1.0 + config_.path_switch_ratio));
      if (keep) {
        std::size_t n = 0;
        if (lead == 1) path_[n++] = {g.centre_x_mm(start.x), g.centre_y_mm(start.y), 0.0};
        for (std::size_t i = 0; i < old->inside; ++i) path_[n++] = kept_[i];
        for (std::size_t i = 1; i < rest.length; ++i)
          path_[n++] = {g.centre_x_mm(rest_cells_[i].x), g.centre_y_mm(rest_cells_[i].y), 0.0};
        path_len_ = n;
        ++paths_kept_;
      }
    }
  }
  if (!keep) {
    for (std::size_t i = 0; i < r.length; ++i) {
      path_[i] = {g.centre_x_mm(path_cells_[i].x), g.centre_y_mm(path_cells_[i].y), 0.0};
    }
    path_len_ = r.length;
  }
  have_plan_ = true;
  plan_failed_ = false;
  return true;
}

std::optional<Planner::KeptCost> Planner::kept_cost(std::size_t n, Cell start) const noexcept {
  const CostGrid& g = inflator_.grid();
  if (n == 0 || !g.inside(start)) return std::nullopt;
  const AStarConfig a = astar_of(config_);
  const auto enterable = [&](Cell from, Cell to) {
    return g.inside(to) && AStar::step_weight(g.at(from), g.at(to), a) > 0;
  };
  Cell prev = start;
  KeptCost k;
  for (std::size_t i = 0; i < n; ++i) {
    const Cell c = g.cell_of(kept_[i].x_mm, kept_[i].y_mm);
    if (!g.inside(c)) break;  // the window has moved: the rest is outside it now
    const std::int32_t dx = std::abs(c.x - prev.x), dy = std::abs(c.y - prev.y);
    if (i == 0 && std::max(dx, dy) > 2) return std::nullopt;
    if (dx == 0 && dy == 0) {
      ++k.inside;
      continue;
    }
    const std::uint32_t w = AStar::step_weight(g.at(prev), g.at(c), a);
    if (w == 0) return std::nullopt;
    // A diagonal step needs both cells beside it enterable, as in A* (no corner cutting).
    if (dx == 1 && dy == 1 &&
        (!enterable(prev, Cell{c.x, prev.y}) || !enterable(prev, Cell{prev.x, c.y})))
      return std::nullopt;
    k.cost += std::uint64_t{AStar::octile(prev, c)} * w;
    prev = c;
    ++k.inside;
  }
  if (k.inside == 0) return std::nullopt;
  k.last = prev;
  return k;
}

std::optional<Pose> Planner::free_cell_near_goal(const Pose& pose) const noexcept {
  const CostGrid& g = inflator_.grid();
  // Centres within this of the goal: the robot standing on one is within the tolerance
  // with half a cell to spare for tracking.
  const double reach = config_.goal_tolerance_mm - g.cell_mm / 2;
  if (reach <= 0) return std::nullopt;
  const Cell centre = g.cell_of(goal_->x_mm, goal_->y_mm);
  const auto span = static_cast<std::int32_t>(std::ceil(reach / g.cell_mm));
  std::optional<Pose> best;
  double best_goal = 0, best_robot = 0;
  for (std::int32_t y = centre.y - span; y <= centre.y + span; ++y) {
    for (std::int32_t x = centre.x - span; x <= centre.x + span; ++x) {
      const Cell c{x, y};
      if (!g.inside(c)) continue;
      const std::uint8_t v = g.at(c);
      if (v != kFree && v != kUnknown && v != kCaution) continue;  // a path may enter it
      const Pose p{g.centre_x_mm(x), g.centre_y_mm(y), 0.0};
      const double to_goal = distance(p, *goal_);
      if (to_goal > reach) continue;
      // Nearest the robot (straight-line): the robot crosses the tolerance circle, where the
      // goal counts as reached, on the side it comes from; aiming at the far side of the
      // goal led it around into corners it could not drive into. Of equals, the one nearer
      // the goal.
      const double to_robot = distance(p, pose);
      if (!best || to_robot < best_robot - 1e-6 ||
          (to_robot <= best_robot + 1e-6 && to_goal < best_goal)) {
        best = p;
        best_goal = to_goal;
        best_robot = to_robot;
      }
    }
  }
  return best;
}

Pose Planner::lookahead_point(const Pose& pose) noexcept {
  if (path_len_ == 0) return target_;
  // Progress: the nearest path point a little ahead of the last one.
  const auto window = static_cast<std::size_t>(2 * config_.lookahead_mm / config_.cell_mm) + 4;
  const std::size_t end = std::min(path_len_, progress_ + window);
  double best = distance(path_[progress_], pose);
  for (std::size_t i = progress_ + 1; i < end; ++i) {
    const double d = distance(path_[i], pose);
    if (d < best) {
      best = d;
      progress_ = i;
    }
  }
  // The path itself is always drivable (A* kept it out of the lethal zone): follow it to at
  // least two cells away, so the bearing is never that of a point under the robot (which
  // turns with it and sets it spinning on the spot) when no shortcut is in sight.
  std::size_t base = progress_;
  while (base + 1 < path_len_ && distance(path_[base], pose) < 2 * config_.cell_mm) ++base;
  // Line-of-sight shortcut: the furthest point within the look-ahead the robot sees.
  Pose target = path_[base];
  std::size_t reached = base;
  for (std::size_t i = base + 1; i < path_len_; ++i) {
    if (distance(path_[i], pose) > config_.lookahead_mm) break;
    if (line_of_sight(pose.x_mm, pose.y_mm, path_[i].x_mm, path_[i].y_mm)) {
      target = path_[i];
      reached = i;
    }
  }
  const CostGrid& g = inflator_.grid();
  const bool goal_inside = g.inside(g.cell_of(target_.x_mm, target_.y_mm));
  if (reached + 1 == path_len_ && goal_inside && distance(target_, pose) <= config_.lookahead_mm &&
      line_of_sight(pose.x_mm, pose.y_mm, target_.x_mm, target_.y_mm)) {
    target = target_;
  }
  return target;
}

PlannerOutput Planner::step(const PlannerInput& in) noexcept {
  const Stamp stamp(last_step_ns_, in.now_ns);
  // 1. Safety supervisor.
  if (!finite(in.pose)) return stop(StopReason::kPoseNotFinite);
  update_slip(in);
  if (in.motor_fault) return stop(StopReason::kMotorFault);
  if (stalled(in)) return stop(StopReason::kStalled);
  bool ranger_fault = false;
  for (const hal::RangeReading& r : in.ranges) ranger_fault |= r.status == hal::RangeStatus::kFault;
  if (in.sensor_fault || ranger_fault) return stop(StopReason::kSensorFault);
  const bool joystick_mode = in.mode == ControlMode::kJoystick;
  if (joystick_mode && !in.joystick_connected) {
    goal_.reset();
    reached_goal_.reset();
    last_joystick_.reset();
    return stop(StopReason::kJoystickDisconnected);
  }
  if (in.map == nullptr) return stop(StopReason::kNoMap);
  const core::Nanos age_ns = in.now_ns - in.map_stamp_ns;
  if (static_cast<double>(age_ns) > config_.stale_perception_ms * 1e6) {
    return stop(StopReason::kStalePerception);
  }

  // 2. Goal.
  if (joystick_mode) {
    if (!in.joystick || !std::isfinite((*in.joystick)[0]) || !std::isfinite((*in.joystick)[1])) {
      goal_.reset();
      reached_goal_.reset();
      last_joystick_.reset();
      return stop(in.joystick ? StopReason::kJoystickDisconnected : StopReason::kJoystickReleased);
    }
    const std::array<double, 2> j = *in.joystick;
    if (std::fabs(j[0]) <= config_.joystick_deadband &&
        std::fabs(j[1]) <= config_.joystick_deadband) {
      goal_.reset();
      reached_goal_.reset();
      last_joystick_.reset();
      return stop(StopReason::kJoystickReleased);
    }
    // A new stick value is a new command: eq. 8 with the robot's heading now, which that
    // command's direction keeps (joystick_yaw_rad_). Held, the goal is moved up from where
    // the robot is each replan period but in the same world direction: the operator asked
    // for "that way", so a detour around an obstacle or the turn toward a stick held to one
    // side does not turn the command with the robot (eq. 8 with the heading at each cycle
    // would chase its own tail: forward-left held spins the robot on the spot).
    const bool moved = !last_joystick_ ||
                       std::fabs(j[0] - (*last_joystick_)[0]) > config_.joystick_deadband / 2 ||
                       std::fabs(j[1] - (*last_joystick_)[1]) > config_.joystick_deadband / 2;
    const bool held_long =
        static_cast<double>(in.now_ns - last_joystick_goal_ns_) >= config_.replan_period_ms * 1e6;
    if (moved || held_long || !goal_) {
      if (moved) {
        last_joystick_ = j;
        joystick_yaw_rad_ = in.pose.yaw_rad;
      }
      Pose anchor = in.pose;
      anchor.yaw_rad = joystick_yaw_rad_;
      goal_ =
          joystick_goal(anchor, j[0], j[1], config_.joystick_scale_mm, config_.joystick_deadband);
      last_joystick_goal_ns_ = in.now_ns;
    }
  } else {
    if (!in.goal || !finite(*in.goal)) {
      goal_.reset();
      reached_goal_.reset();
      return stop(StopReason::kNoGoal);
    }
    goal_ = in.goal;
  }
  const double goal_dist = distance(*goal_, in.pose);
  // Reached within the tolerance; latched until the robot is beyond the tolerance plus
  // goal_hysteresis_mm or the goal moves by more than a cell. Without the latch, a robot
  // that stopped on the circle's edge and coasted (or whose pose estimate moved) a few mm
  // back out drove again and came in again: "goal reached" for a cycle at a time, never
  // standing at rest with it. (Seed 1 trial 24 of `groundeye sim --trials 100`, 22 cycles of
  // "goal reached", was not that: it came within the tolerance 0.7 s before the 30 s limit
  // and stayed within it.)
  if (reached_goal_ && (distance(*goal_, *reached_goal_) > config_.cell_mm ||
                        goal_dist > config_.goal_tolerance_mm + config_.goal_hysteresis_mm)) {
    reached_goal_.reset();
  }
  if (goal_dist <= config_.goal_tolerance_mm && !reached_goal_) reached_goal_ = goal_;
  if (reached_goal_) return stop(StopReason::kGoalReached);

  // 3. Deliberative layer.
  const bool goal_moved = !planned_goal_ || distance(*goal_, *planned_goal_) > config_.cell_mm;
  if (goal_moved) {
    partial_target_.reset();  // the rule keeps a partial target for one goal
    committed_until_ns_ = 0;  // and the commitment a path to it
  }
  const bool due = static_cast<double>(in.now_ns - last_plan_ns_) >= config_.replan_period_ms * 1e6;
  if (goal_moved || due || (!have_plan_ && !plan_failed_)) {
    (void)replan(*in.map, in.pose, in.now_ns, joystick_mode);
  }
  if (plan_failed_) return stop(plan_failure_);
  // At the end of a partial plan (the reachable cell nearest a goal no path reaches, or
  // inside an obstacle): stand and say so (each replan looks again; a goal that clears, or
  // a nearer cell that opens, is driven to).
  const double latency_s =
      config_.latency_ms / 1e3 + static_cast<double>(std::max<core::Nanos>(age_ns, 0)) / 1e9;
  const TrackParams tp{config_.track_width_mm, slip_.slip_left(), slip_.slip_right(),
                       config_.max_speed_mm_s};
  constexpr double kFaceGoalRad = 0.25;
  const double to_goal = wrap_angle(
      std::atan2(goal_->y_mm - in.pose.y_mm, goal_->x_mm - in.pose.x_mm) - in.pose.yaw_rad);
  // The final approach (PlannerConfig::final_approach_mm): facing the goal, straight at it at
  // a creep while the footprint sweep finds the way clear; nothing when it does not.
  // Not when a ranger echoes closer ahead than the map's cells reach (glass, a box the
  // colour of the floor): the sweep checks the footprint against the map alone.
  bool histogram_built = false;
  const auto creep_to_goal = [&]() -> std::optional<PlannerOutput> {
    if (joystick_mode || config_.final_approach_mm <= 0 || config_.sweep_extra_s <= 0 ||
        goal_dist > config_.final_approach_mm || std::fabs(to_goal) > kFaceGoalRad) {
      return std::nullopt;
    }
    if (!histogram_built) {
      histogram_.build(in.map, in.pose, in.ranges, in.rangers, in.now_ns);
      histogram_built = true;
    }
    if (histogram_.free_ahead_mm() < histogram_.map_free_ahead_mm()) return std::nullopt;
    const double v = std::min(config_.final_approach_speed_mm_s,
                              std::sqrt(2.0 * config_.max_decel_mm_s2 * goal_dist));
    const double w = std::clamp(config_.heading_gain * to_goal, -config_.max_yaw_rate_rad_s,
                                config_.max_yaw_rate_rad_s);
    sweep_.gather(in.map, in.pose, sweep_reach_mm_);
    if (sweep_.first_contact_s({v, w, latency_s, config_.max_decel_mm_s2, config_.sweep_extra_s}) !=
        FootprintSweep::kNever) {
      return std::nullopt;
    }
    // stop() for the rest of the output and the turn, backing and slip-sample state (a turn
    // or a backing-out is over; the new command has not been held yet), then the creep.
    PlannerOutput out = stop(partial_ ? partial_reason_ : StopReason::kNone);
    const TrackSpeeds t = body_to_tracks({v, w}, tp);
    out.command = {static_cast<std::int32_t>(std::lround(t.left_mm_s)),
                   static_cast<std::int32_t>(std::lround(t.right_mm_s))};
    out.heading_rad = wrap_angle(in.pose.yaw_rad + to_goal);
    out.speed_mm_s = v;
    out.free_ahead_mm = histogram_.free_ahead_mm();
    last_command_ = out.command;
    last_forward_mm_s_ = v;
    return out;
  };
  // At the partial target, or past it toward the goal (the final approach's creep).
  if (partial_ && (distance(target_, in.pose) <= config_.goal_tolerance_mm ||
                   goal_dist < distance(target_, *goal_))) {
    // Standing there it turns on the spot to face the goal (within kFaceGoalRad), when the
    // footprint sweep finds the turn clear: the camera sees only a narrow view ahead, and
    // what shuts the way lies toward the goal; arriving along a detour, the robot faced
    // elsewhere and never looked at it again (seed 1 trial 71).
    if (std::optional<PlannerOutput> creep = creep_to_goal()) return *creep;
    PlannerOutput out = stop(partial_reason_);
    if (std::fabs(to_goal) <= kFaceGoalRad || config_.sweep_extra_s <= 0) return out;
    const double turn =
        std::copysign(std::clamp(config_.heading_gain * std::fabs(to_goal),
                                 0.3 * config_.max_yaw_rate_rad_s, config_.max_yaw_rate_rad_s),
                      to_goal);
    sweep_.gather(in.map, in.pose, sweep_reach_mm_);
    const FootprintSweep::Motion m{0.0, turn, latency_s, config_.max_decel_mm_s2,
                                   config_.sweep_extra_s};
    if (sweep_.first_contact_s(m) != FootprintSweep::kNever) return out;
    const TrackSpeeds t = body_to_tracks({0.0, turn}, tp);
    out.command = {static_cast<std::int32_t>(std::lround(t.left_mm_s)),
                   static_cast<std::int32_t>(std::lround(t.right_mm_s))};
    out.heading_rad = wrap_angle(in.pose.yaw_rad + to_goal);
    last_command_ = out.command;
    return out;
  }

  // 4. Look-ahead; 5. reactive layer.
  const Pose target = lookahead_point(in.pose);
  const double bearing = wrap_angle(
      std::atan2(target.y_mm - in.pose.y_mm, target.x_mm - in.pose.x_mm) - in.pose.yaw_rad);
  if (!histogram_built) histogram_.build(in.map, in.pose, in.ranges, in.rangers, in.now_ns);
  ReactiveResult fused = histogram_.fuse(bearing);
  // The corridor straight ahead is shut (the governor would give zero) while the chosen
  // heading points into it: an obstacle beside the heading's sector, at a front corner.
  // Standing there forever helps nobody; avoidance picks the nearest direction outside the
  // corridor's angle instead, and the robot turns toward it until the corridor opens.
  // The turn is latched: its side is kept until the corridor has opened by a cell beyond the
  // stop margin. Without the latch the robot rocked on the spot for good, a few degrees either
  // way at the margin (seed 3 trial 62 of `scripts/trials`, 20 s of it): the side flipped
  // with the path's bearing jittering about straight ahead, or the corridor opened by a
  // millimetre and the reactive heading turned the robot straight back into it (seed 1
  // trial 61).
  const double closed = std::atan2(config_.robot_width_mm / 2 + config_.inflation_margin_mm,
                                   config_.robot_length_mm / 2);
  if (fused.all_blocked ||
      (closed_turn_ != 0 && fused.free_ahead_mm >= config_.stop_margin_mm + config_.cell_mm)) {
    closed_turn_ = 0;
  }
  // Near the goal with the corridor toward it shut (the goal by a wall: the corridor's
  // inflation and stop margin reach the wall first), the final approach creeps on where the
  // footprint is clear; turning off the corridor and back rocked the robot on the spot 200
  // mm from the goal for 15 s (seed 1 trial 17 of `scripts/trials`).
  if (fused.free_ahead_mm <= config_.stop_margin_mm && !partial_) {
    if (std::optional<PlannerOutput> creep = creep_to_goal()) return *creep;
  }
  if (closed_turn_ != 0) {
    fused = histogram_.fuse(closed_turn_ * (closed + kClosedEdgeRad), closed);
  } else if (fused.free_ahead_mm <= config_.stop_margin_mm && !fused.all_blocked &&
             std::fabs(fused.heading_rad) < closed) {
    fused = histogram_.fuse(bearing, closed);
    if (!fused.all_blocked) closed_turn_ = static_cast<std::int8_t>(fused.heading_rad > 0 ? 1 : -1);
  }

  // 6. Speed governor, heading control, eq. 11.
  const double u =
      in.measured_tracks ? tracks_to_body(*in.measured_tracks, tp).v_mm_s : last_forward_mm_s_;
  const double v_stop = governed_speed(fused.free_ahead_mm, config_.max_decel_mm_s2, latency_s,
                                       config_.stop_margin_mm, config_.max_speed_mm_s, u);
  // Slowing for the end of the plan: the goal, or the point the plan aims at instead.
  const bool aiming_elsewhere = partial_ || target_beside_goal_;
  const double v_goal = std::sqrt(2.0 * config_.max_decel_mm_s2 *
                                  (aiming_elsewhere ? distance(target_, in.pose) : goal_dist));
  double v = std::min({config_.max_speed_mm_s * fused.speed_factor, v_stop, v_goal});
  // Speeding up follows the acceleration limit (braking is asked for at once).
  const double dt_s =
      static_cast<double>(std::max<core::Nanos>(in.now_ns - last_step_ns_, 0)) / 1e9;
  v = std::min(v, std::max(u, last_forward_mm_s_) + config_.max_accel_mm_s2 * dt_s);
  const double v_allowed = v;  // before heading control slows it for the turn
  const double e = fused.heading_rad;
  double omega =
      std::clamp(config_.heading_gain * e, -config_.max_yaw_rate_rad_s, config_.max_yaw_rate_rad_s);
  if (fused.all_blocked || std::fabs(e) >= config_.turn_in_place_rad) {
    v = 0;
  } else {
    v *= std::cos(std::fabs(e) / config_.turn_in_place_rad * kPi / 2);
  }
  // 7. Footprint sweep: the first clear one of the command, straight on, on the spot, on the
  // spot the other way round, backing out.
  if (config_.sweep_extra_s > 0) {
    sweep_.gather(in.map, in.pose, sweep_reach_mm_);
    const auto clear = [&](double speed, double yaw_rate) {
      const FootprintSweep::Motion m{speed, yaw_rate, latency_s, config_.max_decel_mm_s2,
                                     config_.sweep_extra_s};
      return sweep_.first_contact_s(m) == FootprintSweep::kNever;
    };
    // Back out the way it came (the map remembers what the camera saw on the way in; the
    // sweep checks the rear against it) for reverse_time_s, when the rear is clear.
    const auto back_out = [&] {
      if (!clear(-config_.reverse_speed_mm_s, 0)) return false;
      v = -config_.reverse_speed_mm_s;
      omega = 0;
      start_backing_out(in.now_ns);
      return true;
    };
    // A turn on the spot at the rate heading control would use once stopped.
    const double spin = std::copysign(std::max(std::fabs(omega), 0.5 * config_.max_yaw_rate_rad_s),
                                      e == 0 ? 1.0 : e);
    if (in.now_ns < backing_until_ns_ && clear(-config_.reverse_speed_mm_s, 0)) {
      // Backing out for reverse_time_s: a cycle's worth freed the turn for a moment only.
      ++sweep_overrides_;
      v = -config_.reverse_speed_mm_s;
      omega = 0;
    } else if (v <= 0 && sweep_spin_ != 0) {
      // (v < 0: heading control's speed still ramping up from backing out, not driving.)
      // Turning the long way round, as chosen before: turning back toward the heading as
      // soon as the short way is clear for a moment rocked the robot on the spot, back and
      // forth at the edge of the obstacle, for good (the goal-seeking demo at the bin).
      // When the long way is blocked too, it backs out.
      ++sweep_overrides_;
      if (clear(0, sweep_spin_ * std::fabs(spin))) {
        omega = sweep_spin_ * std::fabs(spin);
      } else if (!back_out()) {
        return stop(StopReason::kNoSafeMove);
      }
    } else if (!clear(v, omega)) {
      ++sweep_overrides_;
      sweep_spin_ = 0;
      // Straight on only while the corridor ahead has at least a cell beyond the stop
      // margin: at the margin the governor leaves a creep of a few mm/s that the sweep
      // always finds clear, so the robot stood pinned there, never turning or backing out
      // (seed 7 trial 7 and seed 3 trial 10 of `groundeye sim --trials 20`, for the last
      // 10 to 15 s). Nor at a creep of heading control's own: with the heading error near
      // turn_in_place_rad its cosine leaves a mm/s or two, and the robot crept straight on
      // at that for 5 s (seed 3 trial 56 of `scripts/trials`).
      constexpr double kMinStraightOnMmS = 20;
      const bool corridor = fused.free_ahead_mm >= config_.stop_margin_mm + config_.cell_mm;
      // With the heading ahead (within turn_in_place_rad), a wider arc toward it first: the
      // command's turn at 1/2, 1/4, 1/8 of its rate, at its speed but at least kArcMinMmS
      // where the governor allows that. Beside a wall the robot cannot turn on the spot,
      // whose rear corner swings 200 mm x the angle toward the wall, but an arc of radius R
      // moves it at most about 200^2 / (2 (R + 175)) mm that way (the centre moves off the
      // wall as the heading turns); straight on alone, at heading control's cosine-scaled
      // speed, drove along it. `scripts/trials`: seed 1 90 -> 92 of 99 goals (trials 12 and
      // 72), seeds 3, 5, 7 unchanged (93 of 98, 95 of 96, 90 of 98): 368 -> 370 of 391. Variants
      // measured: straight on at kArcMinMmS as well (seed 1 trial 19, driving along a wall and
      // backing out for its last 20 s, then ended 0.44 m from its goal instead of 4 m, but seed 5
      // trial 67 rocked at a narrow gap instead: 91, 93, 94, 90 of 99, 98, 96, 98 on seeds 1, 3, 5,
      // 7); arcs beyond turn_in_place_rad too (91 and 91 on seeds 1 and 7, and they gave up what
      // the tests below pin: the long way round at a box corner, backing out when both ways are
      // blocked).
      constexpr double kArcMinMmS = 100;
      const auto arc_toward_heading = [&] {
        const double v_arc = std::min(v_allowed, std::max(v, kArcMinMmS));
        if (std::fabs(e) >= config_.turn_in_place_rad || v_arc < kMinStraightOnMmS || !corridor ||
            omega == 0) {
          return false;
        }
        for (const double k : {0.5, 0.25, 0.125}) {
          if (clear(v_arc, omega * k)) {
            v = v_arc;
            omega *= k;
            return true;
          }
        }
        return false;
      };
      if (arc_toward_heading()) {
        // Driving on (v > 0 ends any turn below).
      } else if (v >= kMinStraightOnMmS && corridor && clear(v, 0)) {
        omega = 0;
      } else if (clear(0, spin)) {
        v = 0;
        omega = spin;
      } else if (clear(0, -spin)) {
        v = 0;
        omega = -spin;
        sweep_spin_ = static_cast<std::int8_t>(omega > 0 ? 1 : -1);
      } else if (!back_out()) {
        return stop(StopReason::kNoSafeMove);
      }
    }
  }
  if (v > 0) sweep_spin_ = 0;  // driving on again: the turn is over
  if (v >= 0) backing_until_ns_ = 0;
  last_forward_mm_s_ = v;
  const TrackSpeeds t = body_to_tracks({v, omega}, tp);
  const hal::MotorCommand cmd{static_cast<std::int32_t>(std::lround(t.left_mm_s)),
                              static_cast<std::int32_t>(std::lround(t.right_mm_s))};
  steady_cycles_ =
      (cmd.left_mm_s == last_command_.left_mm_s && cmd.right_mm_s == last_command_.right_mm_s)
          ? steady_cycles_ + 1
          : 0;
  last_command_ = cmd;

  PlannerOutput out;
  out.command = cmd;
  // Driving a partial plan: the goal cannot be reached yet, and the output says so.
  out.stop = partial_ ? partial_reason_ : StopReason::kNone;
  out.heading_rad = wrap_angle(in.pose.yaw_rad + e);
  out.speed_mm_s = v;
  out.free_ahead_mm = fused.free_ahead_mm;
  out.goal = goal_;
  out.path = {path_.data(), path_len_};
  return out;
}

}  // namespace ge::nav
