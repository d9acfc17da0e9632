#pragma once
#include <torch/torch.h>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "data/SampleRecord.hpp"
#include "pipeline/DescriptorPipeline.hpp"
#include "train/DescriptorRows.hpp"
#include "train/DistributedContext.hpp"

namespace lcpr {

/// The descriptors of a list of samples with the current weights, identical on every rank.
struct SharedDescriptors {
  torch::Tensor descriptors;           ///< N x 256 float32, contiguous; rows of failed frames are NaN
  std::vector<std::uint8_t> valid;     ///< N flags, 1 where the row was computed
  std::vector<FrameFailure> failures;  ///< failed frames of every rank (index = position in the list)

  /// A mining view of the rows (valid while this object lives).
  DescriptorRows rows() const {
    return {descriptors.data_ptr<float>(), static_cast<std::size_t>(descriptors.size(0)),
            static_cast<std::size_t>(descriptors.size(1)), valid.data()};
  }
};

/// Describes sample lists in shards across the ranks (rank r takes the r-th contiguous block of
/// ceil(N / world) samples through its DescriptorPipeline, in eval mode) and gathers the blocks,
/// so every rank ends with the whole N x 256 cache. One process: the whole list, no gathering.
class ShardedDescriber {
 public:
  using Progress = std::function<void(const DescriptorProgress&)>;

  ShardedDescriber(DescriptorPipeline& pipeline, DistributedContext& dist)
      : pipeline_(pipeline), dist_(dist) {}

  /// `progress` reports this rank's shard. With `strict`, a failed frame on any rank is an
  /// lcpr::Error (its message) on every rank, after the gathering.
  SharedDescriptors describe(const std::vector<const SampleRecord*>& samples, bool strict,
                             const Progress& progress = {});

 private:
  DescriptorPipeline& pipeline_;
  DistributedContext& dist_;
};

}  // namespace lcpr
