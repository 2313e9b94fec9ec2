#include "host/vision/box_threshold.hpp"

#include <algorithm>

#include "host/vision/simd_dispatch.hpp"

namespace ge::vision {

namespace {

// Column sums of the rows row - r .. row + r (clamped) into cs[r .. r + n), then the edge
// columns replicated into the pads.
GE_INLINE void column_sums(const ConstPlaneView& src, int row, int r,
                           std::uint16_t* __restrict cs) noexcept {
  const int n = src.width;
  std::uint16_t* c = cs + r;
  const std::uint8_t* first = src.row(std::clamp(row - r, 0, src.height - 1));
  for (int x = 0; x < n; ++x) c[x] = first[x];
  for (int dy = -r + 1; dy <= r; ++dy) {
    const std::uint8_t* s = src.row(std::clamp(row + dy, 0, src.height - 1));
    for (int x = 0; x < n; ++x) c[x] = static_cast<std::uint16_t>(c[x] + s[x]);
  }
  for (int k = 0; k < r; ++k) {
    cs[k] = c[0];
    c[n + k] = c[n - 1];
  }
}

// Sum of side consecutive column sums, a fixed window the compiler unrolls and vectorises.
template <int Side>
GE_INLINE void window_threshold(const std::uint16_t* __restrict cs, int n, std::uint16_t need,
                                std::uint8_t* __restrict out) noexcept {
  for (int x = 0; x < n; ++x) {
    std::uint16_t s = 0;
#pragma GCC unroll 9
    for (int k = 0; k < Side; ++k) s = static_cast<std::uint16_t>(s + cs[x + k]);
    out[x] = s >= need ? 255 : 0;
  }
}

}  // namespace

GE_VECTOR_CLONES void box_mean_threshold(const ConstPlaneView& src, int radius, std::uint8_t t,
                                         const PlaneView& dst,
                                         std::span<std::uint16_t> scratch) noexcept {
  const int r = std::clamp(radius, 0, kBoxMaxRadius);
  const int n = src.width;
  if (n <= 0 || src.height <= 0 || scratch.size() < box_threshold_scratch(n)) {
    return;
  }
  const int side = 2 * r + 1;
  const auto need = static_cast<std::uint16_t>(static_cast<int>(t) * side * side);
  std::uint16_t* cs = scratch.data();
  for (int row = 0; row < src.height; ++row) {
    column_sums(src, row, r, cs);
    std::uint8_t* out = dst.row(row);
    switch (r) {
      case 0: window_threshold<1>(cs, n, need, out); break;
      case 1: window_threshold<3>(cs, n, need, out); break;
      case 2: window_threshold<5>(cs, n, need, out); break;
      case 3: window_threshold<7>(cs, n, need, out); break;
      default: window_threshold<9>(cs, n, need, out); break;
    }
  }
}

}  // namespace ge::vision
