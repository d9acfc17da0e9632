#pragma once
// Building networks and pipelines from ModelOptions (LibTorch); the loading itself is
// runtime/ModelLoader.hpp.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli/ModelOptions.hpp"
#include "model/LcprNet.hpp"
#include "pipeline/DescriptorPipeline.hpp"
#include "runtime/ModelLoader.hpp"

namespace lcpr::cli {

/// The checkpoint(s) of the options: one model per --checkpoint, --variant once for all or once
/// per checkpoint. Throws lcpr::Error for a count mismatch.
std::vector<LoadedModel> loadModels(const ModelOptions& options);

/// The one checkpoint of a single-model command (lcpr::Error unless exactly one is given), with
/// --layout applied (applyLayout).
LoadedModel loadModelOf(const ModelOptions& options, int forward_batch = 0);

/// --layout measured: InferenceLayoutChoice::choose on `model` at the options' sizes and
/// `forward_batch` frames a forward (0: --batch-size; 1 where frames are described one at a time),
/// with the cache file LayoutCache::defaultPath(); a measurement (not a cached one) is reported on
/// stderr in one line. Records the layout in model.info["inference_layout"] either way.
void applyLayout(LoadedModel& model, const ModelOptions& options, int forward_batch = 0);

/// Sizes, batch, loader threads and strictness of the options (validated against the variant).
DescriptorPipelineSettings pipelineSettings(const ModelOptions& options);

/// LibTorch's intra-op threads: the option, or for 0 every core but `loader_threads` (at least
/// one): loader threads reading frames beside OpenMP threads that spin-wait for the cores made an
/// evaluation 5x slower on 2 cores (127 s against 25 s). Returns the count used.
int applyThreads(int threads, int loader_threads = 0);

/// Checks the sizes, the batch and their memory (pipelineSettings), then applyThreads. Every
/// command that runs the network calls it first, before reading any file. Returns the threads.
int applyModelOptions(const ModelOptions& options);

/// {"checkpoint", "variant", "circular_padding", "precision", "image_size", "range_size"}, and
/// with a calibration "calibration" and (auto) "precision_choice": what a place database records
/// about the descriptors it holds.
nlohmann::json modelSettingsJson(const LoadedModel& model, const ModelOptions& options);

}  // namespace lcpr::cli
