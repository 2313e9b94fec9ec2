#pragma once
// Non-owning views of 8-bit image planes, the currency of the vision kernels.

#include <cstddef>
#include <cstdint>

namespace ge::vision {

struct PlaneView {
  std::uint8_t* data = nullptr;
  int width = 0;
  int height = 0;
  int stride = 0;  // bytes from one row to the next

  [[nodiscard]] std::uint8_t* row(int y) const noexcept {
    return data + static_cast<std::ptrdiff_t>(y) * stride;
  }
};

struct ConstPlaneView {
  const std::uint8_t* data = nullptr;
  int width = 0;
  int height = 0;
  int stride = 0;

  ConstPlaneView() = default;
  ConstPlaneView(const std::uint8_t* d, int w, int h, int s)
      : data(d), width(w), height(h), stride(s) {}
  ConstPlaneView(const PlaneView& p)
      : data(p.data), width(p.width), height(p.height), stride(p.stride) {}  // NOLINT
  [[nodiscard]] const std::uint8_t* row(int y) const noexcept {
    return data + static_cast<std::ptrdiff_t>(y) * stride;
  }
};

// The preprocess stage's output at working resolution, one byte per sample: luma, chroma
// (U, V as the camera sent them, 128 = no colour: an opponent colour space that needs no
// division, used by the floor model) and R, G, B.
struct ColourPlanes {
  PlaneView y, r, g, b;
  PlaneView u, v;  // may be null (data == nullptr): then they are not written
};

}  // namespace ge::vision
