#include "eval/Evaluator.hpp"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <limits>

#include "core/Error.hpp"
#include "eval/SharedFrameCache.hpp"
#include "retrieval/PlaceIndex.hpp"

namespace lcpr {
namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// Rows of a float matrix where mask[i], packed.
std::vector<float> packRows(const float* m, const std::vector<std::uint8_t>& mask, int dim) {
  std::vector<float> out;
  for (std::size_t i = 0; i < mask.size(); ++i) {
    if (mask[i])
      out.insert(out.end(), m + i * static_cast<std::size_t>(dim),
                 m + (i + 1) * static_cast<std::size_t>(dim));
  }
  return out;
}

template <typename T>
std::vector<T> packValues(const std::vector<T>& v, const std::vector<std::uint8_t>& mask) {
  std::vector<T> out;
  for (std::size_t i = 0; i < mask.size(); ++i)
    if (mask[i]) out.push_back(v[i]);
  return out;
}

std::size_t maxN(const PlaceMetricsSettings& s) {
  if (s.recall_ns.empty()) throw Error("evaluation: no Recall@N values");
  return static_cast<std::size_t>(*std::max_element(s.recall_ns.begin(), s.recall_ns.end()));
}

std::vector<float> tensorRows(const torch::Tensor& t) {
  const torch::Tensor c = t.to(torch::kFloat32).contiguous();
  return std::vector<float>(c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
}

}  // namespace

Evaluator::Evaluator(EvalSettings settings) : settings_(std::move(settings)) {
  maxN(settings_.metrics);
  settings_.experiments.experiments();  // validates factors and angles early
}

PlaceMetrics Evaluator::score(const float* database, const std::vector<std::uint8_t>& database_valid,
                              const std::vector<PlaceXY>& database_xy, const float* queries,
                              const std::vector<std::uint8_t>& query_valid,
                              const std::vector<PlaceXY>& query_xy, int dim) const {
  const std::vector<float> db = packRows(database, database_valid, dim);
  const std::vector<float> q = packRows(queries, query_valid, dim);
  PlaceIndex index(dim);
  index.add(db.data(), db.size() / static_cast<std::size_t>(dim));
  const TopK top = index.search(q.data(), q.size() / static_cast<std::size_t>(dim), maxN(settings_.metrics));
  return evaluatePlaceRecognition(top, packValues(query_xy, query_valid),
                                  packValues(database_xy, database_valid), settings_.metrics);
}

EvalResults Evaluator::run(const EvalSamples& samples, std::vector<EvalModel>& models,
                           const ProgressFn& progress) const {
  if (models.empty()) throw Error("evaluation: no model to evaluate");
  EvalResults out;
  out.experiments = settings_.experiments.experiments();
  out.num_database = samples.database.size();
  out.num_queries = samples.queries.size();
  out.num_night_queries = samples.nightQueries();
  for (std::size_t m = 0; m < models.size(); ++m) {
    auto report = [&](const std::string& stage, const DescriptorProgress& p) {
      if (progress)
        progress({models[m].label, m, models.size(), stage, p.done, p.total, p.failed, p.seconds});
    };
    out.models.push_back(evaluateModel(samples, models[m], out.experiments, report));
  }
  return out;
}

ModelResult Evaluator::evaluateModel(
    const EvalSamples& samples, EvalModel& model, const std::vector<Experiment>& experiments,
    const std::function<void(const std::string&, const DescriptorProgress&)>& progress) const {
  ModelResult r;
  r.label = model.label;
  r.checkpoint = model.checkpoint;
  r.variant = model.net->config().variant;
  r.circular_padding = model.net->config().circular_padding;
  r.info = model.info;
  DescriptorPipeline pipeline(model.net, settings_.pipeline);
  const std::size_t nd = samples.database.size(), nq = samples.queries.size();

  // The database, once.
  auto t0 = Clock::now();
  std::vector<const SampleRecord*> db_ptrs;
  for (const SampleRecord& s : samples.database) db_ptrs.push_back(&s);
  const DescriptorSet db =
      pipeline.describe(db_ptrs, {}, [&](const DescriptorProgress& p) { progress("database", p); });
  r.database_seconds = secondsSince(t0);
  r.dim = static_cast<int>(db.descriptors.size(1));
  r.database_valid = db.valid;
  for (const FrameFailure& f : db.failures) r.failures.push_back({"database", f.index, f.token, f.message});
  if (db.failures.size() == nd) {
    throw Error("evaluation: none of the " + std::to_string(nd) +
                " database frames could be read; the first: " + db.failures.front().message);
  }

  // Every experiment that changes this model's input, in one pass over the queries.
  std::vector<std::size_t> computed;  // indices into `experiments`
  std::vector<FrameTransforms> transforms;
  for (std::size_t e = 0; e < experiments.size(); ++e) {
    const Experiment& x = experiments[e];
    if (x.kind == ExperimentKind::Baseline || (x.appliesTo(r.variant) && !x.isIdentity())) {
      computed.push_back(e);
      transforms.push_back(x.transforms());
    }
  }
  const std::size_t nc = computed.size();
  std::vector<const SampleRecord*> q_ptrs;
  for (const SampleRecord& s : samples.queries) q_ptrs.push_back(&s);
  SharedFrameCache cache(pipeline.preparer().loader(), q_ptrs, nc);
  t0 = Clock::now();
  const DescriptorSet qs = pipeline.describe(
      nq * nc,
      [&](std::size_t i) {
        Frame f = cache.take(i / nc);
        return pipeline.preparer().prepare(std::move(f), transforms[i % nc]);
      },
      [&](const DescriptorProgress& p) { progress("queries", p); });
  r.query_seconds = secondsSince(t0);
  r.frames_described = nd + nq * nc;
  r.query_valid.assign(nq, 1);
  for (const FrameFailure& f : qs.failures) {
    const std::size_t q = f.index / nc;
    if (!r.query_valid[q]) continue;  // the same frame, another experiment: listed once
    r.query_valid[q] = 0;
    r.failures.push_back({"queries", q, samples.queries[q].token, f.message});
  }
  const std::size_t failed_queries =
      static_cast<std::size_t>(std::count(r.query_valid.begin(), r.query_valid.end(), 0));
  if (failed_queries == nq) {
    throw Error("evaluation: none of the " + std::to_string(nq) +
                " query frames could be read; the first: " + r.failures.back().message);
  }

  // One matrix: database, then every experiment's block of queries.
  const std::size_t dim = static_cast<std::size_t>(r.dim);
  r.rows = nd + experiments.size() * nq;
  r.descriptors = tensorRows(db.descriptors);
  r.descriptors.resize(r.rows * dim, std::numeric_limits<float>::quiet_NaN());
  const std::vector<float> qrows = tensorRows(qs.descriptors);
  auto blockOf = [&](std::size_t e) { return r.descriptors.data() + (nd + e * nq) * dim; };
  for (std::size_t c = 0; c < nc; ++c) {
    float* block = blockOf(computed[c]);
    for (std::size_t q = 0; q < nq; ++q)
      std::memcpy(block + q * dim, qrows.data() + (q * nc + c) * dim, dim * sizeof(float));
  }
  for (std::size_t e = 0; e < experiments.size(); ++e) {
    if (std::find(computed.begin(), computed.end(), e) == computed.end())
      std::memcpy(blockOf(e), blockOf(0), nq * dim * sizeof(float));
  }

  // Metrics per experiment against the undegraded database.
  for (std::size_t e = 0; e < experiments.size(); ++e) {
    ExperimentResult x;
    x.experiment = experiments[e];
    x.applicable = experiments[e].appliesTo(r.variant);
    x.reused_baseline = x.applicable && experiments[e].isIdentity() && e != 0;
    x.descriptor_row = nd + e * nq;
    if (x.applicable)
      x.metrics = score(r.descriptors.data(), r.database_valid, samples.database_xy, blockOf(e),
                        r.query_valid, samples.query_xy, r.dim);
    r.experiments.push_back(std::move(x));
  }

  // Day and night (baseline), where the queries hold both.
  if (settings_.experiments.day_night) {
    for (const bool night : {false, true}) {
      std::vector<std::uint8_t> mask(nq, 0);
      for (std::size_t q = 0; q < nq; ++q)
        mask[q] = r.query_valid[q] && (samples.query_night[q] != 0) == night;
      const std::size_t n = static_cast<std::size_t>(std::count(mask.begin(), mask.end(), 1));
      if (n == 0 ||
          n == static_cast<std::size_t>(std::count(r.query_valid.begin(), r.query_valid.end(), 1))) {
        r.subsets.clear();
        break;
      }
      SubsetResult s;
      s.name = night ? "night" : "day";
      s.queries = n;
      s.metrics = score(r.descriptors.data(), r.database_valid, samples.database_xy, blockOf(0), mask,
                        samples.query_xy, r.dim);
      r.subsets.push_back(std::move(s));
    }
  }
  return r;
}

}  // namespace lcpr
