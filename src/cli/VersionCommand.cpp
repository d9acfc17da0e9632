#include <CLI/CLI.hpp>
#include <iostream>

#include "cli/Commands.hpp"

namespace lcpr::cli {

void addVersionCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("version", "Print the lcpr version");
  cmd->callback([] { std::cout << "lcpr " << LCPR_VERSION << "\n"; });
}

}  // namespace lcpr::cli
