// lcpr query: the k nearest places of query descriptors in a place database, as JSON; with the
// queries' positions also Recall@N and max F1 (docs/PROTOCOL.md "Evaluation"). The queries come from a
// .npy file, or from a splits role described with a checkpoint (--checkpoint --dataroot --splits).
#include <CLI/CLI.hpp>
#include <iostream>

#include "cli/Commands.hpp"
#include "cli/ModelOptions.hpp"
#include "cli/PlaceInputs.hpp"
#include "core/Error.hpp"
#include "core/PlaceMetrics.hpp"
#include "data/FileBytes.hpp"
#include "retrieval/PlaceDatabase.hpp"

namespace lcpr::cli {
namespace {

struct QueryOptions {
  std::string db, descriptors, tokens, positions, out;
  ModelOptions model;
  std::string dataroot, splits, role = "test";
  bool quiet = false;
  std::size_t k = 20;
  int ef_search = 0, nprobe = 0;
};

nlohmann::json matchesJson(const TopK& r, std::size_t q, const PlaceDatabase& db) {
  nlohmann::json list = nlohmann::json::array();
  for (std::size_t j = 0; j < r.k && r.id(q, j) >= 0; ++j) {
    const PlaceRecord& rec = db.record(static_cast<std::size_t>(r.id(q, j)));
    list.push_back({{"rank", j},
                    {"id", r.id(q, j)},
                    {"token", rec.token},
                    {"x", rec.xy.x},
                    {"y", rec.xy.y},
                    {"timestamp_us", rec.timestamp_us},
                    {"distance", r.distance(q, j)}});
  }
  return list;
}

nlohmann::json metricsJson(const PlaceMetrics& m) {
  nlohmann::json recall = nlohmann::json::object();
  for (std::size_t i = 0; i < m.recall.ns.size(); ++i)
    recall[std::to_string(m.recall.ns[i])] = 100.0 * m.recall.recall[i];
  return {{"recall_at_n_percent", recall},
          {"queries_evaluated", m.recall.num_evaluated},
          {"queries_without_positive", m.recall.num_without_positive},
          {"queries_without_positive_policy", "excluded"},
          {"max_f1_sweep", m.max_f1_sweep},
          {"max_f1_exact", m.max_f1_exact}};
}

/// The queries: descriptors, tokens (may be empty) and positions (may be empty).
struct Queries {
  std::vector<float> descriptors;
  int dim = 0;
  std::size_t n = 0;
  std::vector<std::string> tokens;
  std::vector<PlaceXY> xy;
  std::string source;  ///< named in errors
};

/// A database made by one model can only answer queries made by the same model and sizes.
void checkSameModel(const PlaceDatabase& db, const nlohmann::json& query_settings,
                    const std::string& db_path) {
  const nlohmann::json& have = db.modelSettings();
  for (const char* key : {"variant", "image_size", "range_size", "circular_padding"}) {
    if (have.contains(key) && query_settings.contains(key) && have[key] != query_settings[key]) {
      throw Error::at(db_path, std::string("its descriptors were made with ") + key + " " + have[key].dump() +
                                   ", the queries with " + query_settings[key].dump());
    }
  }
}

Queries gatherQueries(const QueryOptions& o, const PlaceDatabase& db) {
  Queries q;
  if (!o.model.checkpoints.empty()) {
    if (!o.descriptors.empty())
      throw Error("lcpr query: give either --descriptors or --checkpoint/--dataroot/--splits");
    PlaceInputs in = placeInputsFromModel(o.model, o.dataroot, o.splits, o.role, o.quiet);
    checkSameModel(db, in.model_settings, o.db);
    q.descriptors = std::move(in.descriptors);
    q.dim = in.dim;
    q.n = in.records.size();
    for (const PlaceRecord& r : in.records) {
      q.tokens.push_back(r.token);
      q.xy.push_back(r.xy);
    }
    q.source = o.splits;
    return q;
  }
  if (o.descriptors.empty())
    throw Error("lcpr query: give --descriptors (or --checkpoint, --dataroot and --splits)");
  q.descriptors = readDescriptors(o.descriptors, &q.dim, &q.n);
  q.source = o.descriptors;
  if (!o.tokens.empty()) {
    q.tokens = readTokens(o.tokens);
    if (q.tokens.size() != q.n)
      throw Error::at(o.tokens,
                      std::to_string(q.tokens.size()) + " tokens for " + std::to_string(q.n) + " queries");
  }
  if (!o.positions.empty()) {
    q.xy = readPositions(o.positions);
    if (q.xy.size() != q.n)
      throw Error::at(o.positions,
                      std::to_string(q.xy.size()) + " positions for " + std::to_string(q.n) + " queries");
  }
  return q;
}

void runQuery(const QueryOptions& o) {
  PlaceDatabase db = PlaceDatabase::load(o.db);
  db.setSearchParameters(o.ef_search, o.nprobe);  // this run only: the file is not rewritten
  const Queries queries = gatherQueries(o, db);
  const std::vector<float>& q = queries.descriptors;
  const std::size_t n = queries.n;
  const std::vector<std::string>& tokens = queries.tokens;
  if (queries.dim != db.dim()) {
    throw Error::at(queries.source, "descriptors have dim " + std::to_string(queries.dim) +
                                        ", the database " + std::to_string(db.dim()));
  }
  TopK r;
  try {
    r = db.search(q.data(), n, o.k);
  } catch (const Error& e) {
    throw Error::at(queries.source, e.what());
  }
  nlohmann::json out = {
      {"database", o.db}, {"k", o.k}, {"distance", "squared L2"}, {"queries", nlohmann::json::array()}};
  for (std::size_t i = 0; i < n; ++i) {
    nlohmann::json entry = {{"query", i}, {"matches", matchesJson(r, i, db)}};
    if (!tokens.empty()) entry["token"] = tokens[i];
    out["queries"].push_back(std::move(entry));
  }
  if (!queries.xy.empty()) {
    const std::vector<PlaceXY>& xy = queries.xy;
    PlaceMetricsSettings ms;
    ms.recall_ns.clear();
    for (int v : {1, 5, 10, 20}) {
      if (static_cast<std::size_t>(v) <= o.k) ms.recall_ns.push_back(v);
    }
    const PlaceMetrics m = evaluatePlaceRecognition(r, xy, db.positions(), ms);
    out["metrics"] = metricsJson(m);
    for (std::size_t i = 0; i < m.recall.ns.size(); ++i) {
      std::cout << "Recall@" << m.recall.ns[i] << " " << 100.0 * m.recall.recall[i] << " %  ";
    }
    std::cout << "max F1 " << m.max_f1_sweep << " (exact " << m.max_f1_exact << "), "
              << m.recall.num_evaluated << " queries evaluated, " << m.recall.num_without_positive
              << " without a database sample within 9 m\n";
  }
  const std::string text = out.dump(1);
  if (o.out.empty()) {
    std::cout << text << "\n";
  } else {
    writeFileAtomic(o.out, text + "\n");
    std::cout << "lcpr query: " << n << " queries, top " << o.k << " -> " << o.out << "\n";
  }
}

}  // namespace

void addQueryCommand(CLI::App& app) {
  auto o = std::make_shared<QueryOptions>();
  auto* cmd = app.add_subcommand("query", "Find the nearest places of query descriptors in a place database");
  cmd->add_option("--db", o->db, "the place database (lcpr index --out)")->required();
  cmd->add_option("--descriptors", o->descriptors, "N x dim query descriptors (.npy)");
  cmd->add_option("-k", o->k, "places per query (default 20)")->check(CLI::Range(1, 100000));
  cmd->add_option("--query-tokens", o->tokens,
                  "N query tokens (one per line or a .json array), copied to the output");
  cmd->add_option("--query-positions", o->positions,
                  "N x 2 query positions: also report Recall@N and max F1");
  cmd->add_option("--out", o->out, "results JSON (default: stdout)");
  cmd->add_option("--ef-search", o->ef_search, "HNSW search candidates for this run");
  cmd->add_option("--nprobe", o->nprobe, "IVF lists scanned for this run");
  addModelOptions(cmd, o->model, false, false);
  cmd->add_option("--dataroot", o->dataroot, "with --checkpoint: the dataroot of the splits' samples");
  cmd->add_option(
      "--splits", o->splits,
      "with --checkpoint: describe the samples of --role of this splits file (their positions give "
      "Recall@N)");
  cmd->add_option("--role", o->role, "with --splits: database, train, val, test, dropped or all")
      ->capture_default_str();
  cmd->add_flag("--quiet", o->quiet, "no progress lines");
  cmd->callback([o] { runQuery(*o); });
}

}  // namespace lcpr::cli
