#pragma once
// The per-epoch curves of a training run, read from its metrics.jsonl (one JSON object a line,
// written by lcpr train), for the evaluation report.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

namespace lcpr {

/// {"file": path, "epochs": [{"epoch": 0, "recall@1": .., ...}, {"epoch": 1, "loss": .., "lr": ..,
/// "recall@1": .., ...}, ...]}: the validation lines (epoch 0, before training) and the epoch
/// summaries, in epoch order (a resumed run's repeated epochs keep their last line). Throws
/// lcpr::Error naming the file and the line for a line that is not JSON or is nested deeper than
/// kMaxJsonDepth (data/BoundedJson.hpp).
nlohmann::json readTrainingLog(const std::filesystem::path& metrics);
/// The same document from a metrics.jsonl's text; `source` names it in errors and in "file".
nlohmann::json parseTrainingLog(const std::string& text, const std::string& source);

/// The metrics.jsonl of the run that wrote `checkpoint`: beside it (last.pth.tar) or one folder up
/// (checkpoints/LCPR_epoch_N.pth.tar). None if there is none.
std::optional<std::filesystem::path> trainingLogOf(const std::filesystem::path& checkpoint);

}  // namespace lcpr
