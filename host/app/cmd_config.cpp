// `groundeye config`: check, show or explain robot files.

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "host/app/commands.hpp"
#include "host/app/robot_config.hpp"

namespace ge::app {

namespace {

int config_check(const std::vector<std::string>& files) {
  int failed = 0;
  for (const std::string& f : files) {
    try {
      const RobotConfig c = load_robot_config_file(f);
      std::printf("%s: ok: %s\n", f.c_str(), summary(c).c_str());
    } catch (const ConfigError& e) {
      std::fprintf(stderr, "%s\n", e.what());
      ++failed;
    }
  }
  return failed == 0 ? 0 : 2;
}

}  // namespace

Command add_config_command(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("config", "Check, show or explain robot files.");
  cmd->require_subcommand(1);
  auto files = std::make_shared<std::vector<std::string>>();
  CLI::App* check = cmd->add_subcommand(
      "check", "Validate robot files; each error names the file, key, value and what is allowed.");
  check->add_option("files", *files, "Robot files (YAML)")->required();
  CLI::App* show = cmd->add_subcommand(
      "show", "Print the built-in demo robot file (a commented starting point for your own).");
  CLI::App* schema =
      cmd->add_subcommand("schema", "List every key of a robot file: type, default, range.");
  return {cmd, [files, check, show, schema] {
            if (*check) return config_check(*files);
            if (*show) {
              const std::string_view text = default_robot_yaml();
              std::fwrite(text.data(), 1, text.size(), stdout);
              return 0;
            }
            if (*schema) {
              std::fputs(describe_schema().c_str(), stdout);
              return 0;
            }
            return 2;
          }};
}

}  // namespace ge::app
