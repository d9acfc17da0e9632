#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>

#include "cli/Commands.hpp"
#include "cli/ReferenceSplits.hpp"
#include "core/Error.hpp"
#include "core/LocationPolicy.hpp"
#include "core/PythonRandom.hpp"
#include "data/NuScenesDataset.hpp"
#include "data/SplitsFile.hpp"

namespace lcpr::cli {
namespace {

struct PrepareArgs {
  std::string dataroot, location, out, draw = "reference", from_reference;
  std::vector<std::string> versions;
  bool test_only = false, trains = false, float64 = false, all_locations = false;
  double sampled_fraction = -1.0;  ///< --sampled-train-fraction; < 0: the location's default
  SplitSettings settings;
};

std::string joined(const std::vector<std::string>& v, const char* sep) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : sep) + x;
  return s;
}

/// The settings of `location` by its default policy (trains or test-only, sampled fraction).
SplitSettings defaultSettings(const SplitSettings& base, const std::string& location) {
  SplitSettings s = base;
  s.location_trains = locationTrainsByDefault(location);
  s.sampled_train_fraction = s.location_trains ? 0.0 : sampledTrainFractionByDefault(location);
  return s;
}

std::string roleText(const SplitSettings& s) {
  if (s.location_trains) return "trains";
  if (s.sampled_train_fraction > 0.0) return "sampled training queries";
  return "test-only";
}

void printSplits(const std::string& location, const SplitsFile& splits, const std::string& out) {
  const SplitSettings& s = splits.settings;
  std::cout << location << " (" << roleText(s)
            << "): " << splits.counts.summary(s.location_trains || s.sampled_train_fraction > 0.0) << "\n";
  std::cout << "wrote " << out << "\n";
}

/// --from-reference: the members of the reference's prepared files, one location or every
/// location that has them.
void importPrepared(const PrepareArgs& a, const SplitSettings& base, NuScenesOptions options) {
  if (a.draw != "reference" || a.sampled_fraction >= 0.0)
    throw Error(
        "prepare: --from-reference takes the reference's members as they are (no --val-draw, "
        "--sampled-train-fraction)");
  if (!a.all_locations) options.locations = {a.location};
  const NuScenesDataset dataset = NuScenesDataset::load(options);
  if (!a.all_locations) {
    const SplitsFile splits = importReferenceSplits(dataset, a.location, a.from_reference, base);
    splits.write(a.out);
    std::cout << "imported the reference's splits of " << a.location << " from " << a.from_reference << "\n";
    printSplits(a.location, splits, a.out);
    return;
  }
  std::vector<std::pair<std::string, std::filesystem::path>> found;
  for (const std::string& l : dataset.locations()) {
    const std::string code = referenceLocationCode(l);
    const std::filesystem::path pkl =
        std::filesystem::path(a.from_reference) / ("nuscenes_infos-" + (code.empty() ? l : code) + ".pkl");
    std::error_code ec;
    if (!code.empty() && std::filesystem::exists(pkl, ec))
      found.emplace_back(l, pkl);
    else
      std::cout << "skipped " << l << ": no " << pkl.string() << "\n";
  }
  if (found.empty())
    throw Error::at(a.from_reference,
                    "no nuscenes_infos-<bs|son|shv|sq>.pkl for a location of " + a.dataroot);
  std::error_code ec;
  std::filesystem::create_directories(a.out, ec);
  if (ec) throw Error::at(a.out, "cannot create the folder: " + ec.message());
  for (const auto& [l, pkl] : found) {
    const SplitsFile splits = importReferenceSplits(dataset, l, a.from_reference, base);
    const std::string file = (std::filesystem::path(a.out) / (l + ".json")).string();
    splits.write(file);
    printSplits(l, splits, file);
  }
}

void runPrepare(const PrepareArgs& a) {
  const auto t0 = std::chrono::steady_clock::now();
  if (a.all_locations == !a.location.empty())
    throw Error(
        "prepare: give either --location L (one location's splits file) or --all-locations (a folder)");
  SplitSettings base = a.settings;
  base.reference_float32 = !a.float64;
  base.validation_draw = a.draw == "token-hash" ? ValidationDraw::TokenHash : ValidationDraw::Reference;
  NuScenesOptions options;
  options.dataroot = a.dataroot;
  options.versions = a.versions;
  if (!a.from_reference.empty()) return importPrepared(a, base, options);
  // The reference draw continues one generator across locations: every location is read, so
  // that the draws before this location's can be replayed.
  const bool replay = base.validation_draw == ValidationDraw::Reference || a.all_locations;
  if (!replay) options.locations = {a.location};
  const NuScenesDataset dataset = NuScenesDataset::load(options);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::vector<std::string> locations = dataset.locations();
  if (!a.all_locations && std::find(locations.begin(), locations.end(), a.location) == locations.end())
    SplitsFile::make(dataset, a.location, base);  // throws, naming the locations there are
  auto plural = [](std::size_t n, const char* what) {
    return std::to_string(n) + " " + what + (n == 1 ? "" : "s");
  };
  std::cout << "read " << joined(dataset.versions, " + ") << " under " << a.dataroot << ": "
            << plural(dataset.scenes.size(), "scene") << ", " << plural(dataset.samples.size(), "keyframe")
            << (replay ? "" : " at " + a.location) << " (" << std::fixed << std::setprecision(1) << seconds
            << " s)\n";
  const std::vector<std::string> order = referenceDrawOrder(locations);
  PythonRandom draws(base.validation_seed);

  if (a.all_locations) {
    std::error_code ec;
    std::filesystem::create_directories(a.out, ec);
    if (ec) throw Error::at(a.out, "cannot create the folder: " + ec.message());
    std::vector<std::string> all = order;  // drawing locations first, in the reference's order
    for (const std::string& l : locations)
      if (std::find(all.begin(), all.end(), l) == all.end()) all.push_back(l);
    for (const std::string& l : all) {
      const SplitsFile splits = SplitsFile::make(dataset, l, defaultSettings(base, l), &draws);
      const std::string file = (std::filesystem::path(a.out) / (l + ".json")).string();
      splits.write(file);
      printSplits(l, splits, file);
    }
    return;
  }

  SplitSettings settings = defaultSettings(base, a.location);
  if (a.test_only || a.trains) {
    settings.location_trains = a.trains;
    if (a.trains) settings.sampled_train_fraction = 0.0;
  }
  if (a.sampled_fraction >= 0.0) settings.sampled_train_fraction = a.sampled_fraction;
  // Replay the draws that the whole-dataroot run makes before this location's, so that both give
  // the same members. A location that draws only because of an override starts a fresh generator.
  const auto at = std::find(order.begin(), order.end(), a.location);
  if (base.validation_draw == ValidationDraw::Reference && at != order.end())
    for (auto it = order.begin(); it != at; ++it)
      SplitsFile::make(dataset, *it, defaultSettings(base, *it), &draws);
  const SplitsFile splits = SplitsFile::make(dataset, a.location, settings, &draws);
  splits.write(a.out);
  printSplits(a.location, splits, a.out);
}

}  // namespace

void addPrepareCommand(CLI::App& app) {
  auto args = std::make_shared<PrepareArgs>();
  auto* cmd = app.add_subcommand("prepare",
                                 "Build the database / query splits of one nuScenes location (splits.json)");
  cmd->add_option("--dataroot", args->dataroot, "nuScenes dataroot (holding v1.0-*/)")->required();
  cmd->add_option("--location", args->location, "location, e.g. boston-seaport, singapore-onenorth");
  cmd->add_flag("--all-locations", args->all_locations,
                "every location's splits, in the reference's draw order, into the folder --out "
                "(<location>.json each)");
  cmd->add_option("--out", args->out, "splits file to write (JSON); with --all-locations a folder")
      ->required();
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
  cmd->add_option("--val-seed", args->settings.validation_seed,
                  "random.seed of the reference draw (or the salt of the token hash)")
      ->capture_default_str();
  cmd->add_option(
         "--val-draw", args->draw,
         "reference (random.sample as the reference's script, CPython's order) or token-hash (a hash "
         "of each token: independent of other locations)")
      ->check(CLI::IsMember({"reference", "token-hash"}))
      ->capture_default_str();
  cmd->add_option("--sampled-train-fraction", args->sampled_fraction,
                  "of a test-only location, this fraction of the queries drawn as training queries (default: "
                  "0.10 for singapore-queenstown, as the reference, else 0)")
      ->check(CLI::Range(0.0, 1.0));
  auto* from_reference = cmd->add_option(
      "--from-reference", args->from_reference,
      "a folder with the reference's prepared files (nuscenes_infos-<bs|son|shv|sq>.pkl of gen_info.py, "
      "bs_db.npy, bs_train_query.npy, ... of gen_index.py): write exactly their members");
  from_reference->excludes(test_only)->excludes(trains);
  cmd->add_flag(
      "--float64", args->float64,
      "exact int64 time and float64 positions (default: float32 like the reference's numpy arrays)");
  cmd->callback([args] { runPrepare(*args); });
}

}  // namespace lcpr::cli
