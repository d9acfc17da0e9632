#pragma once
#include <filesystem>
#include <string>

#include "synth/SynthPlan.hpp"

namespace lcpr::synth {

/// Writes the 13 JSON tables that the nuScenes devkit loads (attribute, calibrated_sensor,
/// category, ego_pose, instance, log, map, sample, sample_annotation, sample_data, scene, sensor,
/// visibility) for a planned dataset, with the real fields, key order, types and token links, in
/// the released layout (json.dump indent=0: one value per line). Keyframes only: every sample
/// has six camera rows and one LIDAR_TOP row in sample_data (is_key_frame true), each with its
/// own ego_pose row of the same token; sample_data prev/next link the keyframes of one channel
/// within a scene, as in nuScenes when sweeps are left out. calibrated_sensor has seven rows per
/// log (the log's vehicle calibration). No annotations: attribute, category, instance,
/// sample_annotation and visibility are empty lists.
struct NuScenesTables {
  /// Writes `dataroot/version/*.json` (the folder must exist). Throws lcpr::Error on I/O errors.
  static void write(const SynthPlan& plan, const std::filesystem::path& dataroot, const std::string& version);
};

}  // namespace lcpr::synth
