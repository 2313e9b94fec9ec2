#include "host/app/drivers.hpp"

#include <string>
#include <vector>

#include "hal/mock/mock_camera.hpp"
#include "hal/mock/mock_imu.hpp"
#include "hal/mock/mock_motor_controller.hpp"
#include "hal/mock/mock_range_sensor_array.hpp"
#include "hal/sim/sim_camera.hpp"
#include "hal/sim/sim_imu.hpp"
#include "hal/sim/sim_motor_controller.hpp"
#include "hal/sim/sim_range_sensor_array.hpp"

namespace ge::app {

namespace {

[[noreturn]] void no_driver(const RobotConfig& c, const char* key, const std::string& name) {
  throw ConfigError(c.source + ": " + key + ": driver '" + name +
                    "' is not available in this build (see `groundeye config schema`)");
}

hal::sim::SimWorld& sim_world(const RobotConfig& c, const DriverOptions& o, const char* key) {
  if (o.sim_world == nullptr) {
    throw ConfigError(c.source + ": " + key +
                      ": driver 'sim' needs a simulated world; run `groundeye sim` (it builds "
                      "the world from --world FILE or the default world)");
  }
  return *o.sim_world;
}

}  // namespace

hal::sim::BaseModel sim_base_model(const RobotConfig& c) {
  hal::sim::BaseModel b;
  b.kind = c.base.kind == BaseKind::kTracked ? hal::sim::BaseKind::kTracked
                                             : hal::sim::BaseKind::kDifferential;
  b.track_width_mm = c.base.track_width_mm;
  b.length_mm = c.base.length_mm;
  b.width_mm = c.base.width_mm;
  b.height_mm = c.camera.mount.height_mm + 50.0;
  b.max_speed_mm_s = c.motors.limits.max_speed_mm_s;
  b.max_accel_mm_s2 = c.motors.limits.max_accel_mm_s2;
  b.max_decel_mm_s2 = c.motors.limits.max_decel_mm_s2;
  return b;
}

hal::sim::CameraModel sim_camera_model(const RobotConfig& c) {
  hal::sim::CameraModel m = hal::sim::pinhole_for_fov(c.camera.width, c.camera.height, 60.0);
  if (c.camera.intrinsics) {
    m.fx = c.camera.intrinsics->fx;
    m.fy = c.camera.intrinsics->fy;
    m.cx = c.camera.intrinsics->cx;
    m.cy = c.camera.intrinsics->cy;
    m.distortion = c.camera.intrinsics->distortion;
  }
  m.height_mm = c.camera.mount.height_mm;
  m.pitch_deg = c.camera.mount.pitch_deg;
  m.x_mm = c.camera.mount.x_mm;
  m.y_mm = c.camera.mount.y_mm;
  m.yaw_deg = c.camera.mount.yaw_deg;
  return m;
}

Drivers make_drivers(const RobotConfig& c, const core::Clock& clock, const DriverOptions& options) {
  Drivers d;
  if (c.camera.driver == "mock") {
    const hal::CameraFormat format{c.camera.width, c.camera.height, hal::PixelFormat::kYuyv,
                                   c.camera.fps};
    const core::Nanos period =
        options.pace_camera && c.camera.fps > 0 ? core::kNanosPerSecond / c.camera.fps : 0;
    d.camera = std::make_unique<hal::mock::MockCamera>(clock, format, period);
  } else if (c.camera.driver == "sim") {
    const core::Nanos period =
        options.pace_camera && c.camera.fps > 0 ? core::kNanosPerSecond / c.camera.fps : 0;
    d.camera = std::make_unique<hal::sim::SimCamera>(
        sim_world(c, options, "camera.driver"), sim_camera_model(c), period, c.pipeline.frame_pool);
  } else {
    no_driver(c, "camera.driver", c.camera.driver);
  }

  if (c.rangers.driver == "mock") {
    d.rangers = std::make_unique<hal::mock::MockRangeSensorArray>(clock, c.rangers.sensors.size());
  } else if (c.rangers.driver == "sim") {
    std::vector<hal::sim::RangerModel> sensors;
    for (const RangerConfig& r : c.rangers.sensors) {
      // At the camera's height: the HMMR paper mounts its sonars in the camera's plane.
      sensors.push_back({r.x_mm, r.y_mm, c.camera.mount.height_mm, r.yaw_deg, r.beam_width_deg,
                         r.min_mm, r.max_mm});
    }
    d.rangers = std::make_unique<hal::sim::SimRangeSensorArray>(
        sim_world(c, options, "rangers.driver"), std::move(sensors));
  } else if (c.rangers.driver != "none") {
    no_driver(c, "rangers.driver", c.rangers.driver);
  }

  if (c.imu.driver == "mock") {
    d.imu = std::make_unique<hal::mock::MockImu>(clock);
  } else if (c.imu.driver == "sim") {
    d.imu = std::make_unique<hal::sim::SimImu>(sim_world(c, options, "imu.driver"));
  } else if (c.imu.driver != "none") {
    no_driver(c, "imu.driver", c.imu.driver);
  }

  if (c.motors.driver == "mock") {
    d.motors = std::make_unique<hal::mock::MockMotorController>(clock);
  } else if (c.motors.driver == "sim") {
    d.motors =
        std::make_unique<hal::sim::SimMotorController>(sim_world(c, options, "motors.driver"));
  } else {
    no_driver(c, "motors.driver", c.motors.driver);
  }
  return d;
}

}  // namespace ge::app
