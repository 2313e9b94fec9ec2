#pragma once
// World files: one YAML file describes one world (hal/sim/worlds/README.md shows every key;
// the shipped scenarios are examples). Validated completely at load, like the robot file: an
// unknown key, a missing key, a wrong type, a value out of range or an obstacle overlapping
// the robot's start footprint fails with a WorldError whose what() names the file, the line
// and column, the key, the value and what is allowed, e.g.
//   worlds/x.yaml:14:42: obstacles[2].height_mm: -5 is not allowed: must be a number greater
//   than 0 and at most 10000
// Start-up only (throws). Built into ge_hal_sim_yaml, which needs yaml-cpp.

#include <stdexcept>
#include <string>
#include <string_view>

#include "hal/sim/sim_world.hpp"
#include "hal/sim/world.hpp"

namespace ge::hal::sim {

class WorldError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// robot: the footprint checked against the obstacles at the start pose.
[[nodiscard]] World load_world_file(const std::string& path, const BaseModel& robot);
[[nodiscard]] World load_world_string(std::string_view yaml, std::string_view source_name,
                                      const BaseModel& robot);

// The world as a world file that load_world_string() reads back to the same world: every
// key the world uses, numbers in their shortest exact form (a random trial's room, e.g., to
// rerun or edit it with `groundeye sim -w`). Keys an obstacle's kind does not take are left
// out (the loader's defaults stand there).
[[nodiscard]] std::string world_yaml(const World& world);

// hal/sim/worlds/default.yaml, embedded at build time, and the world it describes.
[[nodiscard]] std::string_view default_world_yaml() noexcept;
[[nodiscard]] World default_world(const BaseModel& robot);
inline constexpr std::string_view kDefaultWorldSource = "<built-in default world>";

}  // namespace ge::hal::sim
