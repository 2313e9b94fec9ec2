#pragma once
// Builds the HAL implementations a robot file names. The composition root's only switch on
// driver names: adding a driver means a name in robot_config.hpp and a case here.

#include <memory>

#include "hal/camera.hpp"
#include "hal/imu.hpp"
#include "hal/motor_controller.hpp"
#include "hal/range_sensor.hpp"
#include "host/app/robot_config.hpp"
#include "host/core/clock.hpp"

namespace ge::app {

struct Drivers {
  std::unique_ptr<hal::Camera> camera;
  std::unique_ptr<hal::RangeSensorArray> rangers;  // null when rangers.driver is none
  std::unique_ptr<hal::Imu> imu;                   // null when imu.driver is none
  std::unique_ptr<hal::MotorController> motors;
};

struct DriverOptions {
  // Pace the camera at camera.fps on the clock (a real camera is paced by its sensor);
  // false delivers frames as fast as they are asked for (throughput runs).
  bool pace_camera = true;
};

// Throws ConfigError for a driver name without an implementation (the loader normally
// rejects those first). Start-up only.
[[nodiscard]] Drivers make_drivers(const RobotConfig& config, const core::Clock& clock,
                                   const DriverOptions& options);

}  // namespace ge::app
