#pragma once
// Builds the HAL implementations a robot file names. The composition root's only switch on
// driver names: adding a driver means a name in robot_config.hpp and a case here.
// The MCU node (motors.driver mcu_serial; rangers.driver / imu.driver mcu) is one link
// (hal/mcu McuLink) shared by up to three faces, which keep it alive together.

#include <memory>

#include "hal/camera.hpp"
#include "hal/imu.hpp"
#include "hal/motor_controller.hpp"
#include "hal/range_sensor.hpp"
#include "host/app/robot_config.hpp"
#include "host/core/clock.hpp"

namespace ge::hal::sim {
class SimWorld;
struct BaseModel;
struct CameraModel;
}  // namespace ge::hal::sim

namespace ge::app {

struct Drivers {
  std::unique_ptr<hal::Camera> camera;
  std::unique_ptr<hal::RangeSensorArray> rangers;  // null when rangers.driver is none
  std::unique_ptr<hal::Imu> imu;                   // null when imu.driver is none
  std::unique_ptr<hal::MotorController> motors;    // null when DriverOptions::motors is false
};

struct DriverOptions {
  // Pace the camera at camera.fps on the clock (a real camera is paced by its sensor);
  // false delivers frames as fast as they are asked for (throughput runs).
  bool pace_camera = true;
  // false builds no motor controller (Drivers::motors stays null): perception only.
  bool motors = true;
  // The simulated world the "sim" drivers live in; required when any driver is "sim"
  // (`groundeye sim` builds it from a world file). With it, motors.driver "mcu_serial"
  // (and rangers/imu "mcu") run the virtual MCU in lockstep with this world instead of
  // opening motors.serial_port (firmware/virtual/world_mcu.hpp); it steps the node.
  hal::sim::SimWorld* sim_world = nullptr;
};

// What the simulator takes from a robot file: the base (footprint, track width, limits;
// height for collisions: camera height + 50 mm) and the camera (its intrinsics, or a
// 60 degree pinhole when uncalibrated, at camera.mount).
[[nodiscard]] hal::sim::BaseModel sim_base_model(const RobotConfig& config);
[[nodiscard]] hal::sim::CameraModel sim_camera_model(const RobotConfig& config);

// Throws ConfigError for a driver name without an implementation (the loader normally
// rejects those first). Start-up only.
[[nodiscard]] Drivers make_drivers(const RobotConfig& config, const core::Clock& clock,
                                   const DriverOptions& options);

}  // namespace ge::app
