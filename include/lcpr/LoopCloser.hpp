#pragma once
// Online loop closure (torch-free, public): frames in as they come, verified loop closures out.
// Each frame's descriptor is searched among the frames older than a recent window; a match within
// the frozen descriptor threshold is verified by registering the two LiDAR sweeps (Generalized
// ICP) and, if they agree, returned with the relative pose and its information matrix, ready for
// a pose graph. The same detection and verification as `lcpr loops --thresholds`.
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "lcpr/Model.hpp"
#include "lcpr/Sensors.hpp"

namespace lcpr {

struct LoopCloserOptions {
  /// A frozen operating point of `lcpr loops --save-thresholds` (threshold, verification,
  /// recent window, radius, registration settings), checked against the Model's weights; or "".
  std::string thresholds_file;
  /// Without a thresholds file: accept a match whose squared L2 descriptor distance is <= this.
  double threshold = -1.0;
  bool verify = true;              ///< register the two sweeps before accepting (strongly advised)
  double exclude_recent_s = 30.0;  ///< frames of the last N seconds are not searched
  double radius_m = 9.0;           ///< the registered offset between the two vehicles must be within this
  /// The LiDAR's mounting on the vehicle (nuScenes' calibrated_sensor of LIDAR_TOP: p_vehicle =
  /// R p_lidar + t), so that the radius is checked between the vehicles as `lcpr loops` does;
  /// identity: between the sensors.
  std::array<double, 3> lidar_translation{0.0, 0.0, 0.0};
  std::array<double, 4> lidar_rotation_wxyz{1.0, 0.0, 0.0, 0.0};
  /// Registration acceptance (see `lcpr loops --help`): share of points with a match within 1 m.
  double min_fitness = 0.7;
};

/// A verified loop closure: frame `frame` (the newest) recognised frame `matched_frame`.
struct LoopClosure {
  std::size_t frame = 0, matched_frame = 0;  ///< indices in the order frames were added
  std::string id, matched_id;
  std::int64_t timestamp_us = 0, matched_timestamp_us = 0;
  double descriptor_distance = 0.0;  ///< squared L2
  bool verified = false;             ///< registered (false only with verify off)
  double fitness = 0.0, rmse_m = 0.0;
  /// p_frame = R(rotation_wxyz) p_matched + translation: the matched sweep's sensor frame in the
  /// new one's (identity without verification).
  std::array<double, 3> translation{0.0, 0.0, 0.0};
  std::array<double, 4> rotation_wxyz{1.0, 0.0, 0.0, 0.0};
  /// 6 x 6 information matrix of that pose, row-major, (tx, ty, tz, rx, ry, rz).
  std::array<double, 36> information{};
  double verify_ms = 0.0;  ///< what the registration took
};

class LoopCloser {
 public:
  /// `model`: the network the descriptors come from (its weights must be those the thresholds
  /// file was chosen for); it must outlive the LoopCloser. Throws lcpr::Error for a bad file or
  /// option.
  LoopCloser(const Model& model, const LoopCloserOptions& options);
  ~LoopCloser();
  LoopCloser(LoopCloser&&) noexcept;
  LoopCloser& operator=(LoopCloser&&) noexcept;

  /// Describes the frame with the model, then as addDescriptor.
  std::optional<LoopClosure> addFrame(const CameraImagesView& images, const SweepView& sweep,
                                      std::int64_t timestamp_us, const std::string& id = "");
  /// A frame already described (descriptor of the model's size). Timestamps must not decrease
  /// (lcpr::Error). The sweep is kept downsampled (about 8,000 points) for later verifications.
  std::optional<LoopClosure> addDescriptor(const std::vector<float>& descriptor, const SweepView& sweep,
                                           std::int64_t timestamp_us, const std::string& id = "");

  std::size_t frames() const;                        ///< added so far
  const std::vector<LoopClosure>& closures() const;  ///< every verified closure so far
  double threshold() const;                          ///< the descriptor threshold in use

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace lcpr
