#include "cli/PlaceInputs.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include "core/Error.hpp"
#include "data/BoundedJson.hpp"
#include "data/FileBytes.hpp"
#include "data/NpyArray.hpp"

namespace lcpr::cli {
namespace {

void checkRows(std::size_t got, std::size_t want, const std::filesystem::path& path, const char* what) {
  if (got != want) {
    throw Error::at(path.string(), std::to_string(got) + " " + what + ", the descriptors have " +
                                       std::to_string(want) + " rows");
  }
}

}  // namespace

std::vector<float> readDescriptors(const std::filesystem::path& path, int* dim, std::size_t* rows) {
  const NpyArray a = readNpy(path);
  if (a.shape.size() != 2 || a.shape[1] < 1 || a.shape[1] > 65536) {
    throw Error::at(path.string(), "descriptors must be an N x dim array");
  }
  if (a.dtype == NpyDtype::Int64) throw Error::at(path.string(), "descriptors must be float32 or float64");
  *dim = static_cast<int>(a.shape[1]);
  *rows = static_cast<std::size_t>(a.shape[0]);
  return a.toFloat32();
}

std::vector<PlaceXY> readPositions(const std::filesystem::path& path) {
  const NpyArray a = readNpy(path);
  if (a.shape.size() != 2 || (a.shape[1] != 2 && a.shape[1] != 3)) {
    throw Error::at(path.string(), "positions must be an N x 2 (x, y) or N x 3 (x, y, z) array");
  }
  const std::vector<double> v = a.toFloat64();
  const std::size_t cols = static_cast<std::size_t>(a.shape[1]);
  std::vector<PlaceXY> xy(static_cast<std::size_t>(a.shape[0]));
  for (std::size_t i = 0; i < xy.size(); ++i) {
    xy[i] = {v[i * cols], v[i * cols + 1]};
    if (!std::isfinite(xy[i].x) || !std::isfinite(xy[i].y))
      throw Error::at(path.string(), "position " + std::to_string(i) + " is not finite");
  }
  return xy;
}

std::vector<std::int64_t> readTimestamps(const std::filesystem::path& path) {
  const NpyArray a = readNpy(path);
  if (a.shape.size() != 1 || a.dtype != NpyDtype::Int64) {
    throw Error::at(path.string(), "timestamps must be a 1-D int64 array (microseconds)");
  }
  return a.toInt64();
}

std::vector<std::string> readTokens(const std::filesystem::path& path) {
  const std::vector<std::uint8_t> bytes = readFileBytes(path);
  const std::string text(bytes.begin(), bytes.end());
  std::vector<std::string> tokens;
  if (path.extension() == ".json") {
    const nlohmann::json j = parseBoundedJson(text.data(), text.size(), path.string());
    if (!j.is_array()) throw Error::at(path.string(), "tokens must be a JSON array of strings");
    for (const auto& t : j) {
      if (!t.is_string()) throw Error::at(path.string(), "tokens must be a JSON array of strings");
      tokens.push_back(t.get<std::string>());
    }
    return tokens;
  }
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty())
      throw Error::at(path.string(), "line " + std::to_string(tokens.size() + 1) + " is empty");
    tokens.push_back(line);
  }
  return tokens;
}

nlohmann::json readJsonObject(const std::filesystem::path& path) {
  const std::vector<std::uint8_t> bytes = readFileBytes(path);
  // One level less than the database's bound: the file stores them inside {"model": ...}.
  nlohmann::json j = parseBoundedJson(bytes.data(), bytes.size(), path.string(), kMaxJsonDepth - 1);
  if (!j.is_object()) throw Error::at(path.string(), "must hold a JSON object");
  return j;
}

PlaceInputs placeInputsFromFiles(const std::filesystem::path& descriptors,
                                 const std::filesystem::path& tokens, const std::filesystem::path& positions,
                                 const std::filesystem::path& timestamps,
                                 const std::filesystem::path& model_settings) {
  PlaceInputs in;
  std::size_t rows = 0;
  in.descriptors = readDescriptors(descriptors, &in.dim, &rows);
  const std::vector<std::string> names = readTokens(tokens);
  checkRows(names.size(), rows, tokens, "tokens");
  const std::vector<PlaceXY> xy = readPositions(positions);
  checkRows(xy.size(), rows, positions, "positions");
  std::vector<std::int64_t> stamps(rows, 0);
  if (!timestamps.empty()) {
    stamps = readTimestamps(timestamps);
    checkRows(stamps.size(), rows, timestamps, "timestamps");
  }
  in.records.resize(rows);
  for (std::size_t i = 0; i < rows; ++i) in.records[i] = {names[i], xy[i], stamps[i]};
  if (!model_settings.empty()) in.model_settings = readJsonObject(model_settings);
  return in;
}

}  // namespace lcpr::cli
