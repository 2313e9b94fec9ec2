#pragma once
// Fixed-point helpers for the MCU (the F405 has a single-precision FPU, but the control
// code stays integer so it behaves bit-identically on the host tests and on any MCU).
// Angles are Q16 radians (1.0 rad = 65536).

#include <array>
#include <cstdint>

namespace ge::firmware {

inline constexpr std::int32_t kPiQ16 = 205887;      // pi * 65536
inline constexpr std::int32_t kHalfPiQ16 = 102944;  // pi/2 * 65536

[[nodiscard]] constexpr std::int32_t saturate_i32(std::int64_t v) noexcept {
  return v > INT32_MAX ? INT32_MAX : (v < INT32_MIN ? INT32_MIN : static_cast<std::int32_t>(v));
}
[[nodiscard]] constexpr std::int16_t saturate_i16(std::int32_t v) noexcept {
  return v > INT16_MAX ? INT16_MAX : (v < INT16_MIN ? INT16_MIN : static_cast<std::int16_t>(v));
}
[[nodiscard]] constexpr std::int32_t clamp_i32(std::int32_t v, std::int32_t lo,
                                               std::int32_t hi) noexcept {
  return v < lo ? lo : (v > hi ? hi : v);
}

// floor(sqrt(v)), bit by bit (no division: Cortex-M4 has UDIV, but this is branch-light).
[[nodiscard]] constexpr std::uint32_t isqrt_u64(std::uint64_t v) noexcept {
  std::uint64_t root = 0;
  std::uint64_t bit = std::uint64_t{1} << 62;
  while (bit > v) bit >>= 2;
  while (bit != 0) {
    if (v >= root + bit) {
      v -= root + bit;
      root = (root >> 1) + bit;
    } else {
      root >>= 1;
    }
    bit >>= 2;
  }
  return static_cast<std::uint32_t>(root);
}

namespace detail {
// atan(2^-i) in Q16 rad, i = 0..15.
inline constexpr std::array<std::int32_t, 16> kCordicAtanQ16 = {
    51472, 30386, 16055, 8150, 4091, 2047, 1024, 512, 256, 128, 64, 32, 16, 8, 4, 2};
}  // namespace detail

// atan2(y, x) in Q16 rad, (-pi, pi], by CORDIC vectoring (16 iterations, error < 2e-4 rad
// over the whole circle; the tests check it against std::atan2). Inputs any int32 scale.
[[nodiscard]] constexpr std::int32_t atan2_q16(std::int32_t y, std::int32_t x) noexcept {
  if (x == 0 && y == 0) return 0;
  std::int64_t vx = x;
  std::int64_t vy = y;
  std::int32_t angle = 0;
  if (vx < 0) {  // rotate by pi into the right half-plane, where CORDIC converges
    angle = vy >= 0 ? kPiQ16 : -kPiQ16;
    vx = -vx;
    vy = -vy;
  }
  // Scale up so the shifts below keep precision; inputs are at most 2^31, gain < 1.65.
  vx <<= 24;
  vy <<= 24;
  for (int i = 0; i < 16; ++i) {
    const std::int64_t dx = vx >> i;
    const std::int64_t dy = vy >> i;
    if (vy > 0) {
      vx += dy;
      vy -= dx;
      angle += detail::kCordicAtanQ16[static_cast<std::size_t>(i)];
    } else {
      vx -= dy;
      vy += dx;
      angle -= detail::kCordicAtanQ16[static_cast<std::size_t>(i)];
    }
  }
  if (angle > kPiQ16) angle -= 2 * kPiQ16;
  if (angle <= -kPiQ16) angle += 2 * kPiQ16;
  return angle;
}

// Q16 rad -> mrad, rounded.
[[nodiscard]] constexpr std::int32_t q16_to_milli(std::int32_t q16) noexcept {
  return static_cast<std::int32_t>(
      (static_cast<std::int64_t>(q16) * 1000 + (q16 >= 0 ? 32768 : -32768)) / 65536);
}

}  // namespace ge::firmware
