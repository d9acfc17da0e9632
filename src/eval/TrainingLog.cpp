#include "eval/TrainingLog.hpp"

#include <map>
#include <sstream>
#include <string>

#include "core/Error.hpp"
#include "data/BoundedJson.hpp"
#include "data/FileBytes.hpp"

namespace lcpr {

nlohmann::json parseTrainingLog(const std::string& text, const std::string& source) {
  std::istringstream in(text);
  std::map<std::int64_t, nlohmann::json> by_epoch;
  std::string line;
  for (std::size_t number = 1; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    // Bounded: a line is copied below, and copying a value recurses once per level of nesting.
    const nlohmann::json j =
        parseBoundedJson(line.data(), line.size(), source + ":" + std::to_string(number));
    if (!j.is_object() || !j.contains("kind") || !j.contains("epoch") || !j["epoch"].is_number_integer())
      continue;
    const std::string kind = j["kind"].is_string() ? j["kind"].get<std::string>() : "";
    if (kind != "validation" && kind != "epoch") continue;
    nlohmann::json& e = by_epoch[j["epoch"].get<std::int64_t>()];
    if (kind == "epoch") e = nlohmann::json::object();  // a resumed epoch's final summary wins
    for (const char* key :
         {"epoch", "loss", "lr", "recall@1", "recall@5", "recall@10", "recall@20", "validation_queries"})
      if (j.contains(key)) e[key] = j[key];
  }
  nlohmann::json epochs = nlohmann::json::array();
  for (auto& [epoch, e] : by_epoch) epochs.push_back(std::move(e));
  return {{"file", source}, {"epochs", std::move(epochs)}};
}

nlohmann::json readTrainingLog(const std::filesystem::path& metrics) {
  const std::vector<std::uint8_t> bytes = readFileBytes(metrics);
  return parseTrainingLog(std::string(bytes.begin(), bytes.end()), metrics.string());
}

std::optional<std::filesystem::path> trainingLogOf(const std::filesystem::path& checkpoint) {
  for (const std::filesystem::path& dir :
       {checkpoint.parent_path(), checkpoint.parent_path().parent_path()}) {
    std::error_code ec;
    const std::filesystem::path log = (dir.empty() ? std::filesystem::path(".") : dir) / "metrics.jsonl";
    if (std::filesystem::is_regular_file(log, ec)) return log;
  }
  return std::nullopt;
}

}  // namespace lcpr
