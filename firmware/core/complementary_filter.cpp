#include "firmware/core/complementary_filter.hpp"

#include "firmware/core/fixed_math.hpp"

namespace ge::firmware {

namespace {

// Keeps an angle in (-pi, pi] after adding a gyro increment near the wrap.
std::int32_t wrap_pi_q16(std::int32_t a) noexcept {
  if (a > kPiQ16) return a - 2 * kPiQ16;
  if (a <= -kPiQ16) return a + 2 * kPiQ16;
  return a;
}

std::int32_t blend(std::int32_t predicted, std::int32_t measured, std::int32_t alpha_q15) noexcept {
  // Blend on the shortest arc, so a roll near +-pi does not average to 0.
  std::int32_t diff = wrap_pi_q16(measured - predicted);
  const std::int64_t correction = static_cast<std::int64_t>(32768 - alpha_q15) * diff;
  return wrap_pi_q16(predicted + static_cast<std::int32_t>(correction / 32768));
}

}  // namespace

void ComplementaryFilter::update(std::int32_t ax, std::int32_t ay, std::int32_t az,
                                 std::int32_t gx_rad_s_q16, std::int32_t gy_rad_s_q16,
                                 std::uint32_t dt_us) noexcept {
  const std::int32_t roll_acc = atan2_q16(ay, az);
  const std::uint32_t yz = isqrt_u64(static_cast<std::uint64_t>(
      static_cast<std::int64_t>(ay) * ay + static_cast<std::int64_t>(az) * az));
  const std::int32_t pitch_acc = atan2_q16(-ax, static_cast<std::int32_t>(yz));
  if (!initialised_) {
    att_ = {roll_acc, pitch_acc};
    initialised_ = true;
    return;
  }
  // rate (rad/s Q16) * dt (us) / 1e6 -> rad Q16; 64-bit, rounded.
  const auto step = [dt_us](std::int32_t rate) {
    const std::int64_t p = static_cast<std::int64_t>(rate) * dt_us;
    return static_cast<std::int32_t>((p + (p >= 0 ? 500'000 : -500'000)) / 1'000'000);
  };
  att_.roll_q16 = blend(wrap_pi_q16(att_.roll_q16 + step(gx_rad_s_q16)), roll_acc, alpha_q15_);
  att_.pitch_q16 = blend(wrap_pi_q16(att_.pitch_q16 + step(gy_rad_s_q16)), pitch_acc, alpha_q15_);
}

}  // namespace ge::firmware
