// groundeye: the command-line program. Composition root: parses the command line and hands
// over to the chosen subcommand (cmd_*.cpp).

#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "host/app/commands.hpp"
#include "host/app/robot_config.hpp"

namespace ge::app {

RobotConfig load_config(const std::string& path) {
  if (path.empty()) return default_robot_config();
  return load_robot_config_file(path);
}

void stop_motors(hal::MotorController* motors) noexcept {
  if (motors == nullptr) return;
  (void)motors->set_velocity({0, 0});
  (void)motors->disable();
}

}  // namespace ge::app

namespace {
// The project version, from CMake (project(... VERSION ...)).
constexpr const char* kVersion = GE_VERSION;
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "groundeye: sees the floor with one webcam and steers a small robot around obstacles.\n"
      "Start with `groundeye run` (the built-in demo robot on mock drivers), then describe\n"
      "your robot in a YAML file (`groundeye config show` prints a commented example)."};
  app.set_version_flag("--version", std::string("groundeye ") + kVersion);
  app.require_subcommand(1);

  const std::vector<ge::app::Command> commands = {
      ge::app::add_run_command(app),       ge::app::add_config_command(app),
      ge::app::add_sim_command(app),       ge::app::add_label_command(app),
      ge::app::add_eval_command(app),      ge::app::add_devices_command(app),
      ge::app::add_calibrate_command(app),
  };

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version exit 0; every usage error exits 2, like other Unix tools.
    return app.exit(e) == 0 ? 0 : 2;
  }

  try {
    for (const ge::app::Command& c : commands) {
      if (*c.cli) return c.run();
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
