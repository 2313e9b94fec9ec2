// `groundeye label`: the floor segmentation on the user's own still images, image folders or
// video files. Writes <name>.png masks (255 floor, 0 not floor, the input's size) and
// overlay/<name>.png pictures. Without sensors it seeds from the safe region in front of the
// camera (Yu et al. Fig. 6); with a robot file that gives the camera's intrinsics and pitch,
// nothing above the horizon is called floor.

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <optional>
#include <string>
#include <vector>

#include "host/app/commands.hpp"
#include "host/app/image_files.hpp"
#include "host/vision/floor_segmenter.hpp"

namespace ge::app {

namespace {

struct LabelArgs {
  std::vector<std::string> inputs;
  std::string out;
  std::string config;
  int max_side = 320;
};

// Horizon row as a fraction of the image height, from the robot file's camera (pinhole:
// a ray pitch_deg above the optical axis is horizontal), or nothing when uncalibrated.
std::optional<double> horizon_fraction(const RobotConfig& c) {
  if (!c.camera.intrinsics) return std::nullopt;
  const double pitch = c.camera.mount.pitch_deg * M_PI / 180.0;
  const double v = c.camera.intrinsics->cy - c.camera.intrinsics->fy * std::tan(pitch);
  return v / static_cast<double>(c.camera.height);
}

// The segmentation's parameters for still images and videos: the defaults, but the
// classification's threshold at 48 (vision/floor_model.hpp), the one it had before the
// running pipeline went to 40. The lower threshold is guarded there by the motion lane's
// obstacle features (bands, joins, the negative sample), which a picture does not have, and
// it was measured on the simulator only: on real photographs the stricter rule stands.
vision::SegmenterParams label_params() {
  vision::SegmenterParams p;
  p.model.score_threshold = 48;
  return p;
}

class Labeller {
 public:
  Labeller(const LabelArgs& a, std::optional<double> horizon) : args_(a), horizon_(horizon) {}

  // Segments one BGR image; returns the mask at the image's own size.
  cv::Mat label(const cv::Mat& bgr) {
    const cv::Size ws = working_size(bgr.size(), args_.max_side);
    if (!segmenter_ || segmenter_->width() != ws.width || segmenter_->height() != ws.height) {
      segmenter_ = std::make_unique<vision::FloorSegmenter>(ws.width, ws.height, label_params());
    }
    cv::Mat small;
    cv::resize(bgr, small, ws, 0, 0, cv::INTER_AREA);
    const YuvImage yuv = bgr_to_yuv601(small);
    cv::Mat mask(ws, CV_8U), conf(ws, CV_8U);
    const vision::ConstPlaneView y(yuv.y.data(), ws.width, ws.height, ws.width);
    const vision::ConstPlaneView u(yuv.u.data(), ws.width, ws.height, ws.width);
    const vision::ConstPlaneView v(yuv.v.data(), ws.width, ws.height, ws.width);
    segmenter_->segment(
        y, u, v, vision::SeedInputs{},
        vision::PlaneView{mask.data, ws.width, ws.height, static_cast<int>(mask.step)},
        vision::PlaneView{conf.data, ws.width, ws.height, static_cast<int>(conf.step)});
    if (horizon_) {
      const int rows = std::clamp(static_cast<int>(std::ceil(*horizon_ * ws.height)), 0, ws.height);
      if (rows > 0) mask.rowRange(0, rows).setTo(0);
    }
    cv::Mat full;
    cv::resize(mask, full, bgr.size(), 0, 0, cv::INTER_NEAREST);
    return full;
  }
  void forget() {
    if (segmenter_) segmenter_->reset();
  }

 private:
  const LabelArgs& args_;
  std::optional<double> horizon_;
  std::unique_ptr<vision::FloorSegmenter> segmenter_;
};

void write_outputs(const std::filesystem::path& out, const std::string& stem, const cv::Mat& bgr,
                   const cv::Mat& mask) {
  write_png_or_throw(mask, out / (stem + ".png"));
  write_png_or_throw(floor_overlay(bgr, mask), out / "overlay" / (stem + ".png"));
}

int label(const LabelArgs& a) {
  std::optional<double> horizon;
  if (!a.config.empty()) horizon = horizon_fraction(load_config(a.config));
  const InputList in = expand_inputs(a.inputs);
  int failed = 0;
  for (const std::string& m : in.missing) {
    std::fprintf(stderr, "groundeye label: %s: no such file or folder\n", m.c_str());
    ++failed;
  }
  const std::filesystem::path out(a.out);
  std::filesystem::create_directories(out / "overlay");
  Labeller labeller(a, horizon);
  int written = 0;
  for (const std::filesystem::path& f : in.files) {
    const std::string stem = f.stem().string();
    if (is_video_file(f)) {
      cv::VideoCapture video(f.string());
      if (!video.isOpened()) {
        std::fprintf(stderr,
                     "groundeye label: %s: cannot open the video (unsupported codec or corrupt "
                     "file); skipped\n",
                     f.string().c_str());
        ++failed;
        continue;
      }
      labeller.forget();  // frames of one video share the floor model (HMMR eq. 5 recall)
      cv::Mat frame;
      int n = 0;
      while (video.read(frame) && !frame.empty()) {
        char name[32];
        std::snprintf(name, sizeof name, "_%06d", n++);
        write_outputs(out, stem + name, frame, labeller.label(frame));
        ++written;
      }
      std::printf("%s: %d frames\n", f.string().c_str(), n);
      continue;
    }
    if (!is_image_file(f)) {
      std::fprintf(stderr,
                   "groundeye label: %s: not an image or video file this tool reads "
                   "(png, jpg, bmp, tif, webp, pgm/ppm; mp4, avi, mkv, mov, webm); skipped\n",
                   f.string().c_str());
      ++failed;
      continue;
    }
    cv::Mat img;
    try {
      img = cv::imread(f.string(), cv::IMREAD_COLOR);
    } catch (const cv::Exception&) {
      img.release();
    }
    if (img.empty()) {
      std::fprintf(
          stderr,
          "groundeye label: %s: cannot decode the image (corrupt or unsupported); skipped\n",
          f.string().c_str());
      ++failed;
      continue;
    }
    labeller.forget();  // still images are independent
    write_outputs(out, stem, img, labeller.label(img));
    ++written;
  }
  std::printf("labelled %d image%s into %s (masks: <name>.png, pictures: overlay/<name>.png)%s\n",
              written, written == 1 ? "" : "s", out.string().c_str(), failed ? "" : "");
  if (failed > 0)
    std::fprintf(stderr, "groundeye label: %d input%s failed\n", failed, failed == 1 ? "" : "s");
  return failed > 0 ? 1 : 0;
}

}  // namespace

Command add_label_command(CLI::App& app) {
  auto a = std::make_shared<LabelArgs>();
  CLI::App* cmd = app.add_subcommand(
      "label",
      "Find the floor in still images, image folders or video files. Writes a mask per image\n"
      "(<name>.png: 255 floor, 0 not floor, the input's size) and a picture of it\n"
      "(overlay/<name>.png). Seeds from the bottom centre of the image, which must be floor.");
  cmd->add_option("inputs", a->inputs, "Image files, folders of images, or video files")
      ->required();
  cmd->add_option("-o,--out", a->out, "Folder for the masks and overlays")->required();
  cmd->add_option(
         "-c,--config", a->config,
         "Robot file: with camera intrinsics and pitch, nothing above the horizon is floor")
      ->check(CLI::ExistingFile);
  cmd->add_option("--max-side", a->max_side, "Working resolution: the longer side in pixels")
      ->check(CLI::Range(32, 4096))
      ->capture_default_str();
  return {cmd, [a] { return label(*a); }};
}

}  // namespace ge::app
