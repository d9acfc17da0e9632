#pragma once
// A frozen loop-closure operating point: the descriptor threshold chosen on one drive (training or
// validation) and the verification it was chosen with, stored beside the model so that it is
// applied unchanged to new drives (`lcpr loops --save-thresholds`, `--thresholds`).
#include <cstdint>
#include <filesystem>
#include <string>

#include "loop/RegistrationSettings.hpp"

namespace lcpr {

struct LoopThresholds {
  static constexpr const char* kFormat = "lcpr-loop-thresholds";
  static constexpr int kVersion = 1;

  double threshold = 0.0;  ///< squared L2 descriptor distance, accept <= this
  bool verify = false;     ///< candidates must pass SweepRegistration too
  RegistrationSettings registration;
  double exclude_recent_s = 30.0;  ///< LoopClosureSettings::exclude_recent_s it was chosen with
  /// A verified candidate is the same place when the registration puts the two vehicles within
  /// this distance (LoopClosureSettings::positive_radius_m it was chosen with), metres.
  double positive_radius_m = 9.0;
  std::string weights_digest;  ///< the network's weights (runtime weightsDigest): applied to these only
  std::string variant;         ///< "lcpr", "lcpr-i", "lcpr-l"
  bool circular_padding = false;
  // How it was chosen (for the record; not applied).
  double target_precision = 1.0;
  double precision = 0.0, recall = 0.0;
  std::uint64_t true_loops = 0, false_loops = 0;
  std::string chosen_on;  ///< the drive it was chosen on (dataroot and scenes or log)

  /// Writes the JSON file atomically.
  void write(const std::filesystem::path& path) const;
  /// Reads and checks a file (format, version, every field's type and range; at most 1 MiB);
  /// lcpr::Error naming the file and the problem.
  static LoopThresholds read(const std::filesystem::path& path);
};

}  // namespace lcpr
