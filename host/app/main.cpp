// groundeye: the command-line program. Composition root: reads the robot file, builds the
// drivers it names and the pipeline, runs it, reports.

#include <CLI/CLI.hpp>

#include <unistd.h>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "host/app/drivers.hpp"
#include "host/app/perception_pipeline.hpp"
#include "host/app/robot_config.hpp"
#include "host/app/run_report.hpp"
#include "host/core/clock.hpp"

namespace {

std::atomic<bool> g_interrupted{false};
extern "C" void on_signal(int) {
  g_interrupted.store(true);
}

constexpr const char* kVersion = "0.1.0";

struct RunArgs {
  std::string config;
  std::uint64_t frames = 300;
  bool unpaced = false;
  std::string out = "out/run";
  bool quiet = false;
};

ge::app::RobotConfig load_config(const std::string& path) {
  if (path.empty()) return ge::app::default_robot_config();
  return ge::app::load_robot_config_file(path);
}

// Puts the motors in a safe state: zero velocity, then released. Called on every way out.
void stop_motors(ge::hal::MotorController* motors) {
  if (motors == nullptr) return;
  (void)motors->set_velocity({0, 0});
  (void)motors->disable();
}

int run(const RunArgs& a) {
  const ge::app::RobotConfig config = load_config(a.config);
  if (a.config.empty()) {
    std::fprintf(stderr,
                 "groundeye: no --config given: using the built-in demo robot "
                 "(mock drivers; `groundeye config show` prints it)\n");
  }
  const ge::core::MonotonicClock clock;
  ge::app::Drivers drivers = ge::app::make_drivers(config, clock, {.pace_camera = !a.unpaced});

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

  ge::app::PerceptionPipeline pipeline(config, *drivers.camera, clock, clock,
                                       {.max_frames = a.frames});
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  if (!a.quiet) std::fprintf(stderr, "groundeye: %s\n", ge::app::summary(config).c_str());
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

  const ge::app::RunReport report = ge::app::make_report(config, pipeline, wall_s);
  if (!a.quiet) ge::app::print_report(report, stdout);
  const std::string json = (std::filesystem::path(a.out) / "stats.json").string();
  ge::app::write_report_json(report, json);
  std::string png;
  if (const ge::pipeline::FrameRecord* f = pipeline.last_frame(); f != nullptr) {
    png = (std::filesystem::path(a.out) / "frame.png").string();
    ge::app::write_frame_png(*f, png);
  }
  std::printf("\nresults: %s%s%s\n", json.c_str(), png.empty() ? "" : ", ", png.c_str());
  if (report.processed == 0) {
    std::fprintf(stderr, "groundeye: no frame reached the end of the pipeline\n");
    return 4;
  }
  return 0;
}

int config_check(const std::vector<std::string>& files) {
  int failed = 0;
  for (const std::string& f : files) {
    try {
      const ge::app::RobotConfig c = ge::app::load_robot_config_file(f);
      std::printf("%s: ok: %s\n", f.c_str(), ge::app::summary(c).c_str());
    } catch (const ge::app::ConfigError& e) {
      std::fprintf(stderr, "%s\n", e.what());
      ++failed;
    }
  }
  return failed == 0 ? 0 : 2;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "groundeye: sees the floor with one webcam and steers a small robot around obstacles.\n"
      "Start with `groundeye run` (the built-in demo robot on mock drivers), then describe\n"
      "your robot in a YAML file (`groundeye config show` prints a commented example)."};
  app.set_version_flag("--version", std::string("groundeye ") + kVersion);
  app.require_subcommand(1);

  RunArgs run_args;
  CLI::App* run_cmd = app.add_subcommand(
      "run",
      "Run the perception pipeline on the drivers the robot file names, then print\n"
      "per-stage statistics and write stats.json and frame.png to --out.");
  run_cmd
      ->add_option("-c,--config", run_args.config,
                   "Robot file (YAML). Default: the built-in demo robot (mock drivers).")
      ->check(CLI::ExistingFile);
  run_cmd
      ->add_option("-n,--frames", run_args.frames,
                   "Stop after this many captured frames; 0 runs until Ctrl-C.")
      ->capture_default_str();
  run_cmd->add_flag("--unpaced", run_args.unpaced,
                    "Mock camera only: deliver frames as fast as the pipeline asks, instead of "
                    "at camera.fps (shows the pipeline's throughput).");
  run_cmd->add_option("-o,--out", run_args.out, "Folder for stats.json and frame.png.")
      ->capture_default_str();
  run_cmd->add_flag("-q,--quiet", run_args.quiet, "Print only where the results are.");

  CLI::App* config_cmd = app.add_subcommand("config", "Check, show or explain robot files.");
  config_cmd->require_subcommand(1);
  std::vector<std::string> check_files;
  CLI::App* check_cmd = config_cmd->add_subcommand(
      "check", "Validate robot files; each error names the file, key, value and what is allowed.");
  check_cmd->add_option("files", check_files, "Robot files (YAML)")->required();
  std::string show_file;
  CLI::App* show_cmd = config_cmd->add_subcommand(
      "show", "Print the built-in demo robot file (a commented starting point for your own).");
  CLI::App* schema_cmd =
      config_cmd->add_subcommand("schema", "List every key of a robot file: type, default, range.");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version exit 0; every usage error exits 2, like other Unix tools.
    return app.exit(e) == 0 ? 0 : 2;
  }

  try {
    if (*run_cmd) return run(run_args);
    if (*check_cmd) return config_check(check_files);
    if (*show_cmd) {
      const std::string_view text = ge::app::default_robot_yaml();
      std::fwrite(text.data(), 1, text.size(), stdout);
      return 0;
    }
    if (*schema_cmd) {
      std::fputs(ge::app::describe_schema().c_str(), stdout);
      return 0;
    }
  } catch (const ge::app::ConfigError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "groundeye: %s\n", e.what());
    return 1;
  }
  return 0;
}
