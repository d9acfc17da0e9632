#include "eval/ResultsJson.hpp"

#include <algorithm>

#include "core/CameraOrder.hpp"

namespace lcpr {
namespace {

using nlohmann::json;

json curveToJson(const PrCurve& c) {
  json t = json::array(), p = json::array(), r = json::array(), tp = json::array(), fp = json::array(),
       fn = json::array(), tn = json::array();
  for (const PrPoint& x : c.points) {
    t.push_back(x.threshold);
    p.push_back(x.precision);
    r.push_back(x.recall);
    tp.push_back(x.tp);
    fp.push_back(x.fp);
    fn.push_back(x.fn);
    tn.push_back(x.tn);
  }
  return {{"accept", c.inclusive ? "distance <= threshold" : "distance < threshold"},
          {"threshold", t},
          {"precision", p},
          {"recall", r},
          {"tp", tp},
          {"fp", fp},
          {"fn", fn},
          {"tn", tn}};
}

json bestPoint(const PrCurve& c) {
  if (c.points.empty()) return nullptr;
  const PrPoint& b = c.best();
  return {{"threshold", b.threshold},
          {"precision", b.precision},
          {"recall", b.recall},
          {"f1", b.f1},
          {"tp", b.tp},
          {"fp", b.fp},
          {"fn", b.fn},
          {"tn", b.tn}};
}

json failureToJson(const EvalFailure& f) {
  return {{"set", f.set}, {"index", f.index}, {"token", f.token}, {"message", f.message}};
}

json experimentToJson(const ExperimentResult& x, std::size_t queries) {
  const Experiment& e = x.experiment;
  json j = {{"id", e.id},
            {"kind", experimentKindName(e.kind)},
            {"label", e.label},
            {"applicable", x.applicable},
            {"reused_baseline", x.reused_baseline},
            {"descriptor_rows", {x.descriptor_row, x.descriptor_row + queries}}};
  if (e.kind == ExperimentKind::CameraBlackout) {
    j["camera"] = std::string(kCameraChannels[static_cast<std::size_t>(e.camera)]);
  }
  if (e.kind == ExperimentKind::Brightness) j["factor"] = e.value;
  if (e.kind == ExperimentKind::Yaw) j["degrees"] = e.value;
  if (e.kind == ExperimentKind::LidarOcclusion) {
    j["occlusion"] = {{"quarter", e.occlusion.quarter}, {"fill", e.occlusion.fill}};
  }
  j["metrics"] = x.applicable ? metricsToJson(x.metrics) : json(nullptr);
  return j;
}

json modelToJson(const ModelResult& m, std::size_t queries) {
  json experiments = json::array();
  for (const ExperimentResult& x : m.experiments) experiments.push_back(experimentToJson(x, queries));
  json subsets = json::object();
  for (const SubsetResult& s : m.subsets) {
    subsets[s.name] = {{"queries", s.queries}, {"metrics", metricsToJson(s.metrics)}};
  }
  json failures = json::array();
  for (const EvalFailure& f : m.failures) failures.push_back(failureToJson(f));
  const std::size_t db_ok =
      static_cast<std::size_t>(std::count(m.database_valid.begin(), m.database_valid.end(), 1));
  const std::size_t q_ok =
      static_cast<std::size_t>(std::count(m.query_valid.begin(), m.query_valid.end(), 1));
  return {{"label", m.label},
          {"checkpoint", m.checkpoint},
          {"variant", variantName(m.variant)},
          {"circular_padding", m.circular_padding},
          {"load", m.info},
          {"descriptor_dim", m.dim},
          {"descriptor_rows", {{"database", {0, m.database_valid.size()}}, {"total", m.rows}}},
          {"database_described", db_ok},
          {"queries_described", q_ok},
          {"failures", failures},
          {"experiments", experiments},
          {"subsets", subsets},
          {"timing",
           {{"database_seconds", m.database_seconds},
            {"query_seconds", m.query_seconds},
            {"frames_described", m.frames_described},
            {"ms_per_frame", m.frames_described ? 1000.0 * (m.database_seconds + m.query_seconds) /
                                                      static_cast<double>(m.frames_described)
                                                : 0.0}}}};
}

}  // namespace

json metricsToJson(const PlaceMetrics& m) {
  json percent = json::object(), correct = json::object();
  for (std::size_t i = 0; i < m.recall.ns.size(); ++i) {
    percent[std::to_string(m.recall.ns[i])] = 100.0 * m.recall.recall[i];
    correct[std::to_string(m.recall.ns[i])] = m.recall.correct[i];
  }
  return {{"recall_at_n_percent", percent},
          {"correct_at_n", correct},
          {"queries", m.recall.num_queries},
          {"queries_evaluated", m.recall.num_evaluated},
          {"queries_without_positive", m.recall.num_without_positive},
          {"queries_without_positive_policy",
           m.recall.policy == NoPositivePolicy::Exclude ? "excluded" : "missed"},
          {"max_f1_sweep", m.max_f1_sweep},
          {"max_f1_exact", m.max_f1_exact},
          {"best_sweep", bestPoint(m.pr_sweep)},
          {"best_exact", bestPoint(m.pr_exact)},
          {"pr_curve_sweep", curveToJson(m.pr_sweep)},
          {"pr_curve_exact", curveToJson(m.pr_exact)}};
}

json resultsToJson(const EvalResults& r, const json& settings, const json& files) {
  json models = json::array();
  for (const ModelResult& m : r.models) models.push_back(modelToJson(m, r.num_queries));
  json experiments = json::array();
  for (const Experiment& e : r.experiments)
    experiments.push_back({{"id", e.id}, {"kind", experimentKindName(e.kind)}, {"label", e.label}});
  return {{"format", "lcpr-eval"},
          {"format_version", 1},
          {"distance", "squared L2 between descriptors (FAISS METRIC_L2), as the reference's F1 sweep"},
          {"settings", settings},
          {"dataset",
           {{"database", r.num_database},
            {"queries", r.num_queries},
            {"night_queries", r.num_night_queries},
            {"night_rule", "scene description contains 'night' (any case)"}}},
          {"experiments", experiments},
          {"models", models},
          {"files", files}};
}

}  // namespace lcpr
