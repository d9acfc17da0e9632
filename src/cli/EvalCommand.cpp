// lcpr eval: the paper's evaluation of one or several checkpoints on a split: Recall@N, max F1,
// every robustness and invariance experiment; writes results.json, the descriptors as .npy files
// and report.html.
#include <CLI/CLI.hpp>
#include <chrono>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <optional>
#include <set>

#include "cli/Commands.hpp"
#include "cli/ModelLoading.hpp"
#include "cli/ProgressPrinter.hpp"
#include "cli/SignalHandling.hpp"
#include "core/Error.hpp"
#include "core/StopRequest.hpp"
#include "data/FileBytes.hpp"
#include "data/StagedFolder.hpp"
#include "eval/DescriptorExport.hpp"
#include "eval/Evaluator.hpp"
#include "eval/HtmlReport.hpp"
#include "eval/ResultsJson.hpp"
#include "eval/TrainingLog.hpp"

namespace lcpr::cli {
namespace {

struct EvalOptions {
  ModelOptions model;
  std::vector<std::string> labels;
  std::string dataroot, splits, out, experiments = "all", queries = "test", training_log;
  std::vector<double> brightness, yaw;
  int occlusion_quarter = 0;
  float occlusion_fill = -1.0f;
  bool quiet = false;
};

SplitRole queryRole(const std::string& name) {
  if (name == "test") return SplitRole::Test;
  if (name == "validation" || name == "val") return SplitRole::Validation;
  if (name == "train") return SplitRole::Train;
  throw Error("--queries: expected test, validation or train, got '" + name + "'");
}

std::string nowUtc() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S UTC", std::gmtime(&t));
  return buf;
}

/// Labels: as given, else the variant's name (LCPR, LCPR-I, LCPR-L), made unique with the file name.
std::vector<std::string> modelLabels(const EvalOptions& o, const std::vector<LoadedModel>& models) {
  if (!o.labels.empty() && o.labels.size() != models.size()) {
    throw Error("--label: give one label per --checkpoint (" + std::to_string(models.size()) +
                " checkpoints, " + std::to_string(o.labels.size()) + " labels)");
  }
  std::vector<std::string> labels;
  for (const LoadedModel& m : models) {
    std::string v = variantName(m.net->config().variant);
    for (char& c : v) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    labels.push_back(v);
  }
  if (!o.labels.empty()) labels = o.labels;
  std::set<std::string> seen;
  for (std::size_t i = 0; i < labels.size(); ++i) {
    if (seen.insert(labels[i]).second) continue;
    if (!o.labels.empty()) throw Error("--label: '" + labels[i] + "' is given twice");
    labels[i] += " (" + std::filesystem::path(models[i].checkpoint).stem().string() + ")";
    if (!seen.insert(labels[i]).second) labels[i] += " #" + std::to_string(i + 1);
  }
  return labels;
}

EvalSettings evalSettings(const EvalOptions& o) {
  EvalSettings s;
  s.pipeline = pipelineSettings(o.model);
  s.experiments = ExperimentSelection::parse(o.experiments);
  if (!o.brightness.empty()) s.experiments.brightness_factors = o.brightness;
  if (!o.yaw.empty()) s.experiments.yaw_degrees = o.yaw;
  s.experiments.occlusion.quarter = o.occlusion_quarter;
  s.experiments.occlusion.fill = o.occlusion_fill;
  return s;
}

nlohmann::json settingsJson(const EvalOptions& o, const EvalSettings& s, const EvalSamples& samples,
                            int threads) {
  nlohmann::json ids = nlohmann::json::array();
  for (const Experiment& e : s.experiments.experiments()) ids.push_back(e.id);
  const RowRange rows = occludedRows(s.pipeline.frames.range.height, s.experiments.occlusion);
  return {{"lcpr_version", LCPR_VERSION},
          {"created", nowUtc()},
          {"dataroot", std::filesystem::absolute(o.dataroot).string()},
          {"splits", std::filesystem::absolute(o.splits).string()},
          {"location", samples.location},
          {"queries", o.queries == "val" ? "validation" : o.queries},
          {"image_size", o.model.image_size},
          {"range_size", o.model.range_size},
          {"experiments", ids},
          {"day_night", s.experiments.day_night},
          {"brightness_factors", s.experiments.brightness_factors},
          {"yaw_degrees", s.experiments.yaw_degrees},
          {"lidar_occlusion",
           {{"quarter", s.experiments.occlusion.quarter},
            {"rows", {rows.first, rows.last}},
            {"fill", s.experiments.occlusion.fill}}},
          {"positive_radius_m", s.metrics.positive_radius_m},
          {"recall_ns", s.metrics.recall_ns},
          {"sweep_thresholds", s.metrics.sweep_thresholds},
          {"batch_size", s.pipeline.batch_size},
          {"loader_threads", s.pipeline.loader_threads},
          {"threads", threads},
          {"strict", s.pipeline.strict}};
}

void printSummary(const EvalResults& r) {
  for (const ModelResult& m : r.models) {
    std::cout << m.label << " (" << variantName(m.variant) << "):\n";
    for (const ExperimentResult& x : m.experiments) {
      std::cout << "  " << x.experiment.label
                << std::string(x.experiment.label.size() < 40 ? 40 - x.experiment.label.size() : 1, ' ');
      if (!x.applicable) {
        std::cout << "n/a (" << variantName(m.variant) << " does not read this sensor)\n";
        continue;
      }
      for (std::size_t i = 0; i < x.metrics.recall.ns.size(); ++i) {
        std::cout << "R@" << x.metrics.recall.ns[i] << " " << fixed(100.0 * x.metrics.recall.recall[i], 2)
                  << "  ";
      }
      std::cout << "max F1 " << fixed(x.metrics.max_f1_sweep, 4) << " (exact "
                << fixed(x.metrics.max_f1_exact, 4) << ")\n";
    }
    for (const SubsetResult& s : m.subsets) {
      const std::string name = s.name + " queries (" + std::to_string(s.queries) + ")";
      std::cout << "  " << name << std::string(name.size() < 40 ? 40 - name.size() : 1, ' ') << "R@1 "
                << fixed(100.0 * s.metrics.recall.at(1), 2) << "  max F1 " << fixed(s.metrics.max_f1_sweep, 4)
                << "\n";
    }
    if (!m.failures.empty())
      std::cout << "  " << m.failures.size() << " unreadable frames skipped (listed in results.json)\n";
  }
}

/// The files an evaluation writes (an old set's are dropped with it when a new set replaces it).
bool isEvalOutput(const std::string& name) {
  const auto ends = [&](const std::string& suffix) {
    return name.size() >= suffix.size() &&
           name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0;
  };
  return name == "results.json" || name == "report.html" || name == "query_night.npy" ||
         (name.rfind("descriptors", 0) == 0 && ends(".npy")) || ends("_positions.npy") ||
         ends("_timestamps.npy") || ends("_tokens.json");
}

void runEval(const EvalOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  const StopPoint stop_point;  // a signal stops the evaluation at the next frame, outputs unchanged
  const int threads = applyModelOptions(o.model);
  // Everything cheap is checked before the checkpoints and the tables are read.
  const EvalSettings settings = evalSettings(o);
  const std::size_t passes = settings.experiments.experiments().size();  // validates factors and angles
  const SplitRole query_role = queryRole(o.queries);
  // The training curves of the (first) checkpoint's run, for the report: read before the
  // evaluation, so that a broken log fails at once instead of after the work.
  nlohmann::json training;
  if (const auto log = o.training_log.empty() ? trainingLogOf(o.model.checkpoints.front())
                                              : std::optional<std::filesystem::path>(o.training_log))
    training = readTrainingLog(*log);
  std::vector<LoadedModel> loaded = loadModels(o.model);
  const std::vector<std::string> labels = modelLabels(o, loaded);
  for (const LoadedModel& m : loaded) {  // sizes checked before reading any data
    const InputResolution res{settings.pipeline.frames.loader.cameras.height,
                              settings.pipeline.frames.loader.cameras.width,
                              settings.pipeline.frames.range.height, settings.pipeline.frames.range.width};
    res.validate(m.net->config().variant);
  }
  const EvalSamples samples = EvalSamples::load(o.dataroot, o.splits, query_role);
  // The outputs replace the previous ones as a set: written into a staging folder, swapped in.
  StagedFolder staged(o.out);
  const std::string kept =
      "evaluation stopped; the previous outputs in " + staged.target().string() + " are kept";
  std::cout << "lcpr eval: " << samples.location << ", " << samples.database.size() << " database samples, "
            << samples.queries.size() << " " << o.queries << " queries (" << samples.nightQueries()
            << " at night), " << loaded.size() << " model(s), " << passes << " experiments, " << threads
            << " threads\n";

  std::vector<EvalModel> models;
  for (std::size_t i = 0; i < loaded.size(); ++i)
    models.push_back({labels[i], loaded[i].checkpoint, loaded[i].net, loaded[i].info});
  ProgressPrinter printer(o.quiet);
  const Evaluator evaluator(settings);
  const EvalResults results = evaluator.run(samples, models, [&](const EvalProgress& p) {
    printer.update("[" + std::to_string(p.model_index + 1) + "/" + std::to_string(p.num_models) + " " +
                       p.model + "] " + p.stage,
                   p.done, p.total, p.failed, p.seconds);
    throwIfStopRequested(kept);
  });

  nlohmann::json files = writeDescriptorFiles(staged.path(), results, samples);
  files["results"] = "results.json";
  files["report"] = "report.html";
  nlohmann::json doc = resultsToJson(results, settingsJson(o, settings, samples, threads), files);
  if (!training.is_null()) doc["training"] = std::move(training);
  writeFileAtomic(staged.path() / "results.json", doc.dump(1) + "\n");
  writeFileAtomic(staged.path() / "report.html", renderHtmlReport(doc));
  throwIfStopRequested(kept);
  staged.commit(isEvalOutput);
  printSummary(results);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const ExperimentResult& base = results.models.front().experiments.front();
  std::cout << "Recall@1 " << fixed(100.0 * base.metrics.recall.at(1), 2) << " %, max F1 "
            << fixed(base.metrics.max_f1_sweep, 4) << " (" << results.models.front().label << ", "
            << fixed(secs, 1) << " s)\n";
  std::cout << "report: " << (std::filesystem::absolute(o.out) / "report.html").string() << "\n";
}

}  // namespace

void addEvalCommand(CLI::App& app) {
  auto o = std::make_shared<EvalOptions>();
  auto* cmd = app.add_subcommand(
      "eval", "Evaluate checkpoints with the paper's experiments: results.json, report.html");
  addModelOptions(cmd, o->model, true, true);
  cmd->add_option("--label", o->labels,
                  "name of each checkpoint in the results (repeat, in --checkpoint order)")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  cmd->add_option("--dataroot", o->dataroot, "nuScenes-format dataroot (holding v1.0-*/ and samples/)")
      ->required();
  cmd->add_option("--splits", o->splits, "splits file of one location (lcpr prepare)")->required();
  cmd->add_option("--out", o->out, "folder for results.json, report.html and the .npy files")->required();
  cmd->add_option(
         "--experiments", o->experiments,
         "all, none, or a list of occlusion, camera-blackout, lidar-occlusion, brightness, yaw, day-night")
      ->capture_default_str();
  cmd->add_option("--queries", o->queries,
                  "query set: test, validation, or train (how well the network recognises the places it was "
                  "trained on)")
      ->capture_default_str();
  cmd->add_option("--brightness", o->brightness, "brightness factors (default 1,0.8,0.6,0.4,0.2)")
      ->delimiter(',');
  cmd->add_option("--yaw", o->yaw, "yaw angles in degrees (default 55,110,180,250,305,360)")->delimiter(',');
  cmd->add_option("--occlusion-quarter", o->occlusion_quarter,
                  "which quarter of the range rows to occlude: 0 = top .. 3")
      ->check(CLI::Range(0, 3))
      ->capture_default_str();
  cmd->add_option("--occlusion-fill", o->occlusion_fill,
                  "value of occluded range pixels (-1: empty, as no return)")
      ->capture_default_str();
  cmd->add_flag("--quiet", o->quiet, "no progress lines");
  cmd->add_option(
      "--training-log", o->training_log,
      "metrics.jsonl of the training run, for the report's training curves (default: the one beside "
      "the first checkpoint, if any)");
  cmd->callback([o] { runEval(*o); });
}

}  // namespace lcpr::cli
