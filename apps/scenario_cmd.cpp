// `uavplan scenario`: prints a scenario (the preset, or a file after validation) as JSON, the
// way to start a scenario file of one's own.
#include <iostream>
#include <memory>

#include "cli.hpp"
#include "uavplan/io/scenario_json.hpp"

namespace uavplan::cli {

Subcommand add_scenario_command(CLI::App& app) {
  auto src = std::make_shared<ScenarioSource>();
  auto* cmd = app.add_subcommand(
      "scenario",
      "Print a scenario as JSON (indent 2): the preset by default, or a scenario file after "
      "validation. The output is a valid --scenario file to start from.");
  add_scenario_options(cmd, *src);
  return {cmd, [src] {
            // The name may come from a file name that is not UTF-8; JSON output must stay valid.
            std::cout << scenario_to_json(load_scenario(*src))
                             .dump(2, ' ', false, nlohmann::json::error_handler_t::replace)
                      << '\n';
            return exit_code(ExitCode::ok);
          }};
}

}  // namespace uavplan::cli
