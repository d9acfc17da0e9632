#pragma once
#include <torch/torch.h>

#include <vector>

#include "train/DistributedContext.hpp"

namespace lcpr {

/// What the processes of one optimiser step did, summed over all ranks.
struct StepCounts {
  double queries = 0;   ///< queries back-propagated (the gradients' divisor)
  double loss_sum = 0;  ///< sum of their losses
  double failed = 0;    ///< queries skipped for a frame that failed
  double nan = 0;       ///< queries skipped for a NaN loss
  double stop = 0;      ///< ranks asked to stop (a signal): every rank stops after the same step
};

/// Data-parallel gradient averaging, as DistributedDataParallel does it but over whole steps:
/// every rank's summed gradients are all-reduced (one flat buffer, SUM), and once the all-reduce
/// has completed, divided by the number of queries back-propagated on all ranks together, so a
/// step over W ranks equals one process accumulating the same W queries. A parameter without a
/// gradient on every rank stays without one (Adam then leaves it alone, as in one process).
class GradientSync {
 public:
  GradientSync(std::vector<torch::Tensor> params, std::vector<torch::Tensor> buffers,
               DistributedContext& dist)
      : params_(std::move(params)), buffers_(std::move(buffers)), dist_(dist) {}

  /// All-reduces the counts and the gradients, then averages the gradients. Returns the summed
  /// counts (identical on every rank). With queries == 0 the gradients are left unchanged.
  StepCounts reduce(const StepCounts& local);
  /// Every rank takes rank 0's parameters and buffers (the start of a run).
  void broadcastState();
  /// Every rank takes rank 0's buffers (BatchNorm running statistics), as DDP's broadcast_buffers.
  void broadcastBuffers();

 private:
  void broadcastAll(const std::vector<torch::Tensor>& tensors);

  std::vector<torch::Tensor> params_, buffers_;
  DistributedContext& dist_;
};

}  // namespace lcpr
