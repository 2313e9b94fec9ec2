// The robot file: what loads, what the defaults are, and what each mistake is told as.
// Error tests assert on the parts a newcomer needs: the file, the line, the key, the value
// and what is allowed.

#include "host/app/robot_config.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/temp_path.hpp"

namespace ge::app {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;

// The allowed driver names as the loader lists them ("none, mock, ..."), so these tests
// keep passing as drivers are added to robot_config.hpp.
template <std::size_t N>
std::string names(const std::string_view (&list)[N]) {
  std::string out;
  for (std::size_t i = 0; i < N; ++i) {
    if (i > 0) out += ", ";
    out += list[i];
  }
  return out;
}

constexpr const char* kSource = "robots/x.yaml";

// A valid minimal robot file; a test replaces one section (or appends sections) and states
// only what it changes. Lines: 1 robot:, 2 name, 3 camera:, 4 driver, 5 width, 6 height,
// 7 motors:, 8 driver, 9.. extra.
struct RobotText {
  std::string robot = "  name: test\n";
  std::string camera = "  driver: mock\n  width: 640\n  height: 480\n";
  std::string motors = "  driver: mock\n";
  std::string extra;

  [[nodiscard]] std::string str() const {
    return "robot:\n" + robot + "camera:\n" + camera + "motors:\n" + motors + extra;
  }
};

std::string with_extra(std::string extra) {
  RobotText text;
  text.extra = std::move(extra);
  return text.str();
}

std::string with_camera(std::string camera) {
  RobotText text;
  text.camera = std::move(camera);
  return text.str();
}

RobotConfig load(const std::string& yaml) {
  return load_robot_config_string(yaml, kSource);
}

// The message of the ConfigError loading yaml throws (a test failure if it loads).
std::string error_of(const std::string& yaml) {
  try {
    (void)load(yaml);
  } catch (const ConfigError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected a ConfigError for:\n" << yaml;
  return {};
}

std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

const std::filesystem::path kRobotsDir{GE_ROBOTS_DIR};

// --- Shipped robot files ---------------------------------------------------------------------

std::vector<std::filesystem::path> shipped_robot_files() {
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(kRobotsDir)) {
    if (entry.path().extension() == ".yaml") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

class ShippedRobotFile : public ::testing::TestWithParam<std::filesystem::path> {};

TEST_P(ShippedRobotFile, Loads) {
  const RobotConfig config = load_robot_config_file(GetParam().string());
  EXPECT_FALSE(config.name.empty());
  EXPECT_EQ(config.source, GetParam().string());
}

// "tracked-webcam-example.yaml" -> "tracked_webcam_example" (test names are identifiers).
std::string robot_file_test_name(const ::testing::TestParamInfo<std::filesystem::path>& param) {
  std::string name = param.param.stem().string();
  for (char& c : name) {
    if (std::isalnum(static_cast<unsigned char>(c)) == 0) c = '_';
  }
  return name;
}

INSTANTIATE_TEST_SUITE_P(RobotConfig, ShippedRobotFile, ::testing::ValuesIn(shipped_robot_files()),
                         robot_file_test_name);

TEST(RobotConfigShippedFiles, IncludeTheDemoAndTheTrackedExample) {
  const auto files = shipped_robot_files();
  EXPECT_NE(std::find(files.begin(), files.end(), kRobotsDir / "demo.yaml"), files.end());
  EXPECT_NE(std::find(files.begin(), files.end(), kRobotsDir / "tracked-webcam-example.yaml"),
            files.end());
}

// demo.yaml is the file people copy: each driver line's comment lists the drivers there are.
TEST(RobotConfigShippedFiles, TheDemoFilesDriverCommentsListTheDriversThereAre) {
  std::ifstream in(kRobotsDir / "demo.yaml");
  ASSERT_TRUE(in.good());
  std::vector<std::vector<std::string>> listed;
  for (std::string line; std::getline(in, line);) {
    const auto key = line.find("driver:");
    const auto hash = line.find('#');
    if (key == std::string::npos || hash == std::string::npos || line.find_first_not_of(' ') != key)
      continue;
    std::string names = line.substr(hash + 1);
    if (const auto colon = names.find("required:"); colon != std::string::npos)
      names = names.substr(colon + 9);
    std::vector<std::string> list;
    std::istringstream words(names);
    for (std::string w; words >> w;) {
      if (w != "|") list.push_back(w);
    }
    std::sort(list.begin(), list.end());
    listed.push_back(list);
  }
  const auto sorted = [](const auto& names) {
    std::vector<std::string> v(std::begin(names), std::end(names));
    std::sort(v.begin(), v.end());
    return v;
  };
  // In the file's order: camera, rangers, imu, motors, navigation.joystick.
  const std::vector<std::vector<std::string>> expected{
      sorted(kCameraDrivers), sorted(kRangerDrivers), sorted(kImuDrivers), sorted(kMotorDrivers),
      sorted(kJoystickDrivers)};
  EXPECT_EQ(listed, expected);
}

// --- The built-in default --------------------------------------------------------------------

TEST(RobotConfigDefault, IsTheShippedDemoFileByteForByte) {
  EXPECT_EQ(default_robot_yaml(), read_file(kRobotsDir / "demo.yaml"));
}

TEST(RobotConfigDefault, LoadsToTheSameRobotAsDemoYaml) {
  RobotConfig from_file = load_robot_config_file((kRobotsDir / "demo.yaml").string());
  const RobotConfig built_in = default_robot_config();
  EXPECT_EQ(built_in.source, kBuiltInSource);
  from_file.source = built_in.source;
  EXPECT_EQ(built_in, from_file);
}

TEST(RobotConfigDefault, IsTheDemoRobot) {
  const RobotConfig c = default_robot_config();
  EXPECT_EQ(c.name, "demo");
  EXPECT_EQ(c.camera.driver, "mock");
  EXPECT_EQ(c.camera.width, 640u);
  EXPECT_EQ(c.camera.height, 480u);
  EXPECT_EQ(c.pipeline.working_width, 320u);
  EXPECT_EQ(c.pipeline.working_height, 240u);
  EXPECT_EQ(c.decimation(), 2u);
  ASSERT_EQ(c.rangers.sensors.size(), 2u);
  EXPECT_EQ(c.rangers.driver, "mock");
  for (const RangerConfig& sonar : c.rangers.sensors) {
    EXPECT_GT(sonar.x_mm, 0.0) << sonar.name << " faces forward from the front";
    EXPECT_EQ(sonar.beam_width_deg, 15.0);
    EXPECT_EQ(sonar.min_mm, 20u);
    EXPECT_EQ(sonar.max_mm, 4500u);
  }
  EXPECT_EQ(c.imu.driver, "mock");
  EXPECT_EQ(c.motors.driver, "mock");
}

// --- Defaults of optional keys ---------------------------------------------------------------

TEST(RobotConfigDefaults, MinimalFileTakesTheDocumentedDefaults) {
  const RobotConfig c = load(RobotText{}.str());
  EXPECT_EQ(c.source, kSource);
  EXPECT_EQ(c.base.kind, BaseKind::kTracked);
  EXPECT_EQ(c.base.track_width_mm, 300u);
  EXPECT_EQ(c.camera.fps, 30u);
  EXPECT_FALSE(c.camera.intrinsics.has_value());
  EXPECT_EQ(c.camera.mount.height_mm, 300.0);
  EXPECT_EQ(c.camera.mount.pitch_deg, 20.0);
  EXPECT_FALSE(c.camera.exposure.auto_exposure);
  EXPECT_EQ(c.rangers.driver, "none");
  EXPECT_TRUE(c.rangers.sensors.empty());
  EXPECT_EQ(c.imu.driver, "none");
  EXPECT_EQ(c.pipeline.frame_pool, 8u);
  EXPECT_EQ(c.pipeline.ring_capacity, 4u);
  EXPECT_EQ(c.pipeline.capture, ThreadConfig{});
  EXPECT_EQ(c.pipeline.capture.cpu, -1);
  EXPECT_EQ(c.pipeline.capture.priority, 0);
}

TEST(RobotConfigDefaults, WorkingResolutionIsHalfTheCameraResolution) {
  const RobotConfig c = load(with_camera("  driver: mock\n  width: 1280\n  height: 720\n"));
  EXPECT_EQ(c.pipeline.working_width, 640u);
  EXPECT_EQ(c.pipeline.working_height, 360u);
}

TEST(RobotConfigDefaults, GivenWorkingResolutionSetsTheDecimation) {
  const RobotConfig c =
      load(with_extra("pipeline:\n  working_width: 160\n  working_height: 120\n"));
  EXPECT_EQ(c.decimation(), 4u);
}

TEST(RobotConfigDefaults, UnnamedRangersAreNamedByIndex) {
  const RobotConfig c =
      load(with_extra("rangers:\n  driver: mock\n  sensors:\n"
                      "    - { x_mm: 100 }\n    - { x_mm: 100 }\n"));
  ASSERT_EQ(c.rangers.sensors.size(), 2u);
  EXPECT_EQ(c.rangers.sensors[0].name, "ranger0");
  EXPECT_EQ(c.rangers.sensors[1].name, "ranger1");
  EXPECT_EQ(c.rangers.sensors[1].beam_width_deg, 15.0);
}

TEST(RobotConfigDefaults, RangerHeightDefaultsToTheCameraMount) {
  // The simulator's rangers and the grid's low-obstacle rule take this height.
  const RobotConfig c =
      load(with_extra("rangers:\n  driver: mock\n  sensors:\n"
                      "    - { x_mm: 100 }\n    - { x_mm: 100, z_mm: 120 }\n"));
  ASSERT_EQ(c.rangers.sensors.size(), 2u);
  EXPECT_EQ(c.rangers.sensors[0].z_mm, 0.0);
  EXPECT_EQ(c.ranger_z_mm(c.rangers.sensors[0]), c.camera.mount.height_mm);
  EXPECT_EQ(c.ranger_z_mm(c.rangers.sensors[1]), 120.0);
  const std::string message = error_of(
      with_extra("rangers:\n  driver: mock\n  sensors:\n    - name: front\n      z_mm: -3\n"));
  EXPECT_THAT(message, HasSubstr("rangers.sensors[0].z_mm: -3 is not allowed"));
}

TEST(RobotConfigDefaults, DifferentialBaseIsRead) {
  const RobotConfig c = load(with_extra("base:\n  kind: differential\n"));
  EXPECT_EQ(c.base.kind, BaseKind::kDifferential);
  EXPECT_EQ(to_string(c.base.kind), "differential");
}

TEST(RobotConfigDefaults, IntrinsicsAreReadWithDistortion) {
  const RobotConfig c = load(with_camera(
      "  driver: mock\n  width: 640\n  height: 480\n  intrinsics:\n    fx: 500\n    fy: 501.5\n"
      "    cx: 320\n    cy: 240\n    distortion: [0.1, -0.2, 0.001, 0.002, 0.05]\n"));
  ASSERT_TRUE(c.camera.intrinsics.has_value());
  EXPECT_EQ(c.camera.intrinsics->fy, 501.5);
  EXPECT_EQ(c.camera.intrinsics->distortion[1], -0.2);
  EXPECT_EQ(c.camera.intrinsics->distortion[4], 0.05);
}

// --- Unknown and duplicate keys --------------------------------------------------------------

TEST(RobotConfigErrors, UnknownTopLevelKeyListsTheSectionsAndSuggestsTheClosest) {
  const std::string message = error_of(with_extra("camra:\n  fps: 30\n"));
  EXPECT_THAT(message, HasSubstr("robots/x.yaml:9:1: unknown key 'camra' at top level "
                                 "(allowed: robot, base, camera, rangers, imu, motors, "
                                 "pipeline, grid, navigation); did you mean 'camera'?"));
}

TEST(RobotConfigErrors, UnknownNestedKeyNamesItsSection) {
  const std::string message =
      error_of(with_camera("  driver: mock\n  widht: 640\n  height: 480\n"));
  EXPECT_THAT(message, AllOf(HasSubstr("robots/x.yaml:5:3: unknown key 'widht' in 'camera'"),
                             HasSubstr("driver, device, width, height, fps"),
                             HasSubstr("did you mean 'width'?")));
}

TEST(RobotConfigErrors, UnknownKeyIsReportedBeforeTheMissingKeyItCauses) {
  const std::string message =
      error_of(with_camera("  driver: mock\n  width: 640\n  heigth: 480\n"));
  EXPECT_THAT(message, AllOf(HasSubstr("unknown key 'heigth'"), Not(HasSubstr("missing"))));
}

TEST(RobotConfigErrors, UnknownKeyFarFromAnyKnownKeyGetsNoGuess) {
  const std::string message = error_of(with_extra("wheels: 4\n"));
  EXPECT_THAT(message, AllOf(HasSubstr("unknown key 'wheels' at top level"),
                             Not(HasSubstr("did you mean"))));
}

TEST(RobotConfigErrors, DuplicateKeyNamesBothLines) {
  const std::string message =
      error_of(with_camera("  driver: mock\n  width: 640\n  height: 480\n  width: 320\n"));
  EXPECT_THAT(message, HasSubstr("robots/x.yaml:7:3: key 'camera.width' appears twice (first "
                                 "on line 5); keep one"));
}

// --- Missing keys ----------------------------------------------------------------------------

TEST(RobotConfigErrors, MissingRequiredKeyNamesItAndWhatIsAllowed) {
  const std::string message = error_of(with_camera("  width: 640\n  height: 480\n"));
  EXPECT_THAT(message, HasSubstr("robots/x.yaml:3:1: missing key 'camera.driver' (one of: " +
                                 names(kCameraDrivers) + ")"));
}

TEST(RobotConfigErrors, MissingSectionReportsItsFirstRequiredKey) {
  const std::string message = error_of(
      "camera:\n  driver: mock\n  width: 640\n  height: 480\n"
      "motors:\n  driver: mock\n");
  EXPECT_THAT(message, HasSubstr("robots/x.yaml: missing key 'robot.name' (a name of 1 to 64 "
                                 "letters, digits, '_' or '-')"));
}

TEST(RobotConfigErrors, MissingWidthSaysWhatAWidthMustBe) {
  const std::string message = error_of(with_camera("  driver: mock\n  height: 480\n"));
  EXPECT_THAT(message, HasSubstr("missing key 'camera.width' (an even number from 16 to 4096)"));
}

TEST(RobotConfigErrors, EmptyValueIsNotADefault) {
  const std::string message = error_of(with_camera("  driver: mock\n  width:\n  height: 480\n"));
  EXPECT_THAT(message, HasSubstr("robots/x.yaml:5:3: camera.width has no value; must be an even "
                                 "number from 16 to 4096"));
}

// --- Wrong types -----------------------------------------------------------------------------

TEST(RobotConfigErrors, TextWhereANumberBelongsIsNotANumber) {
  const std::string message =
      error_of(with_camera("  driver: mock\n  width: 640\n  height: 480\n  fps: fast\n"));
  EXPECT_THAT(message, HasSubstr("robots/x.yaml:7:8: camera.fps: 'fast' is not a number; must "
                                 "be a whole number from 1 to 240"));
}

TEST(RobotConfigErrors, FractionWhereAWholeNumberBelongsIsNamedSo) {
  const std::string message =
      error_of(with_camera("  driver: mock\n  width: 640\n  height: 480\n  fps: 29.97\n"));
  EXPECT_THAT(message, HasSubstr("camera.fps: 29.97 is not a whole number; must be a whole "
                                 "number from 1 to 240"));
}

TEST(RobotConfigErrors, QuotedNumberIsTextAndTheFixIsToUnquote) {
  const std::string message =
      error_of(with_camera("  driver: mock\n  width: \"640\"\n"
                           "  height: 480\n"));
  EXPECT_THAT(message, HasSubstr("camera.width: \"640\" is quoted, which makes it text; remove "
                                 "the quotes (must be an even number from 16 to 4096)"));
}

TEST(RobotConfigErrors, YesIsNotABoolean) {
  const std::string message = error_of(with_camera(
      "  driver: mock\n  width: 640\n  height: 480\n  exposure:\n    auto_exposure: yes\n"));
  EXPECT_THAT(message, HasSubstr("camera.exposure.auto_exposure: 'yes' is not allowed: must be "
                                 "true or false"));
}

TEST(RobotConfigErrors, ListWhereANumberBelongsNamesTheKind) {
  const std::string message =
      error_of(with_camera("  driver: mock\n  width: [640]\n  height: 480\n"));
  EXPECT_THAT(message, HasSubstr("camera.width: expected an even number from 16 to 4096, found "
                                 "a list"));
}

TEST(RobotConfigErrors, ScalarWhereASectionBelongsShowsTheKeysItTakes) {
  const std::string message = error_of(with_extra("imu: mock\n"));
  EXPECT_THAT(message, HasSubstr("robots/x.yaml:9:1: imu: expected a mapping of keys (driver, "
                                 "serial_port, baud), found the value 'mock'"));
}

TEST(RobotConfigErrors, RobotNameMustBeAnIdentifier) {
  RobotText text;
  text.robot = "  name: my robot\n";
  EXPECT_THAT(error_of(text.str()),
              HasSubstr("robots/x.yaml:2:9: robot.name: 'my robot' is not allowed: must be a "
                        "name of 1 to 64 letters, digits, '_' or '-'"));
}

// --- Values out of range ---------------------------------------------------------------------

TEST(RobotConfigErrors, OutOfRangeValueNamesTheRange) {
  const std::string message =
      error_of(with_camera("  driver: mock\n  width: 641\n  height: 480\n"));
  EXPECT_THAT(message, HasSubstr("robots/x.yaml:5:10: camera.width: 641 is not allowed: must be "
                                 "an even number from 16 to 4096"));
}

TEST(RobotConfigErrors, PitchBeyondStraightDownIsRejected) {
  const std::string message =
      error_of(with_camera("  driver: mock\n  width: 640\n  height: "
                           "480\n  mount:\n    pitch_deg: 95\n"));
  EXPECT_THAT(message, HasSubstr("camera.mount.pitch_deg: 95 is not allowed: must be a number "
                                 "from -90 to 90"));
}

TEST(RobotConfigErrors, MountHeightMustBeAboveTheFloor) {
  const std::string message =
      error_of(with_camera("  driver: mock\n  width: 640\n  height: "
                           "480\n  mount:\n    height_mm: 0\n"));
  EXPECT_THAT(message, HasSubstr("camera.mount.height_mm: 0 is not allowed: must be a number "
                                 "greater than 0 and at most 5000"));
}

TEST(RobotConfigErrors, RingCapacityMustBeAPowerOfTwo) {
  const std::string message = error_of(with_extra("pipeline:\n  ring_capacity: 6\n"));
  EXPECT_THAT(message, HasSubstr("robots/x.yaml:10:18: pipeline.ring_capacity: 6 is not "
                                 "allowed: must be a power of two from 2 to 1024"));
}

TEST(RobotConfigErrors, FramePoolBelowFourIsRejected) {
  const std::string message = error_of(with_extra("pipeline:\n  frame_pool: 3\n"));
  EXPECT_THAT(message, HasSubstr("pipeline.frame_pool: 3 is not allowed: must be a whole number "
                                 "from 4 to 64"));
}

TEST(RobotConfigErrors, ThreadPriorityAbove99IsRejectedWithTheMeaningOfTheRange) {
  const std::string message =
      error_of(with_extra("pipeline:\n  threads:\n    capture: { cpu: 0, priority: 120 }\n"));
  EXPECT_THAT(message, HasSubstr("pipeline.threads.capture.priority: 120 is not allowed: must "
                                 "be a whole number from 0 to 99 (0: normal scheduling; 1 to "
                                 "99: SCHED_FIFO)"));
}

// --- Driver names ----------------------------------------------------------------------------

TEST(RobotConfigErrors, UnknownCameraDriverListsTheAllowedDrivers) {
  const std::string message =
      error_of(with_camera("  driver: usb_cam\n  width: 640\n  height: 480\n"));
  EXPECT_THAT(message, HasSubstr("robots/x.yaml:4:11: camera.driver: 'usb_cam' is not allowed: "
                                 "must be one of: " +
                                 names(kCameraDrivers)));
}

TEST(RobotConfigErrors, UnknownMotorDriverListsTheAllowedDrivers) {
  RobotText text;
  text.motors = "  driver: roboclaw\n";
  EXPECT_THAT(error_of(text.str()),
              HasSubstr("robots/x.yaml:8:11: motors.driver: 'roboclaw' is not allowed: must "
                        "be one of: " +
                        names(kMotorDrivers)));
}

TEST(RobotConfigErrors, UnknownRangerDriverListsNoneAmongTheAllowed) {
  const std::string message = error_of(with_extra("rangers:\n  driver: lidar\n"));
  EXPECT_THAT(message, HasSubstr("rangers.driver: 'lidar' is not allowed: must be one of: " +
                                 names(kRangerDrivers)));
}

TEST(RobotConfigErrors, MiscasedDriverGetsASuggestion) {
  const std::string message = error_of(with_extra("imu:\n  driver: Mock\n"));
  EXPECT_THAT(message, HasSubstr("imu.driver: 'Mock' is not allowed: must be one of: " +
                                 names(kImuDrivers) + "; did you mean 'mock'?"));
}

// --- Working resolution ----------------------------------------------------------------------

TEST(RobotConfigErrors, WorkingResolutionMustBeTheCaptureDividedBy124) {
  const std::string message =
      error_of(with_extra("pipeline:\n  working_width: 300\n  working_height: 240\n"));
  EXPECT_THAT(message, AllOf(HasSubstr("robots/x.yaml:10:18: pipeline.working_width: 300 is "
                                       "not allowed"),
                             HasSubstr("camera resolution (640 x 480) divided by 1, 2 or 4"),
                             HasSubstr("decimates by one integer factor"),
                             HasSubstr("use one of: 640 x 480, 320 x 240, 160 x 120")));
}

TEST(RobotConfigErrors, WorkingResolutionMustUseOneFactorInBothAxes) {
  const std::string message =
      error_of(with_extra("pipeline:\n  working_width: 320\n  working_height: 120\n"));
  EXPECT_THAT(message, AllOf(HasSubstr("robots/x.yaml:11:19: pipeline.working_height: 120 is "
                                       "not allowed: the working resolution (320 x 120)"),
                             HasSubstr("the same factor in both axes")));
}

TEST(RobotConfigErrors, WorkingWidthMustBeEven) {
  const std::string message =
      error_of(with_camera("  driver: mock\n  width: 1292\n  height: 480\n") +
               "pipeline:\n  working_width: 323\n  working_height: 120\n");
  EXPECT_THAT(message, HasSubstr("pipeline.working_width: 323 is not allowed: must be an even "
                                 "number from 16 to 4096"));
}

TEST(RobotConfigErrors, WorkingWidthWithoutHeightAsksForBoth) {
  const std::string message = error_of(with_extra("pipeline:\n  working_width: 320\n"));
  EXPECT_THAT(message, HasSubstr("robots/x.yaml:10:18: pipeline.working_width is set but "
                                 "pipeline.working_height is not: set both"));
}

TEST(RobotConfigErrors, CameraWhoseHalfIsOddNeedsAnExplicitWorkingResolution) {
  const std::string message =
      error_of(with_camera("  driver: mock\n  width: 650\n  height: 480\n"));
  EXPECT_THAT(message, AllOf(HasSubstr("robots/x.yaml:5:10: pipeline: the default working "
                                       "resolution, camera resolution / 2 = 325 x 240, is not "
                                       "allowed: the working width must be even"),
                             HasSubstr("set pipeline.working_width and pipeline.working_height "
                                       "to one of: 650 x 480")));
}

// --- Other cross-field checks ----------------------------------------------------------------

TEST(RobotConfigErrors, RangerMinimumMustBeBelowItsMaximum) {
  const std::string message = error_of(
      with_extra("rangers:\n  driver: mock\n  sensors:\n    - name: front\n      min_mm: 5000\n"));
  EXPECT_THAT(message, HasSubstr("robots/x.yaml:13:15: rangers.sensors[0].min_mm: 5000 is not "
                                 "allowed: must be less than rangers.sensors[0].max_mm (4500, "
                                 "the default)"));
}

TEST(RobotConfigErrors, AtMostSixteenRangers) {
  std::string sensors;
  for (int i = 0; i < 17; ++i) sensors += "    - { x_mm: 0 }\n";
  const std::string message =
      error_of(with_extra("rangers:\n  driver: mock\n  sensors:\n" + sensors));
  EXPECT_THAT(message, HasSubstr("rangers.sensors: 17 items is not allowed: at most 16"));
}

TEST(RobotConfigErrors, RangerNamesMustBeUnique) {
  const std::string message = error_of(
      with_extra("rangers:\n  driver: mock\n  sensors:\n    - name: front\n    - name: front\n"));
  EXPECT_THAT(message, HasSubstr("robots/x.yaml:13:13: rangers.sensors[1].name: 'front' is not "
                                 "allowed: rangers.sensors[0] already has that name"));
}

TEST(RobotConfigErrors, SensorsNeedARangerDriver) {
  const std::string message = error_of(with_extra("rangers:\n  sensors:\n    - name: front\n"));
  EXPECT_THAT(message, HasSubstr("rangers.sensors: 1 sensors are listed but rangers.driver is "
                                 "'none'; set rangers.driver (" +
                                 names(kRangerDrivers) + ")"));
}

TEST(RobotConfigErrors, RangerDriverNeedsSensors) {
  const std::string message = error_of(with_extra("rangers:\n  driver: mock\n"));
  EXPECT_THAT(message, HasSubstr("robots/x.yaml:10:11: rangers.driver: 'mock' needs at least one "
                                 "entry in rangers.sensors"));
}

TEST(RobotConfigErrors, TrackWidthMustFitInsideTheBase) {
  const std::string message = error_of(with_extra("base:\n  track_width_mm: 400\n"));
  EXPECT_THAT(message, HasSubstr("base.track_width_mm: 400 is not allowed: must be at most "
                                 "base.width_mm (350, the default)"));
}

TEST(RobotConfigErrors, PrincipalPointMustLieInTheImage) {
  const std::string message = error_of(with_camera(
      "  driver: mock\n  width: 640\n  height: 480\n  intrinsics:\n    fx: 500\n    fy: 500\n"
      "    cx: 700\n    cy: 240\n"));
  EXPECT_THAT(message, HasSubstr("robots/x.yaml:10:9: camera.intrinsics.cx: 700 is not allowed: "
                                 "the principal point must lie in the image, from 0 to 640 "
                                 "(camera.width)"));
}

TEST(RobotConfigErrors, IntrinsicsWithoutFocalLengthIsIncomplete) {
  const std::string message = error_of(with_camera(
      "  driver: mock\n  width: 640\n  height: 480\n  intrinsics:\n    cx: 320\n    cy: 240\n"));
  EXPECT_THAT(message, HasSubstr("robots/x.yaml:7:3: missing key 'camera.intrinsics.fx' (a "
                                 "number greater than 0 and at most 100000)"));
}

TEST(RobotConfigErrors, DistortionNeedsFiveCoefficients) {
  const std::string message = error_of(with_camera(
      "  driver: mock\n  width: 640\n  height: 480\n  intrinsics:\n    fx: 500\n    fy: 500\n"
      "    cx: 320\n    cy: 240\n    distortion: [0.1, 0.2, 0.0, 0.0]\n"));
  EXPECT_THAT(message, HasSubstr("camera.intrinsics.distortion: expected a list of 5 numbers "
                                 "[k1, k2, p1, p2, k3], each a number from -1000 to 1000, found "
                                 "a list of 4 values"));
}

// --- Files and YAML syntax -------------------------------------------------------------------

TEST(RobotConfigErrors, SyntaxErrorGivesLineAndColumn) {
  const std::string message =
      error_of(with_camera("  driver: mock\n  width: 640: 2\n"
                           "  height: 480\n"));
  EXPECT_THAT(message, HasSubstr("robots/x.yaml:5:13: YAML syntax error: illegal map value"));
}

TEST(RobotConfigErrors, TabIndentationIsExplained) {
  const std::string message = error_of("robot:\n  name: test\ncamera:\n\tdriver: mock\n");
  EXPECT_THAT(message, AllOf(HasSubstr("robots/x.yaml:4:"), HasSubstr("YAML syntax error"),
                             HasSubstr("indented with a tab; YAML allows only spaces")));
}

TEST(RobotConfigErrors, EmptyFileSaysWhatItNeeds) {
  EXPECT_THAT(error_of("# nothing yet\n"),
              HasSubstr("robots/x.yaml: the robot file is empty; it needs at least robot.name, "
                        "camera.driver"));
}

TEST(RobotConfigErrors, TopLevelListIsNotARobot) {
  EXPECT_THAT(error_of("- camera\n- motors\n"),
              HasSubstr("robots/x.yaml:1:1: a robot file is a mapping of sections (robot, base, "
                        "camera, rangers, imu, motors, pipeline, grid, navigation), but this one "
                        "holds a list"));
}

TEST(RobotConfigErrors, TwoDocumentsAreTwoRobots) {
  const std::string message = error_of(RobotText{}.str() + "---\n" + RobotText{}.str());
  EXPECT_THAT(message, HasSubstr("holds 2 YAML documents"));
}

TEST(RobotConfigFile, MissingFileNamesThePath) {
  try {
    (void)load_robot_config_file("robots/does-not-exist.yaml");
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("robots/does-not-exist.yaml: cannot open the robot file: No "
                                    "such file or directory"));
  }
}

TEST(RobotConfigFile, DirectoryIsNotARobotFile) {
  try {
    (void)load_robot_config_file(kRobotsDir.string());
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr(kRobotsDir.string()), HasSubstr("is a directory")));
  }
}

TEST(RobotConfigFile, ErrorsInAFileNameTheFilePath) {
  const std::filesystem::path path = test::unique_temp_path("bad_width.yaml");
  std::ofstream(path) << with_camera("  driver: mock\n  width: 641\n  height: 480\n");
  try {
    (void)load_robot_config_file(path.string());
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr(path.string() + ":5:10: camera.width: 641"));
  }
  std::filesystem::remove(path);
}

// --- Schema description and summary ---------------------------------------------------------

TEST(RobotConfigSchema, DescribesEveryKeyWithRangeAndDefault) {
  const std::string schema = describe_schema();
  EXPECT_THAT(schema, AllOf(HasSubstr("camera.width  (required)"),
                            HasSubstr("an even number from 16 to 4096"),
                            HasSubstr("camera.fps  (default 30)"),
                            HasSubstr("camera.mount.pitch_deg  (default 20)"),
                            HasSubstr("rangers.sensors[].max_mm  (default 4500)"),
                            HasSubstr("rangers.driver  (default none)"),
                            HasSubstr("pipeline.threads.process.priority  (default 0)"),
                            HasSubstr("camera.intrinsics.distortion  (default [0, 0, 0, 0, 0])"),
                            HasSubstr("motors.driver  (required)")));
}

TEST(RobotConfigSchema, SummaryNamesTheRobotDriversAndResolutions) {
  EXPECT_EQ(summary(default_robot_config()),
            "demo (<built-in default>): tracked base; camera mock 640 x 480 @ 30 fps -> 320 x "
            "240, uncalibrated; rangers mock x2; imu mock; motors mock, max 500 mm/s");
}

// --- Device driver keys (hal/linux) ---------------------------------------------------------

TEST(RobotConfigDeviceKeys, OdriveKeysLoadWithTheirValues) {
  RobotText text;
  text.motors =
      "  driver: odrive_can\n  can_interface: can1\n  left_node_id: 3\n  right_node_id: 4\n"
      "  wheel_radius_mm: 42.5\n  gear_ratio: 9.7\n";
  const RobotConfig c = load(text.str());
  EXPECT_EQ(c.motors.can_interface, "can1");
  EXPECT_EQ(c.motors.left_node_id, 3u);
  EXPECT_EQ(c.motors.right_node_id, 4u);
  EXPECT_DOUBLE_EQ(c.motors.wheel_radius_mm, 42.5);
  EXPECT_DOUBLE_EQ(c.motors.gear_ratio, 9.7);
}

TEST(RobotConfigDeviceKeys, OdriveAxesNeedTwoNodeIds) {
  RobotText text;
  text.motors = "  driver: odrive_can\n  left_node_id: 2\n  right_node_id: 2\n";
  EXPECT_THAT(error_of(text.str()),
              HasSubstr("robots/x.yaml:10:18: motors.right_node_id: 2 is not allowed: it equals "
                        "motors.left_node_id"));
}

TEST(RobotConfigDeviceKeys, ANonStandardBaudIsNamedWithTheRatesAllowed) {
  RobotText text;
  text.motors = "  driver: zlac_modbus\n  baud: 100000\n";
  EXPECT_THAT(error_of(text.str()),
              HasSubstr("motors.baud: 100000 is not allowed: must be a standard serial rate "
                        "(1200, 2400"));
  EXPECT_THAT(error_of(with_extra("imu:\n  driver: witmotion\n  baud: 9601\n")),
              HasSubstr("imu.baud: 9601 is not allowed"));
}

TEST(RobotConfigDeviceKeys, Hcsr04SensorsNeedTheirTriggerAndEchoLines) {
  const std::string ok = with_extra(
      "rangers:\n  driver: hcsr04\n  sensors:\n"
      "    - { gpio_chip: gpiochip1, trigger_line: 17, echo_line: 27 }\n");
  const RobotConfig c = load(ok);
  EXPECT_EQ(c.rangers.sensors[0].gpio_chip, "gpiochip1");
  EXPECT_EQ(c.rangers.sensors[0].trigger_line, 17);
  EXPECT_EQ(c.rangers.sensors[0].echo_line, 27);
  EXPECT_THAT(
      error_of(with_extra("rangers:\n  driver: hcsr04\n  sensors:\n    - { trigger_line: 17 }\n")),
      HasSubstr("rangers.sensors[0].echo_line: the hcsr04 driver needs the line offset of the "
                "echo pin"));
  EXPECT_THAT(error_of(with_extra("rangers:\n  driver: hcsr04\n  sensors:\n"
                                  "    - { trigger_line: 5, echo_line: 5 }\n")),
              HasSubstr("echo_line: 5 is not allowed: it is also the trigger_line"));
}

// --- Grid and navigation (issue 5) -----------------------------------------------------------

TEST(RobotConfigGrid, DefaultsAreTheIssuesValues) {
  const RobotConfig c = load(RobotText{}.str());
  EXPECT_EQ(c.grid.size_mm, 4000u);
  EXPECT_EQ(c.grid.cell_mm, 50u);
  EXPECT_EQ(c.grid.cells_per_side(), 80u);
  EXPECT_DOUBLE_EQ(c.grid.occupied_probability, 0.9);
  EXPECT_DOUBLE_EQ(c.grid.obstacle_fraction, 0.25);
  EXPECT_EQ(c.grid.trusted_range_mm, 3000u);
  EXPECT_EQ(c.grid.occlusion_band_mm, 100u);
  EXPECT_EQ(c.grid, default_robot_config().grid) << "demo.yaml writes the defaults out";
}

TEST(RobotConfigGrid, GivenValuesAreRead) {
  const RobotConfig c =
      load(with_extra("grid:\n  size_mm: 6000\n  cell_mm: 100\n  occupied_probability: 0.8\n"
                      "  obstacle_fraction: 0.4\n  trusted_range_mm: 2500\n"
                      "  occlusion_band_mm: 250\n"));
  EXPECT_EQ(c.grid.cells_per_side(), 60u);
  EXPECT_DOUBLE_EQ(c.grid.occupied_probability, 0.8);
  EXPECT_DOUBLE_EQ(c.grid.obstacle_fraction, 0.4);
  EXPECT_EQ(c.grid.trusted_range_mm, 2500u);
  EXPECT_EQ(c.grid.occlusion_band_mm, 250u);
}

TEST(RobotConfigGrid, CellMustDivideTheSizeAndTheFixIsOffered) {
  EXPECT_THAT(error_of(with_extra("grid:\n  size_mm: 4000\n  cell_mm: 30\n")),
              HasSubstr("robots/x.yaml:11:12: grid.cell_mm: 30 does not divide grid.size_mm "
                        "(4000); the grid holds a whole number of cells: use a size_mm of 3990 "
                        "or 4020"));
  EXPECT_THAT(error_of(with_extra("grid:\n  size_mm: 4010\n")),
              HasSubstr("robots/x.yaml:10:12: grid.cell_mm: 50, the default does not divide "
                        "grid.size_mm (4010)"));
}

TEST(RobotConfigGrid, TooManyOrTooFewCellsAreRejected) {
  EXPECT_THAT(error_of(with_extra("grid:\n  size_mm: 50000\n  cell_mm: 10\n")),
              HasSubstr("grid: 5000 cells per side (size_mm 50000 / cell_mm 10) is not allowed: "
                        "at most 1024"));
  EXPECT_THAT(error_of(with_extra("grid:\n  size_mm: 1000\n  cell_mm: 500\n")),
              HasSubstr("gives fewer than 4 cells per side"));
}

TEST(RobotConfigGrid, ProbabilitiesOutOfRangeAreNamed) {
  EXPECT_THAT(error_of(with_extra("grid:\n  occupied_probability: 1.0\n")),
              HasSubstr("grid.occupied_probability: 1.0 is not allowed: must be a number "
                        "greater than 0.5 and at most 0.999"));
  EXPECT_THAT(error_of(with_extra("grid:\n  obstacle_fraction: 25\n")),
              HasSubstr("grid.obstacle_fraction: 25 is not allowed"));
}

TEST(RobotConfigNavigation, DefaultsAreTheIssuesValues) {
  const NavigationSettings n = load(RobotText{}.str()).navigation;
  EXPECT_EQ(n.goal_tolerance_mm, 150u);
  EXPECT_EQ(n.replan_hz, 5u);
  EXPECT_EQ(n.stale_perception_ms, 500u);
  EXPECT_EQ(n.joystick_scale_mm, 1500u);
  EXPECT_EQ(n.inflation_margin_mm, 50u);
  EXPECT_EQ(n.slip_left, 0.0);
  EXPECT_EQ(n.slip_right, 0.0);
  EXPECT_EQ(n.latency_ms, 100u);
  EXPECT_EQ(n.joystick.driver, "none");
  EXPECT_EQ(n.joystick.device, "/dev/input/js0");
  EXPECT_EQ(n, default_robot_config().navigation) << "demo.yaml writes the defaults out";
}

TEST(RobotConfigNavigation, GivenValuesAreRead) {
  const NavigationSettings n =
      load(with_extra("navigation:\n  goal_tolerance_mm: 200\n  replan_hz: 10\n"
                      "  stale_perception_ms: 300\n  joystick_scale_mm: 2000\n"
                      "  inflation_margin_mm: 80\n  slip_left: 0.05\n  slip_right: 0.07\n"
                      "  latency_ms: 120\n  joystick: { driver: linux, device: /dev/input/js1 }\n"))
          .navigation;
  EXPECT_EQ(n.goal_tolerance_mm, 200u);
  EXPECT_EQ(n.replan_hz, 10u);
  EXPECT_EQ(n.stale_perception_ms, 300u);
  EXPECT_EQ(n.joystick_scale_mm, 2000u);
  EXPECT_EQ(n.inflation_margin_mm, 80u);
  EXPECT_DOUBLE_EQ(n.slip_left, 0.05);
  EXPECT_DOUBLE_EQ(n.slip_right, 0.07);
  EXPECT_EQ(n.latency_ms, 120u);
  EXPECT_EQ(n.joystick.driver, "linux");
  EXPECT_EQ(n.joystick.device, "/dev/input/js1");
}

TEST(RobotConfigNavigation, BadValuesAreNamed) {
  EXPECT_THAT(error_of(with_extra("navigation:\n  joystick:\n    driver: gamepad\n")),
              HasSubstr("navigation.joystick.driver: 'gamepad' is not allowed: must be one of: " +
                        names(kJoystickDrivers)));
  EXPECT_THAT(error_of(with_extra("navigation:\n  replan_hz: 0\n")),
              HasSubstr("navigation.replan_hz: 0 is not allowed: must be a whole number from 1"));
  EXPECT_THAT(error_of(with_extra("navigation:\n  slip_left: 1.5\n")),
              HasSubstr("navigation.slip_left: 1.5 is not allowed"));
  EXPECT_THAT(error_of(with_extra("navigation:\n  goal_tolrance_mm: 100\n")),
              HasSubstr("did you mean 'goal_tolerance_mm'?"));
}

TEST(RobotConfigSchema, DescribesTheGridAndNavigationKeys) {
  EXPECT_THAT(describe_schema(), AllOf(HasSubstr("grid.cell_mm  (default 50)"),
                                       HasSubstr("grid.occupied_probability  (default 0.9)"),
                                       HasSubstr("navigation.joystick_scale_mm  (default 1500)"),
                                       HasSubstr("navigation.joystick.driver  (default none)")));
}

}  // namespace
}  // namespace ge::app
