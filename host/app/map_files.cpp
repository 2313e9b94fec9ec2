#include "host/app/map_files.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <stdexcept>

namespace ge::app {

namespace {

void check_cells(std::span<const std::int8_t> cells, const mapping::GridInfo& info,
                 const char* what) {
  if (info.width <= 0 || info.height <= 0 || info.cell_mm <= 0 ||
      cells.size() < static_cast<std::size_t>(info.width) * static_cast<std::size_t>(info.height)) {
    throw std::runtime_error(std::string(what) + ": the grid is empty or smaller than " +
                             std::to_string(info.width) + " x " + std::to_string(info.height) +
                             " cells: export the grid before writing it");
  }
}

std::int8_t cell(std::span<const std::int8_t> cells, const mapping::GridInfo& info, int col,
                 int row) {
  return cells[static_cast<std::size_t>(row) * static_cast<std::size_t>(info.width) +
               static_cast<std::size_t>(col)];
}

}  // namespace

std::vector<std::uint8_t> ros_map_pgm(std::span<const std::int8_t> cells,
                                      const mapping::GridInfo& info,
                                      const MapFileOptions& options) {
  check_cells(cells, info, "map export");
  const std::string header = "P5\n# groundeye occupancy grid, " + std::to_string(info.cell_mm) +
                             " mm cells\n" + std::to_string(info.width) + " " +
                             std::to_string(info.height) + "\n255\n";
  std::vector<std::uint8_t> out(header.begin(), header.end());
  out.reserve(out.size() + static_cast<std::size_t>(info.width) * info.height);
  // map_saver writes the image top row first: the highest world y.
  for (int row = info.height - 1; row >= 0; --row) {
    for (int col = 0; col < info.width; ++col) {
      const int v = cell(cells, info, col, row);
      std::uint8_t px = 205;
      if (v >= 0 && v <= options.free_percent)
        px = 254;
      else if (v >= options.occupied_percent)
        px = 0;
      out.push_back(px);
    }
  }
  return out;
}

std::string ros_map_yaml(const std::string& image_name, const mapping::GridInfo& info) {
  std::ostringstream y;
  y.precision(10);
  y << "image: " << image_name << "\n"
    << "resolution: " << info.cell_mm / 1000.0 << "\n"
    << "origin: [" << info.origin_x_mm / 1000.0 << ", " << info.origin_y_mm / 1000.0 << ", 0.0]\n"
    << "negate: 0\n"
    << "occupied_thresh: 0.65\n"
    << "free_thresh: 0.196\n"
    << "mode: trinary\n";
  return y.str();
}

std::vector<std::filesystem::path> write_ros_map(const std::filesystem::path& stem,
                                                 std::span<const std::int8_t> cells,
                                                 const mapping::GridInfo& info,
                                                 const MapFileOptions& options) {
  std::filesystem::path pgm = stem, yaml = stem;
  pgm += ".pgm";
  yaml += ".yaml";
  const std::vector<std::uint8_t> bytes = ros_map_pgm(cells, info, options);
  {
    std::ofstream f(pgm, std::ios::binary);
    f.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
    if (!f) {
      throw std::runtime_error("cannot write " + pgm.string() +
                               ": check that the folder exists and is writable");
    }
  }
  std::ofstream f(yaml);
  f << ros_map_yaml(pgm.filename().string(), info);
  if (!f) {
    throw std::runtime_error("cannot write " + yaml.string() +
                             ": check that the folder exists and is writable");
  }
  return {pgm, yaml};
}

void write_grid_png(const std::filesystem::path& path, std::span<const std::int8_t> cells,
                    const mapping::GridInfo& info, const MapPicture& pic, int pixels_per_cell) {
  check_cells(cells, info, path.string().c_str());
  const int s = std::clamp(pixels_per_cell, 1, 64);
  const int caption_h = 24;
  const int w = info.width * s, h = info.height * s;
  cv::Mat img(h + caption_h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  for (int row = 0; row < info.height; ++row) {
    for (int col = 0; col < info.width; ++col) {
      const int v = cell(cells, info, col, row);
      cv::Scalar colour(160, 160, 160);  // unknown
      if (v >= 0) {
        const int g = 255 - v * 255 / 100;
        colour = cv::Scalar(g, g, g);
      }
      const int top = caption_h + (info.height - 1 - row) * s;
      cv::rectangle(img, cv::Rect(col * s, top, s, s), colour, cv::FILLED);
    }
  }
  const double mm_per_px = static_cast<double>(info.cell_mm) / s;
  auto px = [&](double x_mm, double y_mm) {  // world -> picture (y up)
    return cv::Point(
        static_cast<int>(std::lround((x_mm - info.origin_x_mm) / mm_per_px)),
        caption_h + h - static_cast<int>(std::lround((y_mm - info.origin_y_mm) / mm_per_px)));
  };
  const double c = std::cos(pic.robot.yaw_rad), sn = std::sin(pic.robot.yaw_rad);
  auto world = [&](double rx, double ry) {  // robot frame -> world
    return px(pic.robot.x_mm + c * rx - sn * ry, pic.robot.y_mm + sn * rx + c * ry);
  };
  auto wedge = [&](double ox, double oy, double yaw, double half, double range) {
    std::vector<cv::Point> pts{world(ox, oy)};
    for (int k = 0; k <= 16; ++k) {
      const double a = yaw - half + 2 * half * k / 16.0;
      pts.push_back(world(ox + range * std::cos(a), oy + range * std::sin(a)));
    }
    return pts;
  };
  for (const MapPicture::Outline& o : pic.outlines) {
    std::vector<cv::Point> pts;
    for (const auto& [x, y] : o.points_mm) pts.push_back(px(x, y));
    cv::polylines(img, pts, true, o.blue ? cv::Scalar(230, 120, 0) : cv::Scalar(0, 0, 255), 1,
                  cv::LINE_AA);
  }
  if (pic.has_camera) {
    const std::vector<cv::Point> fov = wedge(pic.camera_x_mm, pic.camera_y_mm, pic.camera_yaw_rad,
                                             pic.camera_hfov_rad / 2, pic.camera_range_mm);
    cv::polylines(img, fov, true, cv::Scalar(200, 120, 0), 1, cv::LINE_AA);
  }
  for (std::size_t i = 0; i < pic.rangers.size(); ++i) {
    const mapping::RangerGeometry& r = pic.rangers[i];
    double range = r.max_mm;
    bool echo = false;
    if (i < pic.ranges.size() && pic.ranges[i].status == hal::RangeStatus::kValid) {
      range = std::min<double>(pic.ranges[i].range_mm, r.max_mm);
      echo = true;
    }
    const std::vector<cv::Point> cone =
        wedge(r.x_mm, r.y_mm, r.yaw_rad, r.beam_width_rad / 2, range);
    cv::polylines(img, cone, true, echo ? cv::Scalar(0, 140, 255) : cv::Scalar(0, 200, 0), 1,
                  cv::LINE_AA);
  }
  const double hl = pic.robot_length_mm / 2, hw = pic.robot_width_mm / 2;
  const std::vector<cv::Point> body{world(hl, hw), world(hl, -hw), world(-hl, -hw), world(-hl, hw)};
  cv::polylines(img, body, true, cv::Scalar(0, 0, 220), 2, cv::LINE_AA);
  cv::arrowedLine(img, world(0, 0), world(hl * 1.5, 0), cv::Scalar(0, 0, 220), 2, cv::LINE_AA);
  cv::rectangle(img, cv::Point(0, 0), cv::Point(w, caption_h - 1), cv::Scalar(255, 255, 255),
                cv::FILLED);
  char scale[64];
  std::snprintf(scale, sizeof scale, "  %d mm cells", info.cell_mm);
  cv::putText(img, pic.caption + scale, cv::Point(4, 16), cv::FONT_HERSHEY_SIMPLEX, 0.45,
              cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  if (!cv::imwrite(path.string(), img)) {
    throw std::runtime_error("cannot write " + path.string() +
                             ": check that the folder exists and is writable");
  }
}

}  // namespace ge::app
