#pragma once
// Torch-free.
#include <string>
#include <utility>
#include <vector>

#include "core/Error.hpp"

namespace lcpr {

/// A training setting out of range. Besides the message ("training: <problem>") it carries the
/// config-file keys of the settings concerned (TrainConfigFile's own names: "lr", "image_size",
/// ...), so that the command line can say where the offending value came from: the config
/// file's name, line and key, or the option that set it.
class SettingError : public Error {
 public:
  SettingError(std::vector<std::string> keys, const std::string& problem)
      : Error("training: " + problem), keys_(std::move(keys)), problem_(problem) {}

  /// The keys of the settings the problem is about, the most likely culprit first.
  const std::vector<std::string>& keys() const { return keys_; }
  /// The message without the "training: " prefix.
  const std::string& problem() const { return problem_; }

 private:
  std::vector<std::string> keys_;
  std::string problem_;
};

}  // namespace lcpr
