#include "hal/sim/random_world.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "hal/sim/rng.hpp"
#include "hal/sim/sim_world.hpp"

namespace ge::hal::sim {

namespace {

std::uint8_t channel(double v) {
  return static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
}

Rgb random_colour(Rng& rng, double lo, double hi) {
  return {channel(rng.uniform(lo, hi)), channel(rng.uniform(lo, hi)), channel(rng.uniform(lo, hi))};
}

Rgb scaled(const Rgb& c, double f) {
  return {channel(c.r * f), channel(c.g * f), channel(c.b * f)};
}

FloorMaterial random_material(Rng& rng) {
  FloorMaterial m;
  m.texture = static_cast<Texture>(rng.below(4));
  // Floors: browns, greys, muted colours; a tone and a darker second tone.
  const double v = rng.uniform(70, 190);
  m.colour = {channel(v * rng.uniform(0.8, 1.25)), channel(v * rng.uniform(0.75, 1.1)),
              channel(v * rng.uniform(0.55, 1.0))};
  m.colour2 = scaled(m.colour, rng.uniform(0.55, 0.85));
  switch (m.texture) {
    case Texture::kUniform: m.scale_mm = 100; break;
    case Texture::kParquet: m.scale_mm = rng.uniform(70, 140); break;
    case Texture::kCarpet: m.scale_mm = rng.uniform(5, 20); break;
    case Texture::kTiles: m.scale_mm = rng.uniform(200, 500); break;
  }
  m.contrast = rng.uniform(0.05, 0.3);
  return m;
}

// How close the scripted view path may bring the footprint to an obstacle.
constexpr double kViewClearanceMm = 100.0;

// Whether driving w.path up to and including segment `last` keeps the robot's footprint
// kViewClearanceMm clear of every obstacle (the same physics and slip the run will have).
bool path_clear(const World& w, const BaseModel& robot, std::size_t last) {
  World probe = w;
  probe.path.resize(last + 1);
  double end_s = 0;
  for (const PathSegment& s : probe.path) end_s += s.duration_s;
  core::ManualClock clock;
  SimWorld sim(probe, robot, clock);
  constexpr core::Nanos kStepNs = 20 * core::kNanosPerMilli;
  while (sim.time_s() < end_s) {
    double l = 0, r = 0;
    path_command(probe.path, sim.time_s(), l, r);
    sim.command_tracks(l, r);
    sim.step(kStepNs);
    const BaseState& b = sim.base();
    if (sim.collides(b.x_mm, b.y_mm, b.yaw_rad, nullptr, kViewClearanceMm)) return false;
  }
  return true;
}

// The scripted view path never drives the robot into an obstacle: that would score views of
// a box face against the lens and count a collision no planner made. A driving segment that
// would is turned into a turn on the spot at the same track speed (no random draw, so the
// other trials of the seed stay as they were).
void keep_view_path_clear(World& w, const BaseModel& robot) {
  for (std::size_t k = 0; k < w.path.size(); ++k) {
    PathSegment& s = w.path[k];
    if (s.left_mm_s != s.right_mm_s || path_clear(w, robot, k)) continue;
    s.left_mm_s = -s.right_mm_s;
  }
}

}  // namespace

World random_world(std::uint64_t seed, std::uint32_t trial, const BaseModel& robot,
                   const TrialOptions& options) {
  Rng rng = make_rng(seed, Stream::kRandomWorld, trial);
  World w;
  w.name = "random-" + std::to_string(seed) + "-" + std::to_string(trial);
  w.description =
      "random room, trial " + std::to_string(trial) + " of seed " + std::to_string(seed);
  w.seed = seed * 1000003ull + trial;
  w.duration_s = options.views * options.view_interval_s;
  const double lx = rng.uniform(4000, 8000), ly = rng.uniform(3000, 6000);
  w.floor = random_material(rng);
  w.start = {rng.uniform(-lx / 2 + 700, -lx / 4), rng.uniform(-ly / 4, ly / 4),
             rng.uniform(-40, 40)};

  // Walls.
  const double wall_h = rng.uniform(1200, 2500);
  const Rgb wall = random_colour(rng, 150, 235);
  auto add_wall = [&](double x, double y, double len, double yaw) {
    Obstacle o;
    o.kind = ObstacleKind::kWall;
    o.name = "wall" + std::to_string(w.obstacles.size());
    o.x_mm = x;
    o.y_mm = y;
    o.length_mm = len;
    o.width_mm = 100;
    o.height_mm = wall_h;
    o.yaw_deg = yaw;
    o.colour = wall;
    w.obstacles.push_back(o);
  };
  add_wall(0, ly / 2 + 50, lx + 200, 0);
  add_wall(0, -ly / 2 - 50, lx + 200, 0);
  add_wall(lx / 2 + 50, 0, ly, 90);
  add_wall(-lx / 2 - 50, 0, ly, 90);

  // Flat anomalies, mostly in front of the robot where the camera sees them.
  const double yaw0 = w.start.yaw_deg * kDeg;
  auto ahead = [&](double near, double far, double& x, double& y) {
    const double d = rng.uniform(near, far), a = yaw0 + rng.uniform(-0.5, 0.5);
    x = std::clamp(w.start.x_mm + d * std::cos(a), -lx / 2 + 200, lx / 2 - 200);
    y = std::clamp(w.start.y_mm + d * std::sin(a), -ly / 2 + 200, ly / 2 - 200);
  };
  for (std::uint32_t i = 0, n = rng.below(4); i < n; ++i) {
    FloorPatch p;
    p.kind = PatchKind::kTape;
    ahead(600, 2500, p.x_mm, p.y_mm);
    p.length_mm = rng.uniform(600, 2000);
    p.width_mm = rng.uniform(25, 60);
    p.yaw_deg = rng.uniform(-90, 90);
    p.colour = rng.chance(0.6) ? Rgb{25, 25, 28} : random_colour(rng, 20, 230);
    w.patches.push_back(p);
  }
  for (std::uint32_t i = 0, n = rng.below(3); i < n; ++i) {
    FloorPatch p;
    p.kind = PatchKind::kPaper;
    ahead(500, 2500, p.x_mm, p.y_mm);
    p.length_mm = 297;
    p.width_mm = 210;
    p.yaw_deg = rng.uniform(-90, 90);
    p.colour = {236, 236, 230};
    w.patches.push_back(p);
  }
  if (rng.chance(0.3)) {
    FloorPatch p;
    p.kind = PatchKind::kSpecular;
    ahead(800, 2500, p.x_mm, p.y_mm);
    p.length_mm = rng.uniform(600, 1500);
    p.width_mm = rng.uniform(600, 1500);
    p.material = w.floor;
    p.gloss = rng.uniform(0.4, 0.9);
    w.patches.push_back(p);
  }
  if (rng.chance(0.3)) {  // Maier et al. VII.B: a different covering further on
    FloorPatch p;
    p.kind = PatchKind::kCovering;
    ahead(1500, 3000, p.x_mm, p.y_mm);
    p.length_mm = rng.uniform(1500, 3000);
    p.width_mm = rng.uniform(1500, 3000);
    p.yaw_deg = rng.uniform(-20, 20);
    p.material = random_material(rng);
    w.patches.push_back(p);
  }

  // Obstacles, clear of the start.
  const double robot_r = std::hypot(robot.length_mm, robot.width_mm) / 2 + 100;
  const std::uint32_t count = 3 + rng.below(5);
  for (std::uint32_t i = 0, tries = 0; i < count && tries < 200; ++tries) {
    Obstacle o;
    const double pick = rng.uniform();
    if (pick < 0.4) {
      o.kind = ObstacleKind::kBox;
      o.length_mm = rng.uniform(200, 700);
      o.width_mm = rng.uniform(200, 700);
      o.height_mm = rng.uniform(150, 800);
    } else if (pick < 0.6) {
      o.kind = ObstacleKind::kCylinder;
      o.radius_mm = rng.uniform(80, 250);
      o.height_mm = rng.uniform(200, 1000);
    } else if (pick < 0.75) {
      o.kind = ObstacleKind::kChair;
      o.length_mm = 450;
      o.width_mm = 450;
      o.height_mm = 900;
    } else if (pick < 0.85) {
      o.kind = ObstacleKind::kDesk;
      o.length_mm = rng.uniform(800, 1600);
      o.width_mm = rng.uniform(600, 800);
      o.height_mm = 750;
    } else {
      o.kind = ObstacleKind::kBox;  // coloured like the floor: the failure case
      o.length_mm = rng.uniform(250, 600);
      o.width_mm = rng.uniform(250, 600);
      o.height_mm = rng.uniform(150, 500);
      o.floor_coloured = true;
    }
    ahead(900, 3500, o.x_mm, o.y_mm);
    o.yaw_deg = rng.uniform(-90, 90);
    o.colour = random_colour(rng, 30, 230);
    const double r =
        o.kind == ObstacleKind::kCylinder ? o.radius_mm : std::hypot(o.length_mm, o.width_mm) / 2;
    if (std::hypot(o.x_mm - w.start.x_mm, o.y_mm - w.start.y_mm) < r + robot_r) continue;
    o.name = std::string(to_string(o.kind)) + std::to_string(w.obstacles.size());
    w.obstacles.push_back(o);
    ++i;
  }

  // Lighting.
  w.lighting.brightness = rng.uniform(0.7, 1.2);
  w.lighting.gradient_x_per_m = rng.uniform(-0.05, 0.05);
  w.lighting.gradient_y_per_m = rng.uniform(-0.05, 0.05);
  if (rng.chance(0.4)) {
    w.lighting.changes.push_back(
        {rng.uniform(0.2, 0.8) * w.duration_s, w.lighting.brightness * rng.uniform(0.5, 1.5)});
  }
  w.lighting.auto_exposure = rng.chance(0.2);
  if (rng.chance(0.2)) {
    w.lighting.white_balance_drift = 0.05;
    w.lighting.white_balance_period_s = w.duration_s * 2;
  }
  w.camera.noise = rng.uniform(1.0, 3.0);

  // A path of three one-third segments: drive or turn on the spot.
  const double seg = w.duration_s / 3;
  for (int i = 0; i < 3; ++i) {
    PathSegment s;
    s.duration_s = seg;
    if (rng.chance(0.5)) {
      s.left_mm_s = s.right_mm_s = rng.uniform(150, 300);
    } else {
      const double v = rng.uniform(80, 200) * (rng.chance(0.5) ? 1 : -1);
      s.left_mm_s = -v;
      s.right_mm_s = v;
    }
    w.path.push_back(s);
  }
  if (robot.kind == BaseKind::kTracked) {
    w.base.slip_left = rng.uniform(0.02, 0.1);
    w.base.slip_right = rng.uniform(0.02, 0.1);
  }
  keep_view_path_clear(w, robot);
  return w;
}

}  // namespace ge::hal::sim
