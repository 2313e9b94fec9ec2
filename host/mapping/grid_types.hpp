#pragma once
// Plain values shared by the mapping kernels, the grid stage and the planner: poses, the
// grid's configuration and export geometry, ranger placement. Frames as host/vision/
// ground_projection.hpp: robot x forward, y left; world x, y on the floor, yaw counter-
// clockwise seen from above. Lengths in mm.

#include <cstdint>

namespace ge::mapping {

// Poses and points farther out than this (1000 km) or not finite are garbage, not odometry:
// refused, so the grids' float-to-int conversions stay defined.
inline constexpr double kMaxCoordinateMm = 1e9;

// The robot in the world (odometry).
struct Pose2D {
  double x_mm = 0, y_mm = 0, yaw_rad = 0;
};

struct GridConfig {
  std::int32_t size_cells = 80;  // square, robot-centred: 80 x 50 mm = 4 m (issue default)
  std::int32_t cell_mm = 50;
  double occupied_probability = 0.9;     // planner threshold (Gittoes & Green III.E: 90%)
  double obstacle_fraction = 0.25;       // camera cell occupied when > 25% obstacle pixels (III.E)
  std::int32_t trusted_range_mm = 3000;  // camera cells whose centre is farther: unknown
  // A camera cell is judged only from at least this many pixel centres; with fewer it stays
  // unknown (at 320 x 240, 300 mm high, 20 degrees down, a 50 mm cell at 3 m holds about two
  // pixels, so 2 keeps cells out to the trusted range while one stray pixel never decides).
  std::int32_t min_cell_pixels = 2;
  // Occlusion (camera cells): in each image column, obstacle pixels from the obstacle's base
  // upward count as obstacle only while their flat-floor projection lies within this far
  // beyond the base; the column above is unseen. 100 mm (two default cells) keeps the cell
  // just behind the base wholly inside the band, so a base is marked however it falls.
  std::int32_t occlusion_band_mm = 100;
  // Log-odds increments (Maier et al. VI.C, the standard occupancy update) as probabilities
  // of the inverse sensor models: camera cell seen occupied / free, sonar echo arc / cone.
  double camera_hit_probability = 0.7;
  double camera_miss_probability = 0.4;
  double sonar_hit_probability = 0.7;
  double sonar_miss_probability = 0.4;
  // Flicker filter. A cell the camera alone calls occupied takes camera_only_hit_probability,
  // as large as the miss, instead of camera_hit_probability, so a cell whose obstacle pixels
  // flicker (tile texture, lighting changes) must be obstacle in most frames before it can
  // block (with the full hit a third of the frames sufficed). The full hit is kept where the
  // latest ranger evidence on the cell was an echo arc (a floor-coloured obstacle's base
  // line comes from the rangers), and from the camera_steady_frames-th consecutive camera
  // hit on the cell on: evidence consistent over frames, so an obstacle that the camera
  // alone sees steadily blocks on its 4th frame instead of the 3rd (0.6, 0.6, 0.7, 0.7).
  // Without that exception (0: off) seed 11 trial 11 of `groundeye sim --trials 20` hit a
  // cylinder. Defaults keep the exception at 3 frames; 2 still collided there.
  double camera_only_hit_probability = 0.6;
  std::int32_t camera_steady_frames = 3;
  // Sonar evidence on a cell the camera judged in the same update is scaled by this: the
  // camera resolves a cell, a 15 degree cone does not (issue 5: "weighted below the camera").
  double sonar_weight_where_camera_sees = 0.25;
  // ... except an echo arc, which keeps this share: an echo is a detection, and where it
  // and the camera disagree the camera's "floor" may be a floor-coloured obstacle. On
  // `groundeye sim --trials 100` (seed 1) 0.5 took the collision runs from 5 to 3 and the
  // goals reached from 74 to 75 of 99 (trial 17: a grey cylinder on a grey carpet, called
  // floor, its echo arc outvoted; 0.25 for the echo too), seed 3 x 20 16 -> 15 of 19, seed 7
  // 15 of 19 either way; 1.0 lost goals on seeds 3 and 7 (the arc spans the cone's width).
  double sonar_echo_weight_where_camera_sees = 0.5;
  double clamp_probability = 0.99;  // saturation of the log-odds, both ways
  // Low obstacles (see RangerGeometry::z_mm and OccupancyGrid::integrate_sonar): a camera miss
  // on a cell a ranger echoed on (the echo mark set) does not take it below the occupied
  // threshold until this many consecutive camera misses on it (a floor-coloured obstacle
  // reads as floor; once the beam passes over it no echo refreshes the cell). 0: off (the
  // camera's miss always counts in full, the rule before).
  std::int32_t camera_misses_to_overrule_echo = 30;
};

// A feature the motion lane found off the floor (Gittoes & Green III.A: its tracked motion
// does not match the ground plane's), triangulated from the robot's own motion: a point in
// the robot frame at the frame it was seen in, z its height above the floor.
struct FeaturePoint {
  std::int32_t x_mm = 0, y_mm = 0, z_mm = 0;
};

// Where the exported array sits in the world (ROS nav_msgs/MapMetaData, in mm).
struct GridInfo {
  std::int32_t width = 0, height = 0;       // cells
  std::int32_t cell_mm = 0;                 // resolution
  double origin_x_mm = 0, origin_y_mm = 0;  // world position of cell (0,0)'s lower-left corner
};

// One ranger on the robot (as pipeline::RangerPlacement, plus the minimum range and the
// mount height).
struct RangerGeometry {
  double x_mm = 0, y_mm = 0, yaw_rad = 0;  // robot frame
  double beam_width_rad = 0.26;            // full cone angle
  std::uint32_t min_mm = 20, max_mm = 4500;
  // Height of the beam's axis above the floor. A cone of half-angle a at height z passes over
  // anything lower than z - sqrt((d tan a)^2 - s^2) at distance d along the axis and s beside
  // it, so its free space does not clear what an echo found there (integrate_sonar).
  // 0: not known, the cone is taken as reaching the floor everywhere (the rule before).
  double z_mm = 0;
};

}  // namespace ge::mapping
