#pragma once
// Torch-free.
#include <cstdint>
#include <filesystem>
#include <string>

#include "data/FileBytes.hpp"

namespace lcpr {

/// The checkpoint files of a run under <out>:
///   checkpoints/LCPR_epoch_<e>.pth.tar   after every epoch (the reference's name and layout)
///   last.pth.tar                         the newest state, epoch end or mid-epoch: what --resume reads
/// Every file is written atomically (temporary file, fsync, rename): a crash or a full disk leaves
/// the previous file whole. At an epoch end the same bytes go to both files in one pass, each its
/// own inode: damaging or editing one (an editor writing in place, a bad block) leaves the other
/// intact. A checkpoint's bytes come from a producer (CheckpointWriter::serializeTo) and go
/// straight to the files: no buffer of the checkpoint's size.
class CheckpointFiles {
 public:
  /// `keep`: epoch files kept, the oldest removed first (0: all).
  CheckpointFiles(std::filesystem::path out, int keep);

  std::filesystem::path last() const { return out_ / "last.pth.tar"; }
  std::filesystem::path epochFile(std::int64_t epoch) const;

  /// Writes an epoch-end checkpoint (epoch file and last.pth.tar). Throws lcpr::Error naming the
  /// file if it cannot, after which last.pth.tar is what it was.
  void writeEpoch(std::int64_t epoch, const ByteProducer& produce);
  /// Writes a mid-epoch checkpoint to last.pth.tar only. Throws lcpr::Error as writeEpoch.
  void writeLast(const ByteProducer& produce);

 private:
  void prune(std::int64_t newest);

  std::filesystem::path out_;
  int keep_;
};

}  // namespace lcpr
