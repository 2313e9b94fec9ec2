#pragma once
// The simulated world as plain values: floor, flat floor anomalies, obstacles, lighting,
// sensor imperfections, where the robot starts and the path it is scripted to drive. A
// world file (world_file.hpp) or the random generator (random_world.hpp) fills one; Scene
// compiles it into geometry. Lengths in mm, angles in degrees, in the world frame: x, y on
// the floor, z up, yaw positive counter-clockwise seen from above (as the robot frame).
//
// Member initialisers are the defaults of optional world-file keys.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace ge::hal::sim {

// World files give angles in degrees; the simulator works in radians.
inline constexpr double kDeg = 3.14159265358979 / 180.0;

struct Rgb {
  std::uint8_t r = 128;
  std::uint8_t g = 128;
  std::uint8_t b = 128;
  bool operator==(const Rgb&) const = default;
};

enum class Texture : std::uint8_t { kUniform, kParquet, kCarpet, kTiles };

// A floor covering. scale_mm is the element size: plank width (parquet, planks 6x as long),
// tile edge (tiles), grain (carpet), speckle (uniform).
struct FloorMaterial {
  Texture texture = Texture::kUniform;
  Rgb colour{150, 120, 90};
  Rgb colour2{100, 80, 60};  // seams and grout; carpet's second fibre colour
  double scale_mm = 100.0;
  double contrast = 0.15;  // relative tone variation between planks / tiles / fibres, 0..1
  bool operator==(const FloorMaterial&) const = default;
};

// Flat things on the floor that are still floor (ground truth labels them floor):
// dark tape strips (Gittoes & Green Fig. 1), sheets of paper (Lin et al. Fig. 4), a glossy
// patch that mirrors a ceiling light, and a change of covering (Maier et al. VII.B:
// parquet to PVC). A rectangle centred at (x, y), length along yaw, width across.
enum class PatchKind : std::uint8_t { kTape, kPaper, kSpecular, kCovering };

struct FloorPatch {
  PatchKind kind = PatchKind::kTape;
  double x_mm = 0.0;
  double y_mm = 0.0;
  double length_mm = 1000.0;
  double width_mm = 50.0;
  double yaw_deg = 0.0;
  Rgb colour{30, 30, 32};  // tape and paper
  FloorMaterial material;  // covering: the new floor; specular: the glossy floor under the light
  double gloss = 0.8;      // specular: highlight strength, 0..1
  bool operator==(const FloorPatch&) const = default;
};

// Obstacles. Chairs and desks are box compounds (Lin et al. Fig. 8: legs with floor between
// them). Rocks are low sphere caps and steps low boxes (Yu et al. 3.3.1 classes "rock" and
// "stone"); a slope is a wedge rising along its yaw; a ditch is a rectangular hole below
// the floor (Yu et al. 3.3.1 "ditch"); a ball rolls back and forth between (x, y) and
// (to_x, to_y) (Maier et al. VII.E). floor_coloured obstacles wear the floor's own material,
// the known failure case of appearance methods.
enum class ObstacleKind : std::uint8_t {
  kBox,
  kCylinder,
  kWall,
  kChair,
  kDesk,
  kRock,
  kStep,
  kSlope,
  kDitch,
  kBall,
};

struct Obstacle {
  ObstacleKind kind = ObstacleKind::kBox;
  std::string name;  // for reports; defaults to "<kind><index>"
  double x_mm = 0.0;
  double y_mm = 0.0;
  double yaw_deg = 0.0;
  double length_mm = 400.0;  // along yaw (box, wall, chair, desk, step, slope, ditch)
  double width_mm = 400.0;   // across yaw
  double height_mm = 400.0;  // top above the floor (slope: its rise; rock: cap height)
  double radius_mm = 150.0;  // cylinder, rock, ball
  double depth_mm = 200.0;   // ditch: below the floor
  Rgb colour{170, 50, 40};
  bool floor_coloured = false;
  double to_x_mm = 0.0;  // ball: the far end of its track
  double to_y_mm = 0.0;
  double speed_mm_s = 0.0;  // ball
  bool operator==(const Obstacle&) const = default;
};

struct LightChange {
  double at_s = 0.0;        // from this time on...
  double brightness = 1.0;  // ...the global brightness is this (abrupt: a lamp switched)
  bool operator==(const LightChange&) const = default;
};

struct Lighting {
  double brightness = 1.0;        // global gain on every surface
  double gradient_x_per_m = 0.0;  // relative brightness change per metre of world x
  double gradient_y_per_m = 0.0;
  std::vector<LightChange> changes;  // in time order
  // A camera whose automatic exposure drifts toward a mean luma, slowly (Gittoes & Green
  // I.A name automatic shutter and white balance as a failure cause), even when the robot
  // file asks for fixed exposure: a cheap webcam that ignores the setting.
  bool auto_exposure = false;
  double exposure_time_constant_s = 2.0;
  double target_luma = 110.0;
  // Slow white-balance drift: R and B gains swing by +-amplitude over the period.
  double white_balance_drift = 0.0;
  double white_balance_period_s = 20.0;
  bool operator==(const Lighting&) const = default;
};

struct CameraEffects {
  double noise = 2.0;  // sensor noise, standard deviation in 8-bit luma steps
  bool motion_blur = false;
  double exposure_ms = 10.0;  // blur length = image motion during the exposure
  bool operator==(const CameraEffects&) const = default;
};

// HC-SR04-like rangers: the robot file gives placement, beam width and 20..4500 mm limits.
struct SonarModel {
  double noise_mm = 5.0;  // standard deviation of a valid reading
  double dropout = 0.02;  // probability that a reading is lost (no echo)
  double period_ms = 60;  // one measurement per period (HC-SR04 datasheet: >= 60 ms)
  bool operator==(const SonarModel&) const = default;
};

struct ImuModel {
  double gyro_noise_mrad_s = 2.0;
  double gyro_bias_mrad_s = 3.0;  // the largest bias drawn per axis from the seed
  double accel_noise_mm_s2 = 40.0;
  double accel_bias_mm_s2 = 30.0;
  double attitude_noise_mrad = 3.0;
  bool operator==(const ImuModel&) const = default;
};

// HMMR eq. 11: ground speed of a side = track speed * (1 - slip).
struct BaseSim {
  double slip_left = 0.0;
  double slip_right = 0.0;
  double encoder_noise = 0.01;  // relative standard deviation of measured travel
  double counts_per_m = 10000;  // encoder resolution at the track surface
  bool operator==(const BaseSim&) const = default;
};

struct Pose2 {
  double x_mm = 0.0;
  double y_mm = 0.0;
  double yaw_deg = 0.0;
  bool operator==(const Pose2&) const = default;
};

// Without a goal or a joystick script the robot drives a scripted path: track speed
// commands held for a duration each. After the last segment it stops.
struct PathSegment {
  double left_mm_s = 0.0;
  double right_mm_s = 0.0;
  double duration_s = 1.0;
  bool operator==(const PathSegment&) const = default;
};

// Where the planner drives (groundeye sim's navigation): a point on the floor, world frame.
struct Goal {
  double x_mm = 0.0;
  double y_mm = 0.0;
  bool operator==(const Goal&) const = default;
};

// A scripted operator for the semi-autonomous mode (HMMR eq. 8): stick deflection jx
// (forward) and jy (left), each in [-1, 1], held for a duration; (0, 0) is the stick
// released. After the last step the stick is released.
struct JoystickStep {
  double jx = 0.0;
  double jy = 0.0;
  double duration_s = 1.0;
  bool operator==(const JoystickStep&) const = default;
};

struct World {
  std::string name = "world";
  std::string description;
  std::uint64_t seed = 1;
  double duration_s = 8.0;
  double view_range_mm = 30000.0;  // beyond: not visible (open sky, far background)
  Rgb background{150, 170, 200};
  FloorMaterial floor;
  std::vector<FloorPatch> patches;
  std::vector<Obstacle> obstacles;
  Lighting lighting;
  CameraEffects camera;
  SonarModel sonar;
  ImuModel imu;
  BaseSim base;
  Pose2 start;
  std::vector<PathSegment> path;  // empty: default_path()
  // What drives the robot: a goal (the planner, autonomously), a joystick script (the
  // planner, semi-autonomously) or, with neither, the scripted path.
  std::optional<Goal> goal;
  std::vector<JoystickStep> joystick;
  bool operator==(const World&) const = default;
};

[[nodiscard]] const char* to_string(Texture t) noexcept;
[[nodiscard]] const char* to_string(PatchKind k) noexcept;
[[nodiscard]] const char* to_string(ObstacleKind k) noexcept;

// The path driven when a world gives none: 2 s straight at 250 mm/s, a 90 degree turn on
// the spot, 2 s straight. Scaled to the track width so the turn is 90 degrees.
[[nodiscard]] std::vector<PathSegment> default_path(double track_width_mm);

}  // namespace ge::hal::sim
