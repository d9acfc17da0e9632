#pragma once
#include <filesystem>
#include <string>
#include <vector>

namespace lcpr {

/// What NuScenesDataset::load reads.
struct NuScenesOptions {
  std::filesystem::path dataroot;  ///< the folder holding v1.0-*/ , samples/, sweeps/
  /// Table folders to read, in this order (their samples are concatenated). Empty: detected,
  /// see NuScenesDataset::detectVersions.
  std::vector<std::string> versions;
  /// Keep only scenes at these locations (e.g. {"boston-seaport"}); empty: all. Every table row
  /// is still validated.
  std::vector<std::string> locations;
  /// Also check that every kept sensor file exists (one stat per file).
  bool require_files = false;
};

}  // namespace lcpr
