#include "train/CheckpointFiles.hpp"

#include <system_error>

#include "core/Error.hpp"
#include "data/FileBytes.hpp"

namespace lcpr {

CheckpointFiles::CheckpointFiles(std::filesystem::path out, int keep) : out_(std::move(out)), keep_(keep) {
  std::error_code ec;
  std::filesystem::create_directories(out_ / "checkpoints", ec);
  if (ec) throw Error::at((out_ / "checkpoints").string(), "cannot create the folder: " + ec.message());
}

std::filesystem::path CheckpointFiles::epochFile(std::int64_t epoch) const {
  return out_ / "checkpoints" / ("LCPR_epoch_" + std::to_string(epoch) + ".pth.tar");
}

void CheckpointFiles::writeEpoch(std::int64_t epoch, const ByteProducer& produce) {
  writeFilesAtomic({epochFile(epoch), last()}, produce);
  prune(epoch);
}

void CheckpointFiles::writeLast(const ByteProducer& produce) {
  writeFilesAtomic({last()}, produce);
}

void CheckpointFiles::prune(std::int64_t newest) {
  if (keep_ <= 0) return;
  for (std::int64_t e = newest - keep_; e >= 1; --e) {
    std::error_code ec;
    if (!std::filesystem::remove(epochFile(e), ec)) break;  // older ones were removed before
  }
}

}  // namespace lcpr
