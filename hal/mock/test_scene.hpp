#pragma once
// The procedural YUYV scene MockCamera renders, exposed so tests know the ground truth:
// a bright, flat upper "wall", a textured darker "floor" below the horizon row, and a
// dark red box standing on the floor that slides right by a few pixels per frame.
//
// The floor texture is fixed in the image (it does not move with the box), so two frames
// differ only where the box was or is.

#include <cstdint>
#include <span>

#include "hal/camera.hpp"

namespace ge::hal::mock {

// Colours, as YUYV components (BT.601 limited range, like a webcam's output).
constexpr std::uint8_t kSceneWallY = 200;
constexpr std::uint8_t kSceneWallU = 128;
constexpr std::uint8_t kSceneWallV = 128;
constexpr std::uint8_t kSceneFloorY = 92;  // plus a texture term in [0, 15]
constexpr std::uint8_t kSceneFloorU = 116;
constexpr std::uint8_t kSceneFloorV = 140;
constexpr std::uint8_t kSceneBoxY = 56;
constexpr std::uint8_t kSceneBoxU = 100;
constexpr std::uint8_t kSceneBoxV = 196;

struct SceneRect {
  std::uint32_t x = 0;  // left column; always even, so a YUYV macropixel is never split
  std::uint32_t y = 0;  // top row
  std::uint32_t width = 0;
  std::uint32_t height = 0;

  [[nodiscard]] constexpr bool contains(std::uint32_t px, std::uint32_t py) const noexcept {
    return px >= x && px - x < width && py >= y && py - y < height;
  }
};

// First floor row: rows above it are wall.
[[nodiscard]] std::uint32_t test_scene_horizon_row(const CameraFormat& format) noexcept;
// Where the box is in frame frame_index.
[[nodiscard]] SceneRect test_scene_box(const CameraFormat& format,
                                       std::uint32_t frame_index) noexcept;
// Ground truth for segmentation tests: floor that is not covered by the box.
[[nodiscard]] bool test_scene_is_floor(const CameraFormat& format, std::uint32_t frame_index,
                                       std::uint32_t x, std::uint32_t y) noexcept;
// Floor texture term added to kSceneFloorY at (x, y), in [0, 15].
[[nodiscard]] std::uint8_t test_scene_floor_texture(std::uint32_t x, std::uint32_t y) noexcept;

// Writes frame frame_index into dst as YUYV. Preconditions: format.width is even and
// dst.size() >= format.frame_bytes(). No allocation.
void render_test_scene(const CameraFormat& format, std::uint32_t frame_index,
                       std::span<std::uint8_t> dst) noexcept;

}  // namespace ge::hal::mock
