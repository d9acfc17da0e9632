#include "support/TestEnv.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "core/CameraOrder.hpp"

namespace fs = std::filesystem;

extern char** environ;

namespace lcpr::test {
namespace {

fs::path fromEnv(const char* name, const char* fallback) {
  const char* v = std::getenv(name);
  return fs::path(v && *v ? v : fallback);
}

}  // namespace

fs::path sharedDir() {
  fs::path p = fromEnv("LCPR_SHARED_DIR", LCPR_DEFAULT_SHARED_DIR);
  if (!fs::is_directory(p / "parity"))
    throw std::runtime_error("shared fixture folder not found at " + p.string() +
                             " (expected ../shared beside the repository, or set LCPR_SHARED_DIR)");
  return fs::canonical(p);
}

fs::path binaryDir() {
  return fromEnv("LCPR_BINARY_DIR", LCPR_DEFAULT_BINARY_DIR);
}
fs::path sourceDir() {
  return fromEnv("LCPR_SOURCE_DIR", LCPR_DEFAULT_SOURCE_DIR);
}
fs::path lcprBinary() {
  return binaryDir() / "lcpr";
}

std::vector<char> readBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + path.string());
  return std::vector<char>(std::istreambuf_iterator<char>(in), {});
}

void writeBytes(const fs::path& path, const void* data, std::size_t size) {
  std::ofstream out(path, std::ios::binary);
  out.write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

void writeText(const fs::path& path, const std::string& text) {
  writeBytes(path, text.data(), text.size());
}

std::string readText(const fs::path& path) {
  auto b = readBytes(path);
  return std::string(b.begin(), b.end());
}

std::size_t entriesIn(const fs::path& dir) {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++n;
  return n;
}

TempDir::TempDir() {
  std::random_device rd;
  for (int attempt = 0; attempt < 100; ++attempt) {
    fs::path p =
        fs::temp_directory_path() / ("lcpr-test-" + std::to_string(::getpid()) + "-" + std::to_string(rd()));
    if (fs::create_directory(p)) {
      path_ = p;
      return;
    }
  }
  throw std::runtime_error("cannot create a temporary folder");
}

TempDir::~TempDir() {
  std::error_code ec;
  if (!std::getenv("LCPR_KEEP_TEMP")) fs::remove_all(path_, ec);
}

std::vector<std::string> errorLines(const std::string& output) {
  std::vector<std::string> out;
  std::istringstream lines(output);
  for (std::string line; std::getline(lines, line);)
    if (line.rfind("lcpr: error: ", 0) == 0) out.push_back(line);
  return out;
}

std::string shellArg(const std::filesystem::path& path) {
  return " " + shellQuote(path.string());
}

namespace {

std::filesystem::path onlyFileIn(const std::filesystem::path& dir) {
  if (std::filesystem::is_directory(dir))
    for (const auto& e : std::filesystem::directory_iterator(dir)) return e.path();
  ADD_FAILURE() << "no file in " << dir;
  return {};
}

}  // namespace

RealKeyframeFiles RealKeyframeFiles::find() {
  const std::filesystem::path samples = sharedDir() / "data/nuscenes-keyframe/samples";
  RealKeyframeFiles f;
  f.lidar = onlyFileIn(samples / "LIDAR_TOP");
  for (const std::string_view c : kCameraChannels) f.cameras.push_back(onlyFileIn(samples / std::string(c)));
  return f;
}

std::string RealKeyframeFiles::cameraOptions() const {
  std::string s;
  for (std::size_t i = 0; i < cameras.size(); ++i)
    s += " --camera " + std::string(kCameraChannels[i]) + "=" + shellQuote(cameras[i].string());
  return s;
}

std::string RealKeyframeFiles::cameraArgs() const {
  std::string s;
  for (const std::filesystem::path& c : cameras) s += shellArg(c);
  return s;
}

std::vector<std::string> RealKeyframeFiles::paths() const {
  std::vector<std::string> out = {lidar.string()};
  for (const std::filesystem::path& c : cameras) out.push_back(c.string());
  return out;
}

std::string shellQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'')
      out += "'\\''";
    else
      out += c;
  }
  return out + "'";
}

CommandResult run(const std::string& command_line) {
  CommandResult r;
  std::string cmd = command_line + " 2>&1";
  FILE* pipe = ::popen(cmd.c_str(), "r");
  if (!pipe) throw std::runtime_error("popen failed for: " + command_line);
  std::array<char, 4096> buf{};
  std::size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0) r.output.append(buf.data(), n);
  int status = ::pclose(pipe);
  if (WIFEXITED(status))
    r.exit_code = WEXITSTATUS(status);
  else if (WIFSIGNALED(status))
    r.exit_code = 128 + WTERMSIG(status);
  return r;
}

CommandResult runLcpr(const std::string& args) {
  return run(shellQuote(lcprBinary().string()) + " " + args);
}

int spawnLcpr(const std::string& args, const fs::path& log) {
  const std::string cmd =
      "exec " + shellQuote(lcprBinary().string()) + " " + args + " > " + shellQuote(log.string()) + " 2>&1";
  const char* argv[] = {"/bin/sh", "-c", cmd.c_str(), nullptr};
  pid_t pid = 0;
  if (::posix_spawn(&pid, "/bin/sh", nullptr, nullptr, const_cast<char* const*>(argv), environ) != 0)
    return -1;
  return pid;
}

int waitForExit(int pid, double seconds) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  int status = 0;
  while (::waitpid(pid, &status, WNOHANG) != pid) {
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return -1;
}

CommandResult runPython(const std::string& script, const std::vector<std::string>& args) {
  const fs::path python = "/usr/bin/python3";
  if (!fs::exists(python)) {
    ADD_FAILURE() << "/usr/bin/python3 is missing: run scripts/setup.sh (it installs python3-torch)";
    return {};
  }
  TempDir dir;
  const fs::path file = dir / "script.py";
  writeText(file, script);
  std::string cmd = python.string() + " " + shellQuote(file.string());
  for (const auto& a : args) cmd += " " + shellQuote(a);
  CommandResult r = run(cmd);
  if (r.output.find("No module named 'torch'") != std::string::npos)
    ADD_FAILURE() << "/usr/bin/python3 has no torch: run scripts/setup.sh (python3-torch)";
  return r;
}

}  // namespace lcpr::test
