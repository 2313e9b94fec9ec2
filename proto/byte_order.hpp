#pragma once
// Little-endian field access for the fixed-layout payloads. Works on byte spans, never on
// casts of packed structs, so it is alignment- and strict-aliasing-safe on Cortex-M and x86
// alike and usable in constant expressions (the golden vectors are checked at compile time).

#include <cstddef>
#include <cstdint>
#include <span>
#include <type_traits>

namespace ge::proto {

template <typename T>
constexpr void put_le(std::span<std::uint8_t, sizeof(T)> out, T value) noexcept {
  static_assert(std::is_integral_v<T>);
  using U = std::make_unsigned_t<T>;
  auto u = static_cast<U>(value);
  for (std::size_t i = 0; i < sizeof(T); ++i) {
    out[i] = static_cast<std::uint8_t>(u & 0xFFu);
    u = static_cast<U>(u >> 8);  // 1-byte U: shifting by 8 leaves 0, which is what we want
  }
}

template <typename T>
[[nodiscard]] constexpr T get_le(std::span<const std::uint8_t, sizeof(T)> in) noexcept {
  static_assert(std::is_integral_v<T>);
  using U = std::make_unsigned_t<T>;
  std::uint32_t u = 0;
  for (std::size_t i = sizeof(T); i-- > 0;) u = (u << 8) | in[i];
  return static_cast<T>(static_cast<U>(u));
}

}  // namespace ge::proto
