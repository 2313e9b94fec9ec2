#pragma once
// Cameras and synthetic floor masks the mapping tests build: a mask is drawn from floor
// geometry through the double-precision back-projection, so a test knows what each cell
// should read.

#include <cstdint>
#include <functional>
#include <vector>

#include "host/mapping/camera_cells.hpp"
#include "host/mapping/floor_backprojection.hpp"
#include "host/mapping/grid_types.hpp"
#include "host/vision/ground_projection.hpp"
#include "host/vision/image.hpp"

namespace ge::mapping::test {

// The simulator's default: 60 degree pinhole at 320 x 240, 300 mm high, 20 degrees down.
inline vision::CameraGeometry demo_camera(int width = 320, int height = 240) {
  vision::CameraGeometry g;
  const double f = (width / 2.0) / std::tan(30.0 * 3.14159265358979 / 180.0);
  g.fx = g.fy = f;
  g.cx = (width - 1) / 2.0;
  g.cy = (height - 1) / 2.0;
  g.height_mm = 300;
  g.pitch_rad = 20.0 * 3.14159265358979 / 180.0;
  return g;
}

struct Mask {
  int width = 0, height = 0;
  std::vector<std::uint8_t> data;
  [[nodiscard]] vision::ConstPlaneView view() const {
    return vision::ConstPlaneView(data.data(), width, height, width);
  }
};

// 255 where the pixel centre's floor point is floor (is_obstacle false) and 0 where it is an
// obstacle; pixels above the horizon are 0 (what the segmentation reports for walls/sky).
inline Mask draw_mask(const vision::CameraGeometry& g, int width, int height,
                      const std::function<bool(double, double)>& is_obstacle) {
  Mask m{width, height, std::vector<std::uint8_t>(static_cast<std::size_t>(width) * height, 0)};
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const auto p = pixel_to_floor(g, x, y);
      if (p && !is_obstacle(p->x_mm, p->y_mm))
        m.data[static_cast<std::size_t>(y) * width + x] = 255;
    }
  }
  return m;
}

// A 120-cell grid (6 m of 50 mm cells): the robot can back off 2 m from a cell and keep it
// in the window.
inline GridConfig big_grid() {
  GridConfig c;
  c.size_cells = 120;
  return c;
}

// One 50 mm camera cell judged floor, centred on robot-frame point (x, y); the cells
// around it unknown.
inline CameraObservation floor_at_cell(double x_mm, double y_mm) {
  CameraObservation obs;
  obs.cols = obs.rows = 5;
  obs.cell_mm = 50;
  obs.x0_mm = static_cast<std::int32_t>(x_mm) - 125;
  obs.y0_mm = static_cast<std::int32_t>(y_mm) - 125;
  obs.fraction_q8.assign(25, CameraObservation::kUnknown);
  obs.fraction_q8[2 * 5 + 2] = 0;
  return obs;
}

}  // namespace ge::mapping::test
