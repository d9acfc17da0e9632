#pragma once
// A set of output files that replaces the previous set as a whole: written into a staging folder
// beside the target, then swapped in with one atomic rename, so that an interrupted run leaves the
// old set (every file of it) and a finished one the new set, never a mix.
#include <filesystem>
#include <functional>
#include <string>

namespace lcpr {

class StagedFolder {
 public:
  /// Prepares "<target>.tmp.<pid>" (removing stale staging folders of `target` left by processes
  /// that no longer run). Throws lcpr::Error naming the folder if it cannot be made.
  explicit StagedFolder(std::filesystem::path target);
  /// Removes the staging folder unless commit() succeeded.
  ~StagedFolder();
  StagedFolder(const StagedFolder&) = delete;
  StagedFolder& operator=(const StagedFolder&) = delete;

  /// Where to write the new files.
  const std::filesystem::path& path() const { return staging_; }
  const std::filesystem::path& target() const { return target_; }

  /// Makes the staged files the target folder: a rename when the target does not exist, else an
  /// atomic exchange of the two folders (renameat2 RENAME_EXCHANGE), after which the entries of
  /// the old folder that the new set does not have are moved over, unless `old_output(name)`
  /// says they were outputs of the same kind (an old set's extra file, dropped with it), and the
  /// old set is removed. Throws lcpr::Error naming the target; the old set is then intact.
  void commit(const std::function<bool(const std::string&)>& old_output = {});

 private:
  std::filesystem::path target_, staging_;
  bool committed_ = false;
};

}  // namespace lcpr
