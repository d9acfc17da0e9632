#pragma once
// Building networks and pipelines from ModelOptions (LibTorch).
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli/ModelOptions.hpp"
#include "model/LcprNet.hpp"
#include "pipeline/DescriptorPipeline.hpp"

namespace lcpr::cli {

/// A network with its weights, and what loading them said.
struct LoadedModel {
  LcprNet net{nullptr};
  std::string checkpoint;                          ///< the file ("" for random initialisation)
  nlohmann::json info = nlohmann::json::object();  ///< layout, epoch, prefix stripped, file size
};

/// The variant whose state-dict keys a checkpoint holds (fusion blocks: lcpr; only the image
/// branch: lcpr-i; only the LiDAR branch: lcpr-l). Throws lcpr::Error naming the file otherwise.
Variant detectVariant(const std::string& checkpoint);

/// Reads a checkpoint into a new network of `variant` ("" = detectVariant) and the padding
/// option, strictly (StateDict::loadFile), set to run inference in `precision` ("fp32", "bf16",
/// "auto": model/Precision.hpp). Throws lcpr::Error naming the file or the precision.
LoadedModel loadModel(const std::string& checkpoint, const std::string& variant, bool circular_padding,
                      const std::string& precision);
/// A network with the reference's random initialisation (for timing only).
LoadedModel randomModel(const std::string& variant, bool circular_padding, const std::string& precision);

/// The checkpoint(s) of the options: one model per --checkpoint, --variant once for all or once
/// per checkpoint. Throws lcpr::Error for a count mismatch.
std::vector<LoadedModel> loadModels(const ModelOptions& options);

/// Sizes, batch, loader threads and strictness of the options (validated against the variant).
DescriptorPipelineSettings pipelineSettings(const ModelOptions& options);

/// LibTorch's intra-op threads: the option, or for 0 every core but `loader_threads` (at least
/// one): loader threads reading frames beside OpenMP threads that spin-wait for the cores made an
/// evaluation 5x slower on 2 cores (127 s against 25 s). Returns the count used.
int applyThreads(int threads, int loader_threads = 0);

/// Checks the sizes, the batch and their memory (pipelineSettings), then applyThreads. Every
/// command that runs the network calls it first, before reading any file. Returns the threads.
int applyModelOptions(const ModelOptions& options);

/// {"checkpoint", "variant", "circular_padding", "image_size", "range_size"}: what a place
/// database records about the descriptors it holds.
nlohmann::json modelSettingsJson(const LoadedModel& model, const ModelOptions& options);

}  // namespace lcpr::cli
