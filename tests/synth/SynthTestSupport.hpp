#pragma once
// Helpers of the synth tests: generating a small dataset and reading its tables back with
// nlohmann::json (independently of the generator's own table writer).
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/Pose.hpp"
#include "support/JsonFile.hpp"
#include "synth/SynthGenerator.hpp"
#include "synth/SynthSettings.hpp"

namespace lcpr::synth::test {

inline const std::vector<std::string>& tableNames() {
  static const std::vector<std::string> names = {
      "attribute", "calibrated_sensor", "category",    "ego_pose", "instance", "log",       "map",
      "sample",    "sample_annotation", "sample_data", "scene",    "sensor",   "visibility"};
  return names;
}

/// Small settings for tests: tiny images, a small city, few frames.
inline SynthSettings smallSettings(const std::filesystem::path& out) {
  SynthSettings s;
  s.out = out;
  s.logs = 3;
  s.scenes = 2;
  s.frames = 3;
  s.width = 64;
  s.height = 36;
  s.city_size = 500.0;
  s.threads = 2;
  return s;
}

using lcpr::test::readJson;

/// The 13 tables of a dataroot, each also indexed by token.
struct Tables {
  std::map<std::string, nlohmann::json> table;                                   ///< name -> array
  std::map<std::string, std::map<std::string, const nlohmann::json*>> by_token;  ///< name -> token -> row

  explicit Tables(const std::filesystem::path& version_dir) {
    for (const std::string& name : tableNames()) {
      table[name] = readJson(version_dir / (name + ".json"));
      for (const auto& row : table[name])
        if (row.contains("token")) by_token[name][row["token"].get<std::string>()] = &row;
    }
  }
  const nlohmann::json& row(const std::string& name, const std::string& token) const {
    const auto& m = by_token.at(name);
    const auto it = m.find(token);
    if (it == m.end()) throw std::runtime_error(name + ": no row with token " + token);
    return *it->second;
  }
  bool has(const std::string& name, const std::string& token) const {
    return by_token.at(name).count(token) > 0;
  }
  std::string channelOf(const nlohmann::json& sample_data) const {
    const auto& cs = row("calibrated_sensor", sample_data["calibrated_sensor_token"].get<std::string>());
    return row("sensor", cs["sensor_token"].get<std::string>())["channel"].get<std::string>();
  }
};

/// A nuScenes pose row (ego_pose or calibrated_sensor) as a core Pose.
inline Pose poseOf(const nlohmann::json& row) {
  Pose p;
  for (int i = 0; i < 3; ++i) p.translation[i] = row["translation"][i].get<double>();
  for (int i = 0; i < 4; ++i) p.rotation[i] = row["rotation"][i].get<double>();
  return p;
}

}  // namespace lcpr::synth::test
