// writeFileAtomic (temporary file beside the target, fsync, rename) under a full disk: the
// previous file is intact, no temporary is left, and the error names the file and says so.
#include <gtest/gtest.h>

#include <string>

#include "data/FileBytes.hpp"
#include "support/ErrorMatchers.hpp"
#include "support/FileSizeLimit.hpp"
#include "support/TestEnv.hpp"

namespace lcpr {
namespace {

namespace fs = std::filesystem;

std::size_t entriesIn(const fs::path& dir) {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++n;
  return n;
}

TEST(WriteFileAtomic, AFullDiskKeepsThePreviousFile) {
  test::TempDir dir;
  const fs::path path = dir / "state.bin";
  writeFileAtomic(path, std::string("previous contents"));
  const std::string big(1 << 20, 'x');
  for (rlim_t limit :
       {rlim_t{0}, rlim_t{4096}, rlim_t{(1 << 20) - 1}}) {  // nothing, a part, all but one byte
    {
      const test::FileSizeLimit full(limit);
      test::expectError([&] { writeFileAtomic(path, big); }, {path.string(), "write failed (File too large)",
                                                              "the previous file, if any, is intact"});
    }
    EXPECT_EQ(test::readText(path), "previous contents") << limit;
    EXPECT_EQ(entriesIn(dir.path()), 1u) << "a temporary file was left behind at limit " << limit;
  }
  writeFileAtomic(path, big);
  EXPECT_EQ(test::readText(path), big);
}

TEST(WriteFileAtomic, AMissingFolderNamesTheFile) {
  test::TempDir dir;
  test::expectError([&] { writeFileAtomic(dir / "no/such/folder/f.bin", std::string("x")); },
                    {(dir / "no/such/folder/f.bin").string(), "cannot create"});
}

}  // namespace
}  // namespace lcpr
