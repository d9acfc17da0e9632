#include "data/NuScenesDataset.hpp"

#include <algorithm>
#include <unordered_map>

#include "core/Error.hpp"
#include "data/NuScenesVersionReader.hpp"

namespace lcpr {
namespace {

namespace fs = std::filesystem;

void checkUniqueSamples(const NuScenesDataset& d) {
  std::unordered_map<std::string_view, const SampleRecord*> seen;
  seen.reserve(d.samples.size());
  for (const SampleRecord& s : d.samples) {
    const auto [it, fresh] = seen.emplace(s.token, &s);
    if (!fresh)
      throw Error::at((d.dataroot / s.version / "sample.json").string(),
                      "sample " + s.token + " is also in " + it->second->version +
                          " (the same data loaded twice? give --version explicitly)");
  }
}

}  // namespace

std::vector<std::string> NuScenesDataset::detectVersions(const fs::path& dataroot) {
  std::error_code ec;
  if (!fs::is_directory(dataroot, ec))
    throw Error::at(dataroot.string(), "nuScenes dataroot is not a folder");
  std::vector<std::string> found;
  for (const auto& entry : fs::directory_iterator(dataroot, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("v1.0-", 0) == 0 && fs::is_regular_file(entry.path() / "sample.json", ec))
      found.push_back(name);
  }
  std::sort(found.begin(), found.end());
  std::vector<std::string> main;
  for (const char* v : {"v1.0-trainval", "v1.0-test"})
    if (std::find(found.begin(), found.end(), v) != found.end()) main.emplace_back(v);
  if (!main.empty()) return main;
  if (found.empty())
    throw Error::at(dataroot.string(),
                    "no nuScenes table folder (v1.0-*/ with a sample.json) in the dataroot");
  return found;
}

NuScenesDataset NuScenesDataset::load(const NuScenesOptions& options) {
  NuScenesDataset d;
  d.dataroot = options.dataroot;
  d.versions = options.versions.empty() ? detectVersions(options.dataroot) : options.versions;
  for (const std::string& version : d.versions) {
    NuScenesVersionReader reader(options, version);
    reader.readInto(d);
  }
  checkUniqueSamples(d);
  return d;
}

std::unordered_map<std::string, std::size_t> NuScenesDataset::indexByToken() const {
  std::unordered_map<std::string, std::size_t> index;
  index.reserve(samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) index.emplace(samples[i].token, i);
  return index;
}

std::vector<std::string> NuScenesDataset::locations() const {
  std::vector<std::string> out;
  for (const SceneRecord& s : scenes)
    if (std::find(out.begin(), out.end(), s.location) == out.end()) out.push_back(s.location);
  return out;
}

}  // namespace lcpr
