#pragma once
// The robot file: one YAML file describes one robot (camera, sensors and their placement,
// motor controller, limits, pipeline parameters). It is validated completely at load, so a
// typo fails at start-up with the file, key, value and what is allowed, instead of as odd
// behaviour on the floor. host/app/robots/README.md explains the file for newcomers;
// describe_schema() lists every key.
//
// Frames and units: robot frame x forward, y left, z up (as hal/imu.hpp), origin at the
// centre of the base on the floor; angles in degrees, yaw positive to the left (counter-
// clockwise seen from above), camera pitch positive looking down. Units are in the names.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace ge::app {

// --- Driver names -------------------------------------------------------------------------
// The implementations the composition root can build, by the name a robot file uses. This is
// the one place to add a name when a driver lands (and its case in host/app/drivers.cpp);
// the loader rejects any name not listed here and prints the list.
// Planned: camera replay. The MCU node (motors mcu_serial) also serves the rangers and the
// IMU ("mcu"), over one link.
inline constexpr std::string_view kCameraDrivers[] = {"mock", "sim", "v4l2"};
inline constexpr std::string_view kRangerDrivers[] = {"none", "mock", "sim", "hcsr04",
                                                      "mcu"};  // none: no rangers
inline constexpr std::string_view kImuDrivers[] = {"none", "mock", "sim", "witmotion",
                                                   "mcu"};  // none: no IMU
inline constexpr std::string_view kMotorDrivers[] = {"mock", "sim", "odrive_can", "zlac_modbus",
                                                     "mcu_serial"};
inline constexpr std::string_view kJoystickDrivers[] = {"none", "mock",
                                                        "linux"};  // none: no joystick

// The source name of the built-in default robot (RobotConfig::source, error messages).
inline constexpr std::string_view kBuiltInSource = "<built-in default>";

// Limits the loader enforces that other code sizes arrays by.
inline constexpr std::size_t kMaxRangers = 16;

// --- Configuration structs ----------------------------------------------------------------
// Plain values. The member initialisers are the defaults of optional keys (describe_schema()
// prints them from here, so documentation and behaviour cannot disagree).

enum class BaseKind : std::uint8_t {
  kTracked,       // skid-steer tracks: turning slips, so odometry yaw is unreliable
  kDifferential,  // two driven wheels plus casters
};
[[nodiscard]] std::string_view to_string(BaseKind kind) noexcept;

struct BaseConfig {
  BaseKind kind = BaseKind::kTracked;
  std::uint32_t track_width_mm = 300;  // between the track (or wheel) centre lines
  std::uint32_t length_mm = 400;       // overall footprint, used to inflate obstacles
  std::uint32_t width_mm = 350;
  bool operator==(const BaseConfig&) const = default;
};

// Pinhole intrinsics at the capture resolution (camera.width x camera.height), as a
// calibration tool (OpenCV, ROS camera_calibration) reports them.
struct CameraIntrinsics {
  double fx = 0.0;  // focal lengths, pixels
  double fy = 0.0;
  double cx = 0.0;  // principal point, pixels from the top-left corner
  double cy = 0.0;
  std::array<double, 5> distortion{};  // plumb_bob: k1 k2 p1 p2 k3 (OpenCV order)
  bool operator==(const CameraIntrinsics&) const = default;
};

// Where the camera sits on the robot. Pitch and height fix the ground-plane projection
// (inverse perspective mapping), so they matter more than the lateral offsets.
struct CameraMount {
  double height_mm = 300.0;  // optical centre above the floor
  double pitch_deg = 20.0;   // optical axis below the horizon (down positive)
  double x_mm = 0.0;         // ahead of the base centre
  double y_mm = 0.0;         // left of the base centre
  double yaw_deg = 0.0;      // left positive
  bool operator==(const CameraMount&) const = default;
};

// Fixed exposure and white balance by default: Gittoes & Green (I.A) name automatic shutter
// and white balance as a cause of segmentation failures. Maps onto hal::ExposureControls.
struct CameraExposure {
  bool auto_exposure = false;
  std::int32_t exposure_100us = 100;  // used when !auto_exposure (V4L2 exposure_absolute unit)
  bool auto_white_balance = false;
  std::int32_t white_balance_k = 4600;  // used when !auto_white_balance
  std::int32_t gain = -1;               // -1 leaves the device's gain alone
  bool operator==(const CameraExposure&) const = default;
};

struct CameraConfig {
  std::string driver;                  // one of kCameraDrivers
  std::string device = "/dev/video0";  // for device drivers; the mock ignores it
  std::uint32_t width = 0;             // capture resolution, pixels
  std::uint32_t height = 0;
  std::uint32_t fps = 30;
  std::optional<CameraIntrinsics> intrinsics;  // absent: uncalibrated (no undistortion)
  // camera.calibration: a camera file (ROS camera_info YAML, host/app/camera_file.hpp) that
  // filled in intrinsics, resolved against the robot file's folder; empty when none.
  std::string calibration;
  CameraMount mount;
  CameraExposure exposure;
  bool operator==(const CameraConfig&) const = default;
};

struct RangerConfig {
  std::string name;   // unique; defaults to "ranger<index>"
  double x_mm = 0.0;  // position in the robot frame
  double y_mm = 0.0;
  double yaw_deg = 0.0;         // beam axis, left positive
  double beam_width_deg = 15;   // full cone angle (HC-SR04 class sonar: about 15 degrees)
  std::uint32_t min_mm = 20;    // readings below are "too close"
  std::uint32_t max_mm = 4500;  // no echo within this means free space (HMMR sonars: 450 cm)
  // Height of the beam's axis above the floor; 0: at camera.mount.height_mm (the HMMR paper
  // mounts its sonars in the camera's plane, and so does the simulator). The grid uses it to
  // keep a low obstacle the beam passes over (mapping::RangerGeometry::z_mm).
  double z_mm = 0.0;
  // hcsr04 driver: the GPIO chip and line offsets of the trigger and echo pins.
  std::string gpio_chip = "gpiochip0";
  std::int32_t trigger_line = -1;  // -1: not wired (the hcsr04 driver needs both lines)
  std::int32_t echo_line = -1;
  bool operator==(const RangerConfig&) const = default;
};

struct RangersConfig {
  std::string driver = "none";        // one of kRangerDrivers
  std::vector<RangerConfig> sensors;  // empty exactly when driver is "none"
  bool operator==(const RangersConfig&) const = default;
};

struct ImuConfig {
  std::string driver = "none";               // one of kImuDrivers
  std::string serial_port = "/dev/ttyUSB1";  // witmotion: the USB-serial adapter
  std::uint32_t baud = 9600;                 // witmotion: WitMotion's factory rate
  bool operator==(const ImuConfig&) const = default;
};

// The motion envelope every command is clamped to (the planner's speed governor and the
// motor driver both apply it).
struct MotorLimits {
  std::uint32_t max_speed_mm_s = 500;
  std::uint32_t max_accel_mm_s2 = 1000;
  std::uint32_t max_decel_mm_s2 = 2000;  // braking may be harder than speeding up
  bool operator==(const MotorLimits&) const = default;
};

struct MotorsConfig {
  std::string driver;  // one of kMotorDrivers
  MotorLimits limits;
  // odrive_can and zlac_modbus: drive geometry (track sprocket or wheel).
  double wheel_radius_mm = 50.0;
  double gear_ratio = 1.0;  // motor turns per wheel turn (hub motors: 1)
  // odrive_can: the SocketCAN interface and the CAN node id of each side's axis.
  std::string can_interface = "can0";
  std::uint32_t left_node_id = 0;
  std::uint32_t right_node_id = 1;
  // zlac_modbus: the RS-485 adapter and the controller's Modbus address.
  std::string serial_port = "/dev/ttyUSB0";
  std::uint32_t baud = 115200;
  std::uint32_t slave_id = 1;
  bool operator==(const MotorsConfig&) const = default;
};

struct ThreadConfig {
  std::int32_t cpu = -1;      // core to pin to; -1: no pinning
  std::int32_t priority = 0;  // 0: normal scheduling; 1..99: SCHED_FIFO at that priority
  bool operator==(const ThreadConfig&) const = default;
};

struct PipelineConfig {
  // The preprocess stage decimates the capture by one integer factor (1, 2 or 4) in both
  // axes; the loader guarantees camera.width == working_width * decimation() and the same
  // for height. Defaults to half the capture resolution.
  std::uint32_t working_width = 0;
  std::uint32_t working_height = 0;
  std::uint32_t frame_pool = 8;     // capture buffers, allocated at start-up
  std::uint32_t ring_capacity = 4;  // slots of each SPSC ring between stages (power of two)
  ThreadConfig capture;
  ThreadConfig process;
  bool operator==(const PipelineConfig&) const = default;
};

// The robot-centred occupancy grid (issue 5; Gittoes & Green III.E, Maier et al. VI.C).
// The loader guarantees cell_mm divides size_mm.
struct GridSettings {
  std::uint32_t size_mm = 4000;           // side of the square grid, robot at its centre
  std::uint32_t cell_mm = 50;             // side of one cell
  double occupied_probability = 0.9;      // the planner reads a cell as occupied above this
  double obstacle_fraction = 0.25;        // a seen cell is an obstacle above this pixel fraction
  std::uint32_t trusted_range_mm = 3000;  // camera cells farther than this stay unknown
  std::uint32_t occlusion_band_mm = 100;  // obstacle pixels count this far beyond the base
  [[nodiscard]] std::uint32_t cells_per_side() const noexcept {
    return cell_mm == 0 ? 0 : size_mm / cell_mm;
  }
  bool operator==(const GridSettings&) const = default;
};

struct JoystickConfig {
  std::string driver = "none";            // one of kJoystickDrivers
  std::string device = "/dev/input/js0";  // linux: the joystick device node
  bool operator==(const JoystickConfig&) const = default;
};

// Semi-autonomous navigation (HMMR section 4: eqs. 8 and 11).
struct NavigationSettings {
  std::uint32_t goal_tolerance_mm = 150;    // a goal this close counts as reached
  std::uint32_t replan_hz = 5;              // planner rate
  std::uint32_t stale_perception_ms = 500;  // older perception stops the robot
  std::uint32_t joystick_scale_mm = 1500;   // HMMR eq. 8 scale s: full stick -> goal distance
  std::uint32_t inflation_margin_mm = 50;   // clearance added around the footprint
  double slip_left = 0.0;                   // HMMR eq. 11 initial slip i_l of the left track
  double slip_right = 0.0;                  // HMMR eq. 11 initial slip i_r of the right track
  std::uint32_t latency_ms = 100;           // pipeline latency budget for the speed governor
  JoystickConfig joystick;
  bool operator==(const NavigationSettings&) const = default;
};

struct RobotConfig {
  std::string name;         // robot.name: letters, digits, '_' and '-'
  std::string description;  // robot.description, free text
  BaseConfig base;
  CameraConfig camera;
  RangersConfig rangers;
  ImuConfig imu;
  MotorsConfig motors;
  PipelineConfig pipeline;
  GridSettings grid;
  NavigationSettings navigation;
  std::string source;  // the file it was loaded from, or kBuiltInSource

  // camera resolution / working resolution: 1, 2 or 4 after a successful load.
  [[nodiscard]] std::uint32_t decimation() const noexcept {
    return pipeline.working_width == 0 ? 0 : camera.width / pipeline.working_width;
  }
  // A ranger's beam height above the floor: its z_mm, or 0 there: the camera's mount height
  // (the simulator's rangers and the grid's low-obstacle rule both take this).
  [[nodiscard]] double ranger_z_mm(const RangerConfig& r) const noexcept {
    return r.z_mm > 0 ? r.z_mm : camera.mount.height_mm;
  }
  bool operator==(const RobotConfig&) const = default;
};

// --- Loading ------------------------------------------------------------------------------

// Every load failure. what() is one line for a newcomer, shaped like a compiler diagnostic:
//   robots/x.yaml:12:10: camera.width: 641 is not allowed: must be an even number from 16 to
//   4096
// (file, then line:column where the YAML gives one, then the key, the value, what is allowed).
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Reads and validates a robot file. Throws ConfigError (file missing or unreadable, YAML
// syntax error, unknown/missing/duplicate key, wrong type, value out of range, inconsistent
// values). Start-up only.
[[nodiscard]] RobotConfig load_robot_config_file(const std::string& path);

// The same from text; source_name stands for the file in messages and RobotConfig::source.
[[nodiscard]] RobotConfig load_robot_config_string(std::string_view yaml,
                                                   std::string_view source_name);

// The text of host/app/robots/demo.yaml, embedded at build time (it cannot drift from the
// shipped file), and the robot it describes (source == kBuiltInSource).
[[nodiscard]] std::string_view default_robot_yaml() noexcept;
[[nodiscard]] RobotConfig default_robot_config();

// Every key of a robot file with its type, allowed values, default and meaning, for
// `groundeye config --help`-style output. Generated from the loader's own schema.
[[nodiscard]] std::string describe_schema();

// One line for the start-up log, e.g. "demo (<built-in default>): tracked base; camera mock
// 640 x 480 @ 30 fps -> 320 x 240, uncalibrated; rangers mock x2; imu mock; motors mock, max
// 500 mm/s".
[[nodiscard]] std::string summary(const RobotConfig& config);

}  // namespace ge::app
