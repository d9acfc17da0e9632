// libFuzzer target: the small input files of `lcpr index` (src/cli/PlaceInputs.cpp): the token
// list (one per line, or a .json array of strings) and the model settings JSON, which goes into
// the place database. The first byte picks the reader; the rest is the file, written under
// /dev/shm (or $TMPDIR) on each run. Settings that are accepted must survive a database
// round trip unchanged (the depth bound of the reader and of the database file agree).
#include <stdlib.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

#include "cli/PlaceInputs.hpp"
#include "core/Error.hpp"
#include "retrieval/PlaceDatabase.hpp"

namespace {

namespace fs = std::filesystem;

struct Scratch {
  fs::path root;
  Scratch() {
    const char* base =
        fs::is_directory("/dev/shm") ? "/dev/shm" : (getenv("TMPDIR") ? getenv("TMPDIR") : "/tmp");
    std::string tmpl = std::string(base) + "/lcpr-fuzz-inputs-XXXXXX";
    if (!mkdtemp(tmpl.data())) __builtin_trap();
    root = tmpl;
  }
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(root, ec);
  }
};

fs::path write(const fs::path& path, const std::uint8_t* p, std::size_t n) {
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) __builtin_trap();
  if (n > 0 && std::fwrite(p, 1, n, f) != n) __builtin_trap();
  std::fclose(f);
  return path;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static Scratch scratch;
  if (size == 0) return 0;
  const int which = data[0] % 3;
  try {
    if (which == 0) {
      (void)lcpr::cli::readTokens(write(scratch.root / "tokens.txt", data + 1, size - 1));
    } else if (which == 1) {
      (void)lcpr::cli::readTokens(write(scratch.root / "tokens.json", data + 1, size - 1));
    } else {
      const nlohmann::json settings =
          lcpr::cli::readJsonObject(write(scratch.root / "settings.json", data + 1, size - 1));
      const lcpr::PlaceDatabase db(8, lcpr::PlaceIndexSettings{}, settings);
      const std::vector<std::uint8_t> bytes = db.serialize();
      if (lcpr::PlaceDatabase::parse(bytes.data(), bytes.size(), "fuzz.lcprdb").modelSettings() != settings)
        __builtin_trap();
    }
  } catch (const lcpr::Error&) {
  }
  return 0;
}
