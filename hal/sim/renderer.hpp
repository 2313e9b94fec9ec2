#pragma once
// Per-pixel analytic ray caster: renders the scene as the camera sees it, into YUYV (BT.601
// limited range, like a webcam), a ground-truth label image (floor / obstacle / not
// visible) and a z-depth image in mm. 320x240 must render at >= 200 frames/s on one core
// (tests/bench/sim_render_bench.cpp), so:
// - each pixel's undistorted ray (x/z, y/z in the camera frame) is a table built at
//   start-up; per frame the ray is forward + x right + y down, unit length along the optical
//   axis, so the ray parameter of a hit is its z-depth;
// - per frame every primitive, hole and patch gets a bounding box in those normalised
//   coordinates (from its world box's corners), per row the ones overlapping the row are
//   collected, per pixel only those whose box contains the pixel are intersected;
// - the floor is an analytic plane, the textures are integer lattice hashes;
// - no allocation: every buffer is sized in the constructor.

#include <cstdint>
#include <span>
#include <vector>

#include "hal/sim/camera_model.hpp"
#include "hal/sim/scene.hpp"
#include "hal/sim/world.hpp"

namespace ge::hal::sim {

// Lighting at one instant (SimCamera computes it from the world's Lighting and the camera's
// exposure / white-balance state).
struct LightState {
  float brightness = 1.0f;
  float gain_r = 1.0f;  // white balance times exposure gain, per channel
  float gain_g = 1.0f;
  float gain_b = 1.0f;
  float gradient_x_per_mm = 0.0f;
  float gradient_y_per_mm = 0.0f;
};

struct RenderTargets {
  std::span<std::uint8_t> yuyv;       // width * height * 2 bytes
  std::span<std::uint8_t> labels;     // width * height (Label values), or empty
  std::span<std::uint16_t> depth_mm;  // width * height, 0 = not visible; or empty
};

struct RenderStats {
  double mean_luma = 0.0;
  std::uint32_t floor_pixels = 0;
  std::uint32_t obstacle_pixels = 0;
};

class Renderer {
 public:
  // Sizes its buffers for scenes with as many primitives, holes and patches as `scene`
  // (render() must be given such a scene). seed: the world seed (noise stream). Start-up.
  Renderer(const CameraModel& model, const Scene& scene, std::uint64_t seed,
           const CameraEffects& effects);

  [[nodiscard]] const CameraModel& model() const noexcept { return model_; }

  // Renders frame frame_index (selects the noise pattern, so a frame is a pure function of
  // scene, pose, light and index). blur_px: horizontal motion blur length in pixels (0: none).
  // Preconditions: the targets have the documented sizes. No allocation.
  RenderStats render(const Scene& scene, const CameraPose& pose, const LightState& light,
                     float blur_px, std::uint64_t frame_index,
                     const RenderTargets& targets) noexcept;

 private:
  struct Bound {  // in normalised image coordinates
    float x0, x1, y0, y1;
  };
  [[nodiscard]] bool bound_of(const Aabb& box, const CameraPose& pose, Bound& out) const noexcept;

  CameraModel model_;
  std::uint64_t seed_;
  std::vector<float> ray_x_;  // per pixel: undistorted x/z and y/z
  std::vector<float> ray_y_;
  std::vector<float> row_y0_;  // per row: min and max of ray_y_
  std::vector<float> row_y1_;
  float all_x0_ = 0, all_x1_ = 0, all_y0_ = 0, all_y1_ = 0;  // the image's extent
  std::vector<std::int8_t> noise_;  // kNoiseSize Gaussian samples at the configured sigma
  std::vector<Bound> prim_bounds_, hole_bounds_, patch_bounds_;
  std::vector<std::uint8_t> prim_visible_, hole_visible_, patch_visible_;
  std::vector<float> margins_;  // 6 per primitive
  std::vector<std::uint16_t> row_prims_, row_holes_, row_patches_;
  std::vector<std::uint16_t> px_patches_;
  std::vector<std::uint8_t> row_rgb_, row_blur_;
};

}  // namespace ge::hal::sim
