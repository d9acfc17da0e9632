#include "eval/HtmlReport.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

#include "core/Error.hpp"
#include "eval/ReportStyle.hpp"
#include "eval/SvgBarChart.hpp"
#include "eval/SvgLineChart.hpp"
#include "eval/XmlText.hpp"

namespace lcpr {
namespace {

using nlohmann::json;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double numberOr(const json& j, double fallback = kNaN) {
  return j.is_number() ? j.get<double>() : fallback;
}

std::string text(const json& j, const std::string& fallback = "") {
  if (j.is_string()) return j.get<std::string>();
  if (j.is_null()) return fallback;
  return j.dump();
}

/// Recall@n in percent of one experiment of one model, NaN if not applicable or not run.
double recallOf(const json& model, const std::string& id, int n = 1) {
  for (const json& e : model["experiments"]) {
    if (e["id"] == id) {
      if (!e["metrics"].is_object()) return kNaN;
      return numberOr(e["metrics"]["recall_at_n_percent"].value(std::to_string(n), json(nullptr)));
    }
  }
  return kNaN;
}

const json* experimentOf(const json& model, const std::string& id) {
  for (const json& e : model["experiments"])
    if (e["id"] == id) return &e;
  return nullptr;
}

std::vector<int> recallNs(const json& metrics) {
  std::vector<int> ns;
  for (const auto& [k, v] : metrics["recall_at_n_percent"].items()) ns.push_back(std::stoi(k));
  std::sort(ns.begin(), ns.end());
  return ns;
}

bool hasKind(const json& results, const std::string& kind) {
  for (const json& e : results["experiments"])
    if (e["kind"] == kind) return true;
  return false;
}

std::string notRun(const std::string& what) {
  return "<p class=\"empty\">" + xmlEscape(what) +
         " not run in this evaluation (see <code>--experiments</code>).</p>";
}

// ---- sections ---------------------------------------------------------------------------------

std::string header(const json& r) {
  const json& s = r["settings"];
  std::ostringstream h;
  h << "<header><div class=\"wrap\"><h1>LCPR place recognition &#8212; "
    << xmlEscape(text(s["location"], "evaluation")) << "</h1><p>"
    << r["dataset"]["database"].get<std::size_t>() << " database places, "
    << r["dataset"]["queries"].get<std::size_t>() << " " << xmlEscape(text(s["queries"], "test"))
    << " queries"
    << " &#183; images " << xmlEscape(text(s["image_size"])) << ", range image "
    << xmlEscape(text(s["range_size"])) << " &#183; " << xmlEscape(text(s["created"])) << "</p><nav>";
  for (const char* a :
       {"summary", "pr", "ablation", "occlusion", "lighting", "yaw", "experiments", "failures", "settings"}) {
    if (std::string(a) == "ablation" && r["models"].size() < 2) continue;
    h << "<a href=\"#" << a << "\">" << a << "</a>";
  }
  h << "</nav></div></header>";
  return h.str();
}

std::string summary(const json& r) {
  const json& m = r["models"][0];
  const json* base = experimentOf(m, "baseline");
  std::ostringstream s;
  s << "<section id=\"summary\"><h2>Summary &#8212; " << xmlEscape(text(m["label"])) << "</h2>";
  s << "<p class=\"note\">Queries against the database by exact nearest-neighbour search on the descriptors; "
       "a query "
       "is correct at N if one of its N nearest database places lies within 9 m. max F1 over the reference's "
       "1000-threshold sweep of the top-1 distance (exact: over every distinct distance). Published LCPR on "
       "boston-seaport: 97.34 / 99.24 / 99.50 %, max F1 0.9873.</p><div class=\"cards\">";
  const json& mt = (*base)["metrics"];
  for (int n : recallNs(mt)) {
    s << "<div class=\"card\"><div class=\"k\">Recall@" << n << "</div><div class=\"v\">"
      << fixed(numberOr(mt["recall_at_n_percent"][std::to_string(n)]), 2) << "%</div><div class=\"s\">"
      << mt["correct_at_n"][std::to_string(n)].get<std::size_t>() << " of "
      << mt["queries_evaluated"].get<std::size_t>() << " queries</div></div>";
  }
  s << "<div class=\"card\"><div class=\"k\">max F1</div><div class=\"v\">"
    << fixed(numberOr(mt["max_f1_sweep"]), 4) << "</div><div class=\"s\">exact "
    << fixed(numberOr(mt["max_f1_exact"]), 4) << "</div></div>";
  s << "<div class=\"card\"><div class=\"k\">frames</div><div class=\"v\">"
    << m["timing"]["frames_described"].get<std::size_t>() << "</div><div class=\"s\">"
    << fixed(numberOr(m["timing"]["ms_per_frame"]), 1) << " ms each, " << m["failures"].size()
    << " unreadable</div></div></div>";
  if (mt["queries_without_positive"].get<std::size_t>() > 0) {
    s << "<p class=\"note\">" << mt["queries_without_positive"].get<std::size_t>()
      << " queries have no database place within 9 m and are left out, as the reference protocol does.</p>";
  }
  return s.str() + "</section>";
}

void addPrSeries(SvgLineChart& chart, const json& metrics, const std::string& name, const std::string& color,
                 bool dashed) {
  SvgSeries v;
  v.name = name;
  v.color = color;
  v.dashed = dashed;
  v.markers = false;
  const json& c = metrics["pr_curve_sweep"];
  for (std::size_t i = 0; i < c["recall"].size(); ++i)
    v.points.push_back({c["recall"][i], c["precision"][i]});
  if (metrics["best_sweep"].is_object()) {
    v.highlights.push_back({metrics["best_sweep"]["recall"], metrics["best_sweep"]["precision"]});
    v.highlight_note =
        name + ": max F1 " + fixed(numberOr(metrics["best_sweep"]["f1"]), 4) + " (recall, precision)";
  }
  chart.add(std::move(v));
}

std::string prSection(const json& r) {
  SvgAxis x = SvgAxis::nice("Recall", 0.0, 1.0, 5), y = SvgAxis::nice("Precision", 0.0, 1.0, 5);
  SvgLineChart chart("chart-pr", "Precision-recall of the top-1 match", x, y);
  std::size_t i = 0;
  for (const json& m : r["models"]) {
    const json* base = experimentOf(m, "baseline");
    addPrSeries(chart, (*base)["metrics"], text(m["label"]), reportColor(i), false);
    ++i;
  }
  const json& first = r["models"][0];
  std::size_t k = r["models"].size();
  for (const char* subset : {"day", "night"}) {
    if (first["subsets"].contains(subset)) {
      addPrSeries(chart, first["subsets"][subset]["metrics"], text(first["label"]) + " " + subset,
                  reportColor(k++), true);
    }
  }
  return "<section id=\"pr\"><h2>Precision and recall</h2><p class=\"note\">A query is accepted when its "
         "top-1 "
         "distance is below the threshold; accepted and within 9 m is a true positive (the reference's "
         "counts). "
         "Rings mark the max-F1 operating point.</p>" +
         chart.render() + "</section>";
}

std::string ablationSection(const json& r) {
  if (r["models"].size() < 2) return "";
  const json* b0 = experimentOf(r["models"][0], "baseline");
  const std::vector<int> ns = recallNs((*b0)["metrics"]);
  std::ostringstream s;
  s << "<section id=\"ablation\"><h2>Ablation</h2><p class=\"note\">Every checkpoint on the same database "
       "and "
       "queries (paper, boston-seaport: LCPR 97.34, LCPR-I 93.88, LCPR-L 96.21 Recall@1).</p>"
       "<table id=\"table-ablation\"><thead><tr><th>model</th><th>variant</th><th>padding</th>";
  for (int n : ns) s << "<th>R@" << n << "</th>";
  s << "<th>max F1</th><th>max F1 (exact)</th></tr></thead><tbody>";
  for (const json& m : r["models"]) {
    const json& mt = (*experimentOf(m, "baseline"))["metrics"];
    s << "<tr><td>" << xmlEscape(text(m["label"])) << "</td><td>" << xmlEscape(text(m["variant"]))
      << "</td><td>" << (m["circular_padding"].get<bool>() ? "circular" : "zero") << "</td>";
    for (int n : ns) s << reportCell(numberOr(mt["recall_at_n_percent"][std::to_string(n)]));
    s << reportCell(numberOr(mt["max_f1_sweep"]), 4) << reportCell(numberOr(mt["max_f1_exact"]), 4)
      << "</tr>";
  }
  return s.str() + "</tbody></table></section>";
}

std::string occlusionSection(const json& r) {
  std::ostringstream s;
  s << "<section id=\"occlusion\"><h2>Occlusion</h2><p class=\"note\">Each camera blacked out in turn (RGB 0 "
       "before "
       "normalisation), and one quarter of the range image's rows emptied, on the queries only; Recall@1 in "
       "%, with "
       "the change from the undegraded queries. A dash: the variant does not read that sensor.</p>";
  if (!hasKind(r, "camera-blackout") && !hasKind(r, "lidar-occlusion"))
    return s.str() + notRun("Occlusion") + "</section>";
  std::vector<std::pair<std::string, std::string>> rows = {{"none", "baseline"}};
  for (const json& e : r["experiments"]) {
    if (e["kind"] == "camera-blackout") rows.push_back({text(e["id"]).substr(9), text(e["id"])});
    if (e["kind"] == "lidar-occlusion") rows.push_back({"LIDAR_TOP", "lidar-occlusion"});
  }
  s << "<table id=\"table-occlusion\"><thead><tr><th>occluded sensor</th>";
  for (const json& m : r["models"]) s << "<th>" << xmlEscape(text(m["label"])) << "</th>";
  s << "</tr></thead><tbody>";
  std::vector<SvgBarChart::Series> series;
  std::vector<double> all;
  for (std::size_t k = 0; k < r["models"].size(); ++k)
    series.push_back({text(r["models"][k]["label"]), reportColor(k), {}});
  for (const auto& [name, id] : rows) {
    s << "<tr><td>" << xmlEscape(name) << "</td>";
    for (std::size_t k = 0; k < r["models"].size(); ++k) {
      const json& m = r["models"][k];
      const double v = recallOf(m, id), base = recallOf(m, "baseline");
      s << (id == "baseline" ? reportCell(v) : reportDeltaCell(v, base));
      series[k].values.push_back(v);
      all.push_back(v);
    }
    s << "</tr>";
  }
  std::vector<std::string> categories;
  for (const auto& row : rows) categories.push_back(row.first);
  SvgBarChart chart("chart-occlusion", "Recall@1 with one sensor occluded", categories,
                    SvgAxis::percent(all, "Recall@1 (%)"));
  for (auto& v : series) chart.add(std::move(v));
  return s.str() + "</tbody></table>" + chart.render() + "</section>";
}

std::string brightnessChart(const json& r) {
  if (!hasKind(r, "brightness")) return notRun("The brightness experiment");
  std::vector<double> all;
  std::vector<SvgSeries> series;
  std::size_t k = 0;
  for (const json& m : r["models"]) {
    SvgSeries v{text(m["label"]), reportColor(k++), {}, true, false, {}, ""};
    for (const json& e : m["experiments"]) {
      if (e["kind"] != "brightness" || !e["metrics"].is_object()) continue;
      const double y = numberOr(e["metrics"]["recall_at_n_percent"]["1"]);
      v.points.push_back({numberOr(e["factor"]), y});
      all.push_back(y);
    }
    std::sort(v.points.begin(), v.points.end());
    if (!v.points.empty()) series.push_back(std::move(v));
  }
  double hi = 1.0;
  for (const SvgSeries& v : series) hi = std::max(hi, v.points.back().first);
  SvgAxis x = SvgAxis::nice("Brightness factor of the query images", 0.0, hi, 5);
  SvgLineChart chart("chart-brightness", "Recall@1 against image brightness", x,
                     SvgAxis::percent(all, "Recall@1 (%)"));
  for (auto& v : series) chart.add(std::move(v));
  if (series.empty()) return "<p class=\"empty\">No model reads the cameras.</p>";
  return chart.render();
}

std::string dayNight(const json& r) {
  if (!r["settings"].value("day_night", true)) return notRun("The day / night split");
  bool any = false;
  for (const json& m : r["models"]) any = any || m["subsets"].contains("night");
  if (!any) {
    const std::size_t night = r["dataset"].value("night_queries", std::size_t{0});
    if (night > 0 && night == r["dataset"].value("queries", std::size_t{0})) {
      return "<p class=\"empty\" id=\"table-day-night\">Every one of the " + std::to_string(night) +
             " queries is from a night drive, so the results above are the night results; there are no day "
             "queries to compare them with.</p>";
    }
    if (night > 0) {
      return "<p class=\"empty\" id=\"table-day-night\">The queries that could be read are all from day or "
             "all "
             "from night drives, so there is no day / night split.</p>";
    }
    return "<p class=\"empty\" id=\"table-day-night\">These queries hold no night drive (no scene "
           "description "
           "mentions night), so there is no day / night split.</p>";
  }
  std::ostringstream s;
  s << "<table id=\"table-day-night\"><thead><tr><th>queries</th>";
  for (const json& m : r["models"])
    s << "<th>" << xmlEscape(text(m["label"])) << " R@1</th><th>R@5</th><th>max F1</th>";
  s << "<th>count</th></tr></thead><tbody>";
  std::vector<SvgBarChart::Series> series;
  std::vector<double> all;
  for (std::size_t k = 0; k < r["models"].size(); ++k)
    series.push_back({text(r["models"][k]["label"]), reportColor(k), {}});
  for (const char* subset : {"all", "day", "night"}) {
    s << "<tr><td>" << subset << "</td>";
    std::size_t count = 0;
    for (std::size_t k = 0; k < r["models"].size(); ++k) {
      const json& m = r["models"][k];
      const json& mt = std::string(subset) == "all" ? (*experimentOf(m, "baseline"))["metrics"]
                                                    : m["subsets"][subset]["metrics"];
      const double r1 = numberOr(mt["recall_at_n_percent"]["1"]);
      s << reportCell(r1) << reportCell(numberOr(mt["recall_at_n_percent"]["5"]))
        << reportCell(numberOr(mt["max_f1_sweep"]), 4);
      count = mt["queries_evaluated"].get<std::size_t>();
      series[k].values.push_back(r1);
      all.push_back(r1);
    }
    s << "<td>" << count << "</td></tr>";
  }
  SvgBarChart chart("chart-day-night", "Recall@1 of day and night queries", {"all", "day", "night"},
                    SvgAxis::percent(all, "Recall@1 (%)"));
  chart.width = 520;
  for (auto& v : series) chart.add(std::move(v));
  return s.str() + "</tbody></table>" + chart.render();
}

std::string lightingSection(const json& r) {
  return "<section id=\"lighting\"><h2>Lighting</h2><p class=\"note\">Every query image darkened by a "
         "brightness "
         "factor (PIL's ImageEnhance.Brightness, as the reference's image library does it) against the "
         "unchanged "
         "database; and the queries of night drives (scene description mentions night) apart from the day "
         "drives.</p><div class=\"grid2\"><div><h3>Brightness</h3>" +
         brightnessChart(r) + "</div><div><h3>Day and night</h3>" + dayNight(r) + "</div></div></section>";
}

std::string yawSection(const json& r) {
  std::string s =
      "<section id=\"yaw\"><h2>Yaw rotation</h2><p class=\"note\">Each query turned about the vertical "
      "axis: the point cloud rotated by the angle before projection, the six images rolled by the "
      "nearest whole number of camera slots (60&#176; each), against the unrotated database. 0&#176; is "
      "the undegraded query.</p>";
  if (!hasKind(r, "yaw")) return s + notRun("The yaw experiment") + "</section>";
  std::vector<double> all;
  std::vector<SvgSeries> series;
  std::size_t k = 0;
  double hi = 360.0;
  for (const json& m : r["models"]) {
    SvgSeries v{text(m["label"]), reportColor(k++), {{0.0, recallOf(m, "baseline")}}, true, false, {}, ""};
    all.push_back(v.points.front().second);
    for (const json& e : m["experiments"]) {
      if (e["kind"] != "yaw" || !e["metrics"].is_object()) continue;
      const double y = numberOr(e["metrics"]["recall_at_n_percent"]["1"]);
      v.points.push_back({numberOr(e["degrees"]), y});
      hi = std::max(hi, numberOr(e["degrees"]));
      all.push_back(y);
    }
    std::sort(v.points.begin(), v.points.end());
    series.push_back(std::move(v));
  }
  SvgAxis x;
  x.label = "Yaw rotation of the queries (degrees)";
  x.min = std::min(0.0, series.front().points.front().first);
  x.max = hi;
  for (double t = 0.0; t <= hi + 1e-9; t += 60.0) x.ticks.push_back(t);
  SvgLineChart chart("chart-yaw", "Recall@1 against yaw rotation", x, SvgAxis::percent(all, "Recall@1 (%)"));
  for (auto& v : series) chart.add(std::move(v));
  return s + chart.render() + "</section>";
}

std::string experimentsSection(const json& r) {
  std::ostringstream s;
  s << "<section id=\"experiments\"><h2>Every experiment</h2><p class=\"note\">Recall@1 / @5 / @10 in % and "
       "max F1 "
       "(sweep) per query pass; results.json has every count and both precision-recall curves.</p>"
       "<table id=\"table-experiments\"><thead><tr><th>experiment</th>";
  for (const json& m : r["models"]) {
    s << "<th>" << xmlEscape(text(m["label"])) << " R@1</th><th>R@5</th><th>R@10</th><th>max F1</th>";
  }
  s << "</tr></thead><tbody>";
  for (const json& e : r["experiments"]) {
    s << "<tr><td>" << xmlEscape(text(e["label"])) << "</td>";
    for (const json& m : r["models"]) {
      const json* x = experimentOf(m, text(e["id"]));
      const bool ok = x && (*x)["metrics"].is_object();
      for (int n : {1, 5, 10}) s << reportCell(ok ? recallOf(m, text(e["id"]), n) : kNaN);
      s << reportCell(ok ? numberOr((*x)["metrics"]["max_f1_sweep"]) : kNaN, 4);
    }
    s << "</tr>";
  }
  return s.str() + "</tbody></table></section>";
}

/// The training run's curves (results.json "training", from its metrics.jsonl): the loss and the
/// validation Recall@N per epoch, epoch 0 being the untrained network.
std::string trainingSection(const json& r) {
  if (!r.contains("training") || !r["training"].is_object() || !r["training"].contains("epochs")) return "";
  const json& epochs = r["training"]["epochs"];
  SvgSeries loss{"triplet loss (mean over the epoch's queries)", reportColor(0), {}, true, false, {}, ""};
  std::vector<SvgSeries> recall;
  std::vector<double> all;
  int k = 0;
  double last_epoch = 1.0;
  for (int n : {1, 5}) {
    SvgSeries v{"validation Recall@" + std::to_string(n),
                reportColor(static_cast<std::size_t>(k++)),
                {},
                true,
                n != 1,
                {},
                ""};
    for (const json& e : epochs) {
      const std::string key = "recall@" + std::to_string(n);
      if (e.contains(key) && e[key].is_number()) {
        v.points.push_back({numberOr(e["epoch"]), numberOr(e[key])});
        all.push_back(numberOr(e[key]));
      }
    }
    if (!v.points.empty()) recall.push_back(std::move(v));
  }
  double lo = 0.0, hi = 0.0;
  for (const json& e : epochs) {
    last_epoch = std::max(last_epoch, numberOr(e["epoch"], 0.0));
    if (e.contains("loss") && e["loss"].is_number()) {
      loss.points.push_back({numberOr(e["epoch"]), numberOr(e["loss"])});
      hi = std::max(hi, numberOr(e["loss"]));
    }
  }
  std::ostringstream s;
  s << "<section id=\"training\"><h2>Training</h2><p class=\"note\">From "
    << xmlEscape(text(r["training"]["file"], "metrics.jsonl"))
    << ": validation Recall@N after every epoch (epoch 0: the network before training) and the mean triplet "
       "loss of each epoch.</p>";
  const SvgAxis x = SvgAxis::nice("Epoch", 0.0, last_epoch, static_cast<int>(std::min(10.0, last_epoch)));
  if (!recall.empty()) {
    SvgLineChart chart("chart-training-recall", "Validation Recall@N per epoch", x,
                       SvgAxis::percent(all, "Recall (%)"));
    for (auto& v : recall) chart.add(std::move(v));
    s << chart.render();
  }
  if (!loss.points.empty()) {
    SvgLineChart chart("chart-training-loss", "Triplet loss per epoch", x,
                       SvgAxis::nice("Loss", lo, std::max(hi, 1e-3), 5));
    chart.add(std::move(loss));
    s << chart.render();
  }
  return s.str() + "</section>";
}

std::string failuresSection(const json& r) {
  std::ostringstream s;
  s << "<section id=\"failures\"><h2>Unreadable frames</h2>";
  std::size_t total = 0;
  for (const json& m : r["models"]) total += m["failures"].size();
  if (total == 0) return s.str() + "<p class=\"empty\">Every frame was read.</p></section>";
  s << "<p class=\"note\">Skipped and left out of the metrics (run with <code>--strict</code> to stop at the "
       "first "
       "one instead).</p>";
  for (const json& m : r["models"]) {
    if (m["failures"].empty()) continue;
    s << "<h3>" << xmlEscape(text(m["label"])) << ": " << m["failures"].size()
      << "</h3><ul class=\"failures\">";
    for (const json& f : m["failures"]) {
      s << "<li>" << xmlEscape(text(f["set"])) << " " << f["index"].get<std::size_t>() << " <code>"
        << xmlEscape(text(f["token"])) << "</code>: " << xmlEscape(text(f["message"])) << "</li>";
    }
    s << "</ul>";
  }
  return s.str() + "</section>";
}

std::string settingsSection(const json& r) {
  std::ostringstream s;
  s << "<section id=\"settings\"><h2>Settings</h2><table id=\"table-settings\"><tbody>";
  for (const auto& [k, v] : r["settings"].items()) {
    s << "<tr><td>" << xmlEscape(k) << "</td><td style=\"text-align:left;white-space:normal\"><code>"
      << xmlEscape(v.is_string() ? v.get<std::string>() : v.dump()) << "</code></td></tr>";
  }
  for (const json& m : r["models"]) {
    s << "<tr><td>model " << xmlEscape(text(m["label"]))
      << "</td><td style=\"text-align:left;white-space:normal\"><code>"
      << xmlEscape(text(m["variant"]) + ", " + text(m["checkpoint"]) + ", database " +
                   fixed(numberOr(m["timing"]["database_seconds"]), 1) + " s, queries " +
                   fixed(numberOr(m["timing"]["query_seconds"]), 1) + " s")
      << "</code></td></tr>";
  }
  return s.str() + "</tbody></table></section>";
}

}  // namespace

std::string renderHtmlReport(const json& r) {
  if (!r.is_object() || r.value("format", "") != "lcpr-eval" || !r.contains("models") ||
      r["models"].empty()) {
    throw Error("report: not an lcpr-eval results document with at least one model");
  }
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html xmlns=\"http://www.w3.org/1999/xhtml\" lang=\"en\"><head><meta "
       "charset=\"utf-8\"/>"
       "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\"/><title>LCPR evaluation "
       "&#8212; "
    << xmlEscape(text(r["settings"]["location"], "")) << "</title><style>" << reportStyleCss()
    << "</style></head><body>";
  h << header(r) << "<main class=\"wrap\">" << summary(r) << trainingSection(r) << prSection(r)
    << ablationSection(r) << occlusionSection(r) << lightingSection(r) << yawSection(r)
    << experimentsSection(r) << failuresSection(r) << settingsSection(r)
    << "</main><footer class=\"wrap\">Written by lcpr " << xmlEscape(text(r["settings"]["lcpr_version"], ""))
    << ". Every number on this page is in results.json beside it; descriptors.npy and the position and token "
       "files "
       "let anyone recompute them.</footer></body></html>\n";
  return h.str();
}

}  // namespace lcpr
