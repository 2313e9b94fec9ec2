#include "hal/sim/world_file.hpp"

#include "host/core/did_you_mean.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <initializer_list>
#include <map>
#include <span>
#include <sstream>
#include <utility>
#include <vector>

#include "hal/sim/default_world_yaml.hpp"

namespace ge::hal::sim {

namespace {

using Keys = std::vector<std::string_view>;

std::string join(std::span<const std::string_view> names) {
  std::string t;
  for (std::string_view n : names) {
    if (!t.empty()) t += ", ";
    t += n;
  }
  return t;
}

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

using core::did_you_mean;

std::string kind_of(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Sequence: return "a list";
    case YAML::NodeType::Map: return "a mapping";
    case YAML::NodeType::Scalar: return "'" + n.Scalar() + "'";
    default: return "nothing";
  }
}

class Ctx {
 public:
  explicit Ctx(std::string_view source) : source_(source) {}
  [[noreturn]] void fail(const YAML::Mark& m, const std::string& msg) const {
    std::string t = source_;
    if (!m.is_null()) t += ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1);
    throw WorldError(t + ": " + msg);
  }

 private:
  std::string source_;
};

// One YAML mapping: rejects a non-mapping, duplicate and unknown keys on construction, then
// reads typed, range-checked values.
class Map {
 public:
  Map(const Ctx& ctx, const YAML::Node& node, std::string path, YAML::Mark where, Keys allowed)
      : ctx_(ctx),
        node_(node),
        path_(std::move(path)),
        where_(where),
        allowed_(std::move(allowed)) {
    if (!node.IsDefined() || node.IsNull()) return;
    if (!node.IsMap()) {
      ctx_.fail(node.Mark(), (path_.empty() ? std::string("the world file") : path_) +
                                 ": expected a mapping of keys (" + join(allowed_) + "), found " +
                                 kind_of(node));
    }
    for (auto it = node.begin(); it != node.end(); ++it) {
      const std::string key = it->first.Scalar();
      for (const auto& [k, v] : entries_) {
        if (k == key)
          ctx_.fail(it->first.Mark(), "key '" + full(key) + "' appears twice; keep one");
      }
      if (std::find(allowed_.begin(), allowed_.end(), key) == allowed_.end()) {
        ctx_.fail(it->first.Mark(),
                  "unknown key '" + key + "' in " +
                      (path_.empty() ? std::string("the world file") : "'" + path_ + "'") +
                      " (allowed: " + join(allowed_) + ")" + did_you_mean(key, allowed_));
      }
      entries_.emplace_back(key, std::make_pair(it->first, it->second));
    }
  }

  [[nodiscard]] const std::string& path() const { return path_; }
  [[nodiscard]] YAML::Mark where() const { return where_; }
  [[nodiscard]] std::vector<std::string> present() const {
    std::vector<std::string> keys;
    for (const auto& e : entries_) keys.push_back(e.first);
    return keys;
  }
  [[nodiscard]] YAML::Mark mark_of(std::string_view key) const {
    const auto* e = find(key);
    return e == nullptr ? where_ : e->first.Mark();
  }

  void real(std::string_view key, double& out, double lo, double hi, bool required = false,
            bool lo_open = false) const {
    const auto* e = get(key, required, describe(lo, hi, lo_open));
    if (e == nullptr) return;
    out = parse_real(e->second, full(key), lo, hi, lo_open);
  }
  template <class Int>
  void whole(std::string_view key, Int& out, double lo, double hi) const {
    const std::string rule = "a whole number from " + number(lo) + " to " + number(hi);
    const auto* e = get(key, false, rule);
    if (e == nullptr) return;
    const std::string text = scalar(e->second, full(key), rule);
    std::uint64_t v = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
    if (ec != std::errc() || end != text.data() + text.size() || static_cast<double>(v) < lo ||
        static_cast<double>(v) > hi) {
      ctx_.fail(e->second.Mark(), full(key) + ": " + text + " is not allowed: must be " + rule);
    }
    out = static_cast<Int>(v);
  }
  void flag(std::string_view key, bool& out) const {
    const auto* e = get(key, false, "true or false");
    if (e == nullptr) return;
    const std::string text = scalar(e->second, full(key), "true or false");
    if (text == "true") {
      out = true;
    } else if (text == "false") {
      out = false;
    } else {
      ctx_.fail(e->second.Mark(),
                full(key) + ": " + text + " is not allowed: must be true or false");
    }
  }
  void text(std::string_view key, std::string& out, bool required = false) const {
    const auto* e = get(key, required, "text");
    if (e == nullptr) return;
    if (!e->second.IsScalar()) {
      ctx_.fail(e->second.Mark(), full(key) + ": expected text, found " + kind_of(e->second));
    }
    out = e->second.Scalar();
  }
  // One of names (in enum order); returns the index.
  template <class Enum>
  void choice(std::string_view key, Enum& out, std::span<const std::string_view> names,
              bool required = false) const {
    const std::string rule = "one of: " + join(names);
    const auto* e = get(key, required, rule);
    if (e == nullptr) return;
    const std::string t = scalar(e->second, full(key), rule);
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (names[i] == t) {
        out = static_cast<Enum>(i);
        return;
      }
    }
    ctx_.fail(e->second.Mark(),
              full(key) + ": '" + t + "' is not allowed: must be " + rule + did_you_mean(t, names));
  }
  void colour(std::string_view key, Rgb& out) const {
    const std::string rule = "a list of 3 whole numbers [r, g, b], each from 0 to 255";
    const auto* e = get(key, false, rule);
    if (e == nullptr) return;
    const YAML::Node& n = e->second;
    if (!n.IsSequence() || n.size() != 3) {
      ctx_.fail(n.Mark(), full(key) + ": expected " + rule + ", found " + kind_of(n));
    }
    std::uint8_t c[3];
    for (std::size_t i = 0; i < 3; ++i) {
      const std::string p = full(key) + "[" + std::to_string(i) + "]";
      const std::string t = scalar(n[i], p, rule);
      int v = -1;
      const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
      if (ec != std::errc() || end != t.data() + t.size() || v < 0 || v > 255) {
        ctx_.fail(n[i].Mark(),
                  p + ": " + t + " is not allowed: must be a whole number from 0 to 255");
      }
      c[i] = static_cast<std::uint8_t>(v);
    }
    out = {c[0], c[1], c[2]};
  }
  [[nodiscard]] Map sub(std::string_view key, Keys allowed) const {
    const auto* e = find(key);
    if (e == nullptr) return Map(ctx_, YAML::Node(), full(key), where_, std::move(allowed));
    return Map(ctx_, e->second, full(key), e->first.Mark(), std::move(allowed));
  }
  // Elements of a list (absent: none), each as a mapping with these keys.
  [[nodiscard]] std::vector<Map> list(std::string_view key, Keys allowed, std::size_t max) const {
    std::vector<Map> out;
    const auto* e = find(key);
    if (e == nullptr || e->second.IsNull()) return out;
    if (!e->second.IsSequence()) {
      ctx_.fail(e->second.Mark(), full(key) + ": expected a list, found " + kind_of(e->second));
    }
    if (e->second.size() > max) {
      ctx_.fail(e->second.Mark(), full(key) + ": " + std::to_string(e->second.size()) +
                                      " items is not allowed: at most " + std::to_string(max));
    }
    for (std::size_t i = 0; i < e->second.size(); ++i) {
      const YAML::Node item = e->second[i];
      out.emplace_back(ctx_, item, full(key) + "[" + std::to_string(i) + "]", item.Mark(), allowed);
    }
    return out;
  }
  [[nodiscard]] bool has(std::string_view key) const { return find(key) != nullptr; }
  void require(std::string_view key, const std::string& rule) const { (void)get(key, true, rule); }
  [[noreturn]] void fail_key(std::string_view key, const std::string& msg) const {
    ctx_.fail(mark_of(key), full(key) + ": " + msg);
  }
  [[noreturn]] void fail_here(const std::string& msg) const {
    ctx_.fail(where_, path_ + ": " + msg);
  }

 private:
  using Entry = std::pair<std::string, std::pair<YAML::Node, YAML::Node>>;

  [[nodiscard]] std::string full(std::string_view key) const {
    return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
  }
  [[nodiscard]] const std::pair<YAML::Node, YAML::Node>* find(std::string_view key) const {
    for (const auto& e : entries_) {
      if (e.first == key) return &e.second;
    }
    return nullptr;
  }
  [[nodiscard]] const std::pair<YAML::Node, YAML::Node>* get(std::string_view key, bool required,
                                                             const std::string& rule) const {
    const auto* e = find(key);
    if (e == nullptr && required)
      ctx_.fail(where_, "missing key '" + full(key) + "' (" + rule + ")");
    return e;
  }
  [[nodiscard]] std::string scalar(const YAML::Node& n, const std::string& path,
                                   const std::string& rule) const {
    if (n.IsNull()) ctx_.fail(n.Mark(), path + " has no value; must be " + rule);
    if (!n.IsScalar()) ctx_.fail(n.Mark(), path + ": expected " + rule + ", found " + kind_of(n));
    if (n.Tag() == "!") {
      ctx_.fail(n.Mark(),
                path + ": \"" + n.Scalar() + "\" is quoted, which makes it text; must be " + rule);
    }
    return n.Scalar();
  }
  static std::string describe(double lo, double hi, bool lo_open) {
    return lo_open ? "a number greater than " + number(lo) + " and at most " + number(hi)
                   : "a number from " + number(lo) + " to " + number(hi);
  }
  double parse_real(const YAML::Node& n, const std::string& path, double lo, double hi,
                    bool lo_open) const {
    const std::string rule = describe(lo, hi, lo_open);
    const std::string t = scalar(n, path, rule);
    double v = 0;
    const char* begin = t.data() + (t.size() > 1 && t[0] == '+' ? 1 : 0);
    const auto [end, ec] = std::from_chars(begin, t.data() + t.size(), v);
    if (ec != std::errc() || end != t.data() + t.size() || !std::isfinite(v)) {
      ctx_.fail(n.Mark(), path + ": '" + t + "' is not a number; must be " + rule);
    }
    if ((lo_open ? v <= lo : v < lo) || v > hi) {
      ctx_.fail(n.Mark(), path + ": " + t + " is not allowed: must be " + rule);
    }
    return v;
  }

  const Ctx& ctx_;
  YAML::Node node_;
  std::string path_;
  YAML::Mark where_;
  Keys allowed_;
  std::vector<Entry> entries_;
};

constexpr std::string_view kTextureNames[] = {"uniform", "parquet", "carpet", "tiles"};
constexpr std::string_view kPatchNames[] = {"tape", "paper", "specular", "covering"};
constexpr std::string_view kObstacleNames[] = {"box",  "cylinder", "wall",  "chair", "desk",
                                               "rock", "step",     "slope", "ditch", "ball"};
constexpr double kMaxCoord = 100000.0, kMaxSize = 100000.0, kMaxHeight = 10000.0;
constexpr std::size_t kMaxItems = 1000;

const Keys kMaterialKeys = {"texture", "colour", "colour2", "scale_mm", "contrast"};

void read_material(const Map& m, FloorMaterial& f) {
  m.choice("texture", f.texture, kTextureNames);
  m.colour("colour", f.colour);
  m.colour("colour2", f.colour2);
  m.real("scale_mm", f.scale_mm, 0.5, 5000, false, false);
  m.real("contrast", f.contrast, 0, 1);
}

// The keys each obstacle kind takes beyond the common ones, and which are required.
struct KindKeys {
  Keys keys;
  Keys required;
};
KindKeys keys_of(ObstacleKind k) {
  switch (k) {
    case ObstacleKind::kBox:
    case ObstacleKind::kStep:
    case ObstacleKind::kSlope:
      return {{"length_mm", "width_mm", "height_mm"}, {"length_mm", "width_mm", "height_mm"}};
    case ObstacleKind::kWall:
      return {{"length_mm", "width_mm", "height_mm"}, {"length_mm", "height_mm"}};
    case ObstacleKind::kChair:
    case ObstacleKind::kDesk: return {{"length_mm", "width_mm", "height_mm"}, {}};
    case ObstacleKind::kCylinder:
    case ObstacleKind::kRock: return {{"radius_mm", "height_mm"}, {"radius_mm", "height_mm"}};
    case ObstacleKind::kDitch:
      return {{"length_mm", "width_mm", "depth_mm"}, {"length_mm", "width_mm", "depth_mm"}};
    case ObstacleKind::kBall:
      return {{"radius_mm", "to_x_mm", "to_y_mm", "speed_mm_s"}, {"radius_mm"}};
  }
  return {};
}

Obstacle read_obstacle(const Map& m, std::size_t index) {
  Obstacle o;
  m.choice("kind", o.kind, kObstacleNames, true);
  const KindKeys kk = keys_of(o.kind);
  const Keys common = {"kind", "name", "x_mm", "y_mm", "yaw_deg", "colour", "floor_coloured"};
  for (const std::string& key : m.present()) {
    const bool ok = std::find(common.begin(), common.end(), key) != common.end() ||
                    std::find(kk.keys.begin(), kk.keys.end(), key) != kk.keys.end();
    if (!ok) {
      m.fail_key(key, "does not apply to a " + std::string(to_string(o.kind)) +
                          " (its keys: " + join(common) + ", " + join(kk.keys) + ")");
    }
  }
  for (std::string_view key : kk.required) {
    m.require(key, "a " + std::string(to_string(o.kind)) + " needs " + join(kk.required));
  }
  // Defaults that depend on the kind (the struct's are a generic box).
  if (o.kind == ObstacleKind::kWall) o.width_mm = 100;
  if (o.kind == ObstacleKind::kChair) o = Obstacle{o.kind, {}, 0, 0, 0, 450, 450, 900};
  if (o.kind == ObstacleKind::kDesk) o = Obstacle{o.kind, {}, 0, 0, 0, 1200, 700, 750};
  if (o.kind == ObstacleKind::kDitch) o.colour = {80, 62, 45};
  o.name = std::string(to_string(o.kind)) + std::to_string(index);
  m.text("name", o.name);
  m.real("x_mm", o.x_mm, -kMaxCoord, kMaxCoord);
  m.real("y_mm", o.y_mm, -kMaxCoord, kMaxCoord);
  m.real("yaw_deg", o.yaw_deg, -360, 360);
  m.colour("colour", o.colour);
  m.flag("floor_coloured", o.floor_coloured);
  m.real("length_mm", o.length_mm, 0, kMaxSize, false, true);
  m.real("width_mm", o.width_mm, 0, kMaxSize, false, true);
  m.real("height_mm", o.height_mm, 0, kMaxHeight, false, true);
  m.real("radius_mm", o.radius_mm, 0, 5000, false, true);
  m.real("depth_mm", o.depth_mm, 0, 5000, false, true);
  o.to_x_mm = o.x_mm;
  o.to_y_mm = o.y_mm;
  m.real("to_x_mm", o.to_x_mm, -kMaxCoord, kMaxCoord);
  m.real("to_y_mm", o.to_y_mm, -kMaxCoord, kMaxCoord);
  m.real("speed_mm_s", o.speed_mm_s, 0, 10000);
  if (o.kind == ObstacleKind::kRock && o.height_mm > 2 * o.radius_mm) {
    m.fail_key("height_mm", number(o.height_mm) +
                                " is not allowed: a rock is a sphere cap, at most " +
                                "2 * radius_mm (" + number(2 * o.radius_mm) + ") high");
  }
  return o;
}

World read_world(const Ctx& ctx, const YAML::Node& root, const BaseModel& robot) {
  const Map top(ctx, root, "", root.Mark(),
                {"world", "floor", "patches", "obstacles", "lighting", "camera", "sonar", "imu",
                 "base", "robot_start", "path", "goal", "joystick"});
  World w;
  {
    const Map m = top.sub(
        "world", {"name", "description", "seed", "duration_s", "view_range_mm", "background"});
    m.text("name", w.name, true);
    m.text("description", w.description);
    m.whole("seed", w.seed, 0, 9.0e18);
    m.real("duration_s", w.duration_s, 0, 3600, false, true);
    m.real("view_range_mm", w.view_range_mm, 1000, 1.0e6);
    m.colour("background", w.background);
  }
  read_material(top.sub("floor", kMaterialKeys), w.floor);
  for (const Map& m : top.list("patches",
                               {"kind", "x_mm", "y_mm", "length_mm", "width_mm", "yaw_deg",
                                "colour", "material", "gloss"},
                               kMaxItems)) {
    FloorPatch p;
    m.choice("kind", p.kind, kPatchNames, true);
    if (p.kind == PatchKind::kPaper) p.colour = {236, 236, 230};
    p.material = w.floor;
    m.real("x_mm", p.x_mm, -kMaxCoord, kMaxCoord);
    m.real("y_mm", p.y_mm, -kMaxCoord, kMaxCoord);
    m.real("length_mm", p.length_mm, 0, kMaxSize, true, true);
    m.real("width_mm", p.width_mm, 0, kMaxSize, true, true);
    m.real("yaw_deg", p.yaw_deg, -360, 360);
    m.colour("colour", p.colour);
    read_material(m.sub("material", kMaterialKeys), p.material);
    m.real("gloss", p.gloss, 0, 1);
    w.patches.push_back(p);
  }
  std::vector<YAML::Mark> obstacle_marks;
  {
    Keys all = {"kind",      "name",           "x_mm",      "y_mm",     "yaw_deg",
                "colour",    "floor_coloured", "length_mm", "width_mm", "height_mm",
                "radius_mm", "depth_mm",       "to_x_mm",   "to_y_mm",  "speed_mm_s"};
    const std::vector<Map> items = top.list("obstacles", all, kMaxItems);
    for (std::size_t i = 0; i < items.size(); ++i) {
      w.obstacles.push_back(read_obstacle(items[i], i));
      obstacle_marks.push_back(items[i].where());
    }
  }
  {
    const Map m =
        top.sub("lighting", {"brightness", "gradient_x_per_m", "gradient_y_per_m", "changes",
                             "auto_exposure", "exposure_time_constant_s", "target_luma",
                             "white_balance_drift", "white_balance_period_s"});
    m.real("brightness", w.lighting.brightness, 0, 10, false, true);
    m.real("gradient_x_per_m", w.lighting.gradient_x_per_m, -1, 1);
    m.real("gradient_y_per_m", w.lighting.gradient_y_per_m, -1, 1);
    double last = -1;
    for (const Map& c : m.list("changes", {"at_s", "brightness"}, kMaxItems)) {
      LightChange lc;
      c.real("at_s", lc.at_s, 0, 3600, true);
      c.real("brightness", lc.brightness, 0, 10, true, true);
      if (lc.at_s < last)
        c.fail_key("at_s", number(lc.at_s) + " is not allowed: changes must be in time order");
      last = lc.at_s;
      w.lighting.changes.push_back(lc);
    }
    m.flag("auto_exposure", w.lighting.auto_exposure);
    m.real("exposure_time_constant_s", w.lighting.exposure_time_constant_s, 0, 600, false, true);
    m.real("target_luma", w.lighting.target_luma, 16, 235);
    m.real("white_balance_drift", w.lighting.white_balance_drift, 0, 0.5);
    m.real("white_balance_period_s", w.lighting.white_balance_period_s, 0, 3600, false, true);
  }
  {
    const Map m = top.sub("camera", {"noise", "motion_blur", "exposure_ms"});
    m.real("noise", w.camera.noise, 0, 50);
    m.flag("motion_blur", w.camera.motion_blur);
    m.real("exposure_ms", w.camera.exposure_ms, 0, 1000, false, true);
  }
  {
    const Map m = top.sub("sonar", {"noise_mm", "dropout", "period_ms"});
    m.real("noise_mm", w.sonar.noise_mm, 0, 1000);
    m.real("dropout", w.sonar.dropout, 0, 1);
    m.real("period_ms", w.sonar.period_ms, 1, 1000);
  }
  {
    const Map m = top.sub("imu", {"gyro_noise_mrad_s", "gyro_bias_mrad_s", "accel_noise_mm_s2",
                                  "accel_bias_mm_s2", "attitude_noise_mrad"});
    m.real("gyro_noise_mrad_s", w.imu.gyro_noise_mrad_s, 0, 10000);
    m.real("gyro_bias_mrad_s", w.imu.gyro_bias_mrad_s, 0, 10000);
    m.real("accel_noise_mm_s2", w.imu.accel_noise_mm_s2, 0, 100000);
    m.real("accel_bias_mm_s2", w.imu.accel_bias_mm_s2, 0, 100000);
    m.real("attitude_noise_mrad", w.imu.attitude_noise_mrad, 0, 10000);
  }
  {
    const Map m = top.sub("base", {"slip_left", "slip_right", "encoder_noise", "counts_per_m"});
    m.real("slip_left", w.base.slip_left, 0, 0.9);
    m.real("slip_right", w.base.slip_right, 0, 0.9);
    m.real("encoder_noise", w.base.encoder_noise, 0, 0.5);
    m.real("counts_per_m", w.base.counts_per_m, 1, 1.0e7);
  }
  {
    const Map m = top.sub("robot_start", {"x_mm", "y_mm", "yaw_deg"});
    m.real("x_mm", w.start.x_mm, -kMaxCoord, kMaxCoord);
    m.real("y_mm", w.start.y_mm, -kMaxCoord, kMaxCoord);
    m.real("yaw_deg", w.start.yaw_deg, -360, 360);
  }
  for (const Map& m : top.list("path", {"left_mm_s", "right_mm_s", "duration_s"}, kMaxItems)) {
    PathSegment s;
    m.real("left_mm_s", s.left_mm_s, -5000, 5000, true);
    m.real("right_mm_s", s.right_mm_s, -5000, 5000, true);
    m.real("duration_s", s.duration_s, 0, 3600, true, true);
    w.path.push_back(s);
  }
  if (top.has("goal")) {
    const Map m = top.sub("goal", {"x_mm", "y_mm"});
    Goal g;
    m.real("x_mm", g.x_mm, -kMaxCoord, kMaxCoord, true);
    m.real("y_mm", g.y_mm, -kMaxCoord, kMaxCoord, true);
    w.goal = g;
  }
  for (const Map& m : top.list("joystick", {"jx", "jy", "duration_s"}, kMaxItems)) {
    JoystickStep s;
    m.real("jx", s.jx, -1, 1);
    m.real("jy", s.jy, -1, 1);
    m.real("duration_s", s.duration_s, 0, 3600, true, true);
    w.joystick.push_back(s);
  }
  if (w.goal && !w.joystick.empty()) {
    top.fail_key("joystick",
                 "a world drives either to a goal or by a joystick script, not both: remove "
                 "'goal' or 'joystick'");
  }

  // An obstacle on the robot's start footprint would be a collision before the first frame.
  core::ManualClock clock;
  const SimWorld probe(w, robot, clock);
  std::uint16_t hit = 0;
  if (probe.collides(w.start.x_mm, w.start.y_mm, w.start.yaw_deg * 3.14159265358979 / 180.0,
                     &hit)) {
    const Obstacle& o = w.obstacles[hit];
    ctx.fail(obstacle_marks[hit],
             "obstacles[" + std::to_string(hit) + "] (" + to_string(o.kind) + " '" + o.name +
                 "' at x " + number(o.x_mm) + ", y " + number(o.y_mm) +
                 ") is not allowed: it overlaps the robot's start footprint (" +
                 number(robot.length_mm) + " x " + number(robot.width_mm) +
                 " mm at robot_start x " + number(w.start.x_mm) + ", y " + number(w.start.y_mm) +
                 ", yaw " + number(w.start.yaw_deg) + "); move the obstacle or robot_start");
  }
  return w;
}

}  // namespace

namespace {

// world_yaml()'s pieces: numbers shortest-exact (std::to_chars, read back by from_chars),
// text double-quoted with YAML's escapes.
std::string exact(double v) {
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return ec == std::errc() ? std::string(buf, end) : number(v);
}

std::string quoted(std::string_view t) {
  std::string q = "\"";
  for (const char c : t) {
    if (c == '"' || c == '\\') {
      q += '\\';
      q += c;
    } else if (c == '\n') {
      q += "\\n";
    } else {
      q += c;
    }
  }
  return q + "\"";
}

std::string rgb(const Rgb& c) {
  return "[" + std::to_string(c.r) + ", " + std::to_string(c.g) + ", " + std::to_string(c.b) + "]";
}

// "{ k: v, ... }" from key/value pairs, values already formatted.
std::string flow(std::initializer_list<std::pair<std::string_view, std::string>> items) {
  std::string t = "{ ";
  bool first = true;
  for (const auto& [k, v] : items) {
    if (!first) t += ", ";
    first = false;
    t += std::string(k) + ": " + v;
  }
  return t + " }";
}

std::string material_flow(const FloorMaterial& f) {
  return flow({{"texture", std::string(kTextureNames[static_cast<int>(f.texture)])},
               {"colour", rgb(f.colour)},
               {"colour2", rgb(f.colour2)},
               {"scale_mm", exact(f.scale_mm)},
               {"contrast", exact(f.contrast)}});
}

std::string obstacle_flow(const Obstacle& o) {
  std::string t = "{ kind: " + std::string(kObstacleNames[static_cast<int>(o.kind)]) +
                  ", name: " + quoted(o.name) + ", x_mm: " + exact(o.x_mm) +
                  ", y_mm: " + exact(o.y_mm) + ", yaw_deg: " + exact(o.yaw_deg) +
                  ", colour: " + rgb(o.colour) +
                  ", floor_coloured: " + (o.floor_coloured ? "true" : "false");
  for (std::string_view key : keys_of(o.kind).keys) {
    const double v = key == "length_mm"   ? o.length_mm
                     : key == "width_mm"  ? o.width_mm
                     : key == "height_mm" ? o.height_mm
                     : key == "radius_mm" ? o.radius_mm
                     : key == "depth_mm"  ? o.depth_mm
                     : key == "to_x_mm"   ? o.to_x_mm
                     : key == "to_y_mm"   ? o.to_y_mm
                                          : o.speed_mm_s;
    t += ", " + std::string(key) + ": " + exact(v);
  }
  return t + " }";
}

}  // namespace

std::string world_yaml(const World& w) {
  std::string y =
      "# Written by groundeye (hal/sim world_yaml()); hal/sim/worlds/README.md shows every key.\n";
  y += "world:\n  name: " + quoted(w.name) + "\n  description: " + quoted(w.description) +
       "\n  seed: " + std::to_string(w.seed) + "\n  duration_s: " + exact(w.duration_s) +
       "\n  view_range_mm: " + exact(w.view_range_mm) + "\n  background: " + rgb(w.background) +
       "\n\nfloor: " + material_flow(w.floor) + "\n";
  if (!w.patches.empty()) {
    y += "\npatches:\n";
    for (const FloorPatch& p : w.patches) {
      y += "  - " +
           flow({{"kind", std::string(kPatchNames[static_cast<int>(p.kind)])},
                 {"x_mm", exact(p.x_mm)},
                 {"y_mm", exact(p.y_mm)},
                 {"length_mm", exact(p.length_mm)},
                 {"width_mm", exact(p.width_mm)},
                 {"yaw_deg", exact(p.yaw_deg)},
                 {"colour", rgb(p.colour)},
                 {"material", material_flow(p.material)},
                 {"gloss", exact(p.gloss)}}) +
           "\n";
    }
  }
  if (!w.obstacles.empty()) {
    y += "\nobstacles:\n";
    for (const Obstacle& o : w.obstacles) y += "  - " + obstacle_flow(o) + "\n";
  }
  const Lighting& l = w.lighting;
  y += "\nlighting:\n  brightness: " + exact(l.brightness) +
       "\n  gradient_x_per_m: " + exact(l.gradient_x_per_m) +
       "\n  gradient_y_per_m: " + exact(l.gradient_y_per_m) + "\n";
  if (!l.changes.empty()) {
    y += "  changes:\n";
    for (const LightChange& c : l.changes) {
      y += "    - " + flow({{"at_s", exact(c.at_s)}, {"brightness", exact(c.brightness)}}) + "\n";
    }
  }
  y += std::string("  auto_exposure: ") + (l.auto_exposure ? "true" : "false") +
       "\n  exposure_time_constant_s: " + exact(l.exposure_time_constant_s) +
       "\n  target_luma: " + exact(l.target_luma) +
       "\n  white_balance_drift: " + exact(l.white_balance_drift) +
       "\n  white_balance_period_s: " + exact(l.white_balance_period_s) + "\n";
  y += "\ncamera: " +
       flow({{"noise", exact(w.camera.noise)},
             {"motion_blur", w.camera.motion_blur ? "true" : "false"},
             {"exposure_ms", exact(w.camera.exposure_ms)}}) +
       "\nsonar: " +
       flow({{"noise_mm", exact(w.sonar.noise_mm)},
             {"dropout", exact(w.sonar.dropout)},
             {"period_ms", exact(w.sonar.period_ms)}}) +
       "\nimu: " +
       flow({{"gyro_noise_mrad_s", exact(w.imu.gyro_noise_mrad_s)},
             {"gyro_bias_mrad_s", exact(w.imu.gyro_bias_mrad_s)},
             {"accel_noise_mm_s2", exact(w.imu.accel_noise_mm_s2)},
             {"accel_bias_mm_s2", exact(w.imu.accel_bias_mm_s2)},
             {"attitude_noise_mrad", exact(w.imu.attitude_noise_mrad)}}) +
       "\nbase: " +
       flow({{"slip_left", exact(w.base.slip_left)},
             {"slip_right", exact(w.base.slip_right)},
             {"encoder_noise", exact(w.base.encoder_noise)},
             {"counts_per_m", exact(w.base.counts_per_m)}}) +
       "\n\nrobot_start: " +
       flow({{"x_mm", exact(w.start.x_mm)},
             {"y_mm", exact(w.start.y_mm)},
             {"yaw_deg", exact(w.start.yaw_deg)}}) +
       "\n";
  if (!w.path.empty()) {
    y += "\npath:\n";
    for (const PathSegment& s : w.path) {
      y += "  - " +
           flow({{"left_mm_s", exact(s.left_mm_s)},
                 {"right_mm_s", exact(s.right_mm_s)},
                 {"duration_s", exact(s.duration_s)}}) +
           "\n";
    }
  }
  if (w.goal) {
    y += "\ngoal: " + flow({{"x_mm", exact(w.goal->x_mm)}, {"y_mm", exact(w.goal->y_mm)}}) + "\n";
  }
  if (!w.joystick.empty()) {
    y += "\njoystick:\n";
    for (const JoystickStep& s : w.joystick) {
      y += "  - " +
           flow({{"jx", exact(s.jx)}, {"jy", exact(s.jy)}, {"duration_s", exact(s.duration_s)}}) +
           "\n";
    }
  }
  return y;
}

World load_world_string(std::string_view yaml, std::string_view source_name,
                        const BaseModel& robot) {
  const Ctx ctx(source_name);
  YAML::Node root;
  try {
    root = YAML::Load(std::string(yaml));
  } catch (const YAML::Exception& e) {
    ctx.fail(e.mark, "YAML syntax error: " + e.msg +
                         " (check the indentation, and that a space follows each ':')");
  }
  if (!root.IsDefined() || root.IsNull()) {
    ctx.fail(YAML::Mark::null_mark(),
             "the world file is empty; it needs at least world.name "
             "(copy hal/sim/worlds/default.yaml to start)");
  }
  return read_world(ctx, root, robot);
}

World load_world_file(const std::string& path, const BaseModel& robot) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw WorldError(path + ": cannot open the world file: " + std::strerror(errno) +
                     " (scenario worlds are in hal/sim/worlds/)");
  }
  std::ostringstream text;
  text << in.rdbuf();
  return load_world_string(text.str(), path, robot);
}

std::string_view default_world_yaml() noexcept {
  return generated::kDefaultWorldYaml;
}

World default_world(const BaseModel& robot) {
  return load_world_string(default_world_yaml(), kDefaultWorldSource, robot);
}

}  // namespace ge::hal::sim
