#include "cli/Commands.hpp"

#include <CLI/CLI.hpp>
#include <string>

namespace lcpr::cli {

void addCommands(CLI::App& app) {
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("lcpr ") + LCPR_VERSION);
  addVersionCommand(app);
  addPrepareCommand(app);
  addProjectCommand(app);
  addImagesCommand(app);
  addSynthCommand(app);
  addCheckpointInfoCommand(app);
  addIndexCommand(app);
  addQueryCommand(app);
  addTrainCommand(app);
  addEvalCommand(app);
  addDescribeCommand(app);
  addLoopsCommand(app);
  addBenchCommand(app);
  addCalibrateCommand(app);
  addReportCommand(app);
}

}  // namespace lcpr::cli
