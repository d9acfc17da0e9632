#pragma once
// Torch-free.
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

namespace lcpr {

/// Training metrics as JSON Lines (one object per line, flushed as written):
///   {"kind": "step", "epoch": e, "step": s, "steps": n, "loss": .., "queries": .., "lr": .., "seconds": ..,
///    "wait_seconds": .. (waiting for the loaders), "main_thread_cpu_seconds": ..}
///   {"kind": "epoch", "epoch": e, "loss": .., "used": .., "skipped": .., "recall@1": .., ...}
///   {"kind": "frame_failure", "epoch": e, "step": s, "token": .., "message": ..}
///   {"kind": "run", ...} (start of each invocation: settings, resumed or not)
/// Only rank 0 writes it.
class MetricsLog {
 public:
  /// Appends to `path` (created if missing). With `resume_at`, first drops the lines written
  /// after that position by an interrupted run (steps done after its last checkpoint), so the log
  /// of a resumed run reads as the log of one that never stopped. Throws lcpr::Error naming the file.
  struct Position {
    std::int64_t completed_epochs = 0;  ///< epochs finished (their "epoch" lines are kept)
    std::int64_t steps_done = 0;        ///< steps finished in epoch completed_epochs + 1
  };
  explicit MetricsLog(const std::filesystem::path& path, const Position* resume_at = nullptr);

  /// Writes one line. Throws lcpr::Error if the write fails (e.g. a full disk).
  void write(const nlohmann::json& line);

  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  std::ofstream out_;
};

}  // namespace lcpr
