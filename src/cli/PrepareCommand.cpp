#include <CLI/CLI.hpp>
#include <chrono>
#include <iomanip>
#include <iostream>
#include <memory>

#include "cli/Commands.hpp"
#include "core/Error.hpp"
#include "core/LocationPolicy.hpp"
#include "data/NuScenesDataset.hpp"
#include "data/SplitsFile.hpp"

namespace lcpr::cli {
namespace {

struct PrepareArgs {
  std::string dataroot, location, out;
  std::vector<std::string> versions;
  bool test_only = false, trains = false, float64 = false;
  SplitSettings settings;
};

std::string joined(const std::vector<std::string>& v, const char* sep) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : sep) + x;
  return s;
}

void runPrepare(const PrepareArgs& a) {
  const auto t0 = std::chrono::steady_clock::now();
  NuScenesOptions options;
  options.dataroot = a.dataroot;
  options.versions = a.versions;
  options.locations = {a.location};
  const NuScenesDataset dataset = NuScenesDataset::load(options);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  SplitSettings settings = a.settings;
  settings.location_trains = a.test_only ? false : a.trains ? true : locationTrainsByDefault(a.location);
  settings.reference_float32 = !a.float64;
  if (dataset.samples.empty()) {
    // Reload without the filter only to name the locations that do exist.
    options.locations.clear();
    SplitsFile::make(NuScenesDataset::load(options), a.location, settings);
  }
  const SplitsFile splits = SplitsFile::make(dataset, a.location, settings);
  splits.write(a.out);

  auto plural = [](std::size_t n, const char* what) {
    return std::to_string(n) + " " + what + (n == 1 ? "" : "s");
  };
  std::cout << "read " << joined(dataset.versions, " + ") << " under " << a.dataroot << ": "
            << plural(dataset.scenes.size(), "scene") << ", " << plural(dataset.samples.size(), "keyframe")
            << " at " << a.location << " (" << std::fixed << std::setprecision(1) << seconds << " s)\n";
  std::cout << a.location << (settings.location_trains ? " (trains)" : " (test-only)") << ": "
            << splits.counts.summary(settings.location_trains) << "\n";
  std::cout << "wrote " << a.out << "\n";
}

}  // namespace

void addPrepareCommand(CLI::App& app) {
  auto args = std::make_shared<PrepareArgs>();
  auto* cmd = app.add_subcommand("prepare",
                                 "Build the database / query splits of one nuScenes location (splits.json)");
  cmd->add_option("--dataroot", args->dataroot, "nuScenes dataroot (holding v1.0-*/)")->required();
  cmd->add_option("--location", args->location, "location, e.g. boston-seaport, singapore-onenorth")
      ->required();
  cmd->add_option("--out", args->out, "splits file to write (JSON)")->required();
  cmd->add_option(
         "--version", args->versions,
         "table folder(s) to read, in order (default: v1.0-trainval + v1.0-test if present, else the "
         "other v1.0-* folders)")
      ->delimiter(',');
  auto* test_only =
      cmd->add_flag("--test-only", args->test_only, "every non-database sample is a test query");
  auto* trains =
      cmd->add_flag("--trains", args->trains, "train/val/test split even for a singapore-* location");
  test_only->excludes(trains);
  cmd->add_option("--database-spacing", args->settings.database_spacing_m, "database sample spacing, m")
      ->capture_default_str();
  cmd->add_option("--positive-radius", args->settings.positive_radius_m,
                  "drop queries without a database sample this close, m")
      ->capture_default_str();
  cmd->add_option("--train-days", args->settings.train_days, "training queries: day < this")
      ->capture_default_str();
  cmd->add_option("--val-fraction", args->settings.validation_fraction,
                  "fraction of later queries that validate")
      ->capture_default_str();
  cmd->add_option("--val-seed", args->settings.validation_seed, "salt of the validation hash")
      ->capture_default_str();
  cmd->add_flag(
      "--float64", args->float64,
      "exact int64 time and float64 positions (default: float32 like the reference's numpy arrays)");
  cmd->callback([args] { runPrepare(*args); });
}

}  // namespace lcpr::cli
