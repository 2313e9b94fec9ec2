// `groundeye eval`: scores floor masks against ground-truth masks of the same names.

#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "host/app/commands.hpp"
#include "host/app/image_files.hpp"
#include "host/vision/segmentation_metrics.hpp"

namespace ge::app {

namespace {

struct EvalArgs {
  std::string pred;
  std::string gt;
  bool per_file = false;
};

cv::Mat read_mask(const std::filesystem::path& p) {
  try {
    return cv::imread(p.string(), cv::IMREAD_GRAYSCALE);
  } catch (const cv::Exception&) {
    return {};
  }
}

int eval(const EvalArgs& a) {
  std::map<std::string, std::filesystem::path> preds;
  for (const auto& p : expand_inputs({a.pred}).files) {
    if (is_image_file(p)) preds[p.stem().string()] = p;
  }
  const InputList truths = expand_inputs({a.gt});
  if (!truths.missing.empty() || truths.files.empty()) {
    std::fprintf(stderr, "groundeye eval: %s: no ground-truth masks found\n", a.gt.c_str());
    return 2;
  }
  vision::MaskCounts total;
  double tanimoto_sum = 0;
  int frames = 0, frames_ge_09 = 0, failed = 0;
  for (const auto& t : truths.files) {
    if (!is_image_file(t)) continue;
    const std::string stem = t.stem().string();
    const auto it = preds.find(stem);
    if (it == preds.end()) {
      std::fprintf(stderr, "groundeye eval: %s: no prediction named %s.* in %s\n",
                   t.string().c_str(), stem.c_str(), a.pred.c_str());
      ++failed;
      continue;
    }
    const cv::Mat gt = read_mask(t);
    const cv::Mat pr = read_mask(it->second);
    if (gt.empty() || pr.empty()) {
      std::fprintf(stderr, "groundeye eval: %s: cannot decode the mask; skipped\n",
                   (gt.empty() ? t : it->second).string().c_str());
      ++failed;
      continue;
    }
    if (gt.size() != pr.size()) {
      std::fprintf(
          stderr,
          "groundeye eval: %s is %d x %d but %s is %d x %d: a mask must have its image's size\n",
          it->second.string().c_str(), pr.cols, pr.rows, t.string().c_str(), gt.cols, gt.rows);
      ++failed;
      continue;
    }
    const vision::MaskCounts c = vision::count_mask(
        vision::ConstPlaneView(pr.data, pr.cols, pr.rows, static_cast<int>(pr.step)),
        vision::ConstPlaneView(gt.data, gt.cols, gt.rows, static_cast<int>(gt.step)));
    total += c;
    tanimoto_sum += c.tanimoto();
    frames_ge_09 += c.tanimoto() >= 0.9 ? 1 : 0;
    ++frames;
    if (a.per_file) {
      std::printf("%-40s tanimoto %.3f  accuracy %.3f\n", stem.c_str(), c.tanimoto(),
                  c.pixel_accuracy());
    }
  }
  if (frames > 0) {
    std::printf("frames                  %d\n", frames);
    std::printf("pixel_accuracy          %.4f\n", total.pixel_accuracy());
    std::printf("obstacle_miss_rate      %.4f\n", total.obstacle_miss_rate());
    std::printf("false_obstacle_rate     %.4f\n", total.false_obstacle_rate());
    std::printf("tanimoto_mean           %.4f   (floor IoU, HMMR eq. 7)\n", tanimoto_sum / frames);
    std::printf("frames_tanimoto_ge_0_9  %.4f\n", static_cast<double>(frames_ge_09) / frames);
  }
  if (failed > 0)
    std::fprintf(stderr, "groundeye eval: %d mask%s could not be scored\n", failed,
                 failed == 1 ? "" : "s");
  return failed > 0 || frames == 0 ? 1 : 0;
}

}  // namespace

Command add_eval_command(CLI::App& app) {
  auto a = std::make_shared<EvalArgs>();
  CLI::App* cmd = app.add_subcommand(
      "eval",
      "Score floor masks against ground truth of the same names: pixel accuracy, obstacle\n"
      "miss rate, false obstacle rate, Tanimoto index (floor IoU) and the share of frames\n"
      "with Tanimoto >= 0.9. Masks: non-zero = floor; ground truth: 255 floor, 0 not floor,\n"
      "any other value (e.g. 128, not visible) is not scored.");
  cmd->add_option("--pred", a->pred, "Folder of predicted masks (e.g. from groundeye label)")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--gt", a->gt, "Folder of ground-truth masks")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_flag("--per-file", a->per_file, "Also print each file's scores");
  return {cmd, [a] { return eval(*a); }};
}

}  // namespace ge::app
