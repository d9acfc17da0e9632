#pragma once
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace lcpr {

/// Reads a whole file. Throws lcpr::Error naming the file if it is missing or unreadable.
std::vector<std::uint8_t> readFileBytes(const std::filesystem::path& path);

/// Writes a whole file.
/// - A regular file (or a new name) is written atomically: a temporary file beside it
///   ("<path>.tmp.<pid>"), fsync, then rename, so a crash, a signal or a full disk leaves either
///   the old file or the new one, never a torn one. A symbolic link to a regular file is kept and
///   its target is replaced.
/// - A character or block device (/dev/null, /dev/stdout) or a FIFO is written in place, never
///   replaced by a regular file. A FIFO with no reader is refused rather than waited on.
/// - A directory, a socket, a dangling symbolic link or an empty path is refused.
/// Throws lcpr::Error naming the file; the temporary file is removed on every error.
void writeFileAtomic(const std::filesystem::path& path, const void* data, std::size_t size);
inline void writeFileAtomic(const std::filesystem::path& path, const std::string& text) {
  writeFileAtomic(path, text.data(), text.size());
}

/// Receives the bytes of a file piece by piece, in order (see writeFilesAtomic).
using ByteSink = std::function<void(const void* data, std::size_t size)>;
/// Writes a file's bytes into the sink it is given.
using ByteProducer = std::function<void(const ByteSink& sink)>;

/// Writes the bytes `produce` passes to its sink to each of `paths` (distinct files; the same
/// bytes to every one), with writeFileAtomic's rules for each: the pieces go straight to the
/// temporary files, so a large file (a 374 MB training checkpoint) needs no buffer of its own
/// size. Every file is synced before any is renamed into place, in the order given. A write that
/// fails (a full disk) makes the sink drop what follows, and the function then throws naming that
/// file; an exception from `produce` propagates. Either way every temporary file is removed and
/// no target is replaced.
void writeFilesAtomic(const std::vector<std::filesystem::path>& paths, const ByteProducer& produce);

/// Removes "<target>.tmp.<pid>" files and folders beside `target` whose process no longer runs on
/// this machine: what a run killed outright (SIGKILL, power loss) left of an atomic write or a
/// staged folder. writeFileAtomic and StagedFolder call it before writing `target`. Names that do
/// not end in a process number are left alone.
void removeStaleTemporaries(const std::filesystem::path& target) noexcept;

/// Removes the temporary files of atomic writes in progress in this process (writeFileAtomic and
/// the PendingTempFile users). Async-signal-safe: called from the CLI's signal handler, so that an
/// interrupted write leaves neither a torn file nor a "*.tmp.<pid>" behind.
void removePendingTempFiles() noexcept;

/// Registers a temporary path for removePendingTempFiles() for its lifetime (for writers that
/// make their own temporary file). At most 64 at once; beyond that the path is not registered.
class PendingTempFile {
 public:
  explicit PendingTempFile(const std::filesystem::path& path) noexcept;
  ~PendingTempFile();
  PendingTempFile(const PendingTempFile&) = delete;
  PendingTempFile& operator=(const PendingTempFile&) = delete;

 private:
  int slot_ = -1;
};

}  // namespace lcpr
