#include "tests/app/chessboard_views.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <random>

namespace ge::test {
namespace {

using Vec = std::array<double, 3>;
using Mat = std::array<double, 9>;

constexpr double kRadPerDeg = 3.14159265358979323846 / 180.0;

Mat multiply(const Mat& a, const Mat& b) {
  Mat c{};
  for (std::size_t i = 0; i < 3; ++i) {
    for (std::size_t j = 0; j < 3; ++j) {
      for (std::size_t k = 0; k < 3; ++k) c[i * 3 + j] += a[i * 3 + k] * b[k * 3 + j];
    }
  }
  return c;
}

Vec transform(const Mat& m, const Vec& v) {
  return {m[0] * v[0] + m[1] * v[1] + m[2] * v[2], m[3] * v[0] + m[4] * v[1] + m[5] * v[2],
          m[6] * v[0] + m[7] * v[1] + m[8] * v[2]};
}

// Where the ray (x, y, 1) from the camera centre meets the board plane, in board mm; false
// when the plane is behind the camera or edge-on.
bool ray_to_board(const BoardPose& pose, double x, double y, double& bx, double& by) {
  const Mat& r = pose.r;
  const Vec n{r[2], r[5], r[8]};  // board z in camera coordinates
  const Vec& t = pose.t_mm;
  const double denom = n[0] * x + n[1] * y + n[2];
  if (std::abs(denom) < 1e-12) return false;
  const double lambda = (n[0] * t[0] + n[1] * t[1] + n[2] * t[2]) / denom;
  if (!(lambda > 0)) return false;
  const Vec d{lambda * x - t[0], lambda * y - t[1], lambda - t[2]};
  bx = r[0] * d[0] + r[3] * d[1] + r[6] * d[2];  // R^T d
  by = r[1] * d[0] + r[4] * d[1] + r[7] * d[2];
  return true;
}

// Box-filtered square wave (period two squares, +1 on even squares) across one axis: the
// exact average over a footprint of width w when w is below a square.
double soft_parity(double coord, double square, double w) {
  const double s = coord / square;
  const double cell = std::floor(s);
  const double frac = s - cell;
  const double edge = std::min(frac, 1.0 - frac) * square;
  const double sign = std::fmod(std::abs(cell), 2.0) == 0.0 ? 1.0 : -1.0;
  return sign * std::clamp(2.0 * edge / std::max(w, 1e-9), 0.0, 1.0);
}

// Box-filtered indicator of [lo, hi] for a footprint of width w.
double soft_inside(double coord, double lo, double hi, double w) {
  const double ww = std::max(w, 1e-9);
  return std::clamp((coord - lo) / ww + 0.5, 0.0, 1.0) *
         std::clamp((hi - coord) / ww + 0.5, 0.0, 1.0);
}

}  // namespace

BoardPose tilted_pose(const Board& board, double rx_deg, double ry_deg, double rz_deg,
                      std::array<double, 3> centre_mm) {
  const double a = rx_deg * kRadPerDeg, b = ry_deg * kRadPerDeg, c = rz_deg * kRadPerDeg;
  const Mat rx{1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a)};
  const Mat ry{std::cos(b), 0, std::sin(b), 0, 1, 0, -std::sin(b), 0, std::cos(b)};
  const Mat rz{std::cos(c), -std::sin(c), 0, std::sin(c), std::cos(c), 0, 0, 0, 1};
  BoardPose pose;
  pose.r = multiply(rz, multiply(ry, rx));
  const Vec centre{(board.cols - 1) * board.square_mm / 2, (board.rows - 1) * board.square_mm / 2,
                   0};
  const Vec rc = transform(pose.r, centre);
  for (std::size_t i = 0; i < 3; ++i) pose.t_mm[i] = centre_mm[i] - rc[i];
  return pose;
}

GrayImage render_board(const hal::sim::CameraModel& m, const Board& board, const BoardPose& pose,
                       const RenderOptions& o) {
  const int w = static_cast<int>(m.width), h = static_cast<int>(m.height);
  // Undistorted rays on a lattice every kStep pixels, bilinearly interpolated in between:
  // the undistortion is smooth, so this is within 0.01 px of undistorting every pixel at a
  // tenth of the cost (the tests must stay fast in Debug and under sanitizers).
  constexpr int kStep = 4;
  const int gw = w / kStep + 2, gh = h / kStep + 2;
  std::vector<double> gx(static_cast<std::size_t>(gw * gh)), gy(gx.size());
  for (int j = 0; j < gh; ++j) {
    for (int i = 0; i < gw; ++i) {
      double xn = 0, yn = 0;
      hal::sim::undistort(m, (i * kStep - m.cx) / m.fx, (j * kStep - m.cy) / m.fy, xn, yn);
      gx[static_cast<std::size_t>(j * gw + i)] = xn;
      gy[static_cast<std::size_t>(j * gw + i)] = yn;
    }
  }
  const auto ray = [&](double u, double v, double& x, double& y) {
    const double fu = u / kStep, fv = v / kStep;
    const int i = std::clamp(static_cast<int>(fu), 0, gw - 2);
    const int j = std::clamp(static_cast<int>(fv), 0, gh - 2);
    const double a = fu - i, b = fv - j;
    const auto at = [&](const std::vector<double>& g, int di, int dj) {
      return g[static_cast<std::size_t>((j + dj) * gw + i + di)];
    };
    x = (1 - b) * ((1 - a) * at(gx, 0, 0) + a * at(gx, 1, 0)) +
        b * ((1 - a) * at(gx, 0, 1) + a * at(gx, 1, 1));
    y = (1 - b) * ((1 - a) * at(gy, 0, 0) + a * at(gy, 1, 0)) +
        b * ((1 - a) * at(gy, 0, 1) + a * at(gy, 1, 1));
  };

  const double s = board.square_mm;
  const double margin = board.margin_squares * s;
  const double x_lo = -s, x_hi = board.cols * s, y_lo = -s, y_hi = board.rows * s;
  std::mt19937 rng(o.seed);
  std::normal_distribution<double> noise(0.0, o.noise_sigma > 0 ? o.noise_sigma : 1.0);

  GrayImage img;
  img.width = w;
  img.height = h;
  img.pixels.resize(static_cast<std::size_t>(w * h));
  // Board coordinates of every pixel centre of rows v and v + 1 (one extra column), so each
  // pixel's footprint comes from its right and lower neighbours without casting them again.
  struct Hit {
    double x = 0, y = 0;
    bool ok = false;
  };
  const auto cast_row = [&](int v, std::vector<Hit>& row) {
    for (int u = 0; u <= w; ++u) {
      double x = 0, y = 0;
      ray(u, v, x, y);
      Hit& hit = row[static_cast<std::size_t>(u)];
      hit.ok = ray_to_board(pose, x, y, hit.x, hit.y);
    }
  };
  std::vector<Hit> row(static_cast<std::size_t>(w + 1)), below(row.size());
  cast_row(0, row);
  for (int v = 0; v < h; ++v) {
    cast_row(v + 1, below);
    for (int u = 0; u < w; ++u) {
      const Hit& c = row[static_cast<std::size_t>(u)];
      const Hit& r = row[static_cast<std::size_t>(u + 1)];
      const Hit& d = below[static_cast<std::size_t>(u)];
      double value = o.background;
      if (c.ok && r.ok && d.ok) {
        const double wx = std::abs(r.x - c.x) + std::abs(d.x - c.x);
        const double wy = std::abs(r.y - c.y) + std::abs(d.y - c.y);
        // The board's outline is no square edge: the outer squares run up to the margin.
        const double px = std::clamp(c.x, x_lo + s / 2, x_hi - s / 2);
        const double py = std::clamp(c.y, y_lo + s / 2, y_hi - s / 2);
        const double checker = soft_parity(px, s, wx) * soft_parity(py, s, wy);
        const double square_value = o.white + (o.black - o.white) * (checker + 1.0) / 2.0;
        const double inside = soft_inside(c.x, x_lo, x_hi, wx) * soft_inside(c.y, y_lo, y_hi, wy);
        const double paper = soft_inside(c.x, x_lo - margin, x_hi + margin, wx) *
                             soft_inside(c.y, y_lo - margin, y_hi + margin, wy);
        const double on_paper = inside * square_value + (1 - inside) * o.white;
        value = paper * on_paper + (1 - paper) * o.background;
      }
      if (o.noise_sigma > 0) value += noise(rng);
      img.pixels[static_cast<std::size_t>(v * w + u)] =
          static_cast<std::uint8_t>(std::clamp(std::lround(value), 0L, 255L));
    }
    row.swap(below);
  }
  return img;
}

BoardPose floor_board_pose(const hal::sim::CameraModel& camera, double x_mm, double y_mm,
                           bool turned) {
  const hal::sim::CameraPose cp = hal::sim::camera_pose(camera, 0, 0, 0);
  // Camera rows: right, down, forward in robot coordinates.
  const Mat rc{cp.right.x, cp.right.y,   cp.right.z,   cp.down.x,   cp.down.y,
               cp.down.z,  cp.forward.x, cp.forward.y, cp.forward.z};
  // Board axes in the robot frame: x (along a row) to the robot's right, y (down the
  // columns) away from the robot, z up.
  // Turned: x away, y to the right (z down; the plane is the same).
  const Mat b = turned ? Mat{1, 0, 0, 0, -1, 0, 0, 0, -1} : Mat{0, 1, 0, -1, 0, 0, 0, 0, 1};
  BoardPose pose;
  pose.r = multiply(rc, b);
  const Vec offset{x_mm - cp.origin.x, y_mm - cp.origin.y, -static_cast<double>(cp.origin.z)};
  pose.t_mm = transform(rc, offset);
  return pose;
}

bool project_corner(const hal::sim::CameraModel& m, const Board& board, const BoardPose& pose,
                    int col, int row, double& u, double& v) {
  const Vec p = transform(pose.r, Vec{col * board.square_mm, row * board.square_mm, 0});
  const Vec c{p[0] + pose.t_mm[0], p[1] + pose.t_mm[1], p[2] + pose.t_mm[2]};
  if (c[2] <= 1e-6) return false;
  double xd = 0, yd = 0;
  hal::sim::distort(m, c[0] / c[2], c[1] / c[2], xd, yd);
  u = m.fx * xd + m.cx;
  v = m.fy * yd + m.cy;
  return true;
}

bool write_png(const GrayImage& image, const char* path) {
  const cv::Mat mat(image.height, image.width, CV_8U,
                    const_cast<std::uint8_t*>(image.pixels.data()));
  try {
    return cv::imwrite(path, mat);
  } catch (const cv::Exception&) {
    return false;
  }
}

hal::sim::CameraModel test_camera() {
  hal::sim::CameraModel m;
  m.width = 640;
  m.height = 480;
  m.fx = 520.0;
  m.fy = 522.0;
  m.cx = 322.0;
  m.cy = 238.0;
  m.distortion = {-0.28, 0.09, 0.0008, -0.0005, 0.0};
  m.height_mm = 320.0;
  m.pitch_deg = 24.0;
  m.yaw_deg = 2.0;
  m.x_mm = 60.0;
  m.y_mm = 15.0;
  return m;
}

Board view_board() {
  return Board{9, 6, 25.0, 1.0};
}

Board floor_board() {
  return Board{9, 6, 40.0, 1.0};
}

std::vector<BoardPose> calibration_poses() {
  const Board b = view_board();
  return {
      tilted_pose(b, 30, 0, 0, {0, 0, 500}),        tilted_pose(b, -30, 0, 5, {0, 0, 500}),
      tilted_pose(b, 0, 35, 0, {0, 0, 520}),        tilted_pose(b, 0, -35, -5, {0, 0, 520}),
      tilted_pose(b, 25, 25, 10, {-110, -70, 560}), tilted_pose(b, -25, 25, -10, {110, -70, 560}),
      tilted_pose(b, 25, -25, 0, {-110, 70, 560}),  tilted_pose(b, -20, -30, 15, {110, 70, 560}),
  };
}

std::vector<BoardPose> degenerate_poses() {
  const Board b = view_board();
  return {tilted_pose(b, 0, 0, 0, {0, 0, 450}), tilted_pose(b, 0, 0, 0, {20, 10, 520}),
          tilted_pose(b, 0, 0, 0, {-20, -10, 600})};
}

}  // namespace ge::test
