#include "hal/sim/scene.hpp"

#include <algorithm>

#include "hal/sim/rng.hpp"

namespace ge::hal::sim {

namespace {

constexpr float kPi = 3.14159265358979f;

float deg_to_rad(double deg) {
  return static_cast<float>(deg) * (kPi / 180.0f);
}

Aabb rect_bounds(const FloorRect& r, float z0, float z1) {
  const float ex = std::fabs(r.ux) * r.half_length + std::fabs(r.uy) * r.half_width;
  const float ey = std::fabs(r.uy) * r.half_length + std::fabs(r.ux) * r.half_width;
  return Aabb{{r.cx - ex, r.cy - ey, z0}, {r.cx + ex, r.cy + ey, z1}};
}

float smooth(float f) {
  return f * f * (3.0f - 2.0f * f);
}

// floor() without a libm call: x86-64's baseline has no SSE4.1 roundss, and this runs for
// every floor pixel. Valid for |v| < 2^31.
std::int32_t cell(float v) {
  const auto i = static_cast<std::int32_t>(v);
  return i - (v < static_cast<float>(i) ? 1 : 0);
}

float value_noise(float x, float y, std::uint32_t seed) {
  const std::int32_t ix = cell(x), iy = cell(y);
  const float fx = smooth(x - static_cast<float>(ix)), fy = smooth(y - static_cast<float>(iy));
  const float a = hash_unit(ix, iy, seed), b = hash_unit(ix + 1, iy, seed);
  const float c = hash_unit(ix, iy + 1, seed), d = hash_unit(ix + 1, iy + 1, seed);
  const float top = a + (b - a) * fx, bottom = c + (d - c) * fx;
  return top + (bottom - top) * fy;
}

Vec3 rgb(const Rgb& c) {
  return {static_cast<float>(c.r), static_cast<float>(c.g), static_cast<float>(c.b)};
}

}  // namespace

FloorRect make_rect(double cx, double cy, double yaw_rad, double length, double width) noexcept {
  FloorRect r;
  r.cx = static_cast<float>(cx);
  r.cy = static_cast<float>(cy);
  r.ux = static_cast<float>(std::cos(yaw_rad));
  r.uy = static_cast<float>(std::sin(yaw_rad));
  r.half_length = static_cast<float>(length / 2);
  r.half_width = static_cast<float>(width / 2);
  return r;
}

const char* to_string(Texture t) noexcept {
  switch (t) {
    case Texture::kUniform: return "uniform";
    case Texture::kParquet: return "parquet";
    case Texture::kCarpet: return "carpet";
    case Texture::kTiles: return "tiles";
  }
  return "?";
}

const char* to_string(PatchKind k) noexcept {
  switch (k) {
    case PatchKind::kTape: return "tape";
    case PatchKind::kPaper: return "paper";
    case PatchKind::kSpecular: return "specular";
    case PatchKind::kCovering: return "covering";
  }
  return "?";
}

const char* to_string(ObstacleKind k) noexcept {
  switch (k) {
    case ObstacleKind::kBox: return "box";
    case ObstacleKind::kCylinder: return "cylinder";
    case ObstacleKind::kWall: return "wall";
    case ObstacleKind::kChair: return "chair";
    case ObstacleKind::kDesk: return "desk";
    case ObstacleKind::kRock: return "rock";
    case ObstacleKind::kStep: return "step";
    case ObstacleKind::kSlope: return "slope";
    case ObstacleKind::kDitch: return "ditch";
    case ObstacleKind::kBall: return "ball";
  }
  return "?";
}

std::vector<PathSegment> default_path(double track_width_mm) {
  // A turn on the spot at +-v for time T turns by 2 v T / track_width (HMMR eq. 11 without
  // slip): T = (pi/2) * track_width / (2 v).
  constexpr double kSpeed = 250.0, kTurnSpeed = 150.0;
  const double turn_s = (3.14159265358979 / 2) * track_width_mm / (2 * kTurnSpeed);
  return {{kSpeed, kSpeed, 2.0}, {-kTurnSpeed, kTurnSpeed, turn_s}, {kSpeed, kSpeed, 2.0}};
}

float hole_exit(const Hole& h, Vec3 origin, Vec3 dir, Vec3& normal) noexcept {
  const FloorRect& r = h.rect;
  const float ox = origin.x - r.cx, oy = origin.y - r.cy;
  const float u0 = ox * r.ux + oy * r.uy, w0 = -ox * r.uy + oy * r.ux;
  const float du = dir.x * r.ux + dir.y * r.uy, dw = -dir.x * r.uy + dir.y * r.ux;
  float t = 3.0e38f;
  normal = {0.0f, 0.0f, 1.0f};
  if (dir.z < 0.0f) t = (-h.depth_mm - origin.z) / dir.z;
  if (du != 0.0f) {
    const float tu = ((du > 0.0f ? r.half_length : -r.half_length) - u0) / du;
    if (tu < t) {
      t = tu;
      const float s = du > 0.0f ? -1.0f : 1.0f;  // the wall faces back into the hole
      normal = {s * r.ux, s * r.uy, 0.0f};
    }
  }
  if (dw != 0.0f) {
    const float tw = ((dw > 0.0f ? r.half_width : -r.half_width) - w0) / dw;
    if (tw < t) {
      t = tw;
      const float s = dw > 0.0f ? -1.0f : 1.0f;
      normal = {-s * r.uy, s * r.ux, 0.0f};
    }
  }
  return t;
}

Scene::Scene(const World& world)
    : world_(world),
      texture_seed_(static_cast<std::uint32_t>(make_rng(world.seed, Stream::kTextures).next())) {
  for (std::size_t i = 0; i < world.obstacles.size(); ++i) {
    const Obstacle& o = world.obstacles[i];
    const auto index = static_cast<std::uint16_t>(i);
    const float yaw = deg_to_rad(o.yaw_deg);
    const auto x = static_cast<float>(o.x_mm), y = static_cast<float>(o.y_mm);
    const auto len = static_cast<float>(o.length_mm), wid = static_cast<float>(o.width_mm);
    const auto h = static_cast<float>(o.height_mm);
    switch (o.kind) {
      case ObstacleKind::kBox:
      case ObstacleKind::kWall:
      case ObstacleKind::kStep: add_box(o, index, x, y, yaw, len, wid, 0.0f, h); break;
      case ObstacleKind::kChair: {
        // Lin et al. Fig. 8: four legs, a seat at half the height, a backrest at the back.
        constexpr float kLeg = 40.0f, kSeat = 40.0f;
        const float seat_top = h * 0.5f;
        const float c = std::cos(yaw), s = std::sin(yaw);
        for (const float du : {-1.0f, 1.0f}) {
          for (const float dw : {-1.0f, 1.0f}) {
            const float u = du * (len - kLeg) / 2, w = dw * (wid - kLeg) / 2;
            add_box(o, index, x + u * c - w * s, y + u * s + w * c, yaw, kLeg, kLeg, 0.0f,
                    seat_top - kSeat);
          }
        }
        add_box(o, index, x, y, yaw, len, wid, seat_top - kSeat, seat_top);
        const float bu = -(len - kLeg) / 2;
        add_box(o, index, x + bu * c, y + bu * s, yaw, kLeg, wid, seat_top, h);
        break;
      }
      case ObstacleKind::kDesk: {
        constexpr float kLeg = 50.0f, kTop = 30.0f;
        const float c = std::cos(yaw), s = std::sin(yaw);
        for (const float du : {-1.0f, 1.0f}) {
          for (const float dw : {-1.0f, 1.0f}) {
            const float u = du * (len - kLeg) / 2, w = dw * (wid - kLeg) / 2;
            add_box(o, index, x + u * c - w * s, y + u * s + w * c, yaw, kLeg, kLeg, 0.0f,
                    h - kTop);
          }
        }
        add_box(o, index, x, y, yaw, len, wid, h - kTop, h);
        break;
      }
      case ObstacleKind::kCylinder: {
        Primitive p;
        p.kind = Primitive::Kind::kCylinder;
        p.centre = {x, y, 0.0f};
        p.radius = static_cast<float>(o.radius_mm);
        p.z0 = 0.0f;
        p.z1 = h;
        p.colour = o.colour;
        p.floor_coloured = o.floor_coloured;
        p.obstacle = index;
        p.bounds = {{x - p.radius, y - p.radius, 0.0f}, {x + p.radius, y + p.radius, h}};
        primitives_.push_back(p);
        Footprint f;
        f.circle = true;
        f.cx = x;
        f.cy = y;
        f.radius = p.radius;
        f.obstacle = index;
        footprints_.push_back(f);
        break;
      }
      case ObstacleKind::kRock:
      case ObstacleKind::kBall: {
        Primitive p;
        p.kind = Primitive::Kind::kSphere;
        p.radius = static_cast<float>(o.radius_mm);
        // A rock is a sphere cap of height h sunk into the floor; a ball sits on it.
        const float cz = o.kind == ObstacleKind::kRock ? h - p.radius : p.radius;
        p.centre = {x, y, cz};
        p.colour = o.colour;
        p.floor_coloured = o.floor_coloured;
        p.obstacle = index;
        if (o.kind == ObstacleKind::kBall && o.speed_mm_s > 0.0) {
          p.moving = true;
          p.from = p.centre;
          p.to = {static_cast<float>(o.to_x_mm), static_cast<float>(o.to_y_mm), cz};
          p.speed_mm_s = static_cast<float>(o.speed_mm_s);
        }
        const float top = cz + p.radius;
        p.bounds = {{x - p.radius, y - p.radius, 0.0f}, {x + p.radius, y + p.radius, top}};
        Footprint f;
        f.circle = true;
        f.cx = x;
        f.cy = y;
        f.radius = cz < 0.0f ? std::sqrt(p.radius * p.radius - cz * cz) : p.radius;
        f.obstacle = index;
        f.primitive = p.moving ? static_cast<std::int32_t>(primitives_.size()) : -1;
        primitives_.push_back(p);
        footprints_.push_back(f);
        break;
      }
      case ObstacleKind::kSlope: add_wedge(o, index); break;
      case ObstacleKind::kDitch: {
        Hole hole;
        hole.rect = make_rect(o.x_mm, o.y_mm, yaw, o.length_mm, o.width_mm);
        hole.depth_mm = static_cast<float>(o.depth_mm);
        hole.colour = o.colour;
        hole.obstacle = index;
        hole.bounds = rect_bounds(hole.rect, -hole.depth_mm, 0.0f);
        holes_.push_back(hole);
        Footprint f;
        f.rect = hole.rect;
        f.obstacle = index;
        footprints_.push_back(f);
        break;
      }
    }
  }
  for (const FloorPatch& fp : world.patches) {
    Patch p;
    p.rect = make_rect(fp.x_mm, fp.y_mm, deg_to_rad(fp.yaw_deg), fp.length_mm, fp.width_mm);
    p.kind = fp.kind;
    p.colour = fp.colour;
    p.material = fp.material;
    p.gloss = static_cast<float>(fp.gloss);
    p.bounds = rect_bounds(p.rect, 0.0f, 0.0f);
    patches_.push_back(p);
  }
  set_time(0.0);
}

void Scene::add_box(const Obstacle& o, std::uint16_t index, float cx, float cy, float yaw_rad,
                    float length, float width, float z0, float z1) {
  Primitive p;
  p.kind = Primitive::Kind::kConvex;
  const FloorRect r = make_rect(cx, cy, yaw_rad, length, width);
  const Vec3 u{r.ux, r.uy, 0.0f}, w{-r.uy, r.ux, 0.0f};
  const Vec3 c{cx, cy, 0.0f};
  const float cu = dot(u, c), cw = dot(w, c);
  p.planes[0] = {u, cu + r.half_length};
  p.planes[1] = {-1.0f * u, -cu + r.half_length};
  p.planes[2] = {w, cw + r.half_width};
  p.planes[3] = {-1.0f * w, -cw + r.half_width};
  p.planes[4] = {{0.0f, 0.0f, 1.0f}, z1};
  p.planes[5] = {{0.0f, 0.0f, -1.0f}, -z0};
  p.plane_count = 6;
  p.colour = o.colour;
  p.floor_coloured = o.floor_coloured;
  p.obstacle = index;
  p.bounds = rect_bounds(r, z0, z1);
  primitives_.push_back(p);
  Footprint f;
  f.rect = r;
  f.z0 = z0;
  f.obstacle = index;
  footprints_.push_back(f);
}

void Scene::add_wedge(const Obstacle& o, std::uint16_t index) {
  // Rises from the floor at the -yaw end to height_mm at the +yaw end.
  Primitive p;
  p.kind = Primitive::Kind::kConvex;
  const FloorRect r = make_rect(o.x_mm, o.y_mm, deg_to_rad(o.yaw_deg), o.length_mm, o.width_mm);
  const Vec3 u{r.ux, r.uy, 0.0f}, w{-r.uy, r.ux, 0.0f};
  const Vec3 c{r.cx, r.cy, 0.0f};
  const float cu = dot(u, c), cw = dot(w, c);
  const auto h = static_cast<float>(o.height_mm);
  const float s = h / (2.0f * r.half_length);
  // z - s (p - c).u <= h / 2, normalised so the normal shades correctly.
  const Vec3 n{-s * u.x, -s * u.y, 1.0f};
  const float inv = 1.0f / std::sqrt(dot(n, n));
  p.planes[0] = {inv * n, inv * (h / 2 - s * cu)};
  p.planes[1] = {u, cu + r.half_length};
  p.planes[2] = {-1.0f * u, -cu + r.half_length};
  p.planes[3] = {w, cw + r.half_width};
  p.planes[4] = {-1.0f * w, -cw + r.half_width};
  p.planes[5] = {{0.0f, 0.0f, -1.0f}, 0.0f};
  p.plane_count = 6;
  p.colour = o.colour;
  p.floor_coloured = o.floor_coloured;
  p.obstacle = index;
  p.bounds = rect_bounds(r, 0.0f, h);
  primitives_.push_back(p);
  Footprint f;
  f.rect = r;
  f.obstacle = index;
  footprints_.push_back(f);
}

void Scene::set_time(double t_s) noexcept {
  time_s_ = t_s;
  for (std::size_t i = 0; i < primitives_.size(); ++i) {
    Primitive& p = primitives_[i];
    if (!p.moving) continue;
    const Vec3 d = p.to - p.from;
    const double len = std::sqrt(static_cast<double>(dot(d, d)));
    double f = 0.0;
    if (len > 0.0) {
      // Back and forth: a triangle wave of period 2 len / speed.
      const double phase = std::fmod(t_s * p.speed_mm_s / len, 2.0);
      f = phase <= 1.0 ? phase : 2.0 - phase;
    }
    p.centre = p.from + static_cast<float>(f) * d;
    p.bounds = {{p.centre.x - p.radius, p.centre.y - p.radius, 0.0f},
                {p.centre.x + p.radius, p.centre.y + p.radius, p.centre.z + p.radius}};
    for (Footprint& fp : footprints_) {
      if (fp.primitive == static_cast<std::int32_t>(i)) {
        fp.cx = p.centre.x;
        fp.cy = p.centre.y;
      }
    }
  }
}

bool Scene::cast_obstacles(Vec3 origin, Vec3 dir, float max_t, Hit& hit) const noexcept {
  hit.t = max_t;
  hit.primitive = -1;
  for (std::size_t i = 0; i < primitives_.size(); ++i) {
    const Primitive& p = primitives_[i];
    float t = 0.0f;
    Vec3 n;
    bool got = false;
    switch (p.kind) {
      case Primitive::Kind::kConvex: {
        float margin[6];
        for (int k = 0; k < p.plane_count; ++k)
          margin[k] = p.planes[k].d - dot(p.planes[k].n, origin);
        got = intersect_convex(p, margin, dir, t, n);
        break;
      }
      case Primitive::Kind::kCylinder: got = intersect_cylinder(p, origin, dir, t, n); break;
      case Primitive::Kind::kSphere: got = intersect_sphere(p, origin, dir, t, n); break;
    }
    // Parts below the floor (a rock's buried half) are not surfaces the sonar can see.
    if (got && t < hit.t && origin.z + t * dir.z >= 0.0f) {
      hit.t = t;
      hit.normal = n;
      hit.primitive = static_cast<std::int32_t>(i);
    }
  }
  return hit.primitive >= 0;
}

Vec3 Scene::material_colour(const FloorMaterial& m, float x, float y) const noexcept {
  const Vec3 c1 = rgb(m.colour), c2 = rgb(m.colour2);
  const auto s = static_cast<float>(m.scale_mm);
  const auto contrast = static_cast<float>(m.contrast);
  const std::uint32_t seed = texture_seed_;
  switch (m.texture) {
    case Texture::kUniform: {
      const float speck = s / 20.0f;
      const float n = hash_unit(cell(x / speck), cell(y / speck), seed);
      return (1.0f + 0.3f * contrast * (2.0f * n - 1.0f)) * c1;
    }
    case Texture::kParquet: {
      // Planks of width s and length 6 s along x, rows staggered; seams in colour2; a grain
      // stretched along the plank.
      const float plank_length = 6.0f * s;
      const std::int32_t row = cell(y / s);
      const float xs = x + hash_unit(row, 7, seed) * plank_length;
      const std::int32_t col = cell(xs / plank_length);
      const float along = xs - static_cast<float>(col) * plank_length;
      const float across = y - static_cast<float>(row) * s;
      if (along < 1.5f || across < 1.2f) return 0.8f * c2;
      const float tone = hash_unit(col, row, seed);
      // Grain: streaks 2.5 mm across, varying smoothly along the plank (1D value noise).
      const float gx = x / 60.0f;
      const std::int32_t gi = cell(gx), gj = cell(y / 2.5f);
      const float ga = hash_unit(gi, gj, seed ^ 0x5bd1e995u);
      const float gb = hash_unit(gi + 1, gj, seed ^ 0x5bd1e995u);
      const float grain = ga + (gb - ga) * smooth(gx - static_cast<float>(gi));
      return ((1.0f + contrast * (2.0f * tone - 1.0f)) * (0.9f + 0.2f * grain)) * c1;
    }
    case Texture::kCarpet: {
      const float n = 0.55f * value_noise(x / s, y / s, seed) +
                      0.45f * hash_unit(cell(x / 1.5f), cell(y / 1.5f), seed ^ 0x9e3779b9u);
      const float mix = std::min(1.0f, contrast * 2.0f * n);
      return ((1.0f - mix) * c1 + mix * c2);
    }
    case Texture::kTiles: {
      const float grout = std::max(2.0f, s * 0.03f);
      const std::int32_t i = cell(x / s), j = cell(y / s);
      const float fx = x - static_cast<float>(i) * s, fy = y - static_cast<float>(j) * s;
      if (fx < grout || fy < grout) return c2;
      return (1.0f + contrast * (2.0f * hash_unit(i, j, seed) - 1.0f)) * c1;
    }
  }
  return c1;
}

Vec3 Scene::floor_colour(float x, float y, Vec3 view_dir, const std::uint16_t* candidates,
                         std::size_t count) const noexcept {
  const Patch* top = nullptr;
  for (std::size_t k = 0; k < count; ++k) {  // later patches lie on top of earlier ones
    const Patch& p = patches_[candidates[k]];
    if (p.rect.contains(x, y)) top = &p;
  }
  if (top == nullptr) return material_colour(world_.floor, x, y);
  switch (top->kind) {
    case PatchKind::kTape:
    case PatchKind::kPaper: return rgb(top->colour);
    case PatchKind::kCovering: return material_colour(top->material, x, y);
    case PatchKind::kSpecular: {
      // A glossy floor mirrors a ceiling light 2.5 m above the patch centre: Phong lobe of
      // the reflected view ray against the direction to the light (view dependent, so the
      // highlight moves as the robot drives, as on a real polished floor).
      const Vec3 base = material_colour(top->material, x, y);
      const Vec3 r{view_dir.x, view_dir.y, -view_dir.z};
      const Vec3 l{top->rect.cx - x, top->rect.cy - y, 2500.0f};
      const float rl = dot(r, l);
      if (rl <= 0.0f) return base;
      float c = rl / std::sqrt(dot(r, r) * dot(l, l));
      c *= c;
      c *= c;
      c *= c;
      c *= c;
      c *= c;  // ^32
      const float add = top->gloss * 255.0f * c;
      return base + Vec3{add, add, add};
    }
  }
  return material_colour(world_.floor, x, y);
}

bool overlaps(const FloorRect& a, const FloorRect& b) noexcept {
  // Separating axis theorem over the four edge normals.
  const float dx = b.cx - a.cx, dy = b.cy - a.cy;
  const float axes[4][2] = {{a.ux, a.uy}, {-a.uy, a.ux}, {b.ux, b.uy}, {-b.uy, b.ux}};
  for (const auto& ax : axes) {
    const float dist = std::fabs(dx * ax[0] + dy * ax[1]);
    const float ra = a.half_length * std::fabs(a.ux * ax[0] + a.uy * ax[1]) +
                     a.half_width * std::fabs(-a.uy * ax[0] + a.ux * ax[1]);
    const float rb = b.half_length * std::fabs(b.ux * ax[0] + b.uy * ax[1]) +
                     b.half_width * std::fabs(-b.uy * ax[0] + b.ux * ax[1]);
    if (dist > ra + rb) return false;
  }
  return true;
}

bool overlaps(const FloorRect& robot, const Footprint& f) noexcept {
  if (!f.circle) return overlaps(robot, f.rect);
  const float dx = f.cx - robot.cx, dy = f.cy - robot.cy;
  const float u = dx * robot.ux + dy * robot.uy, w = -dx * robot.uy + dy * robot.ux;
  const float cu = std::clamp(u, -robot.half_length, robot.half_length);
  const float cw = std::clamp(w, -robot.half_width, robot.half_width);
  const float eu = u - cu, ew = w - cw;
  return eu * eu + ew * ew <= f.radius * f.radius;
}

}  // namespace ge::hal::sim
