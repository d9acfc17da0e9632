#pragma once
// Helpers every test uses: the shared fixture folder, a scratch folder per test, and running
// commands (the lcpr binary, Debian's /usr/bin/python3 with python3-torch).
#include <filesystem>
#include <string>
#include <vector>

namespace lcpr::test {

/// ../shared beside the repository (LCPR_SHARED_DIR overrides). Fails the test if missing.
std::filesystem::path sharedDir();
/// The build folder (where the lcpr binary is).
std::filesystem::path binaryDir();
/// The repository root.
std::filesystem::path sourceDir();
/// The lcpr executable.
std::filesystem::path lcprBinary();

/// Reads a whole file into bytes; throws std::runtime_error if it cannot.
std::vector<char> readBytes(const std::filesystem::path& path);
void writeBytes(const std::filesystem::path& path, const void* data, std::size_t size);
void writeText(const std::filesystem::path& path, const std::string& text);
std::string readText(const std::filesystem::path& path);
/// The number of entries (files, folders, links) directly in `dir`.
std::size_t entriesIn(const std::filesystem::path& dir);

/// A fresh folder under the system temp dir, removed when the object dies.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

struct CommandResult {
  int exit_code = -1;  ///< the process's exit status (128 + signal when killed)
  std::string output;  ///< stdout and stderr together
};

/// Runs a shell command line and captures its output.
CommandResult run(const std::string& command_line);
/// Runs the lcpr binary with the given arguments (shell-quoted by the caller).
CommandResult runLcpr(const std::string& args);
/// Starts `lcpr <args>` in the background, stdout and stderr to `log`, as a child process the
/// test can signal and wait for (waitpid). Returns its pid, or -1 if it could not start.
int spawnLcpr(const std::string& args, const std::filesystem::path& log);
/// Waits up to `seconds` for the child `pid` to end; returns its exit status (128 + signal when
/// killed), or -1 after SIGKILLing it when it did not end in time.
int waitForExit(int pid, double seconds);
/// Runs a Python script with /usr/bin/python3 (Debian's, with python3-torch). Fails the calling
/// test loudly (never skips) if that interpreter or torch is missing.
CommandResult runPython(const std::string& script, const std::vector<std::string>& args = {});

/// The lines of a command's output that start with "lcpr: error: ", in order.
std::vector<std::string> errorLines(const std::string& output);

/// Single-quotes a string for the shell.
std::string shellQuote(const std::string& s);
/// " '<path>'": one more argument of a command line.
std::string shellArg(const std::filesystem::path& path);

/// The seven sensor files of the one-sample nuScenes keyframe of the shared folder
/// (data/nuscenes-keyframe/samples/<channel>/, one file each).
struct RealKeyframeFiles {
  std::filesystem::path lidar;                 ///< the LIDAR_TOP .pcd.bin
  std::vector<std::filesystem::path> cameras;  ///< the six JPEGs, kCameraChannels order

  /// Fails the calling test for a channel folder without a file.
  static RealKeyframeFiles find();
  /// " --camera CAM_FRONT='...' ...": the six cameras as lcpr describe takes them.
  std::string cameraOptions() const;
  /// " '...' ... '...'": the six cameras as positional arguments, in order.
  std::string cameraArgs() const;
  /// The lidar, then the cameras (a program's argv).
  std::vector<std::string> paths() const;
};

}  // namespace lcpr::test
