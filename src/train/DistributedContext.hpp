#pragma once
#include <torch/torch.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "train/DistributedSettings.hpp"

namespace lcpr {

/// The collectives data-parallel training needs, on LibTorch's c10d: a TCPStore hosted by rank 0
/// at master_addr:master_port for the rendezvous, and a ProcessGroupGloo (CPU tensors) or, in
/// builds with LCPR_WITH_NCCL (a LibTorch with CUDA), a ProcessGroupNCCL. With world_size 1 there
/// is no process group and every collective returns its input. All ranks must call the
/// collectives in the same order. Every call waits until the operation has completed.
class DistributedContext {
 public:
  /// Joins the group (blocks until every rank has, or the timeout passes: lcpr::Error).
  explicit DistributedContext(const DistributedSettings& settings);
  ~DistributedContext();
  DistributedContext(const DistributedContext&) = delete;
  DistributedContext& operator=(const DistributedContext&) = delete;

  int rank() const { return settings_.rank; }
  int worldSize() const { return settings_.world_size; }
  bool isMain() const { return settings_.rank == 0; }
  /// True when there is a process group (world size > 1).
  bool enabled() const { return settings_.enabled(); }
  /// True in builds with the NCCL backend (LCPR_WITH_NCCL).
  static bool ncclAvailable();

  /// Sums `t` (contiguous) over all ranks, in place.
  void allreduceSum(torch::Tensor& t);
  /// Every rank's `t` (the same shape and dtype on all ranks) stacked in rank order:
  /// world_size x t.sizes().
  torch::Tensor allgather(const torch::Tensor& t);
  /// Rank `root`'s `t` copied into every rank's `t` (contiguous, same shape), in place.
  void broadcast(torch::Tensor& t, int root = 0);
  /// Rank 0's bytes on every rank (the other ranks' input is ignored).
  std::vector<std::uint8_t> broadcastBytes(const std::vector<std::uint8_t>& bytes);
  /// Every rank's text, in rank order, on every rank (through the store).
  std::vector<std::string> allgatherText(const std::string& text);
  /// Waits for every rank.
  void barrier();

 private:
  struct Group;
  DistributedSettings settings_;
  std::unique_ptr<Group> group_;
  std::int64_t sequence_ = 0;  ///< numbers the store keys of allgatherText
};

}  // namespace lcpr
