#pragma once
// Lin et al. V.A, Table I on the simulator: the robot stands still in front of a box whose
// face is 1.6 m to 6 m straight ahead; the perception pipeline (segmentation, then the grid
// stage's visual sonar: distance by projection and ray tracing, Lin et al. II) estimates the
// distance along bearing 0, which is compared with the true one. Lin et al. report errors
// within 3% in 5 m; issue 5 asks for a median relative error under 2% within 5 m.
// `groundeye sim` reports it in metrics.json "distance". Tool side: builds its worlds in code
// (hal/sim World), allocates, throws on a robot file it cannot simulate.

#include <cstdint>
#include <string>
#include <vector>

#include "host/app/robot_config.hpp"

namespace ge::app {

struct DistanceTrialOptions {
  // Nominal distances of the box's face from the robot's origin; each trial moves its box by
  // up to +-100 mm, drawn from the seed, so results do not hinge on one pixel alignment.
  std::vector<double> distances_mm = {1600, 2000, 2500, 3000, 3500, 4000, 4500, 5000, 5500, 6000};
  int frames = 4;           // per distance; the estimate is the median over frames 2..n
  double within_mm = 5000;  // the range the median is taken over (Lin et al.: 5 m)
};

struct DistanceTrial {
  double true_mm = 0;
  double estimated_mm = 0;  // 0 when the visual sonar saw no obstacle on bearing 0
  bool measured = false;
  double relative_error = 1;  // |estimated - true| / true; 1 (100%) when not measured
};

struct DistanceReport {
  std::uint64_t seed = 0;
  std::vector<DistanceTrial> trials;
  double within_mm = 5000;
  std::size_t trials_within = 0;
  double median_relative_error_within = 1;  // over trials with true_mm <= within_mm
  double max_relative_error_within = 1;
  double median_relative_error_all = 1;
};

// config: the robot (its camera, mount and rangers); its drivers are replaced by the
// simulated ones. Throws ConfigError when the robot has no camera geometry.
[[nodiscard]] DistanceReport run_distance_trials(const RobotConfig& config, std::uint64_t seed,
                                                 const DistanceTrialOptions& options = {});

// The report as a JSON object (for metrics.json "distance").
[[nodiscard]] std::string distance_json(const DistanceReport& report);

}  // namespace ge::app
