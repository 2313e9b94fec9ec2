#include "hal/sim/renderer.hpp"

#include <algorithm>
#include <cmath>

#include "hal/sim/rng.hpp"

namespace ge::hal::sim {

namespace {

constexpr std::size_t kNoiseSize = 1u << 16;
constexpr float kNear = 10.0f;  // mm: corners closer than this make a box unbounded on screen
// Obstacle shading: ambient plus Lambert toward a light above and slightly behind the
// camera, so faces of a box differ in brightness as under a ceiling light.
constexpr Vec3 kLightDir{0.30f, 0.20f, 0.93f};
constexpr float kAmbient = 0.55f;

std::uint8_t to_u8(float v) noexcept {
  return static_cast<std::uint8_t>(v <= 0.0f ? 0.0f : v >= 255.0f ? 255.0f : v + 0.5f);
}

// BT.601 limited range, 8-bit coefficients (as webcams encode).
int luma(int r, int g, int b) noexcept {
  return 16 + ((66 * r + 129 * g + 25 * b + 128) >> 8);
}
int chroma_u(int r, int g, int b) noexcept {
  return 128 + ((-38 * r - 74 * g + 112 * b + 128) >> 8);
}
int chroma_v(int r, int g, int b) noexcept {
  return 128 + ((112 * r - 94 * g - 18 * b + 128) >> 8);
}
std::uint8_t clamp_u8(int v) noexcept {
  return static_cast<std::uint8_t>(v < 0 ? 0 : v > 255 ? 255 : v);
}

}  // namespace

Renderer::Renderer(const CameraModel& model, const Scene& scene, std::uint64_t seed,
                   const CameraEffects& effects)
    : model_(model), seed_(seed) {
  const std::size_t w = model.width, h = model.height;
  ray_x_.resize(w * h);
  ray_y_.resize(w * h);
  row_y0_.assign(h, 3.0e38f);
  row_y1_.assign(h, -3.0e38f);
  all_x0_ = all_y0_ = 3.0e38f;
  all_x1_ = all_y1_ = -3.0e38f;
  for (std::size_t v = 0; v < h; ++v) {
    for (std::size_t u = 0; u < w; ++u) {
      double xn = 0, yn = 0;
      undistort(model, (static_cast<double>(u) - model.cx) / model.fx,
                (static_cast<double>(v) - model.cy) / model.fy, xn, yn);
      const auto x = static_cast<float>(xn), y = static_cast<float>(yn);
      ray_x_[v * w + u] = x;
      ray_y_[v * w + u] = y;
      row_y0_[v] = std::min(row_y0_[v], y);
      row_y1_[v] = std::max(row_y1_[v], y);
      all_x0_ = std::min(all_x0_, x);
      all_x1_ = std::max(all_x1_, x);
    }
    all_y0_ = std::min(all_y0_, row_y0_[v]);
    all_y1_ = std::max(all_y1_, row_y1_[v]);
  }
  Rng rng = make_rng(seed, Stream::kCameraNoise);
  noise_.resize(kNoiseSize);
  for (std::int8_t& n : noise_) {
    n = static_cast<std::int8_t>(
        std::clamp(std::lround(rng.normal() * effects.noise), -127L, 127L));
  }
  const std::size_t np = scene.primitives().size(), nh = scene.holes().size(),
                    nq = scene.patches().size();
  prim_bounds_.resize(np);
  hole_bounds_.resize(nh);
  patch_bounds_.resize(nq);
  prim_visible_.resize(np);
  hole_visible_.resize(nh);
  patch_visible_.resize(nq);
  margins_.resize(np * 6);
  row_prims_.resize(np);
  row_holes_.resize(nh);
  row_patches_.resize(nq);
  px_patches_.resize(nq);
  row_rgb_.resize(w * 3);
  row_blur_.resize(w * 3);
}

bool Renderer::bound_of(const Aabb& box, const CameraPose& pose, Bound& out) const noexcept {
  // The box clipped to the half-space in front of the camera (z >= kNear): its image is the
  // convex hull of the corners in front and of the points where edges cross the near plane,
  // so a wall that passes beside or behind the robot stays bounded to what is visible.
  out = {3.0e38f, -3.0e38f, 3.0e38f, -3.0e38f};
  Vec3 cam[8];
  for (int i = 0; i < 8; ++i) {
    const Vec3 p{(i & 1) != 0 ? box.hi.x : box.lo.x, (i & 2) != 0 ? box.hi.y : box.lo.y,
                 (i & 4) != 0 ? box.hi.z : box.lo.z};
    const Vec3 d = p - pose.origin;
    cam[i] = {dot(d, pose.right), dot(d, pose.down), dot(d, pose.forward)};
  }
  bool any = false;
  auto add = [&](const Vec3& c) {
    const float x = c.x / c.z, y = c.y / c.z;
    out.x0 = std::min(out.x0, x);
    out.x1 = std::max(out.x1, x);
    out.y0 = std::min(out.y0, y);
    out.y1 = std::max(out.y1, y);
    any = true;
  };
  for (int i = 0; i < 8; ++i) {
    if (cam[i].z >= kNear) add(cam[i]);
    for (int bit = 1; bit < 8; bit <<= 1) {  // each edge once: from the corner without the bit
      if ((i & bit) != 0) continue;
      const Vec3& a = cam[i];
      const Vec3& b = cam[i | bit];
      if ((a.z >= kNear) == (b.z >= kNear)) continue;
      const float t = (kNear - a.z) / (b.z - a.z);
      add(a + t * (b - a));
    }
  }
  if (!any) return false;
  return out.x1 >= all_x0_ && out.x0 <= all_x1_ && out.y1 >= all_y0_ && out.y0 <= all_y1_;
}

RenderStats Renderer::render(const Scene& scene, const CameraPose& pose, const LightState& light,
                             float blur_px, std::uint64_t frame_index,
                             const RenderTargets& targets) noexcept {
  const int w = static_cast<int>(model_.width), h = static_cast<int>(model_.height);
  const std::vector<Primitive>& prims = scene.primitives();
  const std::vector<Hole>& holes = scene.holes();
  const std::vector<Patch>& patches = scene.patches();
  const std::size_t np = std::min(prims.size(), prim_bounds_.size());
  const std::size_t nh = std::min(holes.size(), hole_bounds_.size());
  const std::size_t nq = std::min(patches.size(), patch_bounds_.size());
  const Vec3 o = pose.origin;

  for (std::size_t i = 0; i < np; ++i) {
    prim_visible_[i] = bound_of(prims[i].bounds, pose, prim_bounds_[i]) ? 1 : 0;
    for (int k = 0; k < prims[i].plane_count; ++k) {
      margins_[i * 6 + static_cast<std::size_t>(k)] =
          prims[i].planes[static_cast<std::size_t>(k)].d -
          dot(prims[i].planes[static_cast<std::size_t>(k)].n, o);
    }
  }
  for (std::size_t i = 0; i < nh; ++i) {
    hole_visible_[i] = bound_of(holes[i].bounds, pose, hole_bounds_[i]) ? 1 : 0;
  }
  for (std::size_t i = 0; i < nq; ++i) {
    patch_visible_[i] = bound_of(patches[i].bounds, pose, patch_bounds_[i]) ? 1 : 0;
  }

  // The noise pattern of this frame: a random window of the Gaussian table.
  Rng frame_rng = make_rng(seed_, Stream::kCameraNoise, frame_index + 1);
  const std::uint32_t noise_offset = static_cast<std::uint32_t>(frame_rng.next());
  const std::uint32_t noise_stride = static_cast<std::uint32_t>(frame_rng.next()) | 1u;

  const World& world = scene.world();
  const float max_t = static_cast<float>(world.view_range_mm);
  const Vec3 sky{static_cast<float>(world.background.r) * light.brightness,
                 static_cast<float>(world.background.g) * light.brightness,
                 static_cast<float>(world.background.b) * light.brightness};
  const bool want_labels = !targets.labels.empty(), want_depth = !targets.depth_mm.empty();
  const int blur = blur_px >= 2.0f ? static_cast<int>(blur_px + 0.5f) : 0;
  std::uint64_t luma_sum = 0;
  RenderStats stats;

  for (int v = 0; v < h; ++v) {
    const float ry0 = row_y0_[static_cast<std::size_t>(v)],
                ry1 = row_y1_[static_cast<std::size_t>(v)];
    std::size_t nrp = 0, nrh = 0, nrq = 0;
    for (std::size_t i = 0; i < np; ++i) {
      if (prim_visible_[i] != 0 && prim_bounds_[i].y1 >= ry0 && prim_bounds_[i].y0 <= ry1)
        row_prims_[nrp++] = static_cast<std::uint16_t>(i);
    }
    for (std::size_t i = 0; i < nh; ++i) {
      if (hole_visible_[i] != 0 && hole_bounds_[i].y1 >= ry0 && hole_bounds_[i].y0 <= ry1)
        row_holes_[nrh++] = static_cast<std::uint16_t>(i);
    }
    for (std::size_t i = 0; i < nq; ++i) {
      if (patch_visible_[i] != 0 && patch_bounds_[i].y1 >= ry0 && patch_bounds_[i].y0 <= ry1)
        row_patches_[nrq++] = static_cast<std::uint16_t>(i);
    }
    const std::size_t row = static_cast<std::size_t>(v) * static_cast<std::size_t>(w);
    std::uint8_t* rgb_row = row_rgb_.data();
    for (int u = 0; u < w; ++u) {
      const std::size_t idx = row + static_cast<std::size_t>(u);
      const float xn = ray_x_[idx], yn = ray_y_[idx];
      const Vec3 dir = pose.forward + xn * pose.right + yn * pose.down;
      float best = max_t;
      bool floor_hit = false;
      if (dir.z < 0.0f) {
        const float t = -o.z / dir.z;
        if (t < best) {
          best = t;
          floor_hit = true;
        }
      }
      std::int32_t hit_prim = -1;
      Vec3 normal{0.0f, 0.0f, 1.0f};
      for (std::size_t k = 0; k < nrp; ++k) {
        const std::uint16_t i = row_prims_[k];
        const Bound& b = prim_bounds_[i];
        if (xn < b.x0 || xn > b.x1 || yn < b.y0 || yn > b.y1) continue;
        const Primitive& p = prims[i];
        float t = 0.0f;
        Vec3 n;
        bool got = false;
        switch (p.kind) {
          case Primitive::Kind::kConvex:
            got = intersect_convex(p, &margins_[i * 6], dir, t, n);
            break;
          case Primitive::Kind::kCylinder: got = intersect_cylinder(p, o, dir, t, n); break;
          case Primitive::Kind::kSphere: got = intersect_sphere(p, o, dir, t, n); break;
        }
        if (got && t < best) {
          best = t;
          hit_prim = i;
          normal = n;
          floor_hit = false;
        }
      }
      Vec3 colour = sky;
      Label label = Label::kNotVisible;
      float depth = 0.0f;
      if (floor_hit) {
        const Vec3 p = o + best * dir;
        const Hole* in_hole = nullptr;
        for (std::size_t k = 0; k < nrh; ++k) {
          const std::uint16_t i = row_holes_[k];
          const Bound& b = hole_bounds_[i];
          if (xn < b.x0 || xn > b.x1 || yn < b.y0 || yn > b.y1) continue;
          if (holes[i].rect.contains(p.x, p.y)) {
            in_hole = &holes[i];
            break;
          }
        }
        float lit = light.brightness;
        if (in_hole != nullptr) {
          // Yu et al. 3.3.1: a ditch is an obstacle below the ground plane; its walls and
          // bottom darken with depth (less light reaches them).
          Vec3 n;
          const float t = hole_exit(*in_hole, o, dir, n);
          const float z = o.z + t * dir.z;
          const float shade = 0.35f + 0.65f * (1.0f + z / in_hole->depth_mm);
          colour = shade * Vec3{static_cast<float>(in_hole->colour.r),
                                static_cast<float>(in_hole->colour.g),
                                static_cast<float>(in_hole->colour.b)};
          label = Label::kObstacle;
          depth = t;
        } else {
          std::size_t n = 0;
          for (std::size_t k = 0; k < nrq; ++k) {
            const std::uint16_t i = row_patches_[k];
            const Bound& b = patch_bounds_[i];
            if (xn >= b.x0 && xn <= b.x1 && yn >= b.y0 && yn <= b.y1) px_patches_[n++] = i;
          }
          colour = scene.floor_colour(p.x, p.y, dir, px_patches_.data(), n);
          label = Label::kFloor;
          depth = best;
        }
        lit *=
            std::max(0.05f, 1.0f + light.gradient_x_per_mm * p.x + light.gradient_y_per_mm * p.y);
        colour = lit * colour;
      } else if (hit_prim >= 0) {
        const Primitive& prim = prims[static_cast<std::size_t>(hit_prim)];
        const Vec3 p = o + best * dir;
        Vec3 base;
        if (prim.floor_coloured) {
          base = scene.material_colour(world.floor, p.x + 0.7f * p.z, p.y);
        } else {
          base = {static_cast<float>(prim.colour.r), static_cast<float>(prim.colour.g),
                  static_cast<float>(prim.colour.b)};
        }
        const float shade = kAmbient + (1.0f - kAmbient) * std::max(0.0f, dot(normal, kLightDir));
        const float lit = light.brightness * std::max(0.05f, 1.0f + light.gradient_x_per_mm * p.x +
                                                                 light.gradient_y_per_mm * p.y);
        colour = (shade * lit) * base;
        label = Label::kObstacle;
        depth = best;
      }
      rgb_row[u * 3 + 0] = to_u8(colour.x * light.gain_r);
      rgb_row[u * 3 + 1] = to_u8(colour.y * light.gain_g);
      rgb_row[u * 3 + 2] = to_u8(colour.z * light.gain_b);
      if (want_labels) targets.labels[idx] = static_cast<std::uint8_t>(label);
      if (want_depth) {
        targets.depth_mm[idx] =
            static_cast<std::uint16_t>(depth >= 65535.0f ? 65535.0f : depth + 0.5f);
      }
      if (label == Label::kFloor) ++stats.floor_pixels;
      if (label == Label::kObstacle) ++stats.obstacle_pixels;
    }
    if (blur > 0) {
      // Horizontal box blur: the image motion of a turning robot during the exposure.
      const int half = blur / 2;
      for (int c = 0; c < 3; ++c) {
        int sum = 0, count = 0;
        for (int u = -half; u < w + half; ++u) {
          const int add = u + half, sub = u - half - 1;
          if (add < w) {
            sum += row_rgb_[static_cast<std::size_t>(add * 3 + c)];
            ++count;
          }
          if (sub >= 0) {
            sum -= row_rgb_[static_cast<std::size_t>(sub * 3 + c)];
            --count;
          }
          if (u >= 0 && u < w)
            row_blur_[static_cast<std::size_t>(u * 3 + c)] = static_cast<std::uint8_t>(sum / count);
        }
      }
      rgb_row = row_blur_.data();
    }
    std::uint8_t* out = targets.yuyv.data() + row * 2;
    for (int u = 0; u < w; u += 2) {
      const int r0 = rgb_row[u * 3], g0 = rgb_row[u * 3 + 1], b0 = rgb_row[u * 3 + 2];
      const int r1 = rgb_row[u * 3 + 3], g1 = rgb_row[u * 3 + 4], b1 = rgb_row[u * 3 + 5];
      const std::uint32_t n =
          noise_offset +
          static_cast<std::uint32_t>(row + static_cast<std::size_t>(u)) * noise_stride;
      const int n0 = noise_[n & (kNoiseSize - 1)];
      const int n1 = noise_[(n + noise_stride) & (kNoiseSize - 1)];
      const int nc = noise_[(n >> 16) & (kNoiseSize - 1)] / 2;
      const int y0 = luma(r0, g0, b0) + n0, y1 = luma(r1, g1, b1) + n1;
      const int rm = (r0 + r1 + 1) >> 1, gm = (g0 + g1 + 1) >> 1, bm = (b0 + b1 + 1) >> 1;
      out[u * 2 + 0] = clamp_u8(y0);
      out[u * 2 + 1] = clamp_u8(chroma_u(rm, gm, bm) + nc);
      out[u * 2 + 2] = clamp_u8(y1);
      out[u * 2 + 3] = clamp_u8(chroma_v(rm, gm, bm) - nc);
      luma_sum += static_cast<std::uint64_t>(out[u * 2]) + out[u * 2 + 2];
    }
  }
  stats.mean_luma = static_cast<double>(luma_sum) / (static_cast<double>(w) * h);
  return stats;
}

}  // namespace ge::hal::sim
