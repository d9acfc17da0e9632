#include "train/MetricsLog.hpp"

#include <sstream>
#include <string>

#include "core/Error.hpp"
#include "data/FileBytes.hpp"

namespace lcpr {
namespace {

/// Whether a line of an interrupted run belongs to the resumed history.
bool keepLine(const std::string& text, const MetricsLog::Position& at) {
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object() || !j.contains("epoch") || !j["epoch"].is_number_integer()) return true;
  const std::int64_t epoch = j["epoch"].get<std::int64_t>();
  if (j.contains("kind") && j["kind"] == "epoch") return epoch <= at.completed_epochs;
  if (epoch <= at.completed_epochs) return true;
  if (epoch > at.completed_epochs + 1) return false;
  return j.contains("step") && j["step"].is_number_integer() &&
         j["step"].get<std::int64_t>() <= at.steps_done;
}

}  // namespace

MetricsLog::MetricsLog(const std::filesystem::path& path, const Position* resume_at) : path_(path) {
  if (resume_at && std::filesystem::exists(path)) {
    const std::vector<std::uint8_t> bytes = readFileBytes(path);
    std::istringstream in(std::string(bytes.begin(), bytes.end()));
    std::string kept, line;
    while (std::getline(in, line))
      if (!line.empty() && keepLine(line, *resume_at)) kept += line + "\n";
    writeFileAtomic(path, kept);
  }
  out_.open(path, std::ios::app);
  if (!out_) throw Error::at(path.string(), "cannot open the metrics log for writing");
}

void MetricsLog::write(const nlohmann::json& line) {
  out_ << line.dump() << "\n";
  out_.flush();
  if (!out_) throw Error::at(path_.string(), "cannot write the metrics log (disk full?)");
}

}  // namespace lcpr
