// libFuzzer target: a whole nuScenes version folder (NuScenesDataset::load): the cross-table
// checks (dangling tokens, `next` chains that break, loop or leave their scene, key frames,
// ego poses, file names). The input is the seven tables the reader needs, in the order of
// kTables, separated by NUL bytes (which JSON text cannot hold); they are written into a
// private folder under /dev/shm (or $TMPDIR) on each run. Seeds: corpus/nuscenes_dataset/, the
// tables of tiny `lcpr synth` datasets packed by fuzz/make_seeds.sh.
#include <stdlib.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

#include "core/Error.hpp"
#include "data/NuScenesDataset.hpp"

namespace {

namespace fs = std::filesystem;

constexpr const char* kTables[] = {"sensor", "calibrated_sensor", "log",     "scene",
                                   "sample", "sample_data",       "ego_pose"};
constexpr const char* kVersion = "v1.0-fuzz";

struct Scratch {
  fs::path root;
  Scratch() {
    const char* base =
        fs::is_directory("/dev/shm") ? "/dev/shm" : (getenv("TMPDIR") ? getenv("TMPDIR") : "/tmp");
    std::string tmpl = std::string(base) + "/lcpr-fuzz-dataset-XXXXXX";
    if (!mkdtemp(tmpl.data())) __builtin_trap();
    root = tmpl;
    fs::create_directories(root / kVersion);
  }
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(root, ec);
  }
};

void writeTable(const fs::path& path, const std::uint8_t* p, std::size_t n) {
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) __builtin_trap();
  if (n > 0 && std::fwrite(p, 1, n, f) != n) __builtin_trap();
  std::fclose(f);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static Scratch scratch;
  const std::uint8_t* end = data + size;
  const std::uint8_t* p = data;
  for (const char* name : kTables) {
    const std::uint8_t* q = p;
    while (q < end && *q != 0) ++q;
    writeTable(scratch.root / kVersion / (std::string(name) + ".json"), p, static_cast<std::size_t>(q - p));
    p = q < end ? q + 1 : end;
  }
  lcpr::NuScenesOptions options;
  options.dataroot = scratch.root;
  options.versions = {kVersion};
  try {
    const lcpr::NuScenesDataset d = lcpr::NuScenesDataset::load(options);
    (void)d.locations();
    (void)d.indexByToken();
  } catch (const lcpr::Error&) {
  }
  return 0;
}
