// lcpr report RUN...: runs side by side. A run is an evaluation folder (results.json of lcpr eval),
// a training folder (metrics.jsonl of lcpr train), or either file; an evaluation brings the
// training curves of its checkpoint's run with it (results.json "training").
#include <CLI/CLI.hpp>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "cli/Commands.hpp"
#include "core/Error.hpp"
#include "data/BoundedJson.hpp"
#include "data/FileBytes.hpp"
#include "eval/RunComparison.hpp"
#include "eval/TrainingLog.hpp"

namespace lcpr::cli {
namespace {

namespace fs = std::filesystem;

struct ReportOptions {
  std::vector<std::string> runs, labels;
  std::string out, json;
};

nlohmann::json readResults(const fs::path& file) {
  const std::vector<std::uint8_t> bytes = readFileBytes(file);
  return parseBoundedJson(bytes.data(), bytes.size(), file.string());
}

RunRecord readRun(const fs::path& path) {
  RunRecord run;
  run.source = path.string();
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    const fs::path results = path / "results.json", metrics = path / "metrics.jsonl";
    const bool has_results = fs::is_regular_file(results, ec), has_metrics = fs::is_regular_file(metrics, ec);
    if (!has_results && !has_metrics) {
      throw Error::at(
          path.string(),
          "neither results.json (of lcpr eval --out) nor metrics.jsonl (of lcpr train --out) here");
    }
    if (has_results) run.results = readResults(results), run.source = results.string();
    if (has_metrics) run.training = readTrainingLog(metrics);
    return run;
  }
  if (!fs::exists(path, ec)) throw Error::at(path.string(), "no such file or folder");
  if (path.extension() == ".jsonl")
    run.training = readTrainingLog(path);
  else
    run.results = readResults(path);
  return run;
}

/// The folder a run is named after: the run's folder, or a file's folder.
fs::path runFolder(const std::string& run) {
  fs::path p = fs::path(run).lexically_normal();
  if (p.filename().empty()) p = p.parent_path();  // "dir/"
  std::error_code ec;
  if (!fs::is_directory(p, ec)) p = p.parent_path();
  return fs::absolute(p, ec);
}

/// Default labels: each run's folder name, lengthened with its parent folders until the labels
/// differ ("s1/eval", "s2/eval"); the same folder twice gets "#2".
std::vector<std::string> defaultLabels(const std::vector<std::string>& runs) {
  std::vector<fs::path> folders;
  for (const std::string& r : runs) folders.push_back(runFolder(r));
  std::vector<std::string> labels(runs.size());
  for (std::size_t depth = 1; depth <= 8; ++depth) {
    for (std::size_t i = 0; i < runs.size(); ++i) {
      std::vector<std::string> parts;
      for (fs::path p = folders[i]; parts.size() < depth && !p.filename().empty(); p = p.parent_path())
        parts.insert(parts.begin(), p.filename().string());
      std::string label;
      for (const std::string& part : parts) label += (label.empty() ? "" : "/") + part;
      labels[i] = label.empty() ? runs[i] : label;
    }
    if (std::set<std::string>(labels.begin(), labels.end()).size() == labels.size()) return labels;
  }
  std::set<std::string> seen;
  for (std::string& l : labels) {
    const std::string base = l;
    for (int k = 2; !seen.insert(l).second; ++k) l = base + "#" + std::to_string(k);
  }
  return labels;
}

void runReport(const ReportOptions& o) {
  if (!o.labels.empty() && o.labels.size() != o.runs.size()) {
    throw Error("--label: " + std::to_string(o.labels.size()) + " labels for " +
                std::to_string(o.runs.size()) + " runs (give one per run, or none)");
  }
  const std::vector<std::string> labels = o.labels.empty() ? defaultLabels(o.runs) : o.labels;
  if (std::set<std::string>(labels.begin(), labels.end()).size() != labels.size())
    throw Error("--label: the labels must differ");
  std::vector<RunRecord> runs;
  for (std::size_t i = 0; i < o.runs.size(); ++i) {
    runs.push_back(readRun(o.runs[i]));
    runs.back().label = labels[i];
  }
  const nlohmann::json rows = compareRuns(runs);
  std::cout << runComparisonMarkdown(rows);
  if (!o.json.empty()) {
    writeFileAtomic(
        o.json,
        nlohmann::json({{"format", "lcpr-report"}, {"format_version", 1}, {"rows", rows}}).dump(1) + "\n");
    std::cout << "lcpr report: " << rows.size() << " rows -> " << o.json << "\n";
  }
  if (!o.out.empty()) {
    writeFileAtomic(o.out, renderRunComparisonHtml(runs, rows));
    std::cout << "lcpr report: " << runs.size() << " runs -> " << o.out << "\n";
  }
}

}  // namespace

void addReportCommand(CLI::App& app) {
  auto o = std::make_shared<ReportOptions>();
  auto* cmd = app.add_subcommand(
      "report", "Compare runs side by side: test metrics, experiments and training curves of several runs");
  cmd->add_option("runs", o->runs,
                  "evaluation folders (results.json), training folders (metrics.jsonl) or those files")
      ->required()
      ->expected(1, 64);
  cmd->add_option("--label", o->labels, "a name per run, in order (default: the runs' folder names)")
      ->expected(1, 64);
  cmd->add_option("--out", o->out, "the comparison page (HTML)");
  cmd->add_option("--json", o->json, "the table's rows as JSON");
  cmd->callback([o] { runReport(*o); });
}

}  // namespace lcpr::cli
