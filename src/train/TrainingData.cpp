#include "train/TrainingData.hpp"

#include <cstdio>

#include "core/Error.hpp"
#include "core/TokenHash.hpp"

namespace lcpr {
namespace {

double asUsed(double v, bool f32) {
  return f32 ? static_cast<double>(static_cast<float>(v)) : v;
}

}  // namespace

TrainingData TrainingData::load(const std::filesystem::path& dataroot,
                                const std::filesystem::path& splits_path) {
  TrainingData d;
  d.splits = SplitsFile::read(splits_path);
  NuScenesOptions options;
  options.dataroot = dataroot;
  options.versions = d.splits.versions;
  options.locations = {d.splits.location};
  d.dataset = NuScenesDataset::load(options);
  d.splits.checkAgainst(d.dataset, splits_path.string());
  const auto index = d.dataset.indexByToken();
  const bool f32 = d.splits.settings.reference_float32;
  std::string roles;
  for (const SplitsFile::Entry& e : d.splits.samples) {
    std::vector<const SampleRecord*>* list = nullptr;
    std::vector<PlaceXY>* xy = nullptr;
    if (e.role == SplitRole::Database) {
      list = &d.database;
      xy = &d.database_xy;
    } else if (e.role == SplitRole::Train) {
      list = &d.train;
      xy = &d.train_xy;
    } else if (e.role == SplitRole::Validation) {
      list = &d.validation;
      xy = &d.validation_xy;
    } else {
      continue;
    }
    const auto it = index.find(e.token);
    if (it == index.end())
      throw Error::at(splits_path.string(), "sample " + e.token + " (" + std::string(splitRoleName(e.role)) +
                                                ") is not in the dataroot " + dataroot.string());
    list->push_back(&d.dataset.samples[it->second]);
    xy->push_back({asUsed(e.x, f32), asUsed(e.y, f32)});
    roles += std::string(splitRoleName(e.role)) + ":" + e.token + "\n";
  }
  if (d.database.empty()) throw Error::at(splits_path.string(), "no database sample to train against");
  if (d.train.empty())
    throw Error::at(splits_path.string(),
                    "no training query (a test-only location? see lcpr prepare --trains)");
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(fnv1a64(roles)));
  d.digest = hex;
  return d;
}

}  // namespace lcpr
