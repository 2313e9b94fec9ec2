#include "host/app/camera_file.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "host/core/did_you_mean.hpp"

namespace ge::app {
namespace {

constexpr std::string_view kKeys[] = {"image_width",          "image_height",
                                      "camera_name",          "camera_matrix",
                                      "distortion_model",     "distortion_coefficients",
                                      "rectification_matrix", "projection_matrix"};

constexpr const char* kHowToMake =
    "write it with `groundeye calibrate intrinsics` or ROS camera_calibration";

std::string number_text(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.12g", value);
  return buffer;
}

class Reader {
 public:
  explicit Reader(std::string_view source) : source_(source) {}

  [[noreturn]] void fail(const YAML::Mark& mark, const std::string& message) const {
    std::string text(source_);
    if (!mark.is_null()) {
      text += ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1);
    }
    throw ConfigError(text + ": " + message);
  }

  YAML::Node required(const YAML::Node& root, std::string_view key, const std::string& what) const {
    const YAML::Node node = root[std::string(key)];
    if (!node.IsDefined() || node.IsNull()) {
      fail(root.Mark(), "missing key '" + std::string(key) + "' (" + what + "); a camera file " +
                            "has the ROS camera_info layout: " + kHowToMake);
    }
    return node;
  }

  double number(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar()) fail(node.Mark(), key + ": expected a number");
    double value = 0;
    if (!YAML::convert<double>::decode(node, value) || !std::isfinite(value)) {
      fail(node.Mark(), key + ": '" + node.Scalar() + "' is not a finite number");
    }
    return value;
  }

  std::uint32_t dimension(const YAML::Node& root, std::string_view key) const {
    const YAML::Node node = required(root, key, "the image size in pixels the calibration is for");
    const double value = number(node, std::string(key));
    if (value < 1 || value > 8192 || value != std::floor(value)) {
      fail(node.Mark(), std::string(key) + ": " + node.Scalar() +
                            " is not allowed: must be a whole number of pixels from 1 to 8192");
    }
    return static_cast<std::uint32_t>(value);
  }

  // A {rows, cols, data} matrix of exactly rows x cols numbers.
  std::vector<double> matrix(const YAML::Node& root, std::string_view key, std::size_t rows,
                             std::size_t cols, const std::string& what) const {
    const YAML::Node node = required(root, key, what);
    const std::string name(key);
    if (!node.IsMap()) {
      fail(node.Mark(), name + ": expected a mapping {rows: " + std::to_string(rows) +
                            ", cols: " + std::to_string(cols) + ", data: [...]}");
    }
    for (auto it = node.begin(); it != node.end(); ++it) {
      const std::string sub = it->first.Scalar();
      if (sub != "rows" && sub != "cols" && sub != "data") {
        fail(it->first.Mark(), name + ": unknown key '" + sub + "' (allowed: rows, cols, data)");
      }
    }
    const auto expect_size = [&](const char* sub, std::size_t expected) {
      const YAML::Node n = required(node, sub, "the matrix shape");
      const double value = number(n, name + "." + sub);
      if (value != static_cast<double>(expected)) {
        fail(n.Mark(), name + "." + sub + ": " + n.Scalar() + " is not allowed: must be " +
                           std::to_string(expected) + " (" + what + ")");
      }
    };
    expect_size("rows", rows);
    expect_size("cols", cols);
    const YAML::Node data = required(node, "data", "the numbers, row by row");
    if (!data.IsSequence() || data.size() != rows * cols) {
      fail(data.Mark(), name + ".data: expected a list of " + std::to_string(rows * cols) +
                            " numbers, found " +
                            (data.IsSequence() ? std::to_string(data.size()) + " values"
                                               : std::string("no list")));
    }
    std::vector<double> values;
    for (std::size_t i = 0; i < data.size(); ++i) {
      values.push_back(number(data[i], name + ".data[" + std::to_string(i) + "]"));
    }
    return values;
  }

 private:
  std::string_view source_;
};

Mat3 multiply(const Mat3& a, const Mat3& b) {
  Mat3 c{};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      double sum = 0;
      for (int k = 0; k < 3; ++k) sum += a[i * 3 + k] * b[k * 3 + j];
      c[i * 3 + j] = sum;
    }
  }
  return c;
}

double determinant(const Mat3& m) {
  return m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) +
         m[2] * (m[3] * m[7] - m[4] * m[6]);
}

std::optional<Mat3> inverse(const Mat3& m) {
  const double det = determinant(m);
  if (!std::isfinite(det) || std::abs(det) < 1e-300) return std::nullopt;
  Mat3 r{};
  r[0] = (m[4] * m[8] - m[5] * m[7]) / det;
  r[1] = (m[2] * m[7] - m[1] * m[8]) / det;
  r[2] = (m[1] * m[5] - m[2] * m[4]) / det;
  r[3] = (m[5] * m[6] - m[3] * m[8]) / det;
  r[4] = (m[0] * m[8] - m[2] * m[6]) / det;
  r[5] = (m[2] * m[3] - m[0] * m[5]) / det;
  r[6] = (m[3] * m[7] - m[4] * m[6]) / det;
  r[7] = (m[1] * m[6] - m[0] * m[7]) / det;
  r[8] = (m[0] * m[4] - m[1] * m[3]) / det;
  return r;
}

Mat3 transpose(const Mat3& m) {
  return {m[0], m[3], m[6], m[1], m[4], m[7], m[2], m[5], m[8]};
}

Mat3 camera_matrix(const CameraIntrinsics& k) {
  return {k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1};
}

constexpr double kDegPerRad = 180.0 / 3.14159265358979323846;

}  // namespace

CameraFile parse_camera_file(std::string_view yaml, std::string_view source) {
  const Reader r(source);
  YAML::Node root;
  try {
    root = YAML::Load(std::string(yaml));
  } catch (const YAML::Exception& e) {
    r.fail(e.mark, "YAML syntax error: " + e.msg + " (is this a camera file? " + kHowToMake + ")");
  }
  if (!root.IsMap()) {
    r.fail(root.Mark(), std::string("a camera file is a mapping of the ROS camera_info keys (") +
                            "image_width, image_height, camera_matrix, ...); " + kHowToMake);
  }
  const std::vector<std::string_view> allowed(std::begin(kKeys), std::end(kKeys));
  for (auto it = root.begin(); it != root.end(); ++it) {
    const std::string key = it->first.Scalar();
    if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
    std::string all;
    for (std::string_view k : kKeys) all += (all.empty() ? "" : ", ") + std::string(k);
    r.fail(it->first.Mark(), "unknown key '" + key + "' in a camera file (allowed: " + all + ")" +
                                 core::did_you_mean(key, allowed));
  }

  CameraFile file;
  file.width = r.dimension(root, "image_width");
  file.height = r.dimension(root, "image_height");
  if (const YAML::Node name = root["camera_name"]; name.IsDefined() && !name.IsNull()) {
    if (!name.IsScalar()) r.fail(name.Mark(), "camera_name: expected text");
    file.camera_name = name.Scalar();
  }

  const YAML::Node model =
      r.required(root, "distortion_model", "plumb_bob: k1, k2, p1, p2, k3 in OpenCV order");
  if (!model.IsScalar() || model.Scalar() != "plumb_bob") {
    r.fail(model.Mark(), "distortion_model: '" + (model.IsScalar() ? model.Scalar() : "") +
                             "' is not supported: groundeye reads plumb_bob (5 coefficients); "
                             "calibrate with the standard pinhole model");
  }

  const std::vector<double> k =
      r.matrix(root, "camera_matrix", 3, 3, "[fx, 0, cx, 0, fy, cy, 0, 0, 1]");
  const YAML::Mark k_mark = root["camera_matrix"].Mark();
  if (!(k[0] > 0) || !(k[4] > 0)) {
    r.fail(k_mark, "camera_matrix: the focal lengths fx (data[0] = " + number_text(k[0]) +
                       ") and fy (data[4] = " + number_text(k[4]) +
                       ") must be positive; recalibrate the camera");
  }
  if (std::abs(k[1]) > 1e-6 * k[0] || k[3] != 0 || k[6] != 0 || k[7] != 0 || k[8] != 1) {
    r.fail(
        k_mark,
        "camera_matrix: must have the form [fx, 0, cx, 0, fy, cy, 0, 0, 1] (no skew), "
        "found [" +
            [&] {
              std::string s;
              for (double v : k) s += (s.empty() ? "" : ", ") + number_text(v);
              return s;
            }() +
            "]");
  }
  if (k[2] < 0 || k[2] > file.width || k[5] < 0 || k[5] > file.height) {
    r.fail(k_mark, "camera_matrix: the principal point (" + number_text(k[2]) + ", " +
                       number_text(k[5]) + ") lies outside the " + std::to_string(file.width) +
                       " x " + std::to_string(file.height) +
                       " image; check image_width and image_height, or recalibrate");
  }
  file.intrinsics.fx = k[0];
  file.intrinsics.fy = k[4];
  file.intrinsics.cx = k[2];
  file.intrinsics.cy = k[5];

  const std::vector<double> d =
      r.matrix(root, "distortion_coefficients", 1, 5, "plumb_bob: [k1, k2, p1, p2, k3]");
  std::copy(d.begin(), d.end(), file.intrinsics.distortion.begin());

  if (const YAML::Node n = root["rectification_matrix"]; n.IsDefined() && !n.IsNull()) {
    const std::vector<double> m = r.matrix(root, "rectification_matrix", 3, 3,
                                           "a 3x3 rotation, identity for a monocular "
                                           "camera");
    std::copy(m.begin(), m.end(), file.rectification.begin());
  }
  if (const YAML::Node n = root["projection_matrix"]; n.IsDefined() && !n.IsNull()) {
    const std::vector<double> m =
        r.matrix(root, "projection_matrix", 3, 4, "[fx', 0, cx', Tx, 0, fy', cy', Ty, 0, 0, 1, 0]");
    std::copy(m.begin(), m.end(), file.projection.begin());
  }
  return file;
}

CameraFile read_camera_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    const int err = errno;
    throw ConfigError(path + ": cannot open the camera file: " +
                      (err != 0 ? std::strerror(err) : "unknown error") + " (check the path; " +
                      kHowToMake + ")");
  }
  std::ostringstream text;
  text << in.rdbuf();
  return parse_camera_file(text.str(), path);
}

std::string camera_file_text(const CameraFile& f) {
  const auto list = [](const double* values, std::size_t n) {
    std::string s = "[";
    for (std::size_t i = 0; i < n; ++i) s += (i ? ", " : "") + number_text(values[i]);
    return s + "]";
  };
  const CameraIntrinsics& k = f.intrinsics;
  const double kdata[9] = {k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1};
  std::array<double, 12> p = f.projection;
  if (std::all_of(p.begin(), p.end(), [](double v) { return v == 0; })) {
    p = {k.fx, 0, k.cx, 0, 0, k.fy, k.cy, 0, 0, 0, 1, 0};
  }
  std::string out;
  out += "image_width: " + std::to_string(f.width) + "\n";
  out += "image_height: " + std::to_string(f.height) + "\n";
  out += "camera_name: " + (f.camera_name.empty() ? std::string("camera") : f.camera_name) + "\n";
  out += "camera_matrix:\n  rows: 3\n  cols: 3\n  data: " + list(kdata, 9) + "\n";
  out += "distortion_model: plumb_bob\n";
  out += "distortion_coefficients:\n  rows: 1\n  cols: 5\n  data: " + list(k.distortion.data(), 5) +
         "\n";
  out += "rectification_matrix:\n  rows: 3\n  cols: 3\n  data: " + list(f.rectification.data(), 9) +
         "\n";
  out += "projection_matrix:\n  rows: 3\n  cols: 4\n  data: " + list(p.data(), 12) + "\n";
  return out;
}

void write_camera_file(const std::string& path, const CameraFile& file) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << camera_file_text(file);
  out.flush();
  if (!out) {
    throw std::runtime_error(path + ": cannot write the camera file: " + std::strerror(errno));
  }
}

std::optional<std::string> resolution_mismatch(const CameraFile& file, std::string_view source,
                                               std::uint32_t width, std::uint32_t height,
                                               std::string_view what) {
  if (file.width == width && file.height == height) return std::nullopt;
  return std::string(source) + ": the camera file is for " + std::to_string(file.width) + " x " +
         std::to_string(file.height) + " images, but " + std::string(what) + " is " +
         std::to_string(width) + " x " + std::to_string(height) +
         "; intrinsics hold at one resolution only: calibrate at " + std::to_string(width) + " x " +
         std::to_string(height) + " (or capture at " + std::to_string(file.width) + " x " +
         std::to_string(file.height) + ")";
}

// --- Floor geometry ----------------------------------------------------------------------------

Mat3 mount_rotation(const CameraMount& m, double roll_deg) {
  const double yaw = m.yaw_deg / kDegPerRad, pitch = m.pitch_deg / kDegPerRad;
  const double roll = roll_deg / kDegPerRad;
  const double cy = std::cos(yaw), sy = std::sin(yaw), cp = std::cos(pitch), sp = std::sin(pitch);
  // The axes as hal/sim/camera_model.cpp's camera_pose builds them (robot at the origin).
  const Vec3d forward{cp * cy, cp * sy, -sp};
  const Vec3d right0{sy, -cy, 0};
  const Vec3d down0{-sp * cy, -sp * sy, -cp};
  // Roll about the optical axis, right side down positive.
  const double cr = std::cos(roll), sr = std::sin(roll);
  Mat3 r{};
  for (int i = 0; i < 3; ++i) {
    const auto u = static_cast<std::size_t>(i);
    r[u] = cr * right0[u] + sr * down0[u];
    r[3 + u] = -sr * right0[u] + cr * down0[u];
    r[6 + u] = forward[u];
  }
  return r;
}

Mat3 floor_to_image_homography(const CameraIntrinsics& k, const CameraMount& mount) {
  // p_c = R (p - C) with p = (x, y, 0): p_c = x R e1 + y R e2 - R C, so H = K [r1 r2 -R C]
  // (HMMR eq. 10, then eq. 9's division by the depth is the homogeneous scale).
  const Mat3 r = mount_rotation(mount, 0.0);
  const Vec3d c{mount.x_mm, mount.y_mm, mount.height_mm};
  Mat3 m{};
  for (int i = 0; i < 3; ++i) {
    m[i * 3 + 0] = r[i * 3 + 0];
    m[i * 3 + 1] = r[i * 3 + 1];
    m[i * 3 + 2] = -(r[i * 3 + 0] * c[0] + r[i * 3 + 1] * c[1] + r[i * 3 + 2] * c[2]);
  }
  Mat3 h = multiply(camera_matrix(k), m);
  if (std::abs(h[8]) > 1e-12) {
    const double s = h[8];
    for (double& v : h) v /= s;
  }
  return h;
}

MountEstimate mount_from_pose(const Mat3& r, const Vec3d& t) {
  // Camera centre C = -R^T t; the rows of R are the camera axes in the robot frame.
  const Mat3 rt = transpose(r);
  MountEstimate e;
  e.mount.x_mm = -(rt[0] * t[0] + rt[1] * t[1] + rt[2] * t[2]);
  e.mount.y_mm = -(rt[3] * t[0] + rt[4] * t[1] + rt[5] * t[2]);
  e.mount.height_mm = -(rt[6] * t[0] + rt[7] * t[1] + rt[8] * t[2]);
  const Vec3d right{r[0], r[1], r[2]}, down{r[3], r[4], r[5]}, forward{r[6], r[7], r[8]};
  e.mount.pitch_deg = std::asin(std::clamp(-forward[2], -1.0, 1.0)) * kDegPerRad;
  e.mount.yaw_deg = std::atan2(forward[1], forward[0]) * kDegPerRad;
  e.roll_deg = std::atan2(-right[2], -down[2]) * kDegPerRad;
  return e;
}

std::optional<MountEstimate> mount_from_floor_homography(const CameraIntrinsics& k, const Mat3& h,
                                                         double* column_ratio) {
  const std::optional<Mat3> k_inv = inverse(camera_matrix(k));
  if (!k_inv) return std::nullopt;
  const Mat3 g = multiply(*k_inv, h);
  const auto column = [&](int j) { return Vec3d{g[j], g[3 + j], g[6 + j]}; };
  const auto norm = [](const Vec3d& v) {
    return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  };
  Vec3d r1 = column(0), r2 = column(1), t = column(2);
  const double n1 = norm(r1), n2 = norm(r2);
  if (!(n1 > 0) || !(n2 > 0) || !std::isfinite(n1) || !std::isfinite(n2)) return std::nullopt;
  if (column_ratio != nullptr) *column_ratio = n1 / n2;
  const double lambda = 2.0 / (n1 + n2);
  for (int i = 0; i < 3; ++i) {
    const auto u = static_cast<std::size_t>(i);
    r1[u] *= lambda;
    r2[u] *= lambda;
    t[u] *= lambda;
  }
  // The sign of lambda: the camera must be above the floor. C = -R^T t; with R's first two
  // columns r1, r2 and r3 = r1 x r2, C_z = -(r3 . t) (the third row of R^T).
  for (int attempt = 0; attempt < 2; ++attempt) {
    const Vec3d r3{r1[1] * r2[2] - r1[2] * r2[1], r1[2] * r2[0] - r1[0] * r2[2],
                   r1[0] * r2[1] - r1[1] * r2[0]};
    Mat3 r{r1[0], r2[0], r3[0], r1[1], r2[1], r3[1], r1[2], r2[2], r3[2]};
    // Nearest rotation (the columns are only nearly orthonormal when H is measured): Newton
    // iterations of the polar decomposition, R <- (R + R^-T) / 2.
    for (int i = 0; i < 20; ++i) {
      const std::optional<Mat3> inv = inverse(r);
      if (!inv) return std::nullopt;
      const Mat3 inv_t = transpose(*inv);
      for (std::size_t j = 0; j < 9; ++j) r[j] = 0.5 * (r[j] + inv_t[j]);
    }
    if (determinant(r) > 0) {
      const MountEstimate e = mount_from_pose(r, t);
      if (e.mount.height_mm > 0 && std::isfinite(e.mount.height_mm)) return e;
    }
    for (int i = 0; i < 3; ++i) {
      const auto u = static_cast<std::size_t>(i);
      r1[u] = -r1[u];
      r2[u] = -r2[u];
      t[u] = -t[u];
    }
  }
  return std::nullopt;
}

}  // namespace ge::app
