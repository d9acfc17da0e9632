// StagedFolder: a set of output files replaces the previous set as a whole.
#include <gtest/gtest.h>

#include <string>

#include "core/Error.hpp"
#include "data/FileBytes.hpp"
#include "data/StagedFolder.hpp"
#include "support/TestEnv.hpp"

namespace lcpr {
namespace {

namespace fs = std::filesystem;

TEST(StagedFolder, ANewFolderAppearsOnlyOnCommit) {
  test::TempDir dir;
  const fs::path out = dir / "eval";
  {
    StagedFolder staged(out);
    writeFileAtomic(staged.path() / "results.json", std::string("new"));
    EXPECT_FALSE(fs::exists(out));
    staged.commit();
  }
  EXPECT_EQ(test::readText(out / "results.json"), "new");
  EXPECT_EQ(test::entriesIn(dir.path()), 1u);
}

TEST(StagedFolder, AnAbandonedSetLeavesTheOldOneAndNoStagingFolder) {
  test::TempDir dir;
  const fs::path out = dir / "eval";
  fs::create_directory(out);
  test::writeText(out / "results.json", "old");
  {
    StagedFolder staged(out);
    writeFileAtomic(staged.path() / "results.json", std::string("new"));
  }  // not committed: an error or a signal stopped the run
  EXPECT_EQ(test::readText(out / "results.json"), "old");
  EXPECT_EQ(test::entriesIn(dir.path()), 1u);
}

TEST(StagedFolder, CommitReplacesTheOldSetAndKeepsTheUsersFiles) {
  test::TempDir dir;
  const fs::path out = dir / "eval";
  fs::create_directory(out);
  test::writeText(out / "results.json", "old");
  test::writeText(out / "descriptors_old-model.npy", "old extra output");
  test::writeText(out / "notes.txt", "mine");
  StagedFolder staged(out / "");  // a trailing slash names the same folder
  writeFileAtomic(staged.path() / "results.json", std::string("new"));
  staged.commit(
      [](const std::string& name) { return name.rfind("descriptors", 0) == 0 || name == "results.json"; });
  EXPECT_EQ(test::readText(out / "results.json"), "new");
  EXPECT_FALSE(fs::exists(out / "descriptors_old-model.npy")) << "an output of the old set survived";
  EXPECT_EQ(test::readText(out / "notes.txt"), "mine");
  EXPECT_EQ(test::entriesIn(dir.path()), 1u);
}

TEST(StagedFolder, StaleStagingFoldersOfDeadProcessesAreRemoved) {
  test::TempDir dir;
  const fs::path out = dir / "eval";
  // pid 2^22 + 1 is above Linux's largest pid: no such process.
  const fs::path stale = dir / "eval.tmp.4194305";
  fs::create_directory(stale);
  test::writeText(stale / "results.json", "half written");
  const StagedFolder staged(out);
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_TRUE(fs::is_directory(staged.path()));
}

TEST(StagedFolder, AFileWhereTheFolderShouldBeIsAnError) {
  test::TempDir dir;
  test::writeText(dir / "eval", "a file");
  try {
    StagedFolder staged(dir / "eval");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("exists and is not a folder"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace lcpr
