#pragma once
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace lcpr::synth {

/// What `lcpr synth` generates. Counts multiply: the dataset has
/// locations.size() * logs * scenes * frames samples (keyframes), each with six camera images
/// and one LiDAR sweep.
struct SynthSettings {
  std::filesystem::path out;              ///< dataroot to write (nuScenes layout)
  std::string version = "v1.0-trainval";  ///< the table folder's name under `out`
  std::uint64_t seed = 1;                 ///< everything follows from it
  /// Location (city) names, one separate city each, in table order. By the reference protocol's
  /// analogy, the first is the training location (like boston-seaport) and the others are
  /// zero-shot test locations (like singapore-onenorth).
  std::vector<std::string> locations = {"synth-city-a", "synth-city-b"};
  int logs = 4;                    ///< drives (logs) per location, each on another day
  int scenes = 4;                  ///< scenes per log
  int frames = 40;                 ///< keyframes per scene, 2 Hz (nuScenes scenes have about 40)
  int width = 1600, height = 900;  ///< camera image size, pixels
  int threads = 0;                 ///< worker threads; 0: all cores
  double city_size = 1000.0;       ///< each city is city_size x city_size metres (300..3000)
  int night_every = 3;             ///< logs 3, 6, 9, ... (1-based) of a location are driven at night; 0: none
  double span_days = 160.0;        ///< a location's logs are spread over this many days (> 105)
  double speed_min = 5.5, speed_max = 9.5;  ///< m/s, each log drives at one speed in this range
  int jpeg_quality = 90;
  bool shadows = false;    ///< sun shadows on day drives (about 45 % more rendering time)
  bool overwrite = false;  ///< replace an existing dataset in `out`

  std::int64_t samples() const {
    return static_cast<std::int64_t>(locations.size()) * logs * scenes * frames;
  }
  /// Throws lcpr::Error naming the first invalid setting.
  void validate() const;
};

}  // namespace lcpr::synth
