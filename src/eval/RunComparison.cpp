#include "eval/RunComparison.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "core/Error.hpp"
#include "eval/ReportStyle.hpp"
#include "eval/SvgLineChart.hpp"
#include "eval/XmlText.hpp"

namespace lcpr {
namespace {
// Helpers named apart from the other reports' (the unity build compiles them together).
namespace comparison {

using nlohmann::json;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double numberOr(const json& j) {
  return j.is_number() ? j.get<double>() : kNaN;
}
json numberOrNull(double v) {
  return std::isnan(v) ? json(nullptr) : json(v);
}

std::string stringOr(const json& j, const std::string& key, const std::string& fallback) {
  return j.is_object() && j.contains(key) && j[key].is_string() ? j[key].get<std::string>() : fallback;
}

/// Recall@n percent of a metrics object ({"recall_at_n_percent": {"1": ..}}), NaN if absent.
double recallIn(const json& metrics, int n) {
  if (!metrics.is_object() || !metrics.contains("recall_at_n_percent")) return kNaN;
  const json& r = metrics["recall_at_n_percent"];
  const std::string key = std::to_string(n);
  return r.is_object() && r.contains(key) ? numberOr(r[key]) : kNaN;
}

/// The summary of a training log's epochs: first and last validation Recall@1, the best one after
/// training began (epoch >= 1) and its epoch, the last epoch's loss.
json trainingSummary(const json& training) {
  if (!training.is_object() || !training.contains("epochs") || !training["epochs"].is_array() ||
      training["epochs"].empty())
    return nullptr;
  double initial = kNaN, last = kNaN, best = kNaN, best_epoch = kNaN, loss = kNaN, epochs = 0.0;
  for (const json& e : training["epochs"]) {
    const double epoch = e.contains("epoch") ? numberOr(e["epoch"]) : kNaN;
    if (std::isnan(epoch)) continue;
    epochs = std::max(epochs, epoch);
    const double r = e.contains("recall@1") ? numberOr(e["recall@1"]) : kNaN;
    if (!std::isnan(r)) {
      if (epoch == 0.0) initial = r;
      last = r;
      if (epoch >= 1.0 && (std::isnan(best) || r > best)) best = r, best_epoch = epoch;
    }
    if (e.contains("loss") && e["loss"].is_number()) loss = e["loss"].get<double>();
  }
  return {{"epochs", epochs},
          {"initial_recall@1", numberOrNull(initial)},
          {"last_recall@1", numberOrNull(last)},
          {"best_recall@1", numberOrNull(best)},
          {"best_epoch", numberOrNull(best_epoch)},
          {"last_loss", numberOrNull(loss)}};
}

json modelRow(const RunRecord& run, const json& model, const json& training) {
  json row = {{"run", run.label},
              {"source", run.source},
              {"model", stringOr(model, "label", "")},
              {"variant", stringOr(model, "variant", "")},
              {"training", training}};
  json experiments = json::object();
  json baseline = nullptr;
  if (model.contains("experiments") && model["experiments"].is_array()) {
    for (const json& e : model["experiments"]) {
      const std::string id = stringOr(e, "id", "");
      if (id.empty()) continue;
      if (id == "baseline") {
        baseline = e.value("metrics", json(nullptr));
        continue;
      }
      experiments[id] = numberOrNull(recallIn(e.value("metrics", json(nullptr)), 1));
    }
  }
  row["queries"] = baseline.is_object() ? baseline.value("queries_evaluated", json(nullptr)) : json(nullptr);
  for (int n : {1, 5, 10}) row["recall@" + std::to_string(n)] = numberOrNull(recallIn(baseline, n));
  row["max_f1"] = baseline.is_object() ? numberOrNull(numberOr(baseline.value("max_f1_sweep", json(nullptr))))
                                       : json(nullptr);
  row["experiments"] = std::move(experiments);
  return row;
}

/// The run's training log: its own, else the one its evaluation recorded (results.json "training").
const json& trainingOf(const RunRecord& run) {
  if (run.training.is_null() && run.results.is_object() && run.results.contains("training"))
    return run.results["training"];
  return run.training;
}

/// Experiment ids in the order of their first appearance over the rows.
std::vector<std::string> experimentIds(const json& rows) {
  std::vector<std::string> ids;
  for (const json& row : rows)
    for (const auto& [id, v] : row["experiments"].items())
      if (std::find(ids.begin(), ids.end(), id) == ids.end()) ids.push_back(id);
  return ids;
}

/// The experiments' labels ("CAM_FRONT blacked out", ...) from the results documents.
std::string experimentLabel(const std::vector<RunRecord>& runs, const std::string& id) {
  for (const RunRecord& r : runs) {
    if (!r.results.is_object() || !r.results.contains("experiments") || !r.results["experiments"].is_array())
      continue;
    for (const json& e : r.results["experiments"])
      if (stringOr(e, "id", "") == id) return stringOr(e, "label", id);
  }
  return id;
}

std::string rowName(const json& row, bool with_model) {
  const std::string run = row["run"].get<std::string>();
  const std::string model = row["model"].get<std::string>();
  return with_model && !model.empty() && model != run ? run + " / " + model : run;
}

bool severalModelsInARun(const json& rows) {
  for (std::size_t i = 1; i < rows.size(); ++i)
    if (rows[i]["run"] == rows[i - 1]["run"]) return true;
  return false;
}

std::string number(const json& j, int decimals) {
  return j.is_number() ? fixed(j.get<double>(), decimals) : "-";
}

std::string trainingText(const json& t) {
  if (!t.is_object()) return "-";
  return number(t["initial_recall@1"], 2) + " -> " + number(t["last_recall@1"], 2) + " (best " +
         number(t["best_recall@1"], 2) + " @ " + number(t["best_epoch"], 0) + ")";
}

std::string runsTable(const json& rows, bool with_model) {
  std::ostringstream s;
  s << "<section id=\"runs\"><h2>Runs</h2><p class=\"note\">Test metrics of each run's evaluation "
       "(results.json: Recall@N in percent, max F1 over the 1000-threshold sweep) and, for runs with a "
       "training log, validation Recall@1 before training (epoch 0) and after the last epoch, the best "
       "epoch and the last epoch's mean triplet loss.</p><table id=\"table-runs\"><thead><tr><th>run</th>"
       "<th>variant</th><th>queries</th><th>Recall@1</th><th>Recall@5</th><th>Recall@10</th><th>max "
       "F1</th><th>epochs</th><th>validation R@1, epoch 0</th><th>last</th><th>best (epoch)</th><th>loss</th>"
       "</tr></thead><tbody>";
  for (const json& row : rows) {
    const json& t = row["training"];
    const json none = nullptr;
    s << "<tr><td title=\"" << xmlEscape(row["source"].get<std::string>()) << "\">"
      << xmlEscape(rowName(row, with_model)) << "</td><td>" << xmlEscape(row["variant"].get<std::string>())
      << "</td>" << reportCell(numberOr(row["queries"]), 0) << reportCell(numberOr(row["recall@1"]), 2)
      << reportCell(numberOr(row["recall@5"]), 2) << reportCell(numberOr(row["recall@10"]), 2)
      << reportCell(numberOr(row["max_f1"]), 4) << reportCell(numberOr(t.is_object() ? t["epochs"] : none), 0)
      << reportCell(numberOr(t.is_object() ? t["initial_recall@1"] : none), 2)
      << reportCell(numberOr(t.is_object() ? t["last_recall@1"] : none), 2) << "<td>"
      << (t.is_object() && t["best_recall@1"].is_number()
              ? fixed(t["best_recall@1"].get<double>(), 2) + " (" + number(t["best_epoch"], 0) + ")"
              : "&#8211;")
      << "</td>" << reportCell(numberOr(t.is_object() ? t["last_loss"] : none), 4) << "</tr>";
  }
  return s.str() + "</tbody></table></section>";
}

std::string experimentsTable(const std::vector<RunRecord>& runs, const json& rows, bool with_model) {
  const std::vector<std::string> ids = experimentIds(rows);
  if (ids.empty()) return "";
  std::ostringstream s;
  s << "<section id=\"experiments\"><h2>Experiments side by side</h2><p class=\"note\">Recall@1 (%) of "
       "each experiment, and its change from the same model's baseline; &#8211; where the run did not have "
       "it or it does not apply (a camera blacked out for a LiDAR-only model).</p>"
       "<table id=\"table-runs-experiments\"><thead><tr><th>experiment</th>";
  for (const json& row : rows) s << "<th>" << xmlEscape(rowName(row, with_model)) << "</th>";
  s << "</tr></thead><tbody><tr><td>baseline</td>";
  for (const json& row : rows) s << reportCell(numberOr(row["recall@1"]), 2);
  s << "</tr>";
  for (const std::string& id : ids) {
    s << "<tr><td>" << xmlEscape(experimentLabel(runs, id)) << "</td>";
    for (const json& row : rows) {
      const json& x = row["experiments"];
      s << reportDeltaCell(x.contains(id) ? numberOr(x[id]) : kNaN, numberOr(row["recall@1"]));
    }
    s << "</tr>";
  }
  return s.str() + "</tbody></table></section>";
}

std::string curves(const std::vector<RunRecord>& runs) {
  std::vector<SvgSeries> recall, loss;
  std::vector<double> recall_values;
  double last_epoch = 1.0, max_loss = 1e-3;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const json& t = trainingOf(runs[i]);
    if (!t.is_object() || !t.contains("epochs") || !t["epochs"].is_array()) continue;
    const std::string color = reportColor(i);
    SvgSeries r{runs[i].label, color, {}, true, false, {}, ""};
    SvgSeries l{runs[i].label, color, {}, true, false, {}, ""};
    for (const json& e : t["epochs"]) {
      const double epoch = e.contains("epoch") ? numberOr(e["epoch"]) : kNaN;
      if (std::isnan(epoch)) continue;
      last_epoch = std::max(last_epoch, epoch);
      const double v = e.contains("recall@1") ? numberOr(e["recall@1"]) : kNaN;
      if (!std::isnan(v)) r.points.push_back({epoch, v}), recall_values.push_back(v);
      const double x = e.contains("loss") ? numberOr(e["loss"]) : kNaN;
      if (!std::isnan(x)) l.points.push_back({epoch, x}), max_loss = std::max(max_loss, x);
    }
    if (!r.points.empty()) recall.push_back(std::move(r));
    if (!l.points.empty()) loss.push_back(std::move(l));
  }
  if (recall.empty() && loss.empty()) return "";
  std::ostringstream s;
  s << "<section id=\"curves\"><h2>Training curves</h2><p class=\"note\">Validation Recall@1 after every "
       "epoch (epoch 0: the network before training) and the mean triplet loss of each epoch, one line a "
       "run.</p><div class=\"grid2\">";
  const SvgAxis x = SvgAxis::nice("Epoch", 0.0, last_epoch, static_cast<int>(std::min(10.0, last_epoch)));
  if (!recall.empty()) {
    SvgLineChart chart("chart-runs-validation", "Validation Recall@1 per epoch", x,
                       SvgAxis::percent(recall_values, "Recall@1 (%)"));
    for (auto& r : recall) chart.add(std::move(r));
    s << chart.render();
  }
  if (!loss.empty()) {
    SvgLineChart chart("chart-runs-loss", "Triplet loss per epoch", x,
                       SvgAxis::nice("Loss", 0.0, max_loss, 5));
    for (auto& l : loss) chart.add(std::move(l));
    s << chart.render();
  }
  return s.str() + "</div></section>";
}

}  // namespace comparison
}  // namespace

nlohmann::json compareRuns(const std::vector<RunRecord>& runs) {
  nlohmann::json rows = nlohmann::json::array();
  for (const RunRecord& run : runs) {
    const nlohmann::json& r = run.results;
    if (!r.is_null() && (!r.is_object() || !r.contains("format") || r["format"] != "lcpr-eval" || !r.contains("models") ||
                         !r["models"].is_array())) {
      throw Error::at(run.source, "not an lcpr-eval results document (results.json of lcpr eval)");
    }
    const nlohmann::json summary = comparison::trainingSummary(comparison::trainingOf(run));
    if (r.is_null() || r["models"].empty()) {
      if (summary.is_null()) throw Error::at(run.source, "neither evaluation results nor training epochs");
      rows.push_back(comparison::modelRow(run, nlohmann::json::object(), summary));
      continue;
    }
    for (const nlohmann::json& model : r["models"]) rows.push_back(comparison::modelRow(run, model, summary));
  }
  return rows;
}

std::string runComparisonMarkdown(const nlohmann::json& rows) {
  const std::vector<std::string> ids = comparison::experimentIds(rows);
  const bool with_model = comparison::severalModelsInARun(rows);
  std::ostringstream s;
  s << "| run | variant | queries | R@1 | R@5 | R@10 | max F1 | validation R@1: epoch 0 -> last (best @ "
       "epoch) | "
       "loss |";
  for (const std::string& id : ids) s << " " << id << " |";
  s << "\n|---|---|---|---|---|---|---|---|---|";
  for (std::size_t i = 0; i < ids.size(); ++i) s << "---|";
  s << "\n";
  for (const nlohmann::json& row : rows) {
    const nlohmann::json& t = row["training"];
    s << "| " << comparison::rowName(row, with_model) << " | "
      << (row["variant"].get<std::string>().empty() ? "-" : row["variant"].get<std::string>()) << " | "
      << comparison::number(row["queries"], 0) << " | " << comparison::number(row["recall@1"], 2) << " | "
      << comparison::number(row["recall@5"], 2) << " | " << comparison::number(row["recall@10"], 2) << " | "
      << comparison::number(row["max_f1"], 4) << " | " << comparison::trainingText(t) << " | "
      << (t.is_object() ? comparison::number(t["last_loss"], 4) : "-") << " |";
    for (const std::string& id : ids) {
      const nlohmann::json& x = row["experiments"];
      s << " " << (x.contains(id) ? comparison::number(x[id], 2) : "-") << " |";
    }
    s << "\n";
  }
  return s.str();
}

std::string renderRunComparisonHtml(const std::vector<RunRecord>& runs, const nlohmann::json& rows) {
  const bool with_model = comparison::severalModelsInARun(rows);
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html xmlns=\"http://www.w3.org/1999/xhtml\" lang=\"en\"><head><meta "
       "charset=\"utf-8\"/><meta name=\"viewport\" content=\"width=device-width, initial-scale=1\"/>"
       "<title>LCPR runs compared</title><style>"
    << reportStyleCss() << "</style></head><body><header><div class=\"wrap\"><h1>LCPR runs compared</h1><p>"
    << runs.size() << " runs, " << rows.size() << " rows</p><nav><a href=\"#runs\">runs</a>";
  const std::string experiments = comparison::experimentsTable(runs, rows, with_model);
  const std::string curves = comparison::curves(runs);
  if (!experiments.empty()) h << "<a href=\"#experiments\">experiments</a>";
  if (!curves.empty()) h << "<a href=\"#curves\">curves</a>";
  h << "<a href=\"#sources\">sources</a></nav></div></header><main class=\"wrap\">"
    << comparison::runsTable(rows, with_model) << experiments << curves
    << "<section id=\"sources\"><h2>Sources</h2><table id=\"table-sources\"><tbody>";
  for (const RunRecord& r : runs) {
    h << "<tr><td>" << xmlEscape(r.label) << "</td><td style=\"text-align:left;white-space:normal\"><code>"
      << xmlEscape(r.source) << "</code></td></tr>";
  }
  h << "</tbody></table></section></main><footer class=\"wrap\">Every number on this page comes from the "
       "runs' results.json and metrics.jsonl.</footer></body></html>\n";
  return h.str();
}

}  // namespace lcpr
