#pragma once
// The descriptors of an evaluation as NumPy files, so that anyone can recompute the metrics:
//   descriptors.npy           float32, rows x 256: the first model's matrix (ModelResult::descriptors:
//                             database rows, then one block of query rows per experiment; NaN rows
//                             for frames that could not be read)
//   descriptors_<label>.npy   the same for every further model
//   database_positions.npy    float64, N_db x 2 (x, y in metres, the splits file's)
//   query_positions.npy       float64, N_q x 2
//   database_timestamps.npy   int64, N_db (microseconds); query_timestamps.npy likewise
//   database_tokens.json      the sample tokens, a JSON array; query_tokens.json likewise
//   query_night.npy           int64, N_q: 1 for night queries
// results.json says which rows belong to what ("descriptor_rows").
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "eval/EvalResults.hpp"
#include "eval/EvalSamples.hpp"

namespace lcpr {

/// A file-name-safe form of a model label: lower case letters, digits, '-' and '_' ("LCPR-I" -> "lcpr-i").
std::string labelSlug(const std::string& label);

/// Writes the files above into `dir` (which must exist); returns {"descriptors": {label: file},
/// "database_positions": ..., ...} with names relative to `dir`. Throws lcpr::Error naming a file
/// that cannot be written.
nlohmann::json writeDescriptorFiles(const std::filesystem::path& dir, const EvalResults& results,
                                    const EvalSamples& samples);

}  // namespace lcpr
