#pragma once
// SimRangeSensorArray: HC-SR04-like ultrasonic rangers on the simulated robot. Each sensor
// measures once per SonarModel::period_ms (on the clock): the nearest obstacle surface
// inside its cone (beam_width_deg full angle, sampled by 25 rays: the axis and two rings),
// as the first echo is the nearest reflector. The floor never echoes (at the grazing angles
// of a sonar mounted at camera height it reflects away). Readings beyond max_mm are
// kNoEcho (the HMMR paper's sonars: 450 cm), below min_mm kTooClose; valid readings get
// Gaussian noise, and a fraction SonarModel::dropout are lost (kNoEcho), both drawn from the
// seed. Between measurements read() returns the last one with its stamp.
//
// Sensors sit at the camera's height: the HMMR paper mounts its two front sonars in the
// camera's plane; robot files give no ranger height.
//
// Faults: script faults() (every read) for the whole array, as MockRangeSensorArray:
// drop = kWouldBlock; stuck = the last delivered readings, fresh stamps.

#include <cstdint>
#include <span>
#include <vector>

#include "hal/mock/fault_script.hpp"
#include "hal/range_sensor.hpp"
#include "hal/sim/rng.hpp"
#include "hal/sim/sim_world.hpp"

namespace ge::hal::sim {

struct RangerModel {
  double x_mm = 0.0;  // robot frame
  double y_mm = 0.0;
  double z_mm = 300.0;
  double yaw_deg = 0.0;
  double beam_width_deg = 15.0;
  std::uint32_t min_mm = 20;
  std::uint32_t max_mm = 4500;
};

class SimRangeSensorArray final : public RangeSensorArray {
 public:
  SimRangeSensorArray(const SimWorld& world, std::vector<RangerModel> sensors);

  [[nodiscard]] std::size_t count() const noexcept override { return sensors_.size(); }
  [[nodiscard]] core::Status read(std::span<RangeReading> out) noexcept override;

  // The noise-free distance sensor i would measure now (mm), or a negative value when no
  // obstacle is within its cone up to 2 * max_mm. For tests and for scoring.
  [[nodiscard]] double true_range_mm(std::size_t i) const noexcept;

  [[nodiscard]] mock::FaultScript& faults() noexcept { return faults_; }

 private:
  const SimWorld& world_;
  std::vector<RangerModel> sensors_;
  std::vector<RangeReading> current_;
  std::vector<RangeReading> delivered_;
  std::vector<core::Nanos> next_due_ns_;
  bool has_delivered_ = false;
  Rng rng_;
  mock::FaultScript faults_;
};

}  // namespace ge::hal::sim
