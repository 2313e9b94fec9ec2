#include "hal/linux/hcsr04_gpiod_rangers.hpp"

namespace ge::hal::linux_hal {

core::Result<std::unique_ptr<Hcsr04GpiodRangers>> Hcsr04GpiodRangers::open(
    std::span<const Hcsr04Wiring> wiring, const core::Clock& clock, std::size_t& failed_sensor) {
  std::unique_ptr<Hcsr04GpiodRangers> r(new Hcsr04GpiodRangers());
  r->lines_.reserve(wiring.size() * 2);
  std::vector<Hcsr04Sensor> sensors;
  for (std::size_t i = 0; i < wiring.size(); ++i) {
    failed_sensor = i;
    core::Result<GpiodLine> trigger =
        GpiodLine::open(wiring[i].chip, wiring[i].trigger_line, GpiodLine::Mode::kOutput);
    if (!trigger.ok()) return trigger.error();
    r->lines_.push_back(std::move(trigger).value());
    GpioLine* trigger_line = &r->lines_.back();
    core::Result<GpiodLine> echo =
        GpiodLine::open(wiring[i].chip, wiring[i].echo_line, GpiodLine::Mode::kBothEdges);
    if (!echo.ok()) return echo.error();
    r->lines_.push_back(std::move(echo).value());
    sensors.push_back({trigger_line, &r->lines_.back(), wiring[i].limits});
  }
  r->array_ = std::make_unique<Hcsr04Array>(sensors, clock);
  return r;
}

core::Status Hcsr04GpiodRangers::read(std::span<RangeReading> out) noexcept {
  const core::Status fired = array_->measure_next();
  if (!fired.ok() && fired.error().code != core::ErrorCode::kWouldBlock) return fired;
  return array_->read(out);
}

}  // namespace ge::hal::linux_hal
