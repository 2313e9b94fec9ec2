// World files: every shipped scenario loads; a bad file fails with a named error (file,
// line, key, value, what is allowed).

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "hal/sim/random_world.hpp"
#include "hal/sim/world_file.hpp"

namespace ge::hal::sim {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

std::string error_of(const std::string& yaml) {
  try {
    (void)load_world_string(yaml, "bad.yaml", BaseModel{});
  } catch (const WorldError& e) {
    return e.what();
  }
  return "no error";
}

TEST(SimWorldFile, AMinimalWorldNeedsOnlyAName) {
  const World w = load_world_string("world: { name: tiny }", "tiny.yaml", BaseModel{});
  EXPECT_EQ(w.name, "tiny");
  EXPECT_TRUE(w.obstacles.empty());
}

TEST(SimWorldFile, AnUnknownKeyIsNamedWithASuggestion) {
  EXPECT_THAT(error_of("world: { name: x }\nobstacles:\n  - { kind: box, x_mm: 900, length_mm: 1, "
                       "width_mm: 1, heigth_mm: 5 }\n"),
              AllOf(HasSubstr("bad.yaml:3:"), HasSubstr("unknown key 'heigth_mm'"),
                    HasSubstr("did you mean 'height_mm'")));
}

TEST(SimWorldFile, AMissingKeyIsNamed) {
  EXPECT_THAT(error_of("world: { name: x }\nobstacles:\n  - { kind: box, x_mm: 900 }\n"),
              AllOf(HasSubstr("bad.yaml:3:"), HasSubstr("missing key 'obstacles[0].length_mm'")));
  EXPECT_THAT(error_of("world: { seed: 3 }\n"), HasSubstr("missing key 'world.name'"));
}

TEST(SimWorldFile, AWrongTypeIsNamed) {
  EXPECT_THAT(
      error_of("world: { name: x, duration_s: long }\n"),
      AllOf(HasSubstr("bad.yaml:1:"), HasSubstr("world.duration_s: 'long' is not a number")));
  EXPECT_THAT(error_of("world: { name: x }\nfloor: { colour: [1, 2] }\n"),
              HasSubstr("floor.colour: expected a list of 3 whole numbers"));
}

TEST(SimWorldFile, ANegativeSizeIsOutOfRangeWithWhatIsAllowed) {
  EXPECT_THAT(
      error_of("world: { name: x }\nobstacles:\n  - { kind: box, x_mm: 900, length_mm: 300, "
               "width_mm: 300, height_mm: -5 }\n"),
      AllOf(HasSubstr("bad.yaml:3:"), HasSubstr("obstacles[0].height_mm: -5 is not allowed"),
            HasSubstr("must be a number greater than 0")));
}

TEST(SimWorldFile, AKeyThatDoesNotApplyToTheKindIsNamed) {
  EXPECT_THAT(error_of("world: { name: x }\nobstacles:\n  - { kind: box, x_mm: 900, length_mm: 1, "
                       "width_mm: 1, height_mm: 1, radius_mm: 5 }\n"),
              HasSubstr("obstacles[0].radius_mm: does not apply to a box"));
}

TEST(SimWorldFile, AnObstacleOnTheRobotsStartIsRejected) {
  EXPECT_THAT(error_of("world: { name: x }\nobstacles:\n  - { kind: box, name: crate, x_mm: 100, "
                       "length_mm: 300, width_mm: 300, height_mm: 300 }\n"),
              AllOf(HasSubstr("bad.yaml:3:"), HasSubstr("obstacles[0] (box 'crate'"),
                    HasSubstr("overlaps the robot's start footprint")));
}

TEST(SimWorldFile, AnUnknownKindIsNamedWithTheChoices) {
  EXPECT_THAT(
      error_of("world: { name: x }\nobstacles:\n  - { kind: boxx }\n"),
      AllOf(HasSubstr("obstacles[0].kind: 'boxx' is not allowed"), HasSubstr("one of: box")));
}

TEST(SimWorldFile, AGoalOrAJoystickScriptIsRead) {
  const World a = load_world_string("world: { name: a }\ngoal: { x_mm: 4000, y_mm: -500 }\n",
                                    "a.yaml", BaseModel{});
  ASSERT_TRUE(a.goal.has_value());
  EXPECT_EQ(a.goal->x_mm, 4000);
  EXPECT_EQ(a.goal->y_mm, -500);
  EXPECT_TRUE(a.joystick.empty());
  const World b = load_world_string(
      "world: { name: b }\njoystick:\n  - { jx: 1, jy: 0.5, duration_s: 2 }\n  - { duration_s: 1 "
      "}\n",
      "b.yaml", BaseModel{});
  EXPECT_FALSE(b.goal.has_value());
  ASSERT_EQ(b.joystick.size(), 2u);
  EXPECT_EQ(b.joystick[0].jy, 0.5);
  EXPECT_EQ(b.joystick[1].jx, 0.0);
  const World c = load_world_string("world: { name: c }", "c.yaml", BaseModel{});
  EXPECT_FALSE(c.goal.has_value());
}

TEST(SimWorldFile, AGoalNeedsBothCoordinatesAndExcludesAJoystick) {
  EXPECT_THAT(error_of("world: { name: x }\ngoal: { x_mm: 1000 }\n"), HasSubstr("goal.y_mm"));
  EXPECT_THAT(error_of("world: { name: x }\njoystick:\n  - { jx: 2, duration_s: 1 }\n"),
              AllOf(HasSubstr("joystick[0].jx"), HasSubstr("not allowed")));
  EXPECT_THAT(error_of("world: { name: x }\ngoal: { x_mm: 1, y_mm: 2 }\njoystick:\n  - { "
                       "duration_s: 1 }\n"),
              HasSubstr("either to a goal or by a joystick script"));
}

TEST(SimWorldFile, TheDefaultWorldLoads) {
  const World w = default_world(BaseModel{});
  EXPECT_EQ(w.name, "default");
  EXPECT_FALSE(w.obstacles.empty());
}

TEST(SimWorldFile, ARandomTrialsRoomWritesBackExactly) {
  // `groundeye sim --trials N --trial K` writes its room so: every key the room uses, read
  // back to the same value (the text of the read-back world is the same to the byte); keys
  // a kind does not take take the loader's defaults.
  for (const std::uint64_t seed : {1u, 3u}) {
    for (std::uint32_t trial = 0; trial < 40; ++trial) {
      const World w = random_world(seed, trial, BaseModel{});
      const std::string text = world_yaml(w);
      World back;
      ASSERT_NO_THROW(back = load_world_string(text, "trial.yaml", BaseModel{}))
          << "seed " << seed << " trial " << trial << "\n"
          << text;
      ASSERT_EQ(world_yaml(back), text) << "seed " << seed << " trial " << trial;
      EXPECT_EQ(back.obstacles.size(), w.obstacles.size());
      EXPECT_EQ(back.patches, w.patches);
      EXPECT_EQ(back.lighting, w.lighting);
      EXPECT_EQ(back.start, w.start);
    }
  }
}

TEST(SimWorldFile, NamesWithQuotesAndBackslashesWriteBack) {
  World w;
  w.name = "say \"hi\"";
  w.description = "a\\b: c # d\nsecond line";
  const World back = load_world_string(world_yaml(w), "names.yaml", BaseModel{});
  EXPECT_EQ(back.name, w.name);
  EXPECT_EQ(back.description, w.description);
}

class ShippedWorld : public ::testing::TestWithParam<std::string> {};

TEST_P(ShippedWorld, Loads) {
  const World w = load_world_file(std::string(GE_SIM_WORLDS_DIR) + "/" + GetParam(), BaseModel{});
  EXPECT_FALSE(w.name.empty());
}

TEST_P(ShippedWorld, WritesBackToTheSameWorld) {
  const World w = load_world_file(std::string(GE_SIM_WORLDS_DIR) + "/" + GetParam(), BaseModel{});
  const std::string text = world_yaml(w);
  EXPECT_EQ(load_world_string(text, "written.yaml", BaseModel{}), w) << text;
}

std::vector<std::string> shipped_worlds() {
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(GE_SIM_WORLDS_DIR)) {
    if (e.path().extension() == ".yaml") names.push_back(e.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

INSTANTIATE_TEST_SUITE_P(Worlds, ShippedWorld, ::testing::ValuesIn(shipped_worlds()),
                         [](const auto& param_info) {
                           std::string n = param_info.param.substr(0, param_info.param.size() - 5);
                           for (char& c : n) {
                             if (c == '-') c = '_';
                           }
                           return n;
                         });

}  // namespace
}  // namespace ge::hal::sim
