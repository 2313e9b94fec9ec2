#pragma once
// Map export for users (issue 5 "For users"): the occupancy grid in the ROS map_server
// format (a P5 PGM plus a YAML file: image, resolution, origin, occupied_thresh, free_thresh,
// negate, mode: trinary) and a PNG picture of the grid with the robot, the camera's field of
// view and the sonar cones. Input is the grid as exported (mapping::OccupancyGrid::
// export_occupancy or pipeline::GridSnapshot: -1 unknown, 0..100, row 0 at the lowest y).
// Tool side: allocates, throws std::runtime_error naming the file on failure.

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "hal/range_sensor.hpp"
#include "host/mapping/grid_types.hpp"

namespace ge::app {

// How grid percentages become the trinary image (map_saver's convention): percent >=
// occupied_percent is occupied (0, black), 0..free_percent free (254, white), anything else
// and unknown 205. The YAML then carries map_saver's thresholds (0.65 and 0.196), for which
// those three grey levels read back exactly as occupied, free and unknown.
struct MapFileOptions {
  int occupied_percent = 90;  // the grid's occupied_probability, in percent
  int free_percent = 25;
};

// The PGM's bytes (header and pixels; the image's top row is the grid's highest y).
[[nodiscard]] std::vector<std::uint8_t> ros_map_pgm(std::span<const std::int8_t> cells,
                                                    const mapping::GridInfo& info,
                                                    const MapFileOptions& options = {});
// The YAML text naming image_name (relative to the YAML's folder, as map_server reads it).
[[nodiscard]] std::string ros_map_yaml(const std::string& image_name,
                                       const mapping::GridInfo& info);
// Writes stem.pgm and stem.yaml; returns their paths.
std::vector<std::filesystem::path> write_ros_map(const std::filesystem::path& stem,
                                                 std::span<const std::int8_t> cells,
                                                 const mapping::GridInfo& info,
                                                 const MapFileOptions& options = {});

// What the picture draws over the grid (world frame).
struct MapPicture {
  mapping::Pose2D robot;
  double robot_length_mm = 400, robot_width_mm = 350;
  bool has_camera = false;                                      // the field of view wedge:
  double camera_x_mm = 0, camera_y_mm = 0, camera_yaw_rad = 0;  // robot frame
  double camera_hfov_rad = 1.047;
  double camera_range_mm = 3000;  // the trusted range
  std::vector<mapping::RangerGeometry> rangers;
  std::vector<hal::RangeReading> ranges;  // one per ranger, or empty
  // Closed outlines in world mm drawn over the grid (the simulator's true obstacles, to see
  // what the map missed): red, or blue where marked (floor-coloured ones).
  struct Outline {
    std::vector<std::pair<double, double>> points_mm;
    bool blue = false;
  };
  std::vector<Outline> outlines;
  std::string caption;
};
// A PNG of the grid (unknown grey, free white, occupied from light to black by percent),
// pixels_per_cell on a side, with the picture's overlays and a caption.
void write_grid_png(const std::filesystem::path& path, std::span<const std::int8_t> cells,
                    const mapping::GridInfo& info, const MapPicture& picture,
                    int pixels_per_cell = 8);

}  // namespace ge::app
