// libFuzzer target: the training config reader (TrainConfigFile::applyText, yaml-cpp underneath)
// on arbitrary text. Anything it accepts must leave settings that validate or fail with an
// lcpr::Error; no other exception, crash or unbounded recursion may escape.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/Error.hpp"
#include "train/TrainConfigFile.hpp"
#include "train/TrainSettings.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  lcpr::TrainSettings settings;
  try {
    (void)lcpr::TrainConfigFile::applyText(text, "fuzz.config.yaml", "/fuzz", settings);
    settings.check();
  } catch (const lcpr::Error&) {
  }
  return 0;
}
