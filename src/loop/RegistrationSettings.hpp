#pragma once
// Settings of the geometric verification of a loop candidate (SweepRegistration).
namespace lcpr {

struct RegistrationSettings {
  double min_range_m = 2.5;   ///< points closer to the sensor are dropped (the ego vehicle's own returns)
  double max_range_m = 60.0;  ///< points farther are dropped (sparse, and not shared by nearby sweeps)
  double voxel_m = 0.4;       ///< voxel downsampling of both sweeps before registration, metres
  /// Yaw hypotheses tried from the initial guess (evenly spaced over 360 degrees): a place is
  /// revisited in either direction, and a local method such as GICP converges only from within
  /// a few tens of degrees. Each is refined briefly; the best is refined fully.
  int yaw_hypotheses = 8;
  double coarse_correspondence_m = 3.0;  ///< correspondence distance of the hypotheses' coarse stage
  double max_correspondence_m = 1.0;     ///< correspondence distance of the final refinement
  int coarse_iterations = 10;
  int max_iterations = 40;
  /// Acceptance: the share of source points with a target point within max_correspondence_m
  /// (Open3D's fitness) and the RMS distance of those pairs.
  double min_fitness = 0.7;
  double max_rmse_m = 0.4;
};

}  // namespace lcpr
