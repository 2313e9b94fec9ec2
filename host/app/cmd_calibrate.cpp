// `groundeye calibrate`: the camera's intrinsics from chessboard views (cv::calibrateCamera,
// written as a ROS camera_info file) and its mount (height, pitch, yaw, position) from a
// chessboard lying on the floor (Gittoes & Green III.A: the ground homography from a board on
// the floor, here through cv::solvePnP) or from four measured floor points (Lin et al. V.A:
// the IPT homography from four known ground points). Tool side: allocates and throws.
//
// Every refusal exits 2 with a message that names the input and what to do: too few views,
// a board not found, a degenerate or non-finite result, a camera file for another resolution.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "host/app/camera_file.hpp"
#include "host/app/commands.hpp"
#include "host/app/image_files.hpp"

namespace ge::app {

namespace {

constexpr double kDegPerRad = 180.0 / 3.14159265358979323846;
constexpr std::size_t kMinViews = 3;
// A calibration whose focal length is uncertain by more than this (one standard deviation,
// from cv::calibrateCamera) is refused: the views do not constrain it (all nearly parallel
// to the image plane, or too few).
constexpr double kMaxFocalUncertainty = 0.02;
constexpr double kMaxGroundRmsPx = 2.0;
constexpr double kMinTiltSpreadDeg = 10.0;

// A refusal: the message goes to stderr and the program exits 2.
class CalibrationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct BoardArgs {
  std::string board;  // COLSxROWS inner corners
  double square_mm = 0;
};

struct IntrinsicsArgs {
  std::vector<std::string> inputs;
  BoardArgs board;
  std::string out;
  std::string name = "camera";
  bool k3 = false;
  bool quiet = false;
};

struct GroundArgs {
  std::string image;
  std::string camera;
  BoardArgs board;
  double board_x_mm = 0;
  double board_y_mm = 0;
  bool board_x_given = false;
  std::string points;
  std::string robot;
};

cv::Size parse_board(const std::string& text) {
  int cols = 0, rows = 0;
  char x = 0, extra = 0;
  std::istringstream in(text);
  if (!(in >> cols >> x >> rows) || (x != 'x' && x != 'X') || (in >> extra) || cols < 2 ||
      rows < 2 || cols > 64 || rows > 64) {
    throw CalibrationError("--board " + text +
                           ": expected COLSxROWS, the inner corners of the chessboard (a board "
                           "of 10 x 7 squares has 9x6 inner corners), each from 2 to 64");
  }
  if (cols == rows) {
    throw CalibrationError("--board " + text +
                           ": a square pattern has no orientation (the corners can be found "
                           "turned by 90 degrees); use a board with different counts, e.g. 9x6");
  }
  return {cols, rows};
}

cv::Mat read_gray(const std::filesystem::path& path) {
  cv::Mat img;
  try {
    img = cv::imread(path.string(), cv::IMREAD_GRAYSCALE);
  } catch (const cv::Exception&) {
    img.release();
  }
  if (img.empty()) {
    throw CalibrationError(path.string() +
                           ": cannot read the image (missing, corrupt or not an image file)");
  }
  return img;
}

// The inner corners to sub-pixel precision, or nothing when the board is not in the image.
std::optional<std::vector<cv::Point2f>> find_board(const cv::Mat& gray, cv::Size pattern) {
  std::vector<cv::Point2f> corners;
  const bool found = cv::findChessboardCorners(
      gray, pattern, corners, cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE);
  if (!found) return std::nullopt;
  // The refinement window must stay inside one square: half the smallest corner spacing.
  double spacing = 1e9;
  for (int r = 0; r < pattern.height; ++r) {
    for (int c = 0; c + 1 < pattern.width; ++c) {
      const cv::Point2f d = corners[static_cast<std::size_t>(r * pattern.width + c + 1)] -
                            corners[static_cast<std::size_t>(r * pattern.width + c)];
      spacing = std::min(spacing, std::hypot(static_cast<double>(d.x), static_cast<double>(d.y)));
    }
  }
  const int half = std::clamp(static_cast<int>(spacing * 0.4), 2, 7);
  cv::cornerSubPix(gray, corners, cv::Size(half, half), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-3));
  return corners;
}

std::vector<cv::Point3f> board_points(cv::Size pattern, double square_mm) {
  std::vector<cv::Point3f> points;
  for (int r = 0; r < pattern.height; ++r) {
    for (int c = 0; c < pattern.width; ++c) {
      points.emplace_back(static_cast<float>(c * square_mm), static_cast<float>(r * square_mm),
                          0.0f);
    }
  }
  return points;
}

bool finite(const cv::Mat& m) {
  return cv::checkRange(m);
}

// --- calibrate intrinsics ----------------------------------------------------------------------

int calibrate_intrinsics(const IntrinsicsArgs& a) {
  const cv::Size pattern = parse_board(a.board.board);
  const InputList inputs = expand_inputs(a.inputs);
  if (!inputs.missing.empty()) throw CalibrationError(inputs.missing.front() + ": no such file");
  std::vector<std::filesystem::path> images;
  for (const auto& f : inputs.files) {
    if (is_image_file(f)) images.push_back(f);
  }
  if (images.empty()) {
    throw CalibrationError(
        "no image files among the inputs; give the chessboard pictures "
        "(png, jpg, ...) or a folder holding them");
  }

  std::vector<std::vector<cv::Point2f>> image_points;
  std::vector<std::filesystem::path> used, missed;
  cv::Size size;
  for (std::size_t i = 0; i < images.size(); ++i) {
    const cv::Mat gray = read_gray(images[i]);
    if (size.area() == 0) size = gray.size();
    if (gray.size() != size) {
      throw CalibrationError(images[i].string() + ": is " + std::to_string(gray.cols) + " x " +
                             std::to_string(gray.rows) + " but " + images.front().string() +
                             " is " + std::to_string(size.width) + " x " +
                             std::to_string(size.height) +
                             "; calibrate from pictures of one resolution, the one the robot "
                             "captures at");
    }
    const auto corners = find_board(gray, pattern);
    if (!a.quiet) {
      std::printf("[%zu/%zu] %s: %s\n", i + 1, images.size(), images[i].string().c_str(),
                  corners ? "board found" : "board NOT found");
      std::fflush(stdout);
    }
    if (!corners) {
      missed.push_back(images[i]);
      continue;
    }
    image_points.push_back(*corners);
    used.push_back(images[i]);
  }
  if (image_points.size() < kMinViews) {
    std::string names;
    for (const auto& m : missed) names += (names.empty() ? "" : ", ") + m.string();
    throw CalibrationError(
        "too few views: the " + std::to_string(pattern.width) + "x" +
        std::to_string(pattern.height) + " board was found in " +
        std::to_string(image_points.size()) + " of " + std::to_string(images.size()) +
        " images, at least " + std::to_string(kMinViews) + " are needed (10 to 20 is better)" +
        (names.empty() ? "" : "; board not found in: " + names) +
        ". Check --board (inner corners, COLSxROWS), keep the whole board in view, in focus "
        "and evenly lit");
  }
  if (!missed.empty()) {
    for (const auto& m : missed) {
      std::fprintf(stderr, "groundeye calibrate: %s: board not found; image not used\n",
                   m.string().c_str());
    }
  }

  const std::vector<std::vector<cv::Point3f>> object_points(
      image_points.size(), board_points(pattern, a.board.square_mm));
  cv::Mat k, d, std_intrinsics, std_extrinsics, per_view;
  std::vector<cv::Mat> rvecs, tvecs;
  const int flags = a.k3 ? 0 : cv::CALIB_FIX_K3;
  double rms = 0;
  try {
    rms = cv::calibrateCamera(object_points, image_points, size, k, d, rvecs, tvecs, std_intrinsics,
                              std_extrinsics, per_view, flags);
  } catch (const cv::Exception& e) {
    throw CalibrationError("the calibration failed (" + std::string(e.err) +
                           "); take views with the board tilted in different directions");
  }
  if (!std::isfinite(rms) || !finite(k) || !finite(d) || !finite(std_intrinsics)) {
    throw CalibrationError(
        "the calibration gave non-finite values; the views are degenerate: "
        "take views with the board tilted in different directions");
  }
  CameraFile file;
  file.camera_name = a.name;
  file.width = static_cast<std::uint32_t>(size.width);
  file.height = static_cast<std::uint32_t>(size.height);
  file.intrinsics.fx = k.at<double>(0, 0);
  file.intrinsics.fy = k.at<double>(1, 1);
  file.intrinsics.cx = k.at<double>(0, 2);
  file.intrinsics.cy = k.at<double>(1, 2);
  for (int i = 0; i < 5; ++i) {
    file.intrinsics.distortion[static_cast<std::size_t>(i)] =
        i < d.cols * d.rows ? d.at<double>(i) : 0.0;
  }

  // Zhang's degenerate case: boards on parallel planes add no constraint on the focal length,
  // and cv::calibrateCamera then returns a confident but wrong answer.
  double widest_deg = 0;
  for (std::size_t i = 0; i < rvecs.size(); ++i) {
    for (std::size_t j = i + 1; j < rvecs.size(); ++j) {
      cv::Mat ri, rj;
      cv::Rodrigues(rvecs[i], ri);
      cv::Rodrigues(rvecs[j], rj);
      const double cosine = ri.col(2).dot(rj.col(2));
      widest_deg = std::max(widest_deg, std::acos(std::clamp(cosine, -1.0, 1.0)) * kDegPerRad);
    }
  }
  if (widest_deg < kMinTiltSpreadDeg) {
    char text[64];
    std::snprintf(text, sizeof text, "%.1f", widest_deg);
    throw CalibrationError(std::string("the calibration is degenerate: the board faces the same "
                                       "way in every view (at most ") +
                           text +
                           " degrees apart), which does not fix the focal length. Take views "
                           "with the board tilted by 20 to 45 degrees in different directions; "
                           "nothing written");
  }
  // The lens model must stay monotonic out to the image corners, or the fit is not physical.
  const double corner_r2 =
      std::max({std::pow(file.intrinsics.cx / file.intrinsics.fx, 2),
                std::pow((size.width - file.intrinsics.cx) / file.intrinsics.fx, 2)}) +
      std::max({std::pow(file.intrinsics.cy / file.intrinsics.fy, 2),
                std::pow((size.height - file.intrinsics.cy) / file.intrinsics.fy, 2)});
  const auto& dist = file.intrinsics.distortion;
  for (int i = 1; i <= 50; ++i) {
    const double r2 = corner_r2 * i / 50.0;
    // d/dr of r (1 + k1 r^2 + k2 r^4 + k3 r^6).
    const double slope = 1 + 3 * dist[0] * r2 + 5 * dist[1] * r2 * r2 + 7 * dist[4] * r2 * r2 * r2;
    if (slope <= 0) {
      throw CalibrationError(
          "the calibration is degenerate: its distortion folds the image "
          "back on itself before the corners (k1 " +
          std::to_string(dist[0]) + ", k2 " + std::to_string(dist[1]) +
          "). Take more views, with the board near the image corners too; "
          "nothing written");
    }
  }

  if (!a.quiet) {
    for (std::size_t i = 0; i < used.size(); ++i) {
      std::printf("  view %zu %s: reprojection error %.3f px\n", i + 1, used[i].string().c_str(),
                  per_view.at<double>(static_cast<int>(i)));
    }
  }
  const CameraIntrinsics& in = file.intrinsics;
  const double fx_sd = std_intrinsics.at<double>(0), fy_sd = std_intrinsics.at<double>(1);
  if (!(in.fx > 0) || !(in.fy > 0) || in.cx < 0 || in.cx > size.width || in.cy < 0 ||
      in.cy > size.height || in.fx / in.fy > 1.5 || in.fy / in.fx > 1.5 ||
      fx_sd > kMaxFocalUncertainty * in.fx || fy_sd > kMaxFocalUncertainty * in.fy) {
    char detail[256];
    std::snprintf(detail, sizeof detail,
                  "fx %.1f +- %.1f, fy %.1f +- %.1f, cx %.1f, cy %.1f for %d x %d images", in.fx,
                  fx_sd, in.fy, fy_sd, in.cx, in.cy, size.width, size.height);
    throw CalibrationError(std::string("the calibration is degenerate (") + detail +
                           "): the views do not pin the focal length down. Take views with "
                           "the board tilted by 20 to 45 degrees in different directions and "
                           "at different places in the image; nothing written");
  }
  write_camera_file(a.out, file);
  std::printf(
      "calibrated %d x %d from %zu views: RMS reprojection error %.3f px\n"
      "  fx %.2f  fy %.2f  cx %.2f  cy %.2f (pixels; 1 sigma fx %.2f, fy %.2f)\n"
      "  distortion (plumb_bob k1 k2 p1 p2 k3): %.5f %.5f %.5f %.5f %.5f%s\n"
      "wrote %s (ROS camera_info layout); use it with camera.calibration: %s\n",
      size.width, size.height, used.size(), rms, in.fx, in.fy, in.cx, in.cy, fx_sd, fy_sd,
      in.distortion[0], in.distortion[1], in.distortion[2], in.distortion[3], in.distortion[4],
      a.k3 ? "" : " (k3 fixed at 0; --k3 fits it)", a.out.c_str(),
      std::filesystem::path(a.out).filename().string().c_str());
  if (rms > 1.0) {
    std::fprintf(stderr,
                 "groundeye calibrate: warning: RMS reprojection error %.2f px is high (good "
                 "calibrations are under 0.5 px); check the views above with the largest "
                 "errors for blur or a bent board\n",
                 rms);
  }
  return 0;
}

// --- calibrate ground --------------------------------------------------------------------------

cv::Mat camera_matrix(const CameraIntrinsics& in) {
  return (cv::Mat_<double>(3, 3) << in.fx, 0, in.cx, 0, in.fy, in.cy, 0, 0, 1);
}

cv::Mat distortion(const CameraIntrinsics& in) {
  cv::Mat d(1, 5, CV_64F);
  for (int i = 0; i < 5; ++i) d.at<double>(i) = in.distortion[static_cast<std::size_t>(i)];
  return d;
}

// Orders the board's corners in the robot's terms, whichever way round the board lies and
// whichever end findChessboardCorners starts at: index (i, j) with i counting to the robot's
// right (image u grows) and j away from the robot (image v shrinks). Returns the corners and
// the number of columns across.
struct FloorCorners {
  std::vector<cv::Point2f> image;  // row-major, `across` per row, row 0 nearest the robot
  int across = 0;
  int along = 0;
};

FloorCorners order_floor_corners(const std::vector<cv::Point2f>& c, cv::Size pattern) {
  const int cols = pattern.width, rows = pattern.height;
  const auto at = [&](int col, int row) { return c[static_cast<std::size_t>(row * cols + col)]; };
  const cv::Point2f col_dir = at(cols - 1, 0) - at(0, 0);  // along OpenCV's rows
  const cv::Point2f row_dir = at(0, rows - 1) - at(0, 0);  // along OpenCV's columns
  // The pattern axis closer to the image horizontal runs across the robot's path.
  const bool cols_across = std::abs(col_dir.x) * std::hypot(row_dir.x, row_dir.y) >=
                           std::abs(row_dir.x) * std::hypot(col_dir.x, col_dir.y);
  FloorCorners out;
  out.across = cols_across ? cols : rows;
  out.along = cols_across ? rows : cols;
  const cv::Point2f across_dir = cols_across ? col_dir : row_dir;
  const cv::Point2f along_dir = cols_across ? row_dir : col_dir;
  const bool flip_across = across_dir.x < 0;  // must run to the right in the image
  const bool flip_along = along_dir.y > 0;    // must run up the image (away from the robot)
  for (int j = 0; j < out.along; ++j) {
    for (int i = 0; i < out.across; ++i) {
      const int ia = flip_across ? out.across - 1 - i : i;
      const int ja = flip_along ? out.along - 1 - j : j;
      out.image.push_back(cols_across ? at(ia, ja) : at(ja, ia));
    }
  }
  return out;
}

void check_image_size(const CameraFile& cam, const std::string& cam_path, const cv::Mat& img,
                      const std::string& image_path) {
  if (const auto mismatch = resolution_mismatch(cam, cam_path, static_cast<std::uint32_t>(img.cols),
                                                static_cast<std::uint32_t>(img.rows), image_path)) {
    throw CalibrationError(*mismatch);
  }
}

std::vector<std::array<double, 4>> parse_points(const std::string& text) {
  std::vector<std::array<double, 4>> points;
  // Points are separated by ';' or by spaces (easier to quote in some shells and scripts).
  std::string separated = text;
  std::replace_if(
      separated.begin(), separated.end(), [](char c) { return c == ' ' || c == '\t'; }, ';');
  std::istringstream in(separated);
  std::string item;
  while (std::getline(in, item, ';')) {
    if (item.find_first_not_of(" \t") == std::string::npos) continue;
    std::array<double, 4> p{};
    std::istringstream fields(item);
    std::string field;
    std::size_t n = 0;
    while (std::getline(fields, field, ',')) {
      std::size_t used = 0;
      double value = 0;
      try {
        value = std::stod(field, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (n >= 4 || used == 0 || field.find_first_not_of(" \t", used) != std::string::npos ||
          !std::isfinite(value)) {
        n = 5;
        break;
      }
      p[n++] = value;
    }
    if (n != 4) {
      throw CalibrationError("--points: '" + item +
                             "' is not u,v,x,y (pixel column, pixel row, then the floor point's "
                             "x ahead and y left of the base centre in mm)");
    }
    points.push_back(p);
  }
  if (points.size() != 4) {
    throw CalibrationError("--points: " + std::to_string(points.size()) +
                           " points given; give exactly four, as \"u1,v1,x1,y1;u2,v2,x2,y2;...\"");
  }
  return points;
}

// True when three of the points lie on one line (within `tolerance` of the triangle's size).
bool three_collinear(const std::vector<cv::Point2d>& p, double tolerance) {
  for (std::size_t a = 0; a < p.size(); ++a) {
    for (std::size_t b = a + 1; b < p.size(); ++b) {
      for (std::size_t c = b + 1; c < p.size(); ++c) {
        const cv::Point2d u = p[b] - p[a], v = p[c] - p[a];
        const double area2 = std::abs(u.x * v.y - u.y * v.x);
        const double scale = std::max({u.dot(u), v.dot(v), (p[c] - p[b]).dot(p[c] - p[b])});
        if (!(area2 > tolerance * scale)) return true;
      }
    }
  }
  return false;
}

// Rewrites camera.mount in a robot file, keeping its comments and layout: replaces the values
// of the mount keys that are there and adds the others. The result is validated before the
// file is replaced.
std::string update_robot_text(const std::string& text, const std::string& path,
                              const CameraMount& m) {
  std::vector<std::string> lines;
  {
    std::istringstream in(text);
    std::string line;
    while (std::getline(in, line)) lines.push_back(line);
  }
  const auto indent_of = [](const std::string& l) { return l.find_first_not_of(' '); };
  const auto is_key = [&](const std::string& l, std::size_t indent, const std::string& key) {
    return indent_of(l) == indent && l.compare(indent, key.size() + 1, key + ":") == 0;
  };
  const auto content = [&](const std::string& l) {
    const std::size_t i = indent_of(l);
    return i != std::string::npos && l[i] != '#';
  };
  std::size_t camera = lines.size();
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (is_key(lines[i], 0, "camera")) camera = i;
  }
  if (camera == lines.size()) {
    throw CalibrationError(path +
                           ": has no camera: section; add one (see host/app/robots/"
                           "demo.yaml) or leave out --robot and paste the snippet");
  }
  std::size_t end = camera + 1;  // end of the camera block
  std::size_t child_indent = std::string::npos;
  while (end < lines.size() && (!content(lines[end]) || indent_of(lines[end]) > 0)) {
    if (content(lines[end]) && child_indent == std::string::npos) {
      child_indent = indent_of(lines[end]);
    }
    ++end;
  }
  if (child_indent == std::string::npos) child_indent = 2;
  const std::string pad(child_indent, ' ');
  const std::string pad2(child_indent * 2, ' ');
  char buffer[64];
  const auto value = [&](double v) {
    std::snprintf(buffer, sizeof buffer, "%.1f", v);
    return std::string(buffer);
  };
  const std::vector<std::pair<std::string, std::string>> keys = {
      {"height_mm", value(m.height_mm)},
      {"pitch_deg", (std::snprintf(buffer, sizeof buffer, "%.2f", m.pitch_deg), buffer)},
      {"x_mm", value(m.x_mm)},
      {"y_mm", value(m.y_mm)},
      {"yaw_deg", (std::snprintf(buffer, sizeof buffer, "%.2f", m.yaw_deg), buffer)}};
  std::size_t mount = end;
  for (std::size_t i = camera + 1; i < end; ++i) {
    if (is_key(lines[i], child_indent, "mount")) mount = i;
  }
  if (mount == end) {
    std::vector<std::string> block = {pad +
                                      "mount:                         # groundeye "
                                      "calibrate ground"};
    for (const auto& [k, v] : keys) block.push_back(pad2 + k + ": " + v);
    lines.insert(lines.begin() + static_cast<std::ptrdiff_t>(end), block.begin(), block.end());
  } else {
    if (lines[mount].find('{') != std::string::npos) {
      throw CalibrationError(path +
                             ": camera.mount is written inline ({...}); write it as a "
                             "block (one key per line) or paste the snippet by hand");
    }
    std::size_t mount_end = mount + 1;
    std::size_t key_indent = std::string::npos;
    while (mount_end < lines.size() &&
           (!content(lines[mount_end]) || indent_of(lines[mount_end]) > child_indent)) {
      if (content(lines[mount_end]) && key_indent == std::string::npos) {
        key_indent = indent_of(lines[mount_end]);
      }
      ++mount_end;
    }
    if (key_indent == std::string::npos) key_indent = child_indent * 2;
    for (const auto& [k, v] : keys) {
      bool replaced = false;
      for (std::size_t i = mount + 1; i < mount_end; ++i) {
        if (!is_key(lines[i], key_indent, k)) continue;
        std::string& l = lines[i];
        const std::size_t start = key_indent + k.size() + 1;
        const std::size_t value_start = l.find_first_not_of(' ', start);
        std::size_t comment = l.find(" #", start);
        std::string tail = comment == std::string::npos ? "" : l.substr(comment);
        std::string head = l.substr(0, start) + " " + v;
        // Keep a trailing comment in its column when the new value fits.
        if (!tail.empty() && value_start != std::string::npos && head.size() < comment) {
          head.append(comment - head.size(), ' ');
        }
        l = head + tail;
        replaced = true;
      }
      if (!replaced) {
        lines.insert(lines.begin() + static_cast<std::ptrdiff_t>(mount_end),
                     std::string(key_indent, ' ') + k + ": " + v);
        ++mount_end;
      }
    }
  }
  std::string out;
  for (const auto& l : lines) out += l + "\n";
  return out;
}

int calibrate_ground(const GroundArgs& a) {
  const CameraFile cam = read_camera_file(a.camera);
  const cv::Mat gray = read_gray(a.image);
  check_image_size(cam, a.camera, gray, a.image);
  const cv::Mat k = camera_matrix(cam.intrinsics);
  const cv::Mat d = distortion(cam.intrinsics);
  if (!a.points.empty() && !a.board.board.empty()) {
    throw CalibrationError(
        "give either --board (a chessboard on the floor) or --points (four "
        "measured floor points), not both");
  }

  MountEstimate e;
  std::string method;
  if (!a.points.empty()) {
    // Lin et al. V.A: the IPT homography from four known floor points, on undistorted pixels.
    const auto points = parse_points(a.points);
    std::vector<cv::Point2d> pixels, floor;
    for (const auto& p : points) {
      if (p[0] < 0 || p[0] > gray.cols - 1 || p[1] < 0 || p[1] > gray.rows - 1) {
        char text[96];
        std::snprintf(text, sizeof text, "--points: pixel (%g, %g) lies outside the %d x %d image",
                      p[0], p[1], gray.cols, gray.rows);
        throw CalibrationError(std::string(text) + " " + a.image + "; use its column and row");
      }
      pixels.emplace_back(p[0], p[1]);
      floor.emplace_back(p[2], p[3]);
    }
    if (three_collinear(floor, 0.02) || three_collinear(pixels, 0.02)) {
      throw CalibrationError(
          "--points: three of the four points lie on one line, so they do "
          "not fix the floor's homography; spread them out, e.g. the "
          "corners of a large rectangle on the floor");
    }
    std::vector<cv::Point2d> undistorted;
    cv::undistortPoints(pixels, undistorted, k, d, cv::noArray(), k);
    std::vector<cv::Point2f> src, dst;
    for (std::size_t i = 0; i < 4; ++i) {
      src.emplace_back(static_cast<float>(floor[i].x), static_cast<float>(floor[i].y));
      dst.emplace_back(static_cast<float>(undistorted[i].x), static_cast<float>(undistorted[i].y));
    }
    const cv::Mat h = cv::getPerspectiveTransform(src, dst, cv::DECOMP_SVD);
    Mat3 hm{};
    for (int i = 0; i < 9; ++i) hm[static_cast<std::size_t>(i)] = h.at<double>(i);
    double ratio = 0;
    const auto estimate = mount_from_floor_homography(cam.intrinsics, hm, &ratio);
    if (!estimate || !finite(h)) {
      throw CalibrationError(
          "--points: the four points give a degenerate homography (the "
          "camera would be below the floor); check that each pixel goes "
          "with its floor point, x ahead and y left");
    }
    if (ratio < 0.9 || ratio > 1.1) {
      char text[64];
      std::snprintf(text, sizeof text, "%.2f", ratio);
      throw CalibrationError(
          std::string("--points: the points do not fit a camera with ") + a.camera +
          "'s intrinsics (the floor axes come out scaled differently by a factor " + text +
          "; 1 is consistent): re-measure the points, or check the camera file");
    }
    e = *estimate;
    method = "four floor points (Lin et al. V.A)";
  } else {
    if (a.board.board.empty()) {
      throw CalibrationError(
          "give --board COLSxROWS --square MM --board-x MM (a chessboard on "
          "the floor) or --points u,v,x,y;... (four measured floor points)");
    }
    if (!a.board_x_given) {
      throw CalibrationError(
          "--board-x MM is required with --board: how far ahead of the base "
          "centre the board's nearest-left inner corner lies");
    }
    if (!(a.board.square_mm > 0)) throw CalibrationError("--square MM is required with --board");
    const cv::Size pattern = parse_board(a.board.board);
    const auto corners = find_board(gray, pattern);
    if (!corners) {
      throw CalibrationError(a.image + ": the " + a.board.board +
                             " board was not found; check --board (inner corners), and that "
                             "the whole board is in view, lit evenly and not too far away");
    }
    const FloorCorners fc = order_floor_corners(*corners, pattern);
    // Gittoes & Green III.A: the corners' known floor positions fix the camera's pose with
    // respect to the floor. Robot frame: corner (i across, j along) at x = board_x + j s,
    // y = board_y - i s.
    std::vector<cv::Point3d> object;
    for (int j = 0; j < fc.along; ++j) {
      for (int i = 0; i < fc.across; ++i) {
        object.emplace_back(a.board_x_mm + j * a.board.square_mm,
                            a.board_y_mm - i * a.board.square_mm, 0.0);
      }
    }
    std::vector<cv::Point2d> image(fc.image.begin(), fc.image.end());
    cv::Mat rvec, tvec;
    if (!cv::solvePnP(object, image, k, d, rvec, tvec, false, cv::SOLVEPNP_ITERATIVE) ||
        !finite(rvec) || !finite(tvec)) {
      throw CalibrationError(a.image +
                             ": the board's pose could not be solved; take the "
                             "picture with the board larger in view");
    }
    std::vector<cv::Point2d> reprojected;
    cv::projectPoints(object, rvec, tvec, k, d, reprojected);
    double sum = 0;
    for (std::size_t i = 0; i < image.size(); ++i) {
      const cv::Point2d diff = image[i] - reprojected[i];
      sum += diff.dot(diff);
    }
    const double rms = std::sqrt(sum / static_cast<double>(image.size()));
    std::printf("board found: %d x %d corners, pose RMS reprojection error %.3f px\n", fc.across,
                fc.along, rms);
    if (!(rms < kMaxGroundRmsPx)) {
      throw CalibrationError(a.image + ": the board does not fit a flat board seen by " + a.camera +
                             " (RMS " + std::to_string(rms) +
                             " px); check --square, that the board lies flat, and the camera "
                             "file");
    }
    cv::Mat r;
    cv::Rodrigues(rvec, r);
    Mat3 rm{};
    for (int i = 0; i < 9; ++i) rm[static_cast<std::size_t>(i)] = r.at<double>(i);
    e = mount_from_pose(rm, {tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2)});
    method = "a chessboard on the floor (Gittoes & Green III.A)";
  }
  const CameraMount& m = e.mount;
  if (!std::isfinite(m.height_mm) || !(m.height_mm > 0) || !std::isfinite(m.pitch_deg) ||
      std::abs(m.pitch_deg) > 90 || !std::isfinite(e.roll_deg)) {
    throw CalibrationError("the measured mount is not usable (height " +
                           std::to_string(m.height_mm) +
                           " mm); check the board or point measurements");
  }
  std::printf(
      "camera mount from %s:\n  height %.1f mm, pitch %.2f deg (down positive), roll %.2f deg, "
      "yaw %.2f deg, x %.1f mm, y %.1f mm\n",
      method.c_str(), m.height_mm, m.pitch_deg, e.roll_deg, m.yaw_deg, m.x_mm, m.y_mm);
  if (std::abs(e.roll_deg) > 1.0) {
    std::fprintf(stderr,
                 "groundeye calibrate: warning: the camera is rolled by %.1f deg; the robot file "
                 "assumes a level camera: straighten it and measure again\n",
                 e.roll_deg);
  }
  if (a.robot.empty()) {
    std::printf(
        "robot file snippet:\ncamera:\n  mount:\n    height_mm: %.1f\n    pitch_deg: %.2f\n"
        "    x_mm: %.1f\n    y_mm: %.1f\n    yaw_deg: %.2f\n",
        m.height_mm, m.pitch_deg, m.x_mm, m.y_mm, m.yaw_deg);
    return 0;
  }
  std::ifstream in(a.robot, std::ios::binary);
  if (!in) throw CalibrationError(a.robot + ": cannot open the robot file");
  std::ostringstream text;
  text << in.rdbuf();
  in.close();
  const RobotConfig before = load_robot_config_string(text.str(), a.robot);
  if (const auto mismatch = resolution_mismatch(cam, a.camera, before.camera.width,
                                                before.camera.height, a.robot + "'s camera")) {
    throw CalibrationError(*mismatch);
  }
  const std::string updated = update_robot_text(text.str(), a.robot, m);
  const RobotConfig after = load_robot_config_string(updated, a.robot);
  if (std::abs(after.camera.mount.height_mm - m.height_mm) > 0.1 ||
      std::abs(after.camera.mount.pitch_deg - m.pitch_deg) > 0.01) {
    throw CalibrationError(a.robot +
                           ": could not update camera.mount in place; paste the "
                           "values above by hand");
  }
  std::ofstream out(a.robot, std::ios::binary | std::ios::trunc);
  out << updated;
  out.flush();
  if (!out) throw std::runtime_error(a.robot + ": cannot write the robot file");
  std::printf("updated camera.mount in %s\n", a.robot.c_str());
  return 0;
}

template <class Fn>
int refusing(const char* what, Fn fn) {
  try {
    return fn();
  } catch (const CalibrationError& e) {
    std::fprintf(stderr, "groundeye calibrate %s: %s\n", what, e.what());
    return 2;
  }
}

}  // namespace

Command add_calibrate_command(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand(
      "calibrate",
      "Calibrate the camera: intrinsics from chessboard pictures, then its height and pitch\n"
      "from a chessboard on the floor or four measured floor points.");
  cmd->require_subcommand(1);

  auto ia = std::make_shared<IntrinsicsArgs>();
  CLI::App* intrinsics = cmd->add_subcommand(
      "intrinsics",
      "Intrinsics (focal lengths, principal point, plumb_bob distortion) from pictures of a\n"
      "chessboard held at different tilts; writes a ROS camera_info YAML file.");
  intrinsics->add_option("images", ia->inputs, "Chessboard pictures, or folders of them")
      ->required();
  intrinsics->add_option("--board", ia->board.board, "Inner corners, COLSxROWS (e.g. 9x6)")
      ->required();
  intrinsics->add_option("--square", ia->board.square_mm, "Side of one square, mm")
      ->required()
      ->check(CLI::Range(0.1, 1000.0));
  intrinsics->add_option("-o,--out", ia->out, "Camera file to write, e.g. camera.yaml")->required();
  intrinsics->add_option("--name", ia->name, "camera_name in the file")->capture_default_str();
  intrinsics->add_flag("--k3", ia->k3, "Also fit the k3 radial term (wide-angle lenses)");
  intrinsics->add_flag("-q,--quiet", ia->quiet, "Only the result, no per-image progress");

  auto ga = std::make_shared<GroundArgs>();
  CLI::App* ground = cmd->add_subcommand(
      "ground",
      "The camera's height, pitch, yaw and position on the robot from one picture of a\n"
      "chessboard lying flat on the floor (--board, --square, --board-x, --board-y: where its\n"
      "inner corner nearest the robot on the left lies, ahead of and left of the base centre)\n"
      "or from four floor points whose pixels and positions you measured (--points).");
  ground->add_option("image", ga->image, "Picture from the robot's camera")->required();
  ground->add_option("--camera", ga->camera, "Camera file from calibrate intrinsics")->required();
  ground->add_option("--board", ga->board.board, "Inner corners, COLSxROWS");
  ground->add_option("--square", ga->board.square_mm, "Side of one square, mm")
      ->check(CLI::Range(0.1, 1000.0));
  ground
      ->add_option_function<double>(
          "--board-x",
          [ga](double v) {
            ga->board_x_mm = v;
            ga->board_x_given = true;
          },
          "Distance ahead of the base centre of the board's nearest-left inner corner, mm")
      ->check(CLI::Range(0.0, 20000.0));
  ground->add_option("--board-y", ga->board_y_mm, "Its distance left of the base centre, mm")
      ->check(CLI::Range(-20000.0, 20000.0))
      ->capture_default_str();
  ground->add_option("--points", ga->points,
                     "Four floor points \"u,v,x,y;...\" (';' or spaces between points): pixel "
                     "column and row, then mm ahead and left of the base centre");
  ground->add_option("--robot", ga->robot, "Robot file whose camera.mount to update in place")
      ->check(CLI::ExistingFile);

  return {cmd, [intrinsics, ia, ga] {
            if (*intrinsics)
              return refusing("intrinsics", [&] { return calibrate_intrinsics(*ia); });
            return refusing("ground", [&] { return calibrate_ground(*ga); });
          }};
}

}  // namespace ge::app
