#include "eval/EvalSamples.hpp"

#include <algorithm>
#include <cctype>
#include <unordered_map>

#include "core/Error.hpp"
#include "data/NuScenesDataset.hpp"
#include "data/SplitsFile.hpp"

namespace lcpr {
namespace {

bool mentionsNight(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) { return std::tolower(c); });
  return text.find("night") != std::string::npos;
}

}  // namespace

std::size_t EvalSamples::nightQueries() const {
  return static_cast<std::size_t>(std::count(query_night.begin(), query_night.end(), 1));
}

EvalSamples EvalSamples::load(const std::filesystem::path& dataroot, const std::filesystem::path& splits_path,
                              SplitRole query_role) {
  const SplitsFile splits = SplitsFile::read(splits_path);
  NuScenesOptions options;
  options.dataroot = dataroot;
  options.versions = splits.versions;
  options.locations = {splits.location};
  const NuScenesDataset dataset = NuScenesDataset::load(options);
  if (dataset.samples.empty()) {
    throw Error::at(splits_path.string(),
                    "location '" + splits.location + "' has no samples under " + dataroot.string());
  }
  splits.checkAgainst(dataset, splits_path.string());
  std::unordered_map<std::string, bool> night_scene;
  for (const SceneRecord& s : dataset.scenes) night_scene[s.token] = mentionsNight(s.description);
  const auto by_token = dataset.indexByToken();

  EvalSamples out;
  out.dataroot = dataroot;
  out.splits_path = splits_path;
  out.location = splits.location;
  out.query_role = query_role;
  for (const SplitsFile::Entry& e : splits.samples) {
    const bool db = e.role == SplitRole::Database;
    if (!db && e.role != query_role) continue;
    const auto it = by_token.find(e.token);
    if (it == by_token.end()) {
      throw Error::at(splits_path.string(),
                      "sample " + e.token + " is not in the tables under " + dataroot.string());
    }
    const SampleRecord& rec = dataset.samples[it->second];
    const std::uint8_t night = night_scene[rec.scene_token] ? 1 : 0;
    (db ? out.database : out.queries).push_back(rec);
    (db ? out.database_xy : out.query_xy).push_back({e.x, e.y});
    (db ? out.database_night : out.query_night).push_back(night);
  }
  if (out.database.empty()) throw Error::at(splits_path.string(), "has no database sample");
  if (out.queries.empty()) {
    throw Error::at(splits_path.string(),
                    "has no query with role '" + std::string(splitRoleName(query_role)) + "'");
  }
  return out;
}

}  // namespace lcpr
