#pragma once
#include <filesystem>
#include <string>
#include <unordered_map>
#include <vector>

#include "data/NuScenesOptions.hpp"
#include "data/SampleRecord.hpp"
#include "data/SceneRecord.hpp"

namespace lcpr {

/// The keyframes of a nuScenes v1.0 dataroot, read from the JSON tables scene, log, sample,
/// sample_data, ego_pose, calibrated_sensor and sensor of one or several versions.
///
/// Like the devkit, the sample -> channel index (the devkit's `sample['data']`) is built from the
/// key-frame sample_data rows (is_key_frame, channel via calibrated_sensor -> sensor). Samples
/// come scene by scene in scene-table order, each scene from first_sample_token along `next`
/// (the reference's get_location_sample_tokens), versions in the given order.
///
/// Memory stays bounded for the full v1.0-trainval (sample_data.json and ego_pose.json ~2.6 M
/// rows each): the two big tables are streamed, and only key frames of LIDAR_TOP and the six
/// cameras, and the ego poses they reference, are kept (BENCHMARKS.md "nuScenes tables").
///
/// Errors (lcpr::Error, one line naming the file and the row or token): a missing table, malformed
/// JSON (byte offset), a missing field or a wrong type, a dangling token (sample_data -> sample,
/// calibrated_sensor; key-frame sample_data -> ego_pose; calibrated_sensor -> sensor; scene -> log;
/// sample -> scene), a `next` chain that breaks, loops, leaves its scene or disagrees with the
/// scene's last_sample_token / nbr_samples, two key frames of one channel in a sample, a sample
/// without LIDAR_TOP or one of the six cameras.
struct NuScenesDataset {
  std::filesystem::path dataroot;
  std::vector<std::string> versions;  ///< the table folders read, in order
  std::vector<SceneRecord> scenes;    ///< kept scenes, in order
  std::vector<SampleRecord> samples;  ///< kept keyframes, in order

  static NuScenesDataset load(const NuScenesOptions& options);

  /// The v1.0-* folders of `dataroot` that hold a sample.json: v1.0-trainval and v1.0-test (in
  /// that order, as the reference concatenates them) when either is present; otherwise all the
  /// others (v1.0-mini, ...) in name order. Throws if there is none.
  static std::vector<std::string> detectVersions(const std::filesystem::path& dataroot);

  /// The distinct locations of the kept scenes, in order of first appearance.
  std::vector<std::string> locations() const;

  /// sample token -> index in `samples` (e.g. to join a SplitsFile's entries with their records).
  std::unordered_map<std::string, std::size_t> indexByToken() const;
};

}  // namespace lcpr
