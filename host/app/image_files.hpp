#pragma once
// Image and video files for the tools (`groundeye label`, `groundeye eval`): finding them,
// reading them with OpenCV, and turning a colour image into the planes the floor segmenter
// takes. Tool side: allocation and exceptions are fine here, nothing runs per camera frame.

#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace ge::app {

[[nodiscard]] bool is_image_file(const std::filesystem::path& p);
[[nodiscard]] bool is_video_file(const std::filesystem::path& p);

// Expands the command line's inputs: files stay, folders give their image and video files
// (sorted, not recursive). Inputs that do not exist are returned in missing.
struct InputList {
  std::vector<std::filesystem::path> files;
  std::vector<std::string> missing;
};
[[nodiscard]] InputList expand_inputs(const std::vector<std::string>& inputs);

// Working-resolution planes from an 8-bit BGR image: Y, U, V with the ITU-R BT.601 limited-
// range matrix a webcam's YUYV uses, so stills and camera frames look alike to the model.
struct YuvImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> y, u, v;
};
[[nodiscard]] YuvImage bgr_to_yuv601(const cv::Mat& bgr);

// The working size for an image: the longer side at most max_side, aspect kept, both even.
[[nodiscard]] cv::Size working_size(cv::Size input, int max_side);

// Writes a PNG; throws std::runtime_error naming the path when it cannot.
void write_png_or_throw(const cv::Mat& img, const std::filesystem::path& path);

// The image with floor pixels (mask non-zero) tinted green and the floor outline drawn.
[[nodiscard]] cv::Mat floor_overlay(const cv::Mat& bgr, const cv::Mat& mask);

}  // namespace ge::app
