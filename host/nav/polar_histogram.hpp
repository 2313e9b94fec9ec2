#pragma once
// The reactive layer: a polar obstacle density histogram around the robot (VFH-like,
// Borenstein & Koren's vector field histogram, with VFH+'s enlargement of each obstacle by
// the robot radius) built from the local map and the rangers, fused with goal seeking
// (Lin et al. V.C: "behavior fusion of two navigation behaviors, namely obstacle avoidance
// and goal seeking"; goal seeking moves toward the target, obstacle avoidance steers
// along free directions). Goal seeking proposes the bearing of the A* look-ahead point (or
// of the goal); if its sector is blocked, avoidance picks the free sector nearest to it.
// The fused speed falls with the density in the chosen direction.
//
// Sector s covers robot-frame bearings [-pi + s * 2pi/N, -pi + (s + 1) * 2pi/N).
// Per cell: magnitude (percent^2) * (window - d) / window (VFH's c^2 (a - b d), integer),
// added to every sector within asin(r / d) of its bearing; the sector's nearest clearance
// (d - r) is kept too: a sector is blocked when its clearance is below block_distance_mm.
// It also measures the free distance ahead: the nearest obstacle inside the corridor the
// robot sweeps when it drives straight forward (the speed governor's d).
// No allocation: the histogram arrays are sized at construction.

#include <cstdint>
#include <span>
#include <vector>

#include "hal/range_sensor.hpp"
#include "host/nav/nav_types.hpp"

namespace ge::nav {

struct ReactiveConfig {
  std::size_t sectors = 72;      // 5 degrees each
  double window_mm = 2000;       // obstacles further away do not count
  double robot_radius_mm = 266;  // enlargement (circumscribed radius)
  double half_length_mm = 200;   // footprint, for the corridor ahead
  double half_width_mm = 175;
  double corridor_margin_mm = 50;      // added to half_width for the corridor
  std::int32_t occupied_percent = 90;  // map cells at or above this are obstacles
  double block_distance_mm = 100;      // clearance below which a sector is blocked
  double density_half_speed = 1e6;     // density at which the fused speed halves (about 100
                                       // fully occupied cells 1 m away)
  double ranger_max_age_ms = 300;      // older ranger readings are ignored
};

struct ReactiveResult {
  double heading_rad = 0;    // robot frame, where to steer
  double speed_factor = 0;   // 0..1 of the requested speed
  double free_ahead_mm = 0;  // free travel straight ahead (corridor), capped at window
  bool goal_direction_free = false;
  bool all_blocked = false;
};

class PolarHistogram {
 public:
  // Start-up: allocates; throws std::invalid_argument on a bad config.
  explicit PolarHistogram(const ReactiveConfig& config);

  // Rebuilds from the map cells within window_mm of pose, and the valid ranger readings
  // (rangers[i] places ranges[i]; readings older than ranger_max_age_ms before now_ns are
  // skipped). A reading of kTooClose counts as an obstacle at the ranger itself.
  void build(const LocalMap* map, const Pose& pose, std::span<const hal::RangeReading> ranges,
             std::span<const RangerPlacement> rangers, std::int64_t now_ns) noexcept;

  // Fuses goal seeking (robot-frame bearing of the point to head for) with avoidance.
  // closed_ahead_rad > 0 also counts every sector within that angle of straight ahead as
  // blocked: for when the corridor ahead is shut by an obstacle beside the bearing's sector
  // (a cell at the front corner), so avoidance turns the robot to a direction it can drive.
  [[nodiscard]] ReactiveResult fuse(double goal_bearing_rad,
                                    double closed_ahead_rad = 0) const noexcept;

  [[nodiscard]] std::span<const std::uint32_t> density() const noexcept { return density_; }
  [[nodiscard]] std::span<const double> clearance_mm() const noexcept { return clearance_; }
  [[nodiscard]] double free_ahead_mm() const noexcept { return free_ahead_mm_; }
  // The corridor's free distance from the map's cells alone, before the rangers' echoes: a
  // free_ahead_mm() below it is an echo of something the map does not hold (glass, a box
  // the colour of the floor).
  [[nodiscard]] double map_free_ahead_mm() const noexcept { return map_free_ahead_mm_; }
  [[nodiscard]] std::size_t sector_of(double bearing_rad) const noexcept;
  [[nodiscard]] double sector_centre_rad(std::size_t s) const noexcept;
  [[nodiscard]] const ReactiveConfig& config() const noexcept { return config_; }

 private:
  // extra_mm grows the point (a cell's half diagonal, a sonar cone's half width) for the
  // sectors and the free distance; corridor_extra_mm widens the corridor test.
  void add_point(double ax_mm, double ay_mm, std::uint32_t percent, double extra_mm,
                 double corridor_extra_mm) noexcept;

  ReactiveConfig config_;
  double sector_rad_;
  std::vector<std::uint32_t> density_;
  std::vector<double> clearance_;
  double free_ahead_mm_ = 0;
  double map_free_ahead_mm_ = 0;
};

}  // namespace ge::nav
