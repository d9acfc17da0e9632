#pragma once
// Reading a JSON file a test or the lcpr executable wrote (header-only: nlohmann is header-only).
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace lcpr::test {

/// The parsed file; throws std::runtime_error naming it if it cannot be opened, and
/// nlohmann::json::parse_error if it is not JSON.
inline nlohmann::json readJson(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path.string());
  return nlohmann::json::parse(in);
}

}  // namespace lcpr::test
