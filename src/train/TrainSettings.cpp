#include "train/TrainSettings.hpp"

#include <algorithm>
#include <cmath>

#include "core/Error.hpp"
#include "core/MachineLimits.hpp"
#include "model/MemoryEstimate.hpp"

namespace lcpr {
namespace {

void require(bool ok, const std::string& message) {
  if (!ok) throw Error("training: " + message);
}

bool positive(double v) {
  return v > 0.0 && std::isfinite(v);
}

}  // namespace

void DistributedSettings::validate() const {
  require(world_size >= 1, "world size must be >= 1, got " + std::to_string(world_size));
  require(rank >= 0 && rank < world_size,
          "rank " + std::to_string(rank) + " is outside a world of " + std::to_string(world_size));
  require(master_port >= 1 && master_port <= 65535, "master port must be 1..65535");
  require(!master_addr.empty(), "master address is empty");
  require(backend == "gloo" || backend == "nccl", "backend must be gloo or nccl, got '" + backend + "'");
  require(timeout_s >= 1, "distributed timeout must be >= 1 s");
}

void TrainSettings::check() const {
  require(!dataroot.empty(), "no dataroot (--dataroot or dataroot: in the config)");
  require(!splits.empty(), "no splits file (--splits or splits: in the config)");
  require(!out.empty(), "no output folder (--out or out: in the config)");
  resolution.validate(model.variant);
  require(positive(positive_radius_m), "the positive radius must be > 0 m");
  require(positive(negative_radius_m) && negative_radius_m >= positive_radius_m,
          "the negative radius must be >= the positive radius");
  mining.validate();
  require(positive(lr), "the learning rate must be > 0");
  require(adam_beta1 >= 0.0 && adam_beta1 < 1.0 && adam_beta2 >= 0.0 && adam_beta2 < 1.0,
          "Adam's betas must lie in [0, 1)");
  require(positive(adam_eps), "Adam's eps must be > 0");
  require(lr_step_size >= 1, "the learning-rate step size must be >= 1 epoch");
  require(positive(lr_gamma), "the learning-rate gamma must be > 0");
  require(epochs >= 1, "epochs must be >= 1, got " + std::to_string(epochs));
  require(accumulate >= 1, "accumulate must be >= 1");
  require(threads >= 0, "threads must be >= 0");
  require(loader_threads >= 1, "loader threads must be >= 1");
  require(prefetch_steps >= 1, "prefetch steps must be >= 1");
  require(cache_batch >= 1, "cache batch must be >= 1");
  // Bounds from the machine (docs/LIMITS.md), before anything is loaded or started.
  const MachineLimits& machine = MachineLimits::current();
  checkCountLimit("training: threads", threads, machine.maxThreads(), machine.maxThreadsReason());
  checkCountLimit("training: loader threads", loader_threads, machine.maxLoaderThreads(),
                  machine.maxLoaderThreadsReason());
  checkCountLimit("training: prefetch steps", prefetch_steps, 64, "steps prepared ahead, 8 frames each");
  checkCountLimit("training: cache batch", cache_batch, 4096, "frames per forward pass");
  checkCountLimit("training: accumulate", accumulate, 1 << 20, "queries per optimiser step");
  checkMemoryFits("training at " + sizeText(resolution.image_height, resolution.image_width) + " / " +
                      sizeText(resolution.range_height, resolution.range_width),
                  memoryBytes(), "one training step");
  require(checkpoint_every_steps >= 0, "checkpoint_every_steps must be >= 0");
  require(checkpoint_every_minutes >= 0.0 && std::isfinite(checkpoint_every_minutes),
          "checkpoint_every_minutes must be >= 0");
  require(max_steps >= 0, "max_steps must be >= 0");
  require(keep_checkpoints >= 0, "keep_checkpoints must be >= 0");
  require(!(resume && !init.empty()),
          "--resume continues <out>/last.pth.tar; it cannot be combined with --init");
  distributed.validate();
}

std::uint64_t TrainSettings::memoryBytes() const {
  const std::uint64_t step = trainingMemoryBytes(resolution, 2 + mining.max_negatives);
  // The descriptor cache's forward passes run between steps, not beside them: the larger counts.
  return std::max(step, inferenceMemoryBytes(resolution, cache_batch));
}

}  // namespace lcpr
