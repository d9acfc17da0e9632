#pragma once
#include <string>
#include <vector>

#include "eval/Experiment.hpp"
#include "eval/RangeOcclusion.hpp"

namespace lcpr {

/// Which of the paper's experiments an evaluation runs, and their parameters. The defaults are
/// the paper's: every camera blacked out in turn, the LiDAR occluded, brightness factors 1.0 to
/// 0.2, yaw rotations of 55..360 degrees, day and night subsets.
struct ExperimentSelection {
  bool camera_blackout = true;  ///< each of the six cameras black in turn (6 query passes)
  bool lidar_occlusion = true;  ///< a quarter of the range image occluded (1 pass)
  bool brightness = true;       ///< one pass per factor (factor 1 reuses the baseline)
  bool yaw = true;              ///< one pass per angle
  bool day_night = true;        ///< Recall@N of the day and the night queries (no extra pass)
  std::vector<double> brightness_factors{1.0, 0.8, 0.6, 0.4, 0.2};
  std::vector<double> yaw_degrees{55.0, 110.0, 180.0, 250.0, 305.0, 360.0};
  RangeOcclusionSettings occlusion;  ///< which quarter, which value

  /// "all", "none", or a comma-separated list of: occlusion (= camera-blackout + lidar-occlusion),
  /// camera-blackout, lidar-occlusion, brightness, yaw, day-night. Throws lcpr::Error naming an
  /// unknown entry and the choices.
  static ExperimentSelection parse(const std::string& list);

  /// The query passes, baseline first, then blackouts (camera order), LiDAR occlusion,
  /// brightness factors and yaw angles in the order given. Throws lcpr::Error for a bad factor or
  /// angle, or a duplicate.
  std::vector<Experiment> experiments() const;

  /// The names parse() accepts.
  static const std::vector<std::string>& names();
};

}  // namespace lcpr
