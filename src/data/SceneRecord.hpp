#pragma once
#include <cstddef>
#include <string>

namespace lcpr {

/// A scene as loaded: its samples are NuScenesDataset::samples[first_sample, first_sample + num_samples).
struct SceneRecord {
  std::string token;             ///< scene token
  std::string name;              ///< e.g. "scene-0061"
  std::string log_token;         ///< log token
  std::string logfile;           ///< e.g. "n015-2018-07-24-11-22-45+0800"
  std::string location;          ///< the log's location
  std::string version;           ///< the table folder, e.g. "v1.0-trainval"
  std::size_t first_sample = 0;  ///< index of its first sample in NuScenesDataset::samples
  std::size_t num_samples = 0;   ///< its keyframes, along `next`
  std::string description;       ///< the scene table's description, e.g. "Night, big street" ("" if none)
};

}  // namespace lcpr
