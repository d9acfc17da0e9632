#include "eval/DescriptorExport.hpp"

#include <cctype>

#include "data/FileBytes.hpp"
#include "data/NpyArray.hpp"

namespace lcpr {
namespace {

std::vector<double> xyMatrix(const std::vector<PlaceXY>& xy) {
  std::vector<double> m;
  m.reserve(xy.size() * 2);
  for (const PlaceXY& p : xy) {
    m.push_back(p.x);
    m.push_back(p.y);
  }
  return m;
}

std::vector<std::int64_t> timestamps(const std::vector<SampleRecord>& samples) {
  std::vector<std::int64_t> t;
  for (const SampleRecord& s : samples) t.push_back(s.timestamp);
  return t;
}

void writeTokens(const std::filesystem::path& path, const std::vector<SampleRecord>& samples) {
  nlohmann::json tokens = nlohmann::json::array();
  for (const SampleRecord& s : samples) tokens.push_back(s.token);
  writeFileAtomic(path, tokens.dump() + "\n");
}

}  // namespace

std::string labelSlug(const std::string& label) {
  std::string s;
  for (unsigned char c : label) {
    if (std::isalnum(c)) {
      s += static_cast<char>(std::tolower(c));
    } else if (c == '-' || c == '_') {
      s += static_cast<char>(c);
    } else if (!s.empty() && s.back() != '_') {
      s += '_';
    }
  }
  return s.empty() ? "model" : s;
}

nlohmann::json writeDescriptorFiles(const std::filesystem::path& dir, const EvalResults& results,
                                    const EvalSamples& samples) {
  nlohmann::json files = nlohmann::json::object();
  nlohmann::json descriptors = nlohmann::json::object();
  for (std::size_t m = 0; m < results.models.size(); ++m) {
    const ModelResult& r = results.models[m];
    const std::string name = m == 0 ? "descriptors.npy" : "descriptors_" + labelSlug(r.label) + ".npy";
    writeNpy(dir / name, r.descriptors, {r.rows, static_cast<std::uint64_t>(r.dim)});
    descriptors[r.label] = name;
  }
  files["descriptors"] = descriptors;
  writeNpy(dir / "database_positions.npy", xyMatrix(samples.database_xy), {samples.database_xy.size(), 2});
  writeNpy(dir / "query_positions.npy", xyMatrix(samples.query_xy), {samples.query_xy.size(), 2});
  writeNpy(dir / "database_timestamps.npy", timestamps(samples.database), {samples.database.size()});
  writeNpy(dir / "query_timestamps.npy", timestamps(samples.queries), {samples.queries.size()});
  std::vector<std::int64_t> night(samples.query_night.begin(), samples.query_night.end());
  writeNpy(dir / "query_night.npy", night, {night.size()});
  writeTokens(dir / "database_tokens.json", samples.database);
  writeTokens(dir / "query_tokens.json", samples.queries);
  files["database_positions"] = "database_positions.npy";
  files["query_positions"] = "query_positions.npy";
  files["database_timestamps"] = "database_timestamps.npy";
  files["query_timestamps"] = "query_timestamps.npy";
  files["query_night"] = "query_night.npy";
  files["database_tokens"] = "database_tokens.json";
  files["query_tokens"] = "query_tokens.json";
  return files;
}

}  // namespace lcpr
