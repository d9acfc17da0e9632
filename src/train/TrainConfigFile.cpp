#include "train/TrainConfigFile.hpp"

#include <yaml-cpp/yaml.h>

#include <functional>
#include <map>
#include <set>

#include "core/Error.hpp"
#include "data/FileBytes.hpp"

namespace lcpr {
namespace {

/// One key being applied: its node, name and where it is, for errors.
struct Key {
  const YAML::Node& node;
  std::string name;
  std::string where;  ///< "<file>:<line>: key '<name>'"

  template <typename T>
  T as(const char* type) const {
    try {
      if (!node.IsScalar()) throw YAML::BadConversion(node.Mark());
      return node.as<T>();
    } catch (const YAML::Exception&) {
      throw Error(where + ": expected " + type);
    }
  }
  double number() const { return as<double>("a number"); }
  int integer() const { return as<int>("an integer"); }
  bool flag() const { return as<bool>("true or false"); }
  std::string text() const { return as<std::string>("a string"); }
  std::pair<int, int> pair(const char* what) const {
    if (!node.IsSequence() || node.size() != 2) throw Error(where + ": expected [" + what + "]");
    try {
      return {node[0].as<int>(), node[1].as<int>()};
    } catch (const YAML::Exception&) {
      throw Error(where + ": expected [" + what + "] of integers");
    }
  }
};

using Setter = std::function<void(const Key&, TrainSettings&, const std::filesystem::path& base)>;

std::filesystem::path pathFrom(const Key& k, const std::filesystem::path& base) {
  const std::filesystem::path p = k.text();
  return p.is_relative() ? base / p : p;
}

const std::map<std::string, Setter>& setters() {
  using S = TrainSettings;
  using P = std::filesystem::path;
  static const std::map<std::string, Setter> m = {
      // Data.
      {"dataroot", [](const Key& k, S& s, const P& b) { s.dataroot = pathFrom(k, b); }},
      {"data_root_dir", [](const Key& k, S& s, const P& b) { s.dataroot = pathFrom(k, b); }},
      {"splits", [](const Key& k, S& s, const P& b) { s.splits = pathFrom(k, b); }},
      {"out", [](const Key& k, S& s, const P& b) { s.out = pathFrom(k, b); }},
      // Network.
      {"variant",
       [](const Key& k, S& s, const P&) {
         try {
           s.model.variant = parseVariant(k.text());
         } catch (const Error& e) {
           throw Error(k.where + ": " + e.what());
         }
       }},
      {"circular_padding", [](const Key& k, S& s, const P&) { s.model.circular_padding = k.flag(); }},
      {"image_size",
       [](const Key& k, S& s, const P&) {
         std::tie(s.resolution.image_height, s.resolution.image_width) = k.pair("H, W");
       }},
      {"resize",
       [](const Key& k, S& s, const P&) {
         std::tie(s.resolution.image_height, s.resolution.image_width) = k.pair("H, W");
       }},
      {"range_size",
       [](const Key& k, S& s, const P&) {
         std::tie(s.resolution.range_height, s.resolution.range_width) = k.pair("h, w");
       }},
      {"pretrained", [](const Key& k, S& s, const P& b) { s.pretrained = pathFrom(k, b); }},
      {"init", [](const Key& k, S& s, const P& b) { s.init = pathFrom(k, b); }},
      {"resume_path", [](const Key& k, S& s, const P& b) { s.init = pathFrom(k, b); }},
      {"init_scheduler", [](const Key& k, S& s, const P&) { s.init_scheduler = k.flag(); }},
      {"resume_scheduler", [](const Key& k, S& s, const P&) { s.init_scheduler = k.flag(); }},
      // Protocol.
      {"positive_radius", [](const Key& k, S& s, const P&) { s.positive_radius_m = k.number(); }},
      {"nonTrivPosDistThres", [](const Key& k, S& s, const P&) { s.positive_radius_m = k.number(); }},
      {"negative_radius", [](const Key& k, S& s, const P&) { s.negative_radius_m = k.number(); }},
      {"posDistThr", [](const Key& k, S& s, const P&) { s.negative_radius_m = k.number(); }},
      {"negative_samples", [](const Key& k, S& s, const P&) { s.mining.negative_samples = k.integer(); }},
      {"nNegSample", [](const Key& k, S& s, const P&) { s.mining.negative_samples = k.integer(); }},
      {"closest_negatives", [](const Key& k, S& s, const P&) { s.mining.closest_negatives = k.integer(); }},
      {"max_negatives", [](const Key& k, S& s, const P&) { s.mining.max_negatives = k.integer(); }},
      {"nNeg",
       [](const Key& k, S& s, const P&) {
         s.mining.max_negatives = k.integer();
         s.mining.closest_negatives = 10 * s.mining.max_negatives;
       }},
      {"margin", [](const Key& k, S& s, const P&) { s.mining.margin = k.number(); }},
      // Optimisation.
      {"lr", [](const Key& k, S& s, const P&) { s.lr = k.number(); }},
      {"adam_beta1", [](const Key& k, S& s, const P&) { s.adam_beta1 = k.number(); }},
      {"adam_beta2", [](const Key& k, S& s, const P&) { s.adam_beta2 = k.number(); }},
      {"adam_eps", [](const Key& k, S& s, const P&) { s.adam_eps = k.number(); }},
      {"step_size", [](const Key& k, S& s, const P&) { s.lr_step_size = k.integer(); }},
      {"gamma", [](const Key& k, S& s, const P&) { s.lr_gamma = k.number(); }},
      {"epochs", [](const Key& k, S& s, const P&) { s.epochs = k.integer(); }},
      {"num_epochs", [](const Key& k, S& s, const P&) { s.epochs = k.integer() - 1; }},
      {"accumulate", [](const Key& k, S& s, const P&) { s.accumulate = k.integer(); }},
      // The run.
      {"seed", [](const Key& k, S& s, const P&) { s.seed = k.as<std::uint64_t>("a non-negative integer"); }},
      {"threads", [](const Key& k, S& s, const P&) { s.threads = k.integer(); }},
      {"loader_threads", [](const Key& k, S& s, const P&) { s.loader_threads = k.integer(); }},
      {"num_workers_train", [](const Key& k, S& s, const P&) { s.loader_threads = k.integer(); }},
      {"prefetch_steps", [](const Key& k, S& s, const P&) { s.prefetch_steps = k.integer(); }},
      {"cache_batch", [](const Key& k, S& s, const P&) { s.cache_batch = k.integer(); }},
      {"optimise_cache", [](const Key& k, S& s, const P&) { s.optimise_cache = k.flag(); }},
      {"channels_last", [](const Key& k, S& s, const P&) { s.channels_last = k.flag(); }},
      {"measure_layout", [](const Key& k, S& s, const P&) { s.measure_layout = k.flag(); }},
      {"train_precision",
       [](const Key& k, S& s, const P&) {
         try {
           s.precision = parseTrainPrecision(k.text());
         } catch (const Error& e) {
           throw Error(k.where + ": " + e.what());
         }
       }},
      {"fused_adam", [](const Key& k, S& s, const P&) { s.fused_adam = k.flag(); }},
      {"conv_attention", [](const Key& k, S& s, const P&) { s.conv_attention = k.flag(); }},
      {"freeze_batchnorm", [](const Key& k, S& s, const P&) { s.freeze_batchnorm = k.flag(); }},
      {"shuffled_positives", [](const Key& k, S& s, const P&) { s.shuffled_positives = k.flag(); }},
      {"shuffled_places", [](const Key& k, S& s, const P&) { s.shuffled_places = k.flag(); }},
      {"validate", [](const Key& k, S& s, const P&) { s.validate = k.flag(); }},
      {"strict", [](const Key& k, S& s, const P&) { s.strict = k.flag(); }},
      {"checkpoint_every_steps",
       [](const Key& k, S& s, const P&) { s.checkpoint_every_steps = k.integer(); }},
      {"checkpoint_every_minutes",
       [](const Key& k, S& s, const P&) { s.checkpoint_every_minutes = k.number(); }},
      {"max_steps", [](const Key& k, S& s, const P&) { s.max_steps = k.integer(); }},
      {"keep_checkpoints", [](const Key& k, S& s, const P&) { s.keep_checkpoints = k.integer(); }},
      // Distributed (rank and world size come from the command line or --nproc).
      {"master_addr", [](const Key& k, S& s, const P&) { s.distributed.master_addr = k.text(); }},
      {"master_port", [](const Key& k, S& s, const P&) { s.distributed.master_port = k.integer(); }},
      {"backend", [](const Key& k, S& s, const P&) { s.distributed.backend = k.text(); }},
  };
  return m;
}

const std::set<std::string>& ignoredReferenceKeys() {
  static const std::set<std::string> s = {"database_path",
                                          "train_query_path",
                                          "test_query_path",
                                          "val_query_path",
                                          "info_path",
                                          "num_workers_test",
                                          "log",
                                          "ckpt_dir",
                                          "result_dir",
                                          "cache_dir",
                                          "log_dir"};
  return s;
}

/// The reference's names of our settings: the key SettingError and Result::where use for each.
const std::string& canonicalKey(const std::string& name) {
  static const std::map<std::string, std::string> aliases = {{"data_root_dir", "dataroot"},
                                                             {"resize", "image_size"},
                                                             {"resume_path", "init"},
                                                             {"resume_scheduler", "init_scheduler"},
                                                             {"nonTrivPosDistThres", "positive_radius"},
                                                             {"posDistThr", "negative_radius"},
                                                             {"nNegSample", "negative_samples"},
                                                             {"nNeg", "max_negatives"},
                                                             {"num_epochs", "epochs"},
                                                             {"num_workers_train", "loader_threads"}};
  const auto it = aliases.find(name);
  return it == aliases.end() ? name : it->second;
}

const std::set<std::string>& sections() {
  static const std::set<std::string> s = {"data", "runner", "train", "model"};
  return s;
}

void applyMap(const YAML::Node& map, const std::string& source, const std::filesystem::path& base,
              bool top_level, TrainSettings& settings, TrainConfigFile::Result& result) {
  // YAML forbids a key twice in one mapping, yaml-cpp keeps both: the later would silently win.
  std::map<std::string, int> lines;
  for (const auto& item : map) {
    const std::string name = item.first.as<std::string>();
    const YAML::Node& value = item.second;
    const int line = item.first.Mark().line + 1;
    const std::string where = source + ":" + std::to_string(line) + ": key '" + name + "'";
    if (!lines.emplace(name, line).second)
      throw Error(where + ": given twice in one mapping (first at line " + std::to_string(lines[name]) + ")");
    if (top_level && sections().count(name) && (value.IsMap() || value.IsNull())) {
      if (value.IsMap()) applyMap(value, source, base, false, settings, result);
      continue;
    }
    if (ignoredReferenceKeys().count(name)) {
      result.ignored.push_back(name);
      continue;
    }
    const auto it = setters().find(name);
    if (it == setters().end()) throw Error(where + ": unknown key (README \"Training\" lists the keys)");
    // The same setting under two names, or in two sections.
    const auto [first, inserted] = result.where.emplace(canonicalKey(name), where);
    if (!inserted) throw Error(where + ": repeats " + first->second);
    if (value.IsNull()) continue;
    it->second(Key{value, name, where}, settings, base);
  }
}

}  // namespace

TrainConfigFile::Result TrainConfigFile::applyText(const std::string& text, const std::string& source,
                                                   const std::filesystem::path& base,
                                                   TrainSettings& settings) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw Error::at(source, "not valid YAML: line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  Result result;
  if (root.IsNull()) return result;
  if (!root.IsMap()) throw Error::at(source, "expected a mapping of keys at the top level");
  TrainSettings updated = settings;
  try {
    applyMap(root, source, base, true, updated, result);
  } catch (const YAML::Exception& e) {
    throw Error::at(source, "line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  settings = updated;
  return result;
}

TrainConfigFile::Result TrainConfigFile::apply(const std::filesystem::path& path, TrainSettings& settings) {
  const std::vector<std::uint8_t> bytes = readFileBytes(path);
  const std::filesystem::path base = path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
  return applyText(std::string(bytes.begin(), bytes.end()), path.string(), base, settings);
}

}  // namespace lcpr
