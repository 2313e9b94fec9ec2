#pragma once
// The robot-centred occupancy grid: world-aligned cells (so turning never resamples it),
// stored toroidally: cell (wx, wy) of the world lattice lives at (wx mod N, wy mod N), and
// scrolling with odometry moves the window's origin and clears only the rows and columns
// that enter it, without reallocation or copying.
//
// Each cell holds log-odds in Q8 (int16, 256 = 1 nat), saturating at +-logit(clamp), with
// the standard occupancy update l += logit(p(occupied | z)) (Maier et al. VI.C, "standard
// occupancy grid map updating"; the prior is 0.5, so no prior term). A never-observed cell
// is unknown (exported -1). The planner reads a cell as occupied at or above
// occupied_probability (Gittoes & Green III.E: 90%).
//
// Camera: robot-frame camera cells (camera_cells.hpp) are mapped into the world-aligned
// cells by bilinear interpolation of their obstacle fractions (Maier et al. VI.C: "by using
// bilinear interpolation, the traversability information from the camera image is mapped
// to the coordinate frame of an occupancy map"), in Q16 cell units stepped incrementally.
// Sonar: an inverse sensor model over each ranger's cone (free before the echo, occupied on
// an arc at it, no change beyond), weighted below the camera on cells the camera judged.
// All per-frame work is integer; a few sines and cosines per call are taken in double.

#include <cstdint>
#include <span>
#include <vector>

#include "hal/range_sensor.hpp"
#include "host/mapping/camera_cells.hpp"
#include "host/mapping/grid_types.hpp"

namespace ge::mapping {

class OccupancyGrid {
 public:
  static constexpr std::int16_t kUnknown = INT16_MIN;

  // Start-up: allocates; throws std::invalid_argument for a size below 4 or above 1024
  // cells per side, a cell below 1 mm, or probabilities outside (0, 1).
  explicit OccupancyGrid(const GridConfig& config);

  // Scrolls the window so the robot's cell is at its centre (cells that enter are unknown).
  void recentre(const Pose2D& robot) noexcept;
  // Camera cells seen from pose robot (Gittoes & Green III.E threshold, Maier VI.C bilinear).
  void integrate_camera(const CameraObservation& camera, const Pose2D& robot) noexcept;
  // One reading per ranger (extra entries of either span are ignored). kValid: free to the
  // echo, occupied on the arc at it; kNoEcho: free to max_mm; other states: no update.
  // A free cone leaves alone a cell an echo marked where the beam can pass over what echoed
  // (RangerGeometry::z_mm; the derivation is in the .cpp). camera_seen: this frame's camera
  // cells, or null.
  void integrate_sonar(std::span<const hal::RangeReading> ranges,
                       std::span<const RangerGeometry> rangers, const Pose2D& robot,
                       const CameraObservation* camera_seen) noexcept;

  // Obstacle feature points (FeaturePoint, robot frame at pose robot): each is a detection
  // on its cell, as precise as the camera's and as sure as an echo: the cell takes the
  // sonar hit in full (several points on one cell add up) and the echo mark, with the
  // point's height as what a beam must pass over to clear it, so a camera that reads a
  // floor-coloured face as floor cannot clear it at once either (integrate_camera). A point
  // below the floor (z < 0: in a ditch) marks its cell too, with a top of 0 (no beam meets
  // it); points on the floor (z = 0) or outside the window say nothing.
  void integrate_features(std::span<const FeaturePoint> points, const Pose2D& robot) noexcept;

  // ROS OccupancyGrid convention: -1 unknown, 0..100 percent; row-major, row 0 at the
  // lowest world y, col 0 at the lowest world x; out.size() >= size*size (else nothing is
  // written and info.width = 0).
  void export_occupancy(std::span<std::int8_t> out, GridInfo& info) const noexcept;
  [[nodiscard]] GridInfo info() const noexcept;
  // At or above occupied_probability (false outside the window or unknown).
  [[nodiscard]] bool occupied_at(double x_mm, double y_mm) const noexcept;
  // The raw cell (kUnknown outside the window too), for tests and pictures.
  [[nodiscard]] std::int16_t log_odds_q8_at(double x_mm, double y_mm) const noexcept;

  void clear() noexcept;  // every cell unknown; the window stays

  // The cells under the robot are free: it stands there (the footprint clearing of ROS's
  // costmaps). Every cell whose centre lies inside the rectangle of half_length_mm (along
  // the heading) by half_width_mm around the robot's pose is set to the most free value.
  // Removes what no sensor can see from where it is mounted (the camera does not see under
  // the robot) and what an obstacle's cone or a false detection left where the robot now is.
  // Returns the number of cells set.
  std::uint32_t clear_footprint(const Pose2D& robot, std::int32_t half_length_mm,
                                std::int32_t half_width_mm) noexcept;

  [[nodiscard]] const GridConfig& config() const noexcept { return config_; }
  [[nodiscard]] std::int32_t size() const noexcept { return n_; }
  [[nodiscard]] std::int16_t max_log_odds_q8() const noexcept { return max_q8_; }
  [[nodiscard]] std::int16_t occupied_threshold_q8() const noexcept { return occupied_q8_; }
  [[nodiscard]] std::int16_t camera_hit_q8() const noexcept { return camera_hit_q8_; }
  [[nodiscard]] std::int16_t camera_only_hit_q8() const noexcept { return camera_only_hit_q8_; }
  [[nodiscard]] std::int16_t camera_miss_q8() const noexcept { return camera_miss_q8_; }
  [[nodiscard]] std::int16_t sonar_hit_q8() const noexcept { return sonar_hit_q8_; }
  [[nodiscard]] std::int16_t sonar_miss_q8() const noexcept { return sonar_miss_q8_; }
  // World lattice index of the window's lower-left cell.
  [[nodiscard]] std::int32_t origin_col() const noexcept { return origin_col_; }
  [[nodiscard]] std::int32_t origin_row() const noexcept { return origin_row_; }

  // Saturating Q8 log-odds update of one stored value (the unit the tests pin down).
  [[nodiscard]] static std::int16_t updated(std::int16_t cell, std::int32_t delta_q8,
                                            std::int16_t max_q8) noexcept {
    std::int32_t l = cell == kUnknown ? 0 : cell;
    l += delta_q8;
    if (l > max_q8) l = max_q8;
    if (l < -max_q8) l = -max_q8;
    return static_cast<std::int16_t>(l);
  }

 private:
  [[nodiscard]] std::int32_t wrap(std::int32_t v) const noexcept {
    const std::int32_t m = v % n_;
    return m < 0 ? m + n_ : m;
  }
  [[nodiscard]] bool cell_of(double x_mm, double y_mm, std::int32_t& wx,
                             std::int32_t& wy) const noexcept;
  void clear_storage_column(std::int32_t sc) noexcept;
  void clear_storage_row(std::int32_t sr) noexcept;

  GridConfig config_;
  std::int32_t n_;
  std::int32_t origin_col_ = 0, origin_row_ = 0;
  std::int16_t max_q8_, occupied_q8_;
  std::int16_t camera_hit_q8_, camera_only_hit_q8_, camera_miss_q8_, sonar_hit_q8_, sonar_miss_q8_;
  std::uint8_t camera_steady_;  // camera_steady_frames, at most kMaxRun
  std::int32_t sonar_seen_weight_q8_;
  std::int32_t sonar_echo_seen_weight_q8_;
  std::int32_t obstacle_fraction_q8_;
  std::vector<std::int16_t> cells_;  // n x n, toroidal
  // n x n as cells_: bit 0 (kEchoMark) set where the latest ranger evidence was an echo arc;
  // bits 1-7: consecutive camera hits on the cell, saturating at kMaxRun.
  std::vector<std::uint8_t> marks_;
  static constexpr std::uint8_t kEchoMark = 1, kMaxRun = 15;
  // n x n as cells_, meaningful while the echo mark is set (0 otherwise): echo_top_ the
  // lowest top, in kTopUnitMm, that an obstacle on the cell must have reached into the beam
  // that echoed there (integrate_sonar); echo_misses_ the consecutive camera misses on it.
  std::vector<std::uint8_t> echo_top_;
  std::vector<std::uint8_t> echo_misses_;
  static constexpr std::int32_t kTopUnitMm = 4;
  std::uint8_t camera_overrule_;            // camera_misses_to_overrule_echo, at most 255
  std::vector<std::int8_t> percent_table_;  // index l + max_q8 -> 0..100
};

}  // namespace ge::mapping
