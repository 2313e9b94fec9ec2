#include "host/app/drivers.hpp"

#include <string>

#include "hal/mock/mock_camera.hpp"
#include "hal/mock/mock_imu.hpp"
#include "hal/mock/mock_motor_controller.hpp"
#include "hal/mock/mock_range_sensor_array.hpp"

namespace ge::app {

namespace {

[[noreturn]] void no_driver(const RobotConfig& c, const char* key, const std::string& name) {
  throw ConfigError(c.source + ": " + key + ": driver '" + name +
                    "' is not available in this build (see `groundeye config schema`)");
}

}  // namespace

Drivers make_drivers(const RobotConfig& c, const core::Clock& clock, const DriverOptions& options) {
  Drivers d;
  if (c.camera.driver == "mock") {
    const hal::CameraFormat format{c.camera.width, c.camera.height, hal::PixelFormat::kYuyv,
                                   c.camera.fps};
    const core::Nanos period =
        options.pace_camera && c.camera.fps > 0 ? core::kNanosPerSecond / c.camera.fps : 0;
    d.camera = std::make_unique<hal::mock::MockCamera>(clock, format, period);
  } else {
    no_driver(c, "camera.driver", c.camera.driver);
  }

  if (c.rangers.driver == "mock") {
    d.rangers = std::make_unique<hal::mock::MockRangeSensorArray>(clock, c.rangers.sensors.size());
  } else if (c.rangers.driver != "none") {
    no_driver(c, "rangers.driver", c.rangers.driver);
  }

  if (c.imu.driver == "mock") {
    d.imu = std::make_unique<hal::mock::MockImu>(clock);
  } else if (c.imu.driver != "none") {
    no_driver(c, "imu.driver", c.imu.driver);
  }

  if (c.motors.driver == "mock") {
    d.motors = std::make_unique<hal::mock::MockMotorController>(clock);
  } else {
    no_driver(c, "motors.driver", c.motors.driver);
  }
  return d;
}

}  // namespace ge::app
