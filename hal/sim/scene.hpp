#pragma once
// The world compiled into geometry the renderer and the sonar can intersect analytically:
// convex prisms (boxes, walls, steps, chair and desk parts, wedges for slopes) as sets of
// half-spaces, vertical cylinders, spheres (rocks as caps sunk into the floor, the rolling
// ball), holes in the floor (ditches) and flat patches. Built once at start-up; set_time()
// moves the dynamic parts (the ball) without allocating.
//
// Coordinates: world frame in mm, float on the per-ray path (the range of a room, 20 m,
// keeps float error far below a millimetre).

#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "hal/sim/world.hpp"

namespace ge::hal::sim {

struct Vec3 {
  float x = 0.0f;
  float y = 0.0f;
  float z = 0.0f;
};
[[nodiscard]] constexpr Vec3 operator+(Vec3 a, Vec3 b) noexcept {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
[[nodiscard]] constexpr Vec3 operator-(Vec3 a, Vec3 b) noexcept {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
[[nodiscard]] constexpr Vec3 operator*(float s, Vec3 a) noexcept {
  return {s * a.x, s * a.y, s * a.z};
}
[[nodiscard]] constexpr float dot(Vec3 a, Vec3 b) noexcept {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}

// Ground-truth classes of the label image.
enum class Label : std::uint8_t { kNotVisible = 0, kFloor = 1, kObstacle = 2 };

struct Aabb {
  Vec3 lo;
  Vec3 hi;
};

// Half-space n.p <= d.
struct HalfSpace {
  Vec3 n;
  float d = 0.0f;
};

struct Primitive {
  enum class Kind : std::uint8_t { kConvex, kCylinder, kSphere };
  Kind kind = Kind::kConvex;
  std::uint8_t plane_count = 0;
  std::array<HalfSpace, 6> planes{};  // kConvex
  Vec3 centre;                        // cylinder: axis foot (z = z0); sphere: centre
  float radius = 0.0f;
  float z0 = 0.0f;  // cylinder bottom and top
  float z1 = 0.0f;
  Rgb colour;
  bool floor_coloured = false;
  std::uint16_t obstacle = 0;  // index into World::obstacles
  Aabb bounds;
  // Ball: rolls back and forth between from and to at speed_mm_s.
  bool moving = false;
  Vec3 from;
  Vec3 to;
  float speed_mm_s = 0.0f;
};

// A rectangle on the floor, centred, with its axes (ux, uy) along its length.
struct FloorRect {
  float cx = 0.0f;
  float cy = 0.0f;
  float ux = 1.0f;
  float uy = 0.0f;
  float half_length = 0.0f;
  float half_width = 0.0f;
  [[nodiscard]] bool contains(float x, float y) const noexcept {
    const float dx = x - cx, dy = y - cy;
    const float u = dx * ux + dy * uy, w = -dx * uy + dy * ux;
    return std::fabs(u) < half_length && std::fabs(w) < half_width;
  }
};

struct Hole {  // a ditch
  FloorRect rect;
  float depth_mm = 0.0f;
  Rgb colour;
  std::uint16_t obstacle = 0;
  Aabb bounds;
};

struct Patch {
  FloorRect rect;
  PatchKind kind = PatchKind::kTape;
  Rgb colour;
  FloorMaterial material;
  float gloss = 0.0f;
  Aabb bounds;
};

// 2D shape an obstacle occupies on the floor, for collisions with the robot's footprint.
struct Footprint {
  bool circle = false;
  FloorRect rect;                             // !circle
  float cx = 0.0f, cy = 0.0f, radius = 0.0f;  // circle
  float z0 = 0.0f;  // lowest point above the floor: parts higher than the robot pass over it
  std::uint16_t obstacle = 0;
  std::int32_t primitive = -1;  // the moving primitive it follows, -1 when static
};

// The footprint's axis-aligned bounding box: centre and half extents (mm).
struct FootprintBounds {
  double cx = 0.0, cy = 0.0, half_x = 0.0, half_y = 0.0;
};
[[nodiscard]] inline FootprintBounds bounds(const Footprint& f) noexcept {
  if (f.circle) return {f.cx, f.cy, f.radius, f.radius};
  const FloorRect& r = f.rect;
  const float ax = r.ux < 0 ? -r.ux : r.ux, ay = r.uy < 0 ? -r.uy : r.uy;
  return {r.cx, r.cy, ax * r.half_length + ay * r.half_width,
          ay * r.half_length + ax * r.half_width};
}

struct Hit {
  float t = 0.0f;  // ray parameter; with dir normalised to unit camera-z, the z-depth
  Vec3 normal;
  std::int32_t primitive = -1;  // -1: the floor (or a hole in it)
};

// Ray-primitive intersections. dir need not be normalised; hits at t <= 0 are misses.
// margin[i] = planes[i].d - dot(planes[i].n, origin), precomputed once per origin.
[[nodiscard]] inline bool intersect_convex(const Primitive& p, const float* margin, Vec3 dir,
                                           float& t_out, Vec3& normal) noexcept {
  float t_enter = 0.0f, t_exit = 3.0e38f;
  int face = -1;
  for (int i = 0; i < p.plane_count; ++i) {
    const float denom = dot(p.planes[i].n, dir);
    if (denom == 0.0f) {
      if (margin[i] < 0.0f) return false;
      continue;
    }
    const float t = margin[i] / denom;
    if (denom < 0.0f) {
      if (t > t_enter) {
        t_enter = t;
        face = i;
      }
    } else if (t < t_exit) {
      t_exit = t;
    }
    if (t_enter > t_exit) return false;
  }
  if (face < 0) return false;  // origin inside: not a visible surface
  t_out = t_enter;
  normal = p.planes[face].n;
  return true;
}

[[nodiscard]] inline bool intersect_cylinder(const Primitive& p, Vec3 origin, Vec3 dir,
                                             float& t_out, Vec3& normal) noexcept {
  const float ox = origin.x - p.centre.x, oy = origin.y - p.centre.y;
  const float a = dir.x * dir.x + dir.y * dir.y;
  if (a > 0.0f) {
    const float b = ox * dir.x + oy * dir.y;
    const float c = ox * ox + oy * oy - p.radius * p.radius;
    const float disc = b * b - a * c;
    if (disc < 0.0f) return false;
    const float t = (-b - std::sqrt(disc)) / a;
    if (t > 0.0f) {
      const float z = origin.z + t * dir.z;
      if (z >= p.z0 && z <= p.z1) {
        t_out = t;
        const float inv_r = 1.0f / p.radius;
        normal = {(ox + t * dir.x) * inv_r, (oy + t * dir.y) * inv_r, 0.0f};
        return true;
      }
    }
  }
  if (origin.z > p.z1 && dir.z < 0.0f) {  // the top cap, seen from above
    const float t = (p.z1 - origin.z) / dir.z;
    const float x = ox + t * dir.x, y = oy + t * dir.y;
    if (x * x + y * y <= p.radius * p.radius) {
      t_out = t;
      normal = {0.0f, 0.0f, 1.0f};
      return true;
    }
  }
  return false;
}

[[nodiscard]] inline bool intersect_sphere(const Primitive& p, Vec3 origin, Vec3 dir, float& t_out,
                                           Vec3& normal) noexcept {
  const Vec3 o = origin - p.centre;
  const float a = dot(dir, dir);
  const float b = dot(o, dir);
  const float c = dot(o, o) - p.radius * p.radius;
  const float disc = b * b - a * c;
  if (disc < 0.0f) return false;
  const float t = (-b - std::sqrt(disc)) / a;
  if (t <= 0.0f) return false;
  t_out = t;
  normal = (1.0f / p.radius) * (o + t * dir);
  return true;
}

// Where a ray that entered hole h through the floor at parameter t_floor leaves the hole
// volume (its walls or its bottom): the surface the camera sees inside the ditch.
[[nodiscard]] float hole_exit(const Hole& h, Vec3 origin, Vec3 dir, Vec3& normal) noexcept;

class Scene {
 public:
  // Start-up: compiles the world (allocates).
  explicit Scene(const World& world);

  [[nodiscard]] const World& world() const noexcept { return world_; }
  [[nodiscard]] const std::vector<Primitive>& primitives() const noexcept { return primitives_; }
  [[nodiscard]] const std::vector<Hole>& holes() const noexcept { return holes_; }
  [[nodiscard]] const std::vector<Patch>& patches() const noexcept { return patches_; }
  [[nodiscard]] const std::vector<Footprint>& footprints() const noexcept { return footprints_; }

  // Moves the dynamic primitives to time t_s. No allocation.
  void set_time(double t_s) noexcept;
  [[nodiscard]] double time_s() const noexcept { return time_s_; }

  // Nearest obstacle surface along a ray (floor and holes ignored: the sonar's view).
  // Returns false when nothing is hit within max_t.
  [[nodiscard]] bool cast_obstacles(Vec3 origin, Vec3 dir, float max_t, Hit& hit) const noexcept;

  // Colour of the floor (or a floor-coloured obstacle) material at (x, y), before lighting,
  // in 0..255 per channel.
  [[nodiscard]] Vec3 material_colour(const FloorMaterial& m, float x, float y) const noexcept;
  // The floor's colour at (x, y) with patches applied; view_dir (unnormalised) is needed for
  // specular patches.
  [[nodiscard]] Vec3 floor_colour(float x, float y, Vec3 view_dir,
                                  const std::uint16_t* patch_candidates,
                                  std::size_t patch_count) const noexcept;

 private:
  void add_box(const Obstacle& o, std::uint16_t index, float cx, float cy, float yaw_rad,
               float length, float width, float z0, float z1);
  void add_wedge(const Obstacle& o, std::uint16_t index);

  World world_;
  std::uint32_t texture_seed_ = 0;
  std::vector<Primitive> primitives_;
  std::vector<Hole> holes_;
  std::vector<Patch> patches_;
  std::vector<Footprint> footprints_;
  double time_s_ = 0.0;
};

// Footprint overlap tests for collisions: a rectangle (the robot) against a footprint.
[[nodiscard]] bool overlaps(const FloorRect& robot, const Footprint& f) noexcept;
[[nodiscard]] bool overlaps(const FloorRect& a, const FloorRect& b) noexcept;

[[nodiscard]] FloorRect make_rect(double cx, double cy, double yaw_rad, double length,
                                  double width) noexcept;

}  // namespace ge::hal::sim
