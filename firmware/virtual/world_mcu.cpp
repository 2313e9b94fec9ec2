#include "firmware/virtual/world_mcu.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace ge::firmware::sim {

namespace {

BoardInfo board_for(const hal::sim::SimWorld& world, std::size_t rangers) {
  if (rangers > kMaxRangers) {
    throw std::invalid_argument(
        "virtual MCU: " + std::to_string(rangers) + " rangers, but the node times at most " +
        std::to_string(kMaxRangers) + " (RangeReport carries 6): list at most 6 in the robot file");
  }
  const double counts_per_m = world.world().base.counts_per_m;
  if (!(counts_per_m >= 100.0 && counts_per_m <= 1e6)) {
    throw std::invalid_argument("virtual MCU: the world's base.counts_per_m (" +
                                std::to_string(counts_per_m) +
                                ") is outside 100..1e6: give the encoder resolution in counts/m");
  }
  BoardInfo b;
  b.build_id = 0x5749'524C;  // "WIRL": the world-driven virtual MCU
  b.reset_cause = proto::ResetCause::kPowerOn;
  b.ranger_count = static_cast<std::uint8_t>(rangers == 0 ? 1 : rangers);
  // Q16 mm per (x4) count: 1000 mm / counts_per_m.
  b.geometry.mm_per_count_q16 =
      static_cast<std::int32_t>(std::lround(65536.0 * 1000.0 / counts_per_m));
  return b;
}

}  // namespace

WorldMcu::WorldRangers::WorldRangers(const MicrosClock& clock, const hal::sim::SimWorld& world,
                                     std::vector<hal::sim::RangerModel> models)
    : clock_(clock), echoes_(clock), geometry_(world, std::move(models)) {}

std::int64_t WorldMcu::WorldRangers::range_at(std::uint8_t ch,
                                              std::uint32_t trigger_us) const noexcept {
  for (const Shot& s : shots_[ch])
    if (s.used && s.trigger_us == trigger_us) return s.range_mm;
  return -1;
}

void WorldMcu::WorldRangers::pulse(std::uint8_t ch) noexcept {
  std::uint32_t mm = 0;  // nothing in range: the 38 ms no-echo pulse
  if (ch < geometry_.count()) {
    const double truth = geometry_.true_range_mm(ch);
    if (truth >= 0.0) mm = truth < 1.0 ? 1u : static_cast<std::uint32_t>(std::lround(truth));
  }
  Shot& shot = shots_[ch][next_shot_[ch]];
  next_shot_[ch] = (next_shot_[ch] + 1) % shots_[ch].size();
  shot = {clock_.now_us(), mm, true};
  echoes_.set_distance_mm(ch, mm);
  echoes_.pulse(ch);
}

std::uint16_t WorldMcu::WorldDrive::count(Side side) const noexcept {
  const std::int64_t c = world_.base().encoder_counts[static_cast<std::size_t>(side)];
  return static_cast<std::uint16_t>(static_cast<std::uint64_t>(c) & 0xFFFFu);
}

WorldMcu::WorldMcu(hal::sim::SimWorld& world, WorldMcuConfig config)
    : world_(world),
      clock_(world.clock()),
      config_(std::move(config)),
      t0_ns_(world.now_ns()),
      rangers_(mcu_clock_, world, config_.rangers),
      drive_(world),
      node_(
          NodePeripherals{mcu_clock_, mcu_link_, rangers_, rangers_, imu_, drive_, drive_, estop_},
          board_for(world, config_.rangers.size())),
      port_(8192),
      link_(port_, world.clock(), config_.link) {
  if (world.substep_observer() != nullptr) {
    throw std::invalid_argument(
        "virtual MCU: the simulated world already drives another device (one per world)");
  }
  if (!(config_.full_duty_speed_mm_s > 0.0)) {
    throw std::invalid_argument("virtual MCU: full_duty_speed_mm_s must be > 0");
  }
  sync_clock();
  set_imu();
  node_.start();
  // The handshake needs no time: Hello in, Hello + Status out, read by the host.
  if (const core::Status s = link_.begin_connect(); !s) {
    throw std::runtime_error(std::string("virtual MCU: Hello not sent: ") + s.error().message);
  }
  for (int i = 0; i < 3 && !link_.connected(); ++i) {
    pump_to_node();
    node_.poll();
    pump_to_host();
    link_.service();
  }
  if (!link_.connected()) {
    throw std::runtime_error(
        "virtual MCU: the node did not agree the protocol version (proto/ mismatch between "
        "firmware/core and hal/mcu: rebuild both)");
  }
  world_.set_substep_observer(this);
}

WorldMcu::~WorldMcu() {
  if (world_.substep_observer() == this) world_.set_substep_observer(nullptr);
}

void WorldMcu::sync_clock() noexcept {
  mcu_clock_.set_us(static_cast<std::uint32_t>(
      static_cast<std::uint64_t>((clock_.now_ns() - t0_ns_) / core::kNanosPerMicro)));
}

void WorldMcu::pump_to_node() noexcept {
  for (;;) {
    const std::size_t n = port_.take_written(buf_);
    if (n == 0) break;
    if (!mcu_link_.push_rx(std::span<const std::uint8_t>(buf_.data(), n))) {
      mcu_link_.add_overruns(static_cast<std::uint32_t>(n));  // the UART ring overflowed
    }
  }
}

void WorldMcu::pump_to_host() noexcept {
  for (;;) {
    const std::size_t n = mcu_link_.take_tx(buf_);
    if (n == 0) break;
    // The host port's ring is sized for a second of reports; a full ring drops, like a
    // host that stopped reading its serial port.
    (void)port_.inject(std::span<const std::uint8_t>(buf_.data(), n));
  }
}

void WorldMcu::set_imu() noexcept {
  const hal::sim::BaseState& b = world_.base();
  // Flat floor: no roll or pitch; the body accelerates forward and, turning, centripetally.
  imu_.set_state(0.0, 0.0, 0.0, 0.0, b.yaw_rate_rad_s, b.forward_accel_mm_s2,
                 b.forward_mm_s * b.yaw_rate_rad_s);
}

void WorldMcu::after_substep(hal::sim::SimWorld& world) noexcept {
  sync_clock();
  set_imu();
  pump_to_node();
  node_.poll();
  const double k = config_.full_duty_speed_mm_s / kDutyMaxQ15;
  world.command_tracks(k * drive_.duty(Side::kLeft), k * drive_.duty(Side::kRight));
  pump_to_host();
  if (config_.host_services) link_.service();
}

}  // namespace ge::firmware::sim
