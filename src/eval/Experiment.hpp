#pragma once
#include <string>

#include "eval/RangeOcclusion.hpp"
#include "model/ModelConfig.hpp"
#include "pipeline/FrameTransforms.hpp"

namespace lcpr {

/// The kinds of query degradation of the paper's robustness and invariance studies
/// (docs/PROTOCOL.md "Evaluation"; paper Sections IV-D and IV-E).
enum class ExperimentKind {
  Baseline,        ///< the queries as recorded
  CameraBlackout,  ///< one camera's image black (RGB 0)
  LidarOcclusion,  ///< one quarter of the range image's rows empty
  Brightness,      ///< every query image scaled by a brightness factor
  Yaw,             ///< the query rotated about the vertical axis
};

/// "baseline", "camera-blackout", "lidar-occlusion", "brightness", "yaw".
std::string experimentKindName(ExperimentKind kind);

/// One experiment: what is done to every query frame (the database is never changed).
struct Experiment {
  ExperimentKind kind = ExperimentKind::Baseline;
  std::string id;      ///< unique and stable: "baseline", "blackout-CAM_FRONT", "lidar-occlusion",
                       ///< "brightness-0.8", "yaw-55"
  std::string label;   ///< for people: "CAM_FRONT blacked out", "brightness x0.8", "yaw 55 deg"
  int camera = -1;     ///< CameraBlackout: index into kCameraChannels
  double value = 0.0;  ///< Brightness: the factor; Yaw: the angle in degrees
  RangeOcclusionSettings occlusion;  ///< LidarOcclusion: which rows, what value

  static Experiment baseline();
  static Experiment cameraBlackout(int camera);
  static Experiment lidarOcclusion(const RangeOcclusionSettings& settings);
  static Experiment brightness(double factor);
  static Experiment yaw(double degrees);

  /// The hooks that apply it on the loader threads (empty for the baseline).
  FrameTransforms transforms() const;
  /// True where the frames come out bit for bit as recorded (baseline, brightness 1): the
  /// baseline's descriptors are reused.
  bool isIdentity() const;
  /// False where the variant does not read what the experiment changes (cameras for lcpr-l, the
  /// range image for lcpr-i): its descriptors would equal the baseline's, and the report shows a
  /// dash, as the paper's occlusion table does.
  bool appliesTo(Variant variant) const;
};

}  // namespace lcpr
