// lcpr index: builds (or extends) a place database file from descriptors and sample metadata, or
// from a splits role described with a checkpoint (--checkpoint --dataroot --splits).
#include <CLI/CLI.hpp>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/Commands.hpp"
#include "cli/ModelOptions.hpp"
#include "cli/PlaceInputs.hpp"
#include "core/Error.hpp"
#include "retrieval/PlaceDatabase.hpp"
#include "retrieval/PlaceIndexState.hpp"

namespace lcpr::cli {
namespace {

struct IndexOptions {
  std::string descriptors, tokens, positions, timestamps, settings, out;
  ModelOptions model;
  std::string dataroot, splits, role = "database";
  bool quiet = false;
  std::string factory = "Flat";
  int ef_search = 0, ef_construction = 0, nprobe = 0;
  bool append = false;
};

PlaceIndexSettings indexSettings(const IndexOptions& o) {
  PlaceIndexSettings s;
  s.factory = o.factory;
  if (o.ef_search > 0) s.hnsw_ef_search = o.ef_search;
  if (o.ef_construction > 0) s.hnsw_ef_construction = o.ef_construction;
  if (o.nprobe > 0) s.ivf_nprobe = o.nprobe;
  return s;
}

PlaceInputs gatherInputs(const IndexOptions& o) {
  if (!o.model.checkpoints.empty()) {
    if (!o.descriptors.empty() || !o.tokens.empty() || !o.positions.empty()) {
      throw Error(
          "lcpr index: give either --descriptors/--tokens/--positions or --checkpoint/--dataroot/--splits");
    }
    PlaceInputs in = placeInputsFromModel(o.model, o.dataroot, o.splits, o.role, o.quiet);
    if (!o.settings.empty()) in.model_settings["user"] = readJsonObject(o.settings);
    return in;
  }
  if (o.descriptors.empty() || o.tokens.empty() || o.positions.empty()) {
    throw Error(
        "lcpr index: give --descriptors, --tokens and --positions (or --checkpoint, --dataroot and "
        "--splits)");
  }
  return placeInputsFromFiles(o.descriptors, o.tokens, o.positions, o.timestamps, o.settings);
}

/// --append adds descriptors of the same model only: the model settings recorded in the database
/// (checkpoint, variant, padding, precision, sizes) must equal the new descriptors'. Throws
/// lcpr::Error naming the database and the first setting that differs.
void checkSameModel(const nlohmann::json& database, const nlohmann::json& incoming, const std::string& file) {
  const auto shown = [](const nlohmann::json& j) {
    const std::string s = j.dump();
    return s.size() > 120 ? s.substr(0, 120) + "..." : s;
  };
  const bool has_db = database.is_object() && !database.empty();
  const bool has_new = incoming.is_object() && !incoming.empty();
  if (has_db && !has_new)
    throw Error::at(file,
                    "--append: the database records the model that made its descriptors (" + shown(database) +
                        "); the new descriptors carry none (give the same --settings or model options)");
  if (!has_db && has_new)
    throw Error::at(file, "--append: the database records no model settings, the new descriptors do (" +
                              shown(incoming) + "); descriptors of unknown origin cannot be mixed with them");
  if (!has_db) return;
  for (const auto& [key, value] : database.items()) {
    const auto it = incoming.find(key);
    if (it == incoming.end() || *it != value)
      throw Error::at(file, "--append: model setting '" + key + "' is " + shown(value) +
                                " in the database but " +
                                (it == incoming.end() ? std::string("absent") : shown(*it)) +
                                " for the new descriptors; only descriptors of the same model can be added");
  }
  for (const auto& [key, value] : incoming.items())
    if (!database.contains(key))
      throw Error::at(file, "--append: model setting '" + key + "' (" + shown(value) +
                                ") of the new descriptors is not in the database's settings");
}

void runIndex(const IndexOptions& o) {
  PlaceInputs in = gatherInputs(o);
  PlaceDatabase db = [&] {
    if (!o.append) return PlaceDatabase(in.dim, indexSettings(o), in.model_settings);
    PlaceDatabase existing = PlaceDatabase::load(o.out);
    if (existing.dim() != in.dim) {
      throw Error::at(o.out, "new descriptors have dim " + std::to_string(in.dim) + ", the database " +
                                 std::to_string(existing.dim()));
    }
    checkSameModel(existing.modelSettings(), in.model_settings, o.out);
    return existing;
  }();
  PlaceIndexState::checkSavableFactory(db.index().settings().factory, db.dim());
  try {
    db.add(in.descriptors.data(), in.records);
  } catch (const Error& e) {
    throw Error::at(o.descriptors.empty() ? o.splits : o.descriptors, e.what());
  }
  db.save(o.out);
  std::cout << "lcpr index: " << db.size() << " places (dim " << db.dim() << ", index "
            << db.index().settings().factory << ") -> " << o.out << "\n";
}

}  // namespace

void addIndexCommand(CLI::App& app) {
  auto o = std::make_shared<IndexOptions>();
  auto* cmd = app.add_subcommand("index", "Build a place database from descriptors and sample metadata");
  cmd->add_option("--descriptors", o->descriptors, "N x dim descriptors (.npy, float32)");
  cmd->add_option("--tokens", o->tokens, "N sample tokens: one per line, or a .json array");
  cmd->add_option("--positions", o->positions, "N x 2 positions x, y in metres (.npy)");
  cmd->add_option("--timestamps", o->timestamps, "N timestamps in microseconds (.npy, int64)");
  cmd->add_option("--settings", o->settings, "JSON object describing the model and preprocessing");
  cmd->add_option("--out", o->out, "the database file to write")->required();
  cmd->add_option("--index-factory", o->factory,
                  "FAISS index: Flat (exact), HNSW32, IVF1024,Flat, IVF1024,PQ32 ...");
  cmd->add_option("--ef-search", o->ef_search, "HNSW search candidates (default 64)");
  cmd->add_option("--ef-construction", o->ef_construction, "HNSW build candidates (default 40)");
  cmd->add_option("--nprobe", o->nprobe, "IVF lists scanned per query (default 32)");
  cmd->add_flag("--append", o->append, "add to the existing database --out instead of starting a new one");
  addModelOptions(cmd, o->model, false, false);
  cmd->add_option("--dataroot", o->dataroot, "with --checkpoint: the dataroot of the splits' samples");
  cmd->add_option("--splits", o->splits,
                  "with --checkpoint: describe the samples of --role of this splits file");
  cmd->add_option("--role", o->role, "with --splits: database, train, val, test, dropped or all")
      ->capture_default_str();
  cmd->add_flag("--quiet", o->quiet, "no progress lines");
  cmd->callback([o] { runIndex(*o); });
}

}  // namespace lcpr::cli
