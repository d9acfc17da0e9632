#pragma once
#include <cstdint>

#include "synth/Vec3.hpp"

namespace lcpr::synth {

/// The conditions of one drive: sun or night, sky, haze, clouds, camera exposure, season.
/// Radiance units: a white surface facing the clear-sky noon sun has radiance about 1.
struct Lighting {
  bool night = false;
  Vec3 sun_dir{0.0, 0.0, 1.0};     ///< unit vector towards the sun (global frame)
  Vec3 sun{1.0, 1.0, 1.0};         ///< direct sunlight (0 at night)
  Vec3 ambient{0.35, 0.37, 0.42};  ///< sky light on an upward surface
  Vec3 sky_zenith{0.18, 0.32, 0.62};
  Vec3 sky_horizon{0.62, 0.70, 0.80};
  Vec3 cloud{0.80, 0.80, 0.82};
  double cloud_cover = 0.3;                           ///< 0 clear .. 1 overcast
  double cloud_offset_x = 0.0, cloud_offset_y = 0.0;  ///< metres: where the clouds have drifted to
  double fog_distance = 700.0;  ///< metres: radiance falls to 1/e of its value towards the haze
  double exposure = 1.0;        ///< camera gain
  Vec3 white_balance{1.0, 1.0, 1.0};
  double noise_sigma = 1.5;          ///< image noise, standard deviation in 8-bit levels
  double autumn = 0.0;               ///< foliage colour shift, 0 (summer) .. 1
  double headlight_intensity = 0.0;  ///< irradiance at 1 m on the beam axis (0: lights off)
  bool shadows = false;              ///< cast sun shadows (one more ray per sunlit pixel)
  std::uint64_t seed = 0;            ///< for clouds and noise

  /// Conditions for a drive: `hour` local solar time (0..24), `overcast` 0..1, `day_of_year`
  /// 0..365 (season), `seed` for the per-drive variation (exposure, haze, white balance, clouds).
  static Lighting forDrive(bool night, double hour, double overcast, double day_of_year, std::uint64_t seed);
};

}  // namespace lcpr::synth
