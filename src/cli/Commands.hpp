#pragma once
// Each subcommand lives in its own file and registers itself on the app here. A command's
// callback throws lcpr::Error for bad input; main() turns that into one line and exit code 1.
namespace CLI {
class App;
}

namespace lcpr::cli {

/// The whole command line of `lcpr` on `app`: one subcommand required, --version, and every
/// command below (what main() parses, and what the option-parser fuzz target parses).
void addCommands(CLI::App& app);

void addVersionCommand(CLI::App& app);
void addPrepareCommand(CLI::App& app);
void addProjectCommand(CLI::App& app);
void addImagesCommand(CLI::App& app);
void addSynthCommand(CLI::App& app);
void addCheckpointInfoCommand(CLI::App& app);
void addIndexCommand(CLI::App& app);
void addQueryCommand(CLI::App& app);
void addTrainCommand(CLI::App& app);
void addEvalCommand(CLI::App& app);
void addDescribeCommand(CLI::App& app);
void addLoopsCommand(CLI::App& app);
void addBenchCommand(CLI::App& app);
void addCalibrateCommand(CLI::App& app);
void addReportCommand(CLI::App& app);

}  // namespace lcpr::cli
