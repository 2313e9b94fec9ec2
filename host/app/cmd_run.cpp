// `groundeye run`: the perception pipeline on the drivers the robot file names.

#include <unistd.h>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <string>
#include <thread>

#include "host/app/commands.hpp"
#include "host/app/drivers.hpp"
#include "host/app/perception_pipeline.hpp"
#include "host/app/robot_config.hpp"
#include "host/app/run_report.hpp"
#include "host/core/clock.hpp"

namespace ge::app {

namespace {

std::atomic<bool> g_interrupted{false};
extern "C" void on_signal(int) {
  g_interrupted.store(true);
}

struct RunArgs {
  std::string config;
  std::uint64_t frames = 300;
  bool unpaced = false;
  std::string out = "out/run";
  bool quiet = false;
  std::string motors = "on";  // "off": perception only, no motor controller is built
};

int run(const RunArgs& a) {
  const RobotConfig config = load_config(a.config);
  if (a.config.empty()) {
    std::fprintf(stderr,
                 "groundeye: no --config given: using the built-in demo robot "
                 "(mock drivers; `groundeye config show` prints it)\n");
  }
  const ge::core::MonotonicClock clock;
  Drivers drivers =
      make_drivers(config, clock, {.pace_camera = !a.unpaced, .motors = a.motors == "on"});
  if (drivers.motors == nullptr && !a.quiet) {
    std::fprintf(stderr,
                 "groundeye: --motors off: perception only, motors.driver (%s) not opened\n",
                 config.motors.driver.c_str());
  }

  std::filesystem::create_directories(a.out);
  if (const ge::core::Status s = drivers.camera->start(); !s.ok()) {
    std::fprintf(stderr,
                 "groundeye: camera (%s %s) did not start: %s. Check camera.device "
                 "and that no other program holds the camera.\n",
                 config.camera.driver.c_str(), config.camera.device.c_str(), s.error().message);
    return 3;
  }
  const ge::hal::ExposureControls controls{
      config.camera.exposure.auto_exposure, config.camera.exposure.exposure_100us,
      config.camera.exposure.auto_white_balance, config.camera.exposure.white_balance_k,
      config.camera.exposure.gain};
  if (const ge::core::Status s = drivers.camera->set_controls(controls); !s.ok()) {
    std::fprintf(stderr,
                 "groundeye: camera controls not applied (%s); continuing with the "
                 "device's own settings\n",
                 s.error().message);
  }
  stop_motors(drivers.motors.get());  // start from a known stop

  PerceptionPipeline pipeline(config, *drivers.camera, clock, clock, {.max_frames = a.frames});
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  if (!a.quiet) std::fprintf(stderr, "groundeye: %s\n", summary(config).c_str());
  const auto t0 = std::chrono::steady_clock::now();
  if (const ge::core::Status s = pipeline.start(); !s.ok()) {
    std::fprintf(stderr, "groundeye: pipeline did not start: %s\n", s.error().message);
    stop_motors(drivers.motors.get());
    return 3;
  }
  // Progress on the terminal, from the telemetry side (reads counters, never blocks stages).
  const bool tty = isatty(STDERR_FILENO) != 0;
  auto last_print = t0;
  while (!pipeline.finished()) {
    if (g_interrupted.load()) pipeline.request_stop();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    const auto now = std::chrono::steady_clock::now();
    if (!a.quiet && now - last_print > std::chrono::milliseconds(tty ? 200 : 2000)) {
      last_print = now;
      const double s = std::chrono::duration<double>(now - t0).count();
      const auto done = pipeline.sink().frames();
      std::fprintf(stderr, "%sgroundeye: %llu", tty ? "\r" : "",
                   static_cast<unsigned long long>(done));
      if (a.frames > 0) std::fprintf(stderr, "/%llu", static_cast<unsigned long long>(a.frames));
      std::fprintf(stderr, " frames, %.1f frames/s%s", s > 0 ? static_cast<double>(done) / s : 0.0,
                   tty ? "   " : "\n");
    }
  }
  pipeline.join();
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!a.quiet && tty) std::fprintf(stderr, "\n");
  drivers.camera->stop();
  stop_motors(drivers.motors.get());

  const RunReport report = make_report(config, pipeline, wall_s);
  if (!a.quiet) print_report(report, stdout);
  const std::string json = (std::filesystem::path(a.out) / "stats.json").string();
  write_report_json(report, json);
  std::string pngs;
  if (const ge::pipeline::FrameRecord* f = pipeline.last_frame(); f != nullptr) {
    const std::string frame_png = (std::filesystem::path(a.out) / "frame.png").string();
    const std::string floor_png = (std::filesystem::path(a.out) / "floor.png").string();
    write_frame_png(*f, frame_png);
    write_floor_overlay_png(*f, floor_png);
    pngs = ", " + frame_png + ", " + floor_png;
  }
  std::printf("\nresults: %s%s\n", json.c_str(), pngs.c_str());
  if (report.processed == 0) {
    std::fprintf(stderr, "groundeye: no frame reached the end of the pipeline\n");
    return 4;
  }
  return 0;
}

}  // namespace

Command add_run_command(CLI::App& app) {
  auto args = std::make_shared<RunArgs>();
  CLI::App* cmd = app.add_subcommand(
      "run",
      "Run the perception pipeline on the drivers the robot file names, then print\n"
      "per-stage statistics and write stats.json, frame.png and floor.png (the segmented\n"
      "floor over the newest frame) to --out.");
  cmd->add_option("-c,--config", args->config,
                  "Robot file (YAML). Default: the built-in demo robot (mock drivers).")
      ->check(CLI::ExistingFile);
  cmd->add_option("-n,--frames", args->frames,
                  "Stop after this many captured frames; 0 runs until Ctrl-C.")
      ->capture_default_str();
  cmd->add_flag("--unpaced", args->unpaced,
                "Mock camera only: deliver frames as fast as the pipeline asks, instead of "
                "at camera.fps (shows the pipeline's throughput).");
  cmd->add_option("-o,--out", args->out, "Folder for stats.json, frame.png and floor.png.")
      ->capture_default_str();
  cmd->add_flag("-q,--quiet", args->quiet, "Print only where the results are.");
  cmd->add_option("--motors", args->motors,
                  "on: build the motor controller the robot file names (held stopped); off: "
                  "perception only, the motor controller is not opened.")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  return {cmd, [args] { return run(*args); }};
}

}  // namespace ge::app
