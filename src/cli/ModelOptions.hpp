#pragma once
// The options every command that runs the network shares (lcpr eval, describe, index, query,
// loops, bench runtime), torch-free so that commands can declare them without LibTorch.
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace lcpr::cli {

struct ModelOptions {
  std::vector<std::string> checkpoints;  ///< --checkpoint (eval: repeatable, one model each)
  std::vector<std::string>
      variants;                   ///< --variant: lcpr, lcpr-i, lcpr-l; none: read from the checkpoint's keys
  bool circular_padding = false;  ///< --circular-padding
  std::string image_size = "256x704";  ///< --image-size HxW of each camera image
  std::string range_size = "32x1056";  ///< --range-size HxW of the range image
  int threads = 0;         ///< --threads for the network (0: the cores minus --loader-threads, at least 1)
  int batch_size = 4;      ///< --batch-size frames per forward pass
  int loader_threads = 1;  ///< --loader-threads reading frames ahead of the network
  bool strict = false;     ///< --strict: the first unreadable frame ends the run
  std::string precision = "fp32";  ///< --precision fp32|bf16|int8|auto of the network (model/Precision.hpp)
  std::string calibration;         ///< --calibration FILE: int8's activation ranges (lcpr calibrate)
  /// --layout cpu|measured: the inference layout by this CPU's features, or the fastest measured
  /// here (runtime/InferenceLayoutChoice.hpp, cached in data/LayoutCache.hpp's file)
  std::string layout = "cpu";
};

/// Adds the options to `cmd`. `several`: --checkpoint and --variant may repeat (eval's ablation);
/// `required`: --checkpoint must be given.
void addModelOptions(CLI::App* cmd, ModelOptions& options, bool several, bool required);

}  // namespace lcpr::cli
