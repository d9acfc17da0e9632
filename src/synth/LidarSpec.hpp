#pragma once

namespace lcpr::synth {

/// A spinning multi-beam LiDAR like nuScenes' Velodyne HDL-32E at 20 Hz: 32 beams evenly spaced
/// from -30.67 to +10.67 degrees of elevation, 1084 firings per revolution (34,688 returns a
/// sweep, as in the real nuScenes files, which store every firing: a beam without a return is
/// written as the point (0, 0, 0) with intensity 0). Points are stored firing by firing, each
/// firing's 32 beams from ring 0 (lowest) to ring 31, the azimuth turning clockwise seen from
/// above (decreasing in the sensor frame), as in the real files.
struct LidarSpec {
  int beams = 32;
  int firings = 1084;
  double elevation_min_deg = -30.67;
  double elevation_max_deg = 10.67;
  double start_azimuth_deg = -172.0;  ///< sensor-frame azimuth of the first firing
  double max_range = 100.0;           ///< metres; farther surfaces give no return
  double range_sigma = 0.02;          ///< metres, Gaussian range noise (HDL-32E: +-2 cm)
  double dropout = 0.005;             ///< probability that a return is lost at random
};

}  // namespace lcpr::synth
