#include "train/TrainSettings.hpp"

#include <algorithm>
#include <cmath>

#include "core/Error.hpp"
#include "core/MachineLimits.hpp"
#include "model/MemoryEstimate.hpp"
#include "train/SettingError.hpp"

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
  // Each check names the config keys of the settings it is about (SettingError).
  const auto need = [](std::vector<std::string> keys, bool ok, const std::string& problem) {
    if (!ok) throw SettingError(std::move(keys), problem);
  };
  // The checks of another module, with the keys they concern.
  const auto as = [](std::vector<std::string> keys, const auto& check) {
    try {
      check();
    } catch (const SettingError&) {
      throw;
    } catch (const Error& e) {
      const std::string what = e.what();
      const std::string prefix = "training: ";
      throw SettingError(std::move(keys), what.rfind(prefix, 0) == 0 ? what.substr(prefix.size()) : what);
    }
  };
  need({"dataroot"}, !dataroot.empty(), "no dataroot (--dataroot or dataroot: in the config)");
  need({"splits"}, !splits.empty(), "no splits file (--splits or splits: in the config)");
  need({"out"}, !out.empty(), "no output folder (--out or out: in the config)");
  as({"image_size", "variant"}, [&] { resolution.validateImage(model.variant); });
  as({"range_size", "variant"}, [&] { resolution.validateRange(model.variant); });
  as({"range_size", "image_size"}, [&] { resolution.validate(model.variant); });
  need({"positive_radius"}, positive(positive_radius_m), "the positive radius must be > 0 m");
  need({"negative_radius", "positive_radius"},
       positive(negative_radius_m) && negative_radius_m >= positive_radius_m,
       "the negative radius must be >= the positive radius");
  need({"negative_samples"}, mining.negative_samples >= 0, "negative samples must be >= 0");
  need({"closest_negatives", "max_negatives"}, mining.closest_negatives >= 1,
       "closest negatives must be >= 1");
  need({"max_negatives"}, mining.max_negatives >= 1, "max negatives must be >= 1");
  need({"margin"}, mining.margin >= 0.0 && std::isfinite(mining.margin),
       "the margin must be a finite number >= 0");
  need({"lr"}, positive(lr), "the learning rate must be > 0");
  need({"adam_beta1"}, adam_beta1 >= 0.0 && adam_beta1 < 1.0, "Adam's beta1 must lie in [0, 1)");
  need({"adam_beta2"}, adam_beta2 >= 0.0 && adam_beta2 < 1.0, "Adam's beta2 must lie in [0, 1)");
  need({"adam_eps"}, positive(adam_eps), "Adam's eps must be > 0");
  need({"step_size"}, lr_step_size >= 1, "the learning-rate step size must be >= 1 epoch");
  need({"gamma"}, positive(lr_gamma), "the learning-rate gamma must be > 0");
  need({"epochs"}, epochs >= 1, "epochs must be >= 1, got " + std::to_string(epochs));
  need({"accumulate"}, accumulate >= 1, "accumulate must be >= 1");
  need({"threads"}, threads >= 0, "threads must be >= 0");
  need({"loader_threads"}, loader_threads >= 1, "loader threads must be >= 1");
  need({"prefetch_steps"}, prefetch_steps >= 1, "prefetch steps must be >= 1");
  need({"cache_batch"}, cache_batch >= 1, "cache batch must be >= 1");
  // Bounds from the machine (docs/LIMITS.md), before anything is loaded or started.
  const MachineLimits& machine = MachineLimits::current();
  as({"threads"}, [&] {
    checkCountLimit("training: threads", threads, machine.maxThreads(), machine.maxThreadsReason());
  });
  as({"loader_threads"}, [&] {
    checkCountLimit("training: loader threads", loader_threads, machine.maxLoaderThreads(),
                    machine.maxLoaderThreadsReason());
  });
  as({"prefetch_steps"}, [&] {
    checkCountLimit("training: prefetch steps", prefetch_steps, 64, "steps prepared ahead, 8 frames each");
  });
  as({"cache_batch"},
     [&] { checkCountLimit("training: cache batch", cache_batch, 4096, "frames per forward pass"); });
  as({"accumulate"},
     [&] { checkCountLimit("training: accumulate", accumulate, 1 << 20, "queries per optimiser step"); });
  as({"image_size", "range_size", "max_negatives", "cache_batch"}, [&] {
    checkMemoryFits("training at " + sizeText(resolution.image_height, resolution.image_width) + " / " +
                        sizeText(resolution.range_height, resolution.range_width),
                    memoryBytes(), "one training step");
  });
  need({"checkpoint_every_steps"}, checkpoint_every_steps >= 0, "checkpoint_every_steps must be >= 0");
  need({"checkpoint_every_minutes"},
       checkpoint_every_minutes >= 0.0 && std::isfinite(checkpoint_every_minutes),
       "checkpoint_every_minutes must be >= 0");
  need({"max_steps"}, max_steps >= 0, "max_steps must be >= 0");
  need({"keep_checkpoints"}, keep_checkpoints >= 0, "keep_checkpoints must be >= 0");
  need({"init"}, !(resume && !init.empty()),
       "--resume continues <out>/last.pth.tar; it cannot be combined with --init");
  need({"master_port"}, distributed.master_port >= 1 && distributed.master_port <= 65535,
       "master port must be 1..65535");
  need({"master_addr"}, !distributed.master_addr.empty(), "master address is empty");
  need({"backend"}, distributed.backend == "gloo" || distributed.backend == "nccl",
       "backend must be gloo or nccl, got '" + distributed.backend + "'");
  distributed.validate();  // rank and world size, from the command line
}

std::uint64_t TrainSettings::memoryBytes() const {
  const std::uint64_t step = trainingMemoryBytes(resolution, 2 + mining.max_negatives);
  // The descriptor cache's forward passes run between steps, not beside them: the larger counts.
  return std::max(step, inferenceMemoryBytes(resolution, cache_batch));
}

TrainingSpeedups TrainSettings::speedups() const {
  TrainingSpeedups s = TrainingSpeedups::forThisCpu(precision);
  if (channels_last && *channels_last != s.channels_last) {
    s.channels_last = *channels_last;
    s.reason += *channels_last ? "; channels-last asked for" : "; default layout asked for";
  }
  if (!fused_adam) {
    s.fused_adam = false;
    s.reason += "; LibTorch's Adam asked for";
  }
  if (!conv_attention && s.conv_attention) {
    s.conv_attention = false;
    s.reason += "; LibTorch's attention products asked for";
  }
  return s;
}

}  // namespace lcpr
