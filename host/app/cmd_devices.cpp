// `groundeye devices`: the V4L2 capture devices on this machine with their formats, frame
// sizes and rates, to choose camera.device, width, height and fps for a robot file.

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "hal/linux/v4l2_camera.hpp"
#include "host/app/commands.hpp"

namespace ge::app {

namespace {

namespace v4l2 = hal::linux_hal;

std::string rates_text(const v4l2::V4l2FrameSize& size) {
  char buffer[64];
  if (size.rates.empty()) {
    if (size.max_fps <= 0.0) return "rate not reported";
    std::snprintf(buffer, sizeof buffer, "%.4g to %.4g fps", size.min_fps, size.max_fps);
    return buffer;
  }
  std::string text;
  for (const v4l2::V4l2FrameRate& r : size.rates) {
    std::snprintf(buffer, sizeof buffer, "%s%.4g", text.empty() ? "" : " ", r.fps());
    text += buffer;
  }
  return text + " fps";
}

void print_device(const v4l2::V4l2DeviceInfo& info) {
  std::printf("%s: %s (driver %s, %s)\n", info.path.c_str(), info.card.c_str(), info.driver.c_str(),
              info.bus_info.c_str());
  if (info.formats.empty()) std::printf("  no capture formats listed\n");
  for (const v4l2::V4l2FormatInfo& f : info.formats) {
    std::printf("  %s  %s%s\n", f.fourcc_text.c_str(), f.description.c_str(),
                f.supported || f.fourcc_text == "MJPG"
                    ? ""
                    : "  (groundeye cannot use it: YUYV or MJPEG only)");
    if (f.size_range && f.sizes.size() == 2) {
      std::printf("    %u x %u to %u x %u: %s\n", f.sizes[0].width, f.sizes[0].height,
                  f.sizes[1].width, f.sizes[1].height, rates_text(f.sizes[1]).c_str());
      continue;
    }
    for (const v4l2::V4l2FrameSize& s : f.sizes) {
      std::printf("    %u x %u: %s\n", s.width, s.height, rates_text(s).c_str());
    }
  }
}

int list_cameras(const std::string& dir, bool all) {
  const std::vector<std::string> nodes = v4l2::list_devices(dir);
  int shown = 0;
  for (const std::string& node : nodes) {
    const v4l2::V4l2Probe probe = v4l2::describe(node);
    if (!probe.ok) {
      // A webcam registers metadata nodes next to its capture node: not worth a line unless
      // asked, but a node that could not be opened at all (permissions) is.
      if (all || probe.error != core::ErrorCode::kNotSupported) {
        std::printf("%s\n", probe.message.c_str());
      }
      continue;
    }
    if (shown > 0) std::printf("\n");
    print_device(probe.info);
    ++shown;
  }
  if (shown == 0) {
    std::printf(
        "no V4L2 capture devices found in %s (%zu video node%s); plug in a camera, or "
        "check that its driver is loaded\n",
        dir.c_str(), nodes.size(), nodes.size() == 1 ? "" : "s");
  }
  return 0;
}

}  // namespace

Command add_devices_command(CLI::App& app) {
  struct Args {
    std::string dir = "/dev";
    bool all = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "devices",
      "List the cameras (V4L2 capture devices) with their formats, frame sizes and frame\n"
      "rates, to fill in camera.device, width, height and fps of a robot file.");
  cmd->add_option("--dir", args->dir, "Folder holding the video* device nodes.")
      ->capture_default_str();
  cmd->add_flag("-a,--all", args->all,
                "Also name the video nodes that are not capture devices (metadata, output).");
  return {cmd, [args] { return list_cameras(args->dir, args->all); }};
}

}  // namespace ge::app
