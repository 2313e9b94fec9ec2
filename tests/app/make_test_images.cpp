// Writes the inputs of the label/eval CLI tests into a folder: a synthetic floor scene
// (textured floor, white wall, blue box, the floor 255 in its ground truth), a portrait
// variant, a corrupt "image" and a ground-truth mask of the wrong size.
//   ge_make_test_images DIR

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <random>

namespace {

void scene(int w, int h, cv::Mat& bgr, cv::Mat& truth) {
  bgr.create(h, w, CV_8UC3);
  truth.create(h, w, CV_8U);
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> n(-10, 10);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const bool wall = y < h * 2 / 5;
      const bool box = x > w / 2 && x < w * 3 / 4 && y > h / 2 && y < h * 3 / 4;
      cv::Vec3b c;
      if (wall) {
        c = cv::Vec3b(225, 228, 230);
      } else if (box) {
        c = cv::Vec3b(170, 60, 30);
      } else {
        const int k = n(rng);
        c = cv::Vec3b(cv::saturate_cast<uchar>(70 + k), cv::saturate_cast<uchar>(105 + k),
                      cv::saturate_cast<uchar>(150 + k));
      }
      bgr.at<cv::Vec3b>(y, x) = c;
      truth.at<uchar>(y, x) = (!wall && !box) ? 255 : 0;
    }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: ge_make_test_images DIR\n");
    return 2;
  }
  const std::filesystem::path dir(argv[1]);
  std::filesystem::create_directories(dir / "images");
  std::filesystem::create_directories(dir / "gt");
  std::filesystem::create_directories(dir / "gt_wrong_size");
  cv::Mat bgr, truth;
  scene(640, 480, bgr, truth);
  cv::imwrite((dir / "images" / "landscape.png").string(), bgr);
  cv::imwrite((dir / "gt" / "landscape.png").string(), truth);
  scene(300, 500, bgr, truth);
  cv::imwrite((dir / "images" / "portrait.jpg").string(), bgr, {cv::IMWRITE_JPEG_QUALITY, 95});
  cv::imwrite((dir / "gt" / "portrait.png").string(), truth);
  cv::Mat small;
  scene(64, 48, small, truth);
  cv::imwrite((dir / "gt_wrong_size" / "landscape.png").string(), truth);
  std::ofstream(dir / "broken.png") << "this is not a PNG";
  return 0;
}
