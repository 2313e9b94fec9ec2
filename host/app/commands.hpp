#pragma once
// The subcommands of the groundeye program. Each lives in its own cmd_<name>.cpp, adds its
// options to the CLI and returns what to run when the user picks it; main.cpp lists them.
// A subcommand exists only when it works.

#include <CLI/CLI.hpp>

#include <functional>
#include <string>

#include "hal/motor_controller.hpp"
#include "host/app/robot_config.hpp"

namespace ge::app {

struct Command {
  CLI::App* cli;             // the subcommand, to test whether it was chosen
  std::function<int()> run;  // its work; returns the process exit code
};

[[nodiscard]] Command add_run_command(CLI::App& app);
[[nodiscard]] Command add_config_command(CLI::App& app);
[[nodiscard]] Command add_sim_command(CLI::App& app);
[[nodiscard]] Command add_label_command(CLI::App& app);
[[nodiscard]] Command add_eval_command(CLI::App& app);
[[nodiscard]] Command add_devices_command(CLI::App& app);
[[nodiscard]] Command add_calibrate_command(CLI::App& app);

// Shared by the commands: the robot file at path, or the built-in demo robot when empty.
[[nodiscard]] RobotConfig load_config(const std::string& path);
// Puts the motors in a safe state: zero velocity, then released. Called on every way out.
void stop_motors(hal::MotorController* motors) noexcept;

}  // namespace ge::app
