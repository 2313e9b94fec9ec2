#pragma once
// Deterministic random numbers for the simulator. SplitMix64 (Steele, Lea & Flood 2014): a
// 64-bit state, one multiply-xorshift chain per draw, identical on every platform, so a
// world is reproducible to the byte from its seed (std:: distributions are not specified
// bit-exactly across standard libraries). Each consumer derives its own stream from the
// world seed and a stream id, so reading one sensor more often never changes another.

#include <cmath>
#include <cstdint>

namespace ge::hal::sim {

class Rng {
 public:
  explicit constexpr Rng(std::uint64_t seed, std::uint64_t stream = 0) noexcept
      : state_(seed ^ (stream * 0xD1B54A32D192ED03ull)) {
    (void)next();
  }

  constexpr std::uint64_t next() noexcept {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  // Uniform in [0, 1), 53 bits.
  double uniform() noexcept { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) noexcept { return lo + (hi - lo) * uniform(); }
  // Uniform integer in [0, n).
  std::uint32_t below(std::uint32_t n) noexcept {
    return static_cast<std::uint32_t>(((next() >> 32) * n) >> 32);
  }
  bool chance(double p) noexcept { return uniform() < p; }
  // Standard normal (Box-Muller; one value per call keeps the stream simple).
  double normal() noexcept {
    const double u1 = 1.0 - uniform();  // (0, 1]
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }

 private:
  std::uint64_t state_;
};

// Stream ids, one per consumer of randomness.
enum class Stream : std::uint64_t {
  kCameraNoise = 1,
  kSonar = 2,
  kImu = 3,
  kEncoders = 4,
  kTextures = 5,
  kRandomWorld = 6,
};

[[nodiscard]] inline Rng make_rng(std::uint64_t seed, Stream s, std::uint64_t sub = 0) noexcept {
  return Rng(seed, static_cast<std::uint64_t>(s) * 0x10001ull + sub);
}

// Integer lattice hash for procedural textures (no state: any point, any order).
[[nodiscard]] constexpr std::uint32_t hash2(std::int32_t x, std::int32_t y,
                                            std::uint32_t seed) noexcept {
  std::uint32_t h = seed ^ (static_cast<std::uint32_t>(x) * 0x27D4EB2Du) ^
                    (static_cast<std::uint32_t>(y) * 0x165667B1u);
  h ^= h >> 15;
  h *= 0x2C1B3C6Du;
  h ^= h >> 12;
  h *= 0x297A2D39u;
  h ^= h >> 15;
  return h;
}

// hash2 as a float in [0, 1).
[[nodiscard]] constexpr float hash_unit(std::int32_t x, std::int32_t y,
                                        std::uint32_t seed) noexcept {
  return static_cast<float>(hash2(x, y, seed) >> 8) * (1.0f / 16777216.0f);
}

}  // namespace ge::hal::sim
