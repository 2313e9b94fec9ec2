#include "host/app/drivers.hpp"

#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "firmware/virtual/world_mcu.hpp"
#include "hal/linux/hcsr04_gpiod_rangers.hpp"
#include "hal/linux/libjpeg_mjpeg_decoder.hpp"
#include "hal/linux/odrive_can_motors.hpp"
#include "hal/linux/termios_serial_port.hpp"
#include "hal/linux/v4l2_camera.hpp"
#include "hal/linux/witmotion_serial_imu.hpp"
#include "hal/linux/zlac_modbus_motors.hpp"

#include "hal/mcu/mcu_link.hpp"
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

// A device the robot file names is not there or refused (start-up: an exception).
[[noreturn]] void device_failed(const RobotConfig& c, const std::string& key,
                                const core::Error& e) {
  throw std::runtime_error(
      c.source + ": " + key + ": " + e.message +
      (e.os_errno != 0 ? std::string(" (") + std::strerror(e.os_errno) + ")" : std::string()));
}

std::unique_ptr<hal::MotorController> make_odrive(const RobotConfig& c, const core::Clock& clock) {
  hal::linux_hal::OdriveConfig o;
  o.node_ids = {c.motors.left_node_id, c.motors.right_node_id};
  o.wheel_radius_mm = c.motors.wheel_radius_mm;
  o.gear_ratio = c.motors.gear_ratio;
  o.max_speed_mm_s = c.motors.limits.max_speed_mm_s;
  o.max_accel_mm_s2 = c.motors.limits.max_accel_mm_s2;
  o.max_decel_mm_s2 = c.motors.limits.max_decel_mm_s2;
  auto m = hal::linux_hal::OdriveCanMotors::open(c.motors.can_interface, clock, o);
  if (!m.ok()) device_failed(c, "motors.can_interface: " + c.motors.can_interface, m.error());
  return std::move(m).value();
}

std::unique_ptr<hal::MotorController> make_zlac(const RobotConfig& c, const core::Clock& clock) {
  hal::linux_hal::ModbusRtuConfig link;
  link.device = c.motors.serial_port;
  link.baud = c.motors.baud;
  link.slave_id = static_cast<int>(c.motors.slave_id);
  hal::linux_hal::ZlacConfig z;
  z.wheel_radius_mm = c.motors.wheel_radius_mm;
  z.max_speed_mm_s = c.motors.limits.max_speed_mm_s;
  z.max_accel_mm_s2 = c.motors.limits.max_accel_mm_s2;
  z.max_decel_mm_s2 = c.motors.limits.max_decel_mm_s2;
  auto m = std::make_unique<hal::linux_hal::ZlacModbusMotors>(clock, link, z);
  if (const core::Status s = m->open(); !s.ok()) {
    device_failed(c, "motors.serial_port: " + c.motors.serial_port, s.error());
  }
  return m;
}

std::unique_ptr<hal::Imu> make_witmotion(const RobotConfig& c, const core::Clock& clock) {
  hal::linux_hal::SerialConfig port;
  port.device = c.imu.serial_port;
  port.baud = c.imu.baud;
  auto imu = std::make_unique<hal::linux_hal::WitmotionSerialImu>(clock, port);
  if (const core::Status s = imu->open(); !s.ok()) {
    device_failed(c, "imu.serial_port: " + c.imu.serial_port, s.error());
  }
  return imu;
}

std::unique_ptr<hal::RangeSensorArray> make_hcsr04(const RobotConfig& c, const core::Clock& clock) {
  std::vector<hal::linux_hal::Hcsr04Wiring> wiring;
  for (const RangerConfig& r : c.rangers.sensors) {
    hal::linux_hal::Hcsr04Wiring w;
    w.chip = r.gpio_chip;
    w.trigger_line = static_cast<unsigned>(r.trigger_line);  // >= 0: the loader checked
    w.echo_line = static_cast<unsigned>(r.echo_line);
    w.limits.min_mm = r.min_mm;
    w.limits.max_mm = r.max_mm;
    wiring.push_back(w);
  }
  std::size_t failed = 0;
  auto rangers = hal::linux_hal::Hcsr04GpiodRangers::open(wiring, clock, failed);
  if (!rangers.ok()) {
    const RangerConfig& r = c.rangers.sensors[failed];
    device_failed(c,
                  "rangers.sensors[" + std::to_string(failed) + "] (" + r.name + ", " +
                      r.gpio_chip + " lines " + std::to_string(r.trigger_line) + "/" +
                      std::to_string(r.echo_line) + ")",
                  rangers.error());
  }
  return std::move(rangers).value();
}

// ---- the groundeye MCU node (firmware/): one link, up to three faces ----
//
// motors.driver mcu_serial opens the link (motors.serial_port, motors.baud); rangers.driver
// and imu.driver mcu read the node's rangers and IMU through the same link. With a
// simulated world (`groundeye sim`) the node is the virtual MCU in lockstep with the world
// (firmware/virtual/world_mcu.hpp) instead of a serial port: the same firmware/core, codec
// and McuLink as on the robot.

// The faces hold the link (and what it runs on) alive together.
class SharedMcuRanges final : public hal::RangeSensorArray {
 public:
  explicit SharedMcuRanges(std::shared_ptr<hal::mcu::McuLink> l) noexcept : l_(std::move(l)) {}
  [[nodiscard]] std::size_t count() const noexcept override { return l_->ranges().count(); }
  [[nodiscard]] core::Status read(std::span<hal::RangeReading> out) noexcept override {
    return l_->ranges().read(out);
  }

 private:
  std::shared_ptr<hal::mcu::McuLink> l_;
};

class SharedMcuImu final : public hal::Imu {
 public:
  explicit SharedMcuImu(std::shared_ptr<hal::mcu::McuLink> l) noexcept : l_(std::move(l)) {}
  [[nodiscard]] core::Result<hal::ImuSample> read() noexcept override { return l_->imu().read(); }

 private:
  std::shared_ptr<hal::mcu::McuLink> l_;
};

class SharedMcuMotors final : public hal::MotorController {
 public:
  explicit SharedMcuMotors(std::shared_ptr<hal::mcu::McuLink> l) noexcept : l_(std::move(l)) {}
  [[nodiscard]] core::Status enable() override { return l_->motors().enable(); }
  [[nodiscard]] core::Status disable() noexcept override { return l_->motors().disable(); }
  [[nodiscard]] core::Status set_velocity(const hal::MotorCommand& cmd) noexcept override {
    return l_->motors().set_velocity(cmd);
  }
  [[nodiscard]] core::Status estop() noexcept override { return l_->motors().estop(); }
  [[nodiscard]] core::Status clear_faults() override { return l_->motors().clear_faults(); }
  [[nodiscard]] core::Result<hal::MotorState> state() noexcept override {
    return l_->motors().state();
  }

 private:
  std::shared_ptr<hal::mcu::McuLink> l_;
};

struct SerialMcu {
  SerialMcu(const core::Clock& clock, const hal::linux_hal::SerialConfig& port_config,
            const hal::mcu::McuLinkConfig& link_config)
      : port(clock, port_config), link(port, clock, link_config) {}
  hal::linux_hal::TermiosSerialPort port;
  hal::mcu::McuLink link;
};

std::shared_ptr<hal::mcu::McuLink> make_mcu_link(const RobotConfig& c, const core::Clock& clock,
                                                 const DriverOptions& o) {
  if (c.motors.driver != "mcu_serial") {
    throw ConfigError(c.source + ": driver 'mcu' reads the rangers and IMU through the MCU " +
                      "link, which motors.driver: mcu_serial opens; set motors.driver to " +
                      "mcu_serial (with motors.serial_port) or pick another ranger/IMU driver");
  }
  hal::mcu::McuLinkConfig lc;
  lc.max_speed_mm_s = static_cast<std::int32_t>(c.motors.limits.max_speed_mm_s);
  if (o.sim_world != nullptr) {
    firmware::sim::WorldMcuConfig wc;
    wc.link = lc;
    if (c.rangers.driver == "mcu") {
      for (const RangerConfig& r : c.rangers.sensors) {
        // At the camera's height, as the sim's own rangers (HMMR: sonars in the camera plane).
        wc.rangers.push_back({r.x_mm, r.y_mm, c.camera.mount.height_mm, r.yaw_deg, r.beam_width_deg,
                              r.min_mm, r.max_mm});
      }
    }
    std::shared_ptr<firmware::sim::WorldMcu> mcu;
    try {
      mcu = std::make_shared<firmware::sim::WorldMcu>(*o.sim_world, std::move(wc));
    } catch (const std::invalid_argument& e) {
      throw ConfigError(c.source + ": motors.driver: mcu_serial in the simulator: " + e.what());
    }
    return {mcu, &mcu->link()};
  }
  hal::linux_hal::SerialConfig pc;
  pc.device = c.motors.serial_port;
  pc.baud = c.motors.baud;
  auto mcu = std::make_shared<SerialMcu>(clock, pc, lc);
  const std::string key = "motors.serial_port: " + c.motors.serial_port;
  if (const core::Status s = mcu->port.open(); !s.ok()) device_failed(c, key, s.error());
  // The MCU may be booting (it answers within ~100 ms of reset): wait up to 2 s.
  if (const core::Status s = mcu->link.connect(2 * core::kNanosPerSecond); !s.ok()) {
    device_failed(c, key, s.error());
  }
  return {mcu, &mcu->link};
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
  std::shared_ptr<hal::mcu::McuLink> mcu;
  const bool wants_mcu = c.rangers.driver == "mcu" || c.imu.driver == "mcu" ||
                         (options.motors && c.motors.driver == "mcu_serial");
  if (wants_mcu) mcu = make_mcu_link(c, clock, options);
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
  } else if (c.camera.driver == "v4l2") {
    hal::linux_hal::V4l2CameraConfig v;
    v.device = c.camera.device;
    v.width = c.camera.width;
    v.height = c.camera.height;
    v.fps = c.camera.fps;
    // start() opens it; MJPEG is decoded (libjpeg-turbo, fixed arenas) when the camera has
    // no YUYV at the wanted size.
    d.camera = std::make_unique<hal::linux_hal::V4l2Camera>(
        clock, v, std::make_unique<hal::linux_hal::LibjpegMjpegDecoder>());
  } else {
    no_driver(c, "camera.driver", c.camera.driver);
  }

  if (c.rangers.driver == "mock") {
    d.rangers = std::make_unique<hal::mock::MockRangeSensorArray>(clock, c.rangers.sensors.size());
  } else if (c.rangers.driver == "sim") {
    std::vector<hal::sim::RangerModel> sensors;
    for (const RangerConfig& r : c.rangers.sensors) {
      // At z_mm, by default the camera's height: the HMMR paper mounts its sonars in the
      // camera's plane.
      sensors.push_back(
          {r.x_mm, r.y_mm, c.ranger_z_mm(r), r.yaw_deg, r.beam_width_deg, r.min_mm, r.max_mm});
    }
    d.rangers = std::make_unique<hal::sim::SimRangeSensorArray>(
        sim_world(c, options, "rangers.driver"), std::move(sensors));
  } else if (c.rangers.driver == "hcsr04") {
    d.rangers = make_hcsr04(c, clock);
  } else if (c.rangers.driver == "mcu") {
    d.rangers = std::make_unique<SharedMcuRanges>(mcu);
  } else if (c.rangers.driver != "none") {
    no_driver(c, "rangers.driver", c.rangers.driver);
  }

  if (c.imu.driver == "mock") {
    d.imu = std::make_unique<hal::mock::MockImu>(clock);
  } else if (c.imu.driver == "sim") {
    d.imu = std::make_unique<hal::sim::SimImu>(sim_world(c, options, "imu.driver"));
  } else if (c.imu.driver == "witmotion") {
    d.imu = make_witmotion(c, clock);
  } else if (c.imu.driver == "mcu") {
    d.imu = std::make_unique<SharedMcuImu>(mcu);
  } else if (c.imu.driver != "none") {
    no_driver(c, "imu.driver", c.imu.driver);
  }

  if (!options.motors) {
    // Perception only (`groundeye run --motors off`): the motor port is not even opened.
  } else if (c.motors.driver == "mock") {
    d.motors = std::make_unique<hal::mock::MockMotorController>(clock);
  } else if (c.motors.driver == "sim") {
    d.motors =
        std::make_unique<hal::sim::SimMotorController>(sim_world(c, options, "motors.driver"));
  } else if (c.motors.driver == "odrive_can") {
    d.motors = make_odrive(c, clock);
  } else if (c.motors.driver == "zlac_modbus") {
    d.motors = make_zlac(c, clock);
  } else if (c.motors.driver == "mcu_serial") {
    d.motors = std::make_unique<SharedMcuMotors>(mcu);
  } else {
    no_driver(c, "motors.driver", c.motors.driver);
  }
  return d;
}

}  // namespace ge::app
