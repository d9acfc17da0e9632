#pragma once
// The checkpoint layout of the reference training code (docs/PROTOCOL.md "Training"):
// torch.save({'epoch': epoch, 'net': net.state_dict(), 'scheduler': scheduler.state_dict()}),
// plus any further entries our training stores for an exact resume (optimiser, RNG, negative
// cache). Python loads ours with torch.load and net.load_state_dict(ck['net'], strict=True).
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "checkpoint/PyValue.hpp"

namespace lcpr {

struct ReferenceCheckpoint {
  std::int64_t epoch = 0;  ///< 'epoch': the epoch number the reference stores
  PyValue net;             ///< 'net': the state dict, a dict str -> tensor (see StateDict::of)
  PyValue scheduler;       ///< 'scheduler': the LR scheduler's state_dict() (a dict; None if absent)
  /// Further top-level entries, written after the three above in this order (e.g. 'optimizer').
  std::vector<std::pair<std::string, PyValue>> extra;

  /// {'epoch': int, 'net': ..., 'scheduler': ..., extra...} as a plain dict.
  PyValue toValue() const;
  /// From a loaded checkpoint; throws lcpr::Error naming `source` if 'epoch' (int) or 'net' (dict)
  /// is missing. Entries other than the three are kept in `extra`.
  static ReferenceCheckpoint fromValue(const PyValue& root, const std::string& source);

  /// Writes the checkpoint atomically in the zip format (CheckpointWriter::write).
  void write(const std::filesystem::path& path) const;
  /// Reads one (zip or legacy).
  static ReferenceCheckpoint read(const std::filesystem::path& path);
};

}  // namespace lcpr
