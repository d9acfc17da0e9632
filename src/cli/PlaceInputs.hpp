#pragma once
// What `lcpr index` puts into a place database: descriptors from a .npy file with their tokens and
// positions, or (the `--checkpoint --dataroot --splits` form) computed with the model from a
// splits role; both fill the same struct, so the database code does not change.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli/ModelOptions.hpp"
#include "core/PlaceXY.hpp"
#include "retrieval/PlaceRecord.hpp"

namespace lcpr::cli {

struct PlaceInputs {
  int dim = 0;                                               ///< descriptor size
  std::vector<float> descriptors;                            ///< records.size() x dim
  std::vector<PlaceRecord> records;                          ///< token, position and timestamp of each row
  nlohmann::json model_settings = nlohmann::json::object();  ///< how the descriptors were made
};

/// N x dim descriptors from a .npy file (float32, or float64 converted). Throws lcpr::Error.
std::vector<float> readDescriptors(const std::filesystem::path& path, int* dim, std::size_t* rows);
/// N x 2 (or N x 3, z ignored) positions from a .npy file, metres.
std::vector<PlaceXY> readPositions(const std::filesystem::path& path);
/// N int64 timestamps (microseconds) from a .npy file.
std::vector<std::int64_t> readTimestamps(const std::filesystem::path& path);
/// Tokens: a .json array of strings, or any other file with one token per line.
std::vector<std::string> readTokens(const std::filesystem::path& path);
/// A JSON object from a file.
nlohmann::json readJsonObject(const std::filesystem::path& path);

/// Puts descriptors, tokens, positions and (optional, else 0) timestamps together, checking that
/// every file has the same number of rows.
PlaceInputs placeInputsFromFiles(const std::filesystem::path& descriptors,
                                 const std::filesystem::path& tokens, const std::filesystem::path& positions,
                                 const std::filesystem::path& timestamps,
                                 const std::filesystem::path& model_settings);

/// The samples of `role` of a splits file described by the checkpoint of `model` (exactly one):
/// descriptors, tokens, the splits' positions, timestamps, and model_settings saying which
/// checkpoint, variant and sizes made them. Unreadable frames are skipped (listed on stderr)
/// unless model.strict. Implemented in ModelPlaceInputs.cpp (LibTorch).
PlaceInputs placeInputsFromModel(const ModelOptions& model, const std::string& dataroot,
                                 const std::string& splits, const std::string& role, bool quiet);

}  // namespace lcpr::cli
