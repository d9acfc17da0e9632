#pragma once
#include <functional>

#include "core/ImageU8.hpp"
#include "core/PointCloud.hpp"
#include "synth/CityLayout.hpp"
#include "synth/SynthPlan.hpp"
#include "synth/SynthSettings.hpp"
#include "synth/SynthSummary.hpp"
#include "synth/World.hpp"

namespace lcpr::synth {

/// Generates a synthetic nuScenes-format dataset: plans the drives (DrivePlanner), builds each
/// city (CityBuilder) and writes its map mask, then for each log builds that day's world and
/// renders every keyframe in parallel over `threads` workers (six camera images by ray casting,
/// JPEG-encoded; one LiDAR sweep, .pcd.bin), and finally writes the tables (NuScenesTables) and
/// `<out>/lcpr_synth.json` (the settings and summary of the run; the version folder holds
/// exactly the 13 tables, as a real one). Output bytes depend only on
/// the settings (seed included), not on the number of threads.
class SynthGenerator {
 public:
  using ProgressFn = std::function<void(const SynthProgress&)>;

  /// Runs the whole generation. `progress` (optional) is called from worker threads, serialised.
  static SynthSummary run(const SynthSettings& settings, const ProgressFn& progress = {});

  /// The sensor data of one keyframe, as run() writes it (for tests and benchmarks).
  struct FrameData {
    std::array<ImageU8, kNumCameras> images;  ///< kCameraChannels order
    PointCloud lidar;                         ///< sensor frame
  };
  static FrameData renderFrame(const World& world, const SynthPlan& plan, const SynthLog& log, int scene,
                               int frame);
};

}  // namespace lcpr::synth
