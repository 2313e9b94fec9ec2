// The ROS map_server export on a small grid: P5 header, rows flipped so the image's top is
// the highest y, trinary grey levels, and the YAML keys map_server reads.

#include "host/app/map_files.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace ge::app {
namespace {

// 3 x 2 cells; row 0 (lowest y): unknown, free (0), 24%; row 1: 50%, 90%, 100%.
const std::vector<std::int8_t> kCells{-1, 0, 24, 50, 90, 100};
const mapping::GridInfo kInfo{3, 2, 50, -1500.0, 250.0};

TEST(RosMapPgm, IsAP5ImageWithTheHighestRowFirstAndTrinaryGreys) {
  const std::vector<std::uint8_t> pgm = ros_map_pgm(kCells, kInfo);
  const std::string text(pgm.begin(), pgm.end());
  ASSERT_EQ(text.rfind("P5\n", 0), 0u);
  const std::string dims = "\n3 2\n255\n";
  const std::size_t at = text.find(dims);
  ASSERT_NE(at, std::string::npos);
  const std::vector<std::uint8_t> pixels(
      pgm.begin() + static_cast<std::ptrdiff_t>(at + dims.size()), pgm.end());
  // Top image row = grid row 1: 50% (neither) -> 205, 90% -> 0, 100% -> 0.
  // Bottom image row = grid row 0: unknown -> 205, 0% -> 254, 24% -> 254.
  EXPECT_EQ(pixels, (std::vector<std::uint8_t>{205, 0, 0, 205, 254, 254}));
}

TEST(RosMapYaml, NamesTheImageResolutionInMetresOriginAndThresholds) {
  const std::string y = ros_map_yaml("map.pgm", kInfo);
  EXPECT_NE(y.find("image: map.pgm\n"), std::string::npos);
  EXPECT_NE(y.find("resolution: 0.05\n"), std::string::npos);
  EXPECT_NE(y.find("origin: [-1.5, 0.25, 0.0]\n"), std::string::npos);
  EXPECT_NE(y.find("negate: 0\n"), std::string::npos);
  EXPECT_NE(y.find("occupied_thresh: 0.65\n"), std::string::npos);
  EXPECT_NE(y.find("free_thresh: 0.196\n"), std::string::npos);
  EXPECT_NE(y.find("mode: trinary\n"), std::string::npos);
}

// map_server's trinary reading: p = (255 - v) / 255 (negate 0); occupied above
// occupied_thresh, free below free_thresh, else unknown. The three grey levels round-trip.
TEST(RosMapYaml, TheGreyLevelsReadBackAsOccupiedFreeAndUnknown) {
  auto read_back = [](int v) {
    const double p = (255.0 - v) / 255.0;
    return p > 0.65 ? 100 : p < 0.196 ? 0 : -1;
  };
  EXPECT_EQ(read_back(0), 100);
  EXPECT_EQ(read_back(254), 0);
  EXPECT_EQ(read_back(205), -1);
}

TEST(WriteRosMap, WritesBothFilesAndTheYamlNamesThePgmBesideIt) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("ge_map_files_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto files = write_ros_map(dir / "grid", kCells, kInfo);
  ASSERT_EQ(files.size(), 2u);
  std::ifstream yaml(dir / "grid.yaml");
  const std::string text((std::istreambuf_iterator<char>(yaml)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("image: grid.pgm\n"), std::string::npos);
  EXPECT_EQ(std::filesystem::file_size(dir / "grid.pgm"), ros_map_pgm(kCells, kInfo).size());
  MapPicture pic;
  pic.robot = {-1400, 300, 0.3};
  pic.has_camera = true;
  pic.rangers = {{180, 60, 0, 0.26, 20, 4500}};
  pic.ranges = {{800, hal::RangeStatus::kValid, 0}};
  pic.caption = "test";
  write_grid_png(dir / "grid.png", kCells, kInfo, pic);
  EXPECT_GT(std::filesystem::file_size(dir / "grid.png"), 100u);
  std::filesystem::remove_all(dir);
}

TEST(WriteGridPng, DrawsTheOutlinesInWorldMillimetres) {
  // 20 x 20 unknown cells of 50 mm from (-1500, 250), 8 pixels a cell (6.25 mm a pixel) under
  // a 24-pixel caption; a red square and a blue one (a floor-coloured obstacle).
  const mapping::GridInfo info{20, 20, 50, -1500.0, 250.0};
  const std::vector<std::int8_t> unknown(400, -1);
  MapPicture pic;
  pic.robot = {-1000, 1000, 0};
  pic.outlines.push_back({{{-1400, 350}, {-1100, 350}, {-1100, 650}, {-1400, 650}}, false});
  pic.outlines.push_back({{{-800, 850}, {-600, 850}, {-600, 1050}, {-800, 1050}}, true});
  const std::filesystem::path file = std::filesystem::temp_directory_path() /
                                     ("ge_grid_png_" + std::to_string(::getpid()) + ".png");
  write_grid_png(file, unknown, info, pic);
  const cv::Mat img = cv::imread(file.string(), cv::IMREAD_COLOR);
  std::filesystem::remove(file);
  ASSERT_EQ(img.cols, 160);
  ASSERT_EQ(img.rows, 184);
  auto pixel = [&](double x_mm, double y_mm) {  // the strongest-coloured pixel within 1
    const int u = static_cast<int>((x_mm + 1500) / 6.25),
              v = 24 + 160 - static_cast<int>((y_mm - 250) / 6.25);
    cv::Vec3b best = img.at<cv::Vec3b>(v, u);
    for (int dv = -1; dv <= 1; ++dv)
      for (int du = -1; du <= 1; ++du) {
        const cv::Vec3b p = img.at<cv::Vec3b>(v + dv, u + du);
        if (std::abs(p[2] - p[0]) > std::abs(best[2] - best[0])) best = p;
      }
    return best;  // B, G, R
  };
  const cv::Vec3b red = pixel(-1250, 350), blue = pixel(-700, 1050), inside = pixel(-1250, 500);
  EXPECT_GT(red[2], red[0] + 100) << "the red square's lower edge";
  EXPECT_GT(blue[0], blue[2] + 100) << "the blue square's upper edge";
  EXPECT_EQ(inside[0], inside[2]) << "inside: the grey of unknown cells";
}

TEST(WriteRosMap, AnEmptyGridIsRefusedWithAMessage) {
  EXPECT_THROW((void)ros_map_pgm({}, mapping::GridInfo{}), std::runtime_error);
  EXPECT_THROW((void)write_ros_map("/nonexistent-folder/x", kCells, kInfo), std::runtime_error);
}

}  // namespace
}  // namespace ge::app
