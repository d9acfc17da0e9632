#include "eval/TrainingLog.hpp"

#include <map>
#include <sstream>
#include <string>

#include "core/Error.hpp"
#include "data/FileBytes.hpp"

namespace lcpr {

nlohmann::json readTrainingLog(const std::filesystem::path& metrics) {
  const std::vector<std::uint8_t> bytes = readFileBytes(metrics);
  std::istringstream in(std::string(bytes.begin(), bytes.end()));
  std::map<std::int64_t, nlohmann::json> by_epoch;
  std::string line;
  for (std::size_t number = 1; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(line);
    } catch (const nlohmann::json::exception& e) {
      throw Error::at(metrics.string() + ":" + std::to_string(number),
                      std::string("not a JSON line: ") + e.what());
    }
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
  return {{"file", metrics.string()}, {"epochs", std::move(epochs)}};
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
