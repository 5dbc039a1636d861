// `uavplan planners`: the registry's planner names with a one-line summary each.
#include <iostream>

#include "cli.hpp"
#include "uavplan/io/report.hpp"
#include "uavplan/planners/registry.hpp"

namespace uavplan::cli {

Subcommand add_planners_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("planners", "List the planners --algo accepts.");
  return {cmd, [] {
            std::vector<std::vector<std::string>> rows;
            for (const PlannerEntry& p : planner_registry()) rows.push_back({p.name, p.summary});
            std::cout << text_table({"name", "summary"}, rows, "ll");
            return exit_code(ExitCode::ok);
          }};
}

}  // namespace uavplan::cli
