#pragma once
// Worlds and cameras the sim tests build.

#include <cstdint>
#include <vector>

#include "hal/sim/camera_model.hpp"
#include "hal/sim/world.hpp"

namespace ge::test {

// An empty, noise-free floor; add obstacles and patches per test.
inline hal::sim::World quiet_world() {
  hal::sim::World w;
  w.name = "test";
  w.camera.noise = 0.0;
  w.sonar.noise_mm = 0.0;
  w.sonar.dropout = 0.0;
  w.imu = {0, 0, 0, 0, 0};
  w.base.encoder_noise = 0.0;
  return w;
}

inline hal::sim::CameraModel small_camera() {
  hal::sim::CameraModel m = hal::sim::pinhole_for_fov(160, 120, 60.0);
  m.height_mm = 300;
  m.pitch_deg = 20;
  return m;
}

inline hal::sim::Obstacle box_at(double x, double y, double length, double width, double height) {
  hal::sim::Obstacle o;
  o.kind = hal::sim::ObstacleKind::kBox;
  o.x_mm = x;
  o.y_mm = y;
  o.length_mm = length;
  o.width_mm = width;
  o.height_mm = height;
  return o;
}

}  // namespace ge::test
