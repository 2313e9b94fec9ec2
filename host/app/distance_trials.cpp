#include "host/app/distance_trials.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "hal/sim/sim_world.hpp"
#include "hal/sim/world.hpp"
#include "host/app/drivers.hpp"
#include "host/app/perception_pipeline.hpp"
#include "host/core/clock.hpp"
#include "host/pipeline/seed_lane.hpp"

namespace ge::app {

namespace {

namespace sim = hal::sim;

double median(std::vector<double> v) {
  if (v.empty()) return 1.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::uint64_t splitmix(std::uint64_t& s) {
  std::uint64_t z = (s += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// Lin et al. Table I: a static obstacle straight ahead on a plain floor.
sim::World trial_world(double face_mm, std::uint64_t seed) {
  sim::World w;
  w.name = "distance";
  w.seed = seed;
  w.duration_s = 1.0;
  w.path = {sim::PathSegment{0, 0, 60}};  // stand still
  sim::Obstacle box;
  box.kind = sim::ObstacleKind::kBox;
  box.name = "target";
  box.length_mm = 300;
  box.width_mm = 800;
  box.height_mm = 500;
  box.x_mm = face_mm + box.length_mm / 2;
  box.y_mm = 0;
  w.obstacles.push_back(box);
  return w;
}

}  // namespace

DistanceReport run_distance_trials(const RobotConfig& robot, std::uint64_t seed,
                                   const DistanceTrialOptions& options) {
  RobotConfig config = robot;
  config.camera.driver = "sim";
  if (config.rangers.driver != "none") config.rangers.driver = "sim";
  if (config.imu.driver != "none") config.imu.driver = "sim";
  config.motors.driver = "sim";
  const std::optional<vision::CameraGeometry> geometry = working_camera_geometry(config);
  if (!geometry) {
    throw ConfigError(config.source + ": the distance trials need the camera's geometry");
  }
  const pipeline::SeedLane seed_lane(seed_lane_config(config));
  DistanceReport report;
  report.seed = seed;
  report.within_mm = options.within_mm;
  std::uint64_t rng = seed * 0x2545F4914F6CDD1Dull + 7;
  const core::Nanos period = core::kNanosPerSecond / std::max<std::uint32_t>(config.camera.fps, 1);
  for (const double nominal : options.distances_mm) {
    const double jitter = static_cast<double>(splitmix(rng) % 201) - 100.0;
    const double face = nominal + jitter;
    core::ManualClock clock;
    const core::MonotonicClock timing;
    const sim::World world = trial_world(face, seed + static_cast<std::uint64_t>(nominal));
    sim::SimWorld sim_world(world, sim_base_model(config), clock);
    Drivers d = make_drivers(config, clock, {.pace_camera = true, .sim_world = &sim_world});
    if (!d.camera->start().ok()) throw std::runtime_error("distance trials: sim camera failed");
    if (d.motors && !d.motors->enable().ok()) {
      throw std::runtime_error("distance trials: sim motors failed");
    }
    PerceptionPipeline pipeline(config, *d.camera, clock, timing, {});
    std::vector<hal::RangeReading> ranges(d.rangers ? d.rangers->count() : 0);
    std::vector<double> estimates;
    std::uint64_t cursor = 0;
    core::LatestValue<pipeline::GridSnapshot>::Read read{};
    for (int i = 0; i < options.frames; ++i) {
      sim_world.step(period);
      if (d.rangers && !d.rangers->read(ranges).ok()) ranges.assign(ranges.size(), {});
      std::optional<hal::ImuSample> imu;
      if (d.imu) {
        if (const core::Result<hal::ImuSample> s = d.imu->read(); s.ok()) imu = s.value();
      }
      pipeline.seed_channel().publish(
          seed_lane.compute(ranges, imu ? &*imu : nullptr, {}, clock.now_ns()));
      pipeline::PoseState pose;
      pose.pose = {sim_world.odometry().x_mm, sim_world.odometry().y_mm,
                   sim_world.odometry().yaw_rad};
      pose.stamp_ns = clock.now_ns();
      pipeline.pose_channel().publish(pose);
      if (!pipeline.step_once() || i == 0) continue;
      if (!pipeline.grid_channel().read(read, cursor)) continue;
      const mapping::VisualSonarBins& bins = read.value.sonar;
      const std::uint16_t v = bins.distance_mm[bins.bin_of(0.0)];
      if (read.value.camera_valid && v < mapping::VisualSonarBins::kNoObstacle) {
        estimates.push_back(v);
      }
    }
    d.camera->stop();
    DistanceTrial t;
    t.true_mm = face;
    if (!estimates.empty()) {
      t.measured = true;
      t.estimated_mm = median(estimates);
      t.relative_error = std::fabs(t.estimated_mm - face) / face;
    }
    report.trials.push_back(t);
  }
  std::vector<double> within, all;
  report.max_relative_error_within = 0;
  for (const DistanceTrial& t : report.trials) {
    all.push_back(t.relative_error);
    if (t.true_mm <= options.within_mm) {
      within.push_back(t.relative_error);
      report.max_relative_error_within =
          std::max(report.max_relative_error_within, t.relative_error);
    }
  }
  report.trials_within = within.size();
  report.median_relative_error_within = median(within);
  report.median_relative_error_all = median(all);
  return report;
}

std::string distance_json(const DistanceReport& r) {
  std::ostringstream j;
  j.precision(6);
  j << "{\"setup\": \"Lin et al. Table I: box face 1.6 m to 6 m straight ahead, robot still; "
       "visual sonar on bearing 0\", \"seed\": "
    << r.seed << ", \"within_mm\": " << r.within_mm
    << ", \"median_relative_error_within\": " << r.median_relative_error_within
    << ", \"max_relative_error_within\": " << r.max_relative_error_within
    << ", \"median_relative_error_all\": " << r.median_relative_error_all << ", \"trials\": [";
  for (std::size_t i = 0; i < r.trials.size(); ++i) {
    const DistanceTrial& t = r.trials[i];
    j << (i ? ", " : "") << "{\"true_mm\": " << t.true_mm
      << ", \"estimated_mm\": " << (t.measured ? t.estimated_mm : 0.0)
      << ", \"measured\": " << (t.measured ? "true" : "false")
      << ", \"relative_error\": " << t.relative_error << "}";
  }
  j << "]}";
  return j.str();
}

}  // namespace ge::app
