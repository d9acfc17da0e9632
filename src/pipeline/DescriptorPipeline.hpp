#pragma once
#include <torch/torch.h>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "data/SampleRecord.hpp"
#include "model/LcprNet.hpp"
#include "pipeline/FramePreparer.hpp"

namespace lcpr {

/// How a pipeline turns samples into descriptors.
struct DescriptorPipelineSettings {
  FramePreparerSettings frames;  ///< image size, range projection, substitution switches
  int batch_size = 1;            ///< frames per forward pass
  int loader_threads = 1;        ///< threads reading and preprocessing ahead of the network
  int prefetch = 4;              ///< prepared frames buffered ahead of the network (bounds memory)
  bool optimise = true;          ///< fold BatchNorm, channels-last, fast attention (within 1e-4)
  /// false: a frame that cannot be read is reported, counted and skipped (its row is NaN);
  /// true: the first such frame stops the run with its error.
  bool strict = false;
};

/// A frame that could not be described, and why.
struct FrameFailure {
  std::size_t index = 0;  ///< position in the request
  std::string token;      ///< its sample token, if known
  std::string message;    ///< the error (names the file and the problem)
};

/// Descriptors of a request, row i for request item i.
struct DescriptorSet {
  torch::Tensor descriptors;           ///< N x D float32 (D = 256); rows of failed frames are NaN
  std::vector<std::uint8_t> valid;     ///< N flags: 1 where the row was computed
  std::vector<FrameFailure> failures;  ///< the failed frames, in index order
  std::size_t dropped_non_finite = 0;  ///< NaN/inf LiDAR points dropped over all frames
};

/// Progress of a describe() call, reported after every batch.
struct DescriptorProgress {
  std::size_t done = 0;    ///< frames finished (described or failed)
  std::size_t total = 0;   ///< frames requested
  std::size_t failed = 0;  ///< frames that failed
  double seconds = 0.0;    ///< since the call started
};

/// Raw files -> descriptors: loader threads read, decode, resize and project frames ahead of the
/// network (bounded by `prefetch`), the calling thread batches them through the network in eval
/// mode without gradients. Results are in request order and independent of the thread count.
class DescriptorPipeline {
 public:
  using Producer = std::function<PreparedFrame(std::size_t index)>;
  using ProgressFn = std::function<void(const DescriptorProgress&)>;

  /// `net` is shared, not copied: the pipeline switches it to eval mode (and, with `optimise`,
  /// folds its BatchNorms from the current weights) at every describe() call.
  DescriptorPipeline(LcprNet net, const DescriptorPipelineSettings& settings);

  /// Descriptors of samples (e.g. a split's database), with the experiment transforms applied.
  DescriptorSet describe(const std::vector<const SampleRecord*>& samples,
                         const FrameTransforms& transforms = {}, const ProgressFn& progress = {});

  /// The general form: `produce(i)` makes frame i on a loader thread (throws lcpr::Error on
  /// unreadable input).
  DescriptorSet describe(std::size_t n, const Producer& produce, const ProgressFn& progress = {});

  /// One prepared frame now, on the calling thread (online use): 1 x D, the row describe() gives
  /// the frame in a batch of one. Prepares the network on the first call (and when it is in
  /// training mode); after changing the weights otherwise, call prepareNetwork().
  torch::Tensor describeOne(const PreparedFrame& frame);

  /// Eval mode and, with `optimise`, the inference speed-ups from the current weights.
  void prepareNetwork();

  const FramePreparer& preparer() const { return preparer_; }
  const DescriptorPipelineSettings& settings() const { return settings_; }
  LcprNet& net() { return net_; }

 private:
  torch::Tensor forward(const std::vector<PreparedFrame>& batch);

  LcprNet net_;
  DescriptorPipelineSettings settings_;
  FramePreparer preparer_;
  InputResolution resolution_;
  bool prepared_ = false;  ///< prepareNetwork() has run
};

}  // namespace lcpr
