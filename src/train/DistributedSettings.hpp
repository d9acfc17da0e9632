#pragma once
// Torch-free.
#include <cstdint>
#include <string>

namespace lcpr {

/// Where one process sits in a data-parallel training run (LibTorch c10d).
struct DistributedSettings {
  int rank = 0;        ///< this process, 0 .. world_size - 1; rank 0 writes checkpoints and logs
  int world_size = 1;  ///< processes in the run; 1: no process group at all
  std::string master_addr = "127.0.0.1";  ///< host of rank 0's c10d TCPStore
  int master_port = 29500;                ///< its port
  /// "gloo" (CPU tensors; always built) or "nccl" (CUDA tensors; only in builds with
  /// LCPR_WITH_NCCL, i.e. a LibTorch with CUDA, which Debian's is not).
  std::string backend = "gloo";
  int timeout_s = 1800;  ///< how long a collective or the rendezvous may wait for the other ranks

  bool enabled() const { return world_size > 1; }
  /// Throws lcpr::Error naming the first inconsistent setting.
  void validate() const;
};

}  // namespace lcpr
