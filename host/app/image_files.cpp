#include "host/app/image_files.hpp"

#include <algorithm>
#include <cctype>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace ge::app {

namespace {

std::string lower_extension(const std::filesystem::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return e;
}

std::uint8_t sat(double v) {
  return static_cast<std::uint8_t>(std::clamp(v + 0.5, 0.0, 255.0));
}

}  // namespace

bool is_image_file(const std::filesystem::path& p) {
  static const char* const kExt[] = {".png",  ".jpg",  ".jpeg", ".bmp", ".tif",
                                     ".tiff", ".webp", ".pgm",  ".ppm"};
  const std::string e = lower_extension(p);
  return std::any_of(std::begin(kExt), std::end(kExt), [&](const char* k) { return e == k; });
}

bool is_video_file(const std::filesystem::path& p) {
  static const char* const kExt[] = {".mp4", ".avi", ".mkv", ".mov", ".webm", ".mjpg", ".mjpeg"};
  const std::string e = lower_extension(p);
  return std::any_of(std::begin(kExt), std::end(kExt), [&](const char* k) { return e == k; });
}

InputList expand_inputs(const std::vector<std::string>& inputs) {
  InputList out;
  for (const std::string& in : inputs) {
    const std::filesystem::path p(in);
    std::error_code ec;
    if (std::filesystem::is_directory(p, ec)) {
      std::vector<std::filesystem::path> found;
      for (const auto& entry : std::filesystem::directory_iterator(p, ec)) {
        if (entry.is_regular_file() &&
            (is_image_file(entry.path()) || is_video_file(entry.path()))) {
          found.push_back(entry.path());
        }
      }
      std::sort(found.begin(), found.end());
      out.files.insert(out.files.end(), found.begin(), found.end());
    } else if (std::filesystem::exists(p, ec)) {
      out.files.push_back(p);
    } else {
      out.missing.push_back(in);
    }
  }
  return out;
}

YuvImage bgr_to_yuv601(const cv::Mat& bgr) {
  YuvImage img;
  img.width = bgr.cols;
  img.height = bgr.rows;
  const std::size_t n = static_cast<std::size_t>(bgr.cols) * static_cast<std::size_t>(bgr.rows);
  img.y.resize(n);
  img.u.resize(n);
  img.v.resize(n);
  for (int r = 0; r < bgr.rows; ++r) {
    const auto* row = bgr.ptr<cv::Vec3b>(r);
    for (int c = 0; c < bgr.cols; ++c) {
      const double b = row[c][0], g = row[c][1], rr = row[c][2];
      const std::size_t i = static_cast<std::size_t>(r) * static_cast<std::size_t>(bgr.cols) +
                            static_cast<std::size_t>(c);
      img.y[i] = sat(16.0 + 0.257 * rr + 0.504 * g + 0.098 * b);
      img.u[i] = sat(128.0 - 0.148 * rr - 0.291 * g + 0.439 * b);
      img.v[i] = sat(128.0 + 0.439 * rr - 0.368 * g - 0.071 * b);
    }
  }
  return img;
}

cv::Size working_size(cv::Size input, int max_side) {
  const int longer = std::max(input.width, input.height);
  const double s = longer > max_side ? static_cast<double>(max_side) / longer : 1.0;
  auto even = [](double v) { return std::max(2, static_cast<int>(v / 2.0 + 0.5) * 2); };
  return {even(input.width * s), even(input.height * s)};
}

void write_png_or_throw(const cv::Mat& img, const std::filesystem::path& path) {
  bool ok = false;
  try {
    ok = cv::imwrite(path.string(), img);
  } catch (const cv::Exception&) {
    ok = false;
  }
  if (!ok)
    throw std::runtime_error("cannot write " + path.string() +
                             ": check that the folder is writable");
}

cv::Mat floor_overlay(const cv::Mat& bgr, const cv::Mat& mask) {
  cv::Mat out = bgr.clone();
  for (int y = 0; y < out.rows; ++y) {
    auto* row = out.ptr<cv::Vec3b>(y);
    const auto* m = mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < out.cols; ++x) {
      if (m[x] == 0) continue;
      row[x] = cv::Vec3b(static_cast<std::uint8_t>(row[x][0] * 0.6),
                         static_cast<std::uint8_t>(row[x][1] * 0.6 + 102),
                         static_cast<std::uint8_t>(row[x][2] * 0.6));
    }
  }
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  cv::drawContours(out, contours, -1, cv::Scalar(0, 255, 0), std::max(1, out.cols / 320));
  return out;
}

}  // namespace ge::app
