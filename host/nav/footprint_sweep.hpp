#pragma once
// The command's sweep against the map: before a motor command goes out, the rectangular
// footprint is driven along the arc that (v, omega) describes over the time it takes to
// stop, and the first time it would touch an occupied cell is found (the admissible-
// velocity test of Fox, Burgard and Thrun's dynamic window approach; HMMR's "trajectory
// feasibility against the floor map"). The inflated grid A* plans on keeps the robot's
// centre off obstacles by the inscribed radius and the corridor ahead keeps straight
// travel clear, but neither sees a corner swing into a box while the robot turns on the
// spot or along an arc: the trials' collisions were corners.
//
// gather() collects, once per cycle, the occupied cells near the robot in the robot
// frame, and the obstacles' hidden bodies: the unknown cells reached from an occupied cell
// through unknown cells in at most hidden_body_cells 8-connected steps. The camera sees an
// obstacle's face and leaves the body behind it unknown; the rangers, mounted at camera
// height, pass over a low one; and a robot that drove along an obstacle never saw its flank
// (the camera sees 30 degrees either side and not within ~300 mm): issue 8's trials turned a
// corner into such unseen parts (seed 11 trial 6 one cell behind the face; seed 7 trial 13,
// a 207 mm box passed on its flank, 3 to 4 cells from the nearest cell seen occupied). A
// lone unknown cell, or unknown space farther from anything seen occupied, is not an
// obstacle (unknown is traversable, inflation.hpp). first_contact_s() then tests a
// candidate command. A cell touches the footprint
// when its centre lies within the rectangle grown by half a cell and margin_mm. A cell that
// touches it already at t = 0 (a false obstacle beside the robot, a cell the footprint
// clearing missed, or the real obstacle the robot has come up to) may stay touching, but a
// move that takes it deeper in (its depth inside the grown rectangle, the smaller of the two
// distances to the edges, by more than kDeeperMm) is a contact: the robot may move away
// from what it touches, not into it. (Before, such cells were left out altogether, so that
// forbidding every move would not freeze the robot; then a robot that had come up to a box
// corner with the map's cells for it touching its grown footprint turned on the spot into
// the box: seed 1 trial 0 of `scripts/trials`.) Doubles for the geometry; a few hundred
// points a cycle. No allocation: the point buffers are sized at construction.

#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "host/nav/nav_types.hpp"

namespace ge::nav {

struct SweepConfig {
  double half_length_mm = 200, half_width_mm = 175;  // the footprint about the centre
  double margin_mm = 10;                             // grows the footprint
  double step_s = 0.05;                              // time step along the arc
  std::int32_t occupied_percent = 90;                // map cells at or above this are obstacles
  std::size_t max_points = 4096;                     // capacity of the gathered cells
  // How far (8-connected steps of one map cell) an obstacle's hidden body reaches from a
  // cell seen occupied into unknown cells; 1: only the unknown cells beside it. 4 cells of
  // 50 mm (200 mm): seed 7 trial 13's box flank (see above); the planner derives it from
  // PlannerConfig::hidden_body_mm.
  std::int32_t hidden_body_cells = 4;
  // Capacity (cells) of the flood's scratch window: the gathered square grown by
  // hidden_body_cells each side; 0: derived from max_points. A larger window floods less
  // deep at its rim (a deeper seed is cut off), never outside the buffers.
  std::size_t max_window_cells = 0;
};

class FootprintSweep {
 public:
  static constexpr double kNever = std::numeric_limits<double>::infinity();

  // Start-up: allocates; throws std::invalid_argument on a bad config.
  explicit FootprintSweep(const SweepConfig& config);

  // The occupied cells of map (and the hidden bodies' unknown cells, above) whose centres
  // lie within reach_mm of pose (robot frame), those that touch the footprint already apart
  // (with their depth; none when the map is absent). Size max_points for the square of side
  // 2 * reach_mm + 2 cells; cells past it are left out.
  void gather(const LocalMap* map, const Pose& pose, double reach_mm) noexcept;

  // How the robot would move from the pose of the last gather() on the command: forward
  // speed v for latency_s, then braking at decel_mm_s2 to a stop, while it keeps turning at
  // omega until extra_s after the stop (turning goes on as long as the command holds; the
  // extra time stands for the next cycle or two).
  struct Motion {
    double v_mm_s = 0, omega_rad_s = 0;
    double latency_s = 0.1, decel_mm_s2 = 1000, extra_s = 0.25;
  };
  // The first time at which the footprint so moving touches a gathered cell, or takes one
  // that touches it already deeper in; kNever if neither happens.
  [[nodiscard]] double first_contact_s(const Motion& m) const noexcept;

  [[nodiscard]] std::size_t points() const noexcept { return n_; }     // not touching yet
  [[nodiscard]] std::size_t touching() const noexcept { return nt_; }  // touching already
  static constexpr double kDeeperMm = 1.0;
  [[nodiscard]] const SweepConfig& config() const noexcept { return config_; }

 private:
  [[nodiscard]] bool touches(double x_mm, double y_mm, double grow_mm) const noexcept;
  // How far inside the rectangle grown by grow_mm the point lies (negative outside).
  [[nodiscard]] double depth(double x_mm, double y_mm, double grow_mm) const noexcept;

  SweepConfig config_;
  double grow_mm_ = 0;
  std::vector<double> x_, y_;  // robot frame at gather() time
  std::size_t n_ = 0;
  std::vector<double> tx_, ty_, td_;  // the cells touching already, and their depth
  std::size_t nt_ = 0;
  std::vector<std::uint8_t> steps_;  // flood window: steps from an occupied cell, or kFar
  std::vector<std::int32_t> queue_;  // breadth-first queue over the window
  static constexpr std::uint8_t kFar = 255;
};

}  // namespace ge::nav
