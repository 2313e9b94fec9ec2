#pragma once
// Random worlds for trials (Lin et al. V.B: a synthetic room, random textures each trial,
// a random path observing 10 consecutive views, scored against ground truth). Every trial
// is a pure function of (seed, trial): a room of random size with walls, a random floor
// texture and colours, tape and paper on the floor, sometimes a glossy patch or a change
// of covering, boxes, cylinders, chairs, desks, some coloured like the floor, a lighting
// change in some trials, and a path of short drives and turns. Obstacles never overlap the
// robot's start footprint (inflated by 100 mm), and the path keeps the footprint 100 mm
// clear of them (a drive that would not becomes a turn on the spot).

#include <cstdint>

#include "hal/sim/sim_world.hpp"
#include "hal/sim/world.hpp"

namespace ge::hal::sim {

struct TrialOptions {
  std::uint32_t views = 10;      // frames scored per trial (Lin et al. V.B)
  double view_interval_s = 0.3;  // time between views
};

[[nodiscard]] World random_world(std::uint64_t seed, std::uint32_t trial, const BaseModel& robot,
                                 const TrialOptions& options = {});

}  // namespace ge::hal::sim
