#include "hal/mock/test_scene.hpp"

#include <algorithm>
#include <cstddef>

namespace ge::hal::mock {

std::uint32_t test_scene_horizon_row(const CameraFormat& format) noexcept {
  return format.height * 2 / 5;
}

SceneRect test_scene_box(const CameraFormat& format, std::uint32_t frame_index) noexcept {
  const std::uint32_t horizon = test_scene_horizon_row(format);
  const std::uint32_t floor_rows = format.height - horizon;
  SceneRect box;
  box.width = std::max<std::uint32_t>(2, (format.width / 6) & ~1u);
  box.width = std::min(box.width, format.width & ~1u);
  box.height = std::max<std::uint32_t>(1, floor_rows / 3);
  box.height = std::min(box.height, floor_rows);
  box.y = horizon + floor_rows / 5;
  if (box.y + box.height > format.height) box.y = format.height - box.height;
  // Two pixels a frame at least, so consecutive frames always differ.
  const std::uint32_t step = std::max<std::uint32_t>(2, (format.width / 64) & ~1u);
  const std::uint32_t travel = format.width - box.width + 1;
  box.x = static_cast<std::uint32_t>((static_cast<std::uint64_t>(frame_index) * step) % travel);
  box.x &= ~1u;
  return box;
}

bool test_scene_is_floor(const CameraFormat& format, std::uint32_t frame_index, std::uint32_t x,
                         std::uint32_t y) noexcept {
  return y >= test_scene_horizon_row(format) && !test_scene_box(format, frame_index).contains(x, y);
}

std::uint8_t test_scene_floor_texture(std::uint32_t x, std::uint32_t y) noexcept {
  // A cheap integer hash (Teschner et al. spatial hash primes): irregular like carpet or
  // concrete, but the same every run.
  const std::uint32_t h = (x * 73856093u) ^ (y * 19349663u);
  return static_cast<std::uint8_t>((h >> 13) & 15u);
}

void render_test_scene(const CameraFormat& format, std::uint32_t frame_index,
                       std::span<std::uint8_t> dst) noexcept {
  const std::uint32_t horizon = test_scene_horizon_row(format);
  const SceneRect box = test_scene_box(format, frame_index);
  const std::size_t stride = static_cast<std::size_t>(format.width) * 2;
  for (std::uint32_t y = 0; y < format.height; ++y) {
    std::uint8_t* row = dst.data() + y * stride;
    const bool box_row = y >= box.y && y - box.y < box.height;
    for (std::uint32_t x = 0; x + 1 < format.width; x += 2) {
      std::uint8_t* px = row + static_cast<std::size_t>(x) * 2;
      if (y < horizon) {
        px[0] = kSceneWallY;
        px[1] = kSceneWallU;
        px[2] = kSceneWallY;
        px[3] = kSceneWallV;
      } else if (box_row && x >= box.x && x - box.x < box.width) {
        px[0] = kSceneBoxY;
        px[1] = kSceneBoxU;
        px[2] = kSceneBoxY;
        px[3] = kSceneBoxV;
      } else {
        px[0] = static_cast<std::uint8_t>(kSceneFloorY + test_scene_floor_texture(x, y));
        px[1] = kSceneFloorU;
        px[2] = static_cast<std::uint8_t>(kSceneFloorY + test_scene_floor_texture(x + 1, y));
        px[3] = kSceneFloorV;
      }
    }
  }
}

}  // namespace ge::hal::mock
