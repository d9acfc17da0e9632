// writeFileAtomic (temporary file beside the target, fsync, rename) under a full disk: the
// previous file is intact, no temporary is left, and the error names the file and says so. The
// same for writeFilesAtomic's pieces into several files at once.
// Devices and FIFOs are written in place, never replaced by a regular file; what cannot be
// written is refused with one line.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "core/Error.hpp"
#include "data/FileBytes.hpp"
#include "support/ErrorMatchers.hpp"
#include "support/FileSizeLimit.hpp"
#include "support/NullDevice.hpp"
#include "support/TestEnv.hpp"

namespace lcpr {
namespace {

namespace fs = std::filesystem;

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
    EXPECT_EQ(test::entriesIn(dir.path()), 1u) << "a temporary file was left behind at limit " << limit;
  }
  writeFileAtomic(path, big);
  EXPECT_EQ(test::readText(path), big);
}

TEST(WriteFilesAtomic, ThePiecesGoToEveryFileEachItsOwn) {
  test::TempDir dir;
  fs::create_directory(dir / "sub");
  const std::vector<fs::path> paths{dir / "sub" / "epoch.bin", dir / "last.bin"};
  writeFileAtomic(paths[1], std::string("previous"));
  const std::string a(70000, 'a'), b = "bc", c(1 << 20, 'c');
  writeFilesAtomic(paths, [&](const ByteSink& sink) {
    sink(a.data(), a.size());
    sink(b.data(), 0);  // an empty piece is allowed
    sink(b.data(), b.size());
    sink(c.data(), c.size());
  });
  for (const fs::path& p : paths) {
    EXPECT_EQ(test::readText(p), a + b + c) << p;
    EXPECT_EQ(fs::hard_link_count(p), 1u) << p;
  }
  EXPECT_EQ(test::entriesIn(dir.path()), 2u);  // sub/ and last.bin, no temporary
  EXPECT_EQ(test::entriesIn(dir / "sub"), 1u);
}

TEST(WriteFilesAtomic, AFullDiskReplacesNoneAndNamesTheFile) {
  test::TempDir dir;
  const std::vector<fs::path> paths{dir / "epoch.bin", dir / "last.bin"};
  for (const fs::path& p : paths) writeFileAtomic(p, std::string("previous ") + p.filename().string());
  const std::string piece(1 << 20, 'x');
  int pieces_offered = 0;
  {
    const test::FileSizeLimit full(4096);
    test::expectError(
        [&] {
          writeFilesAtomic(paths, [&](const ByteSink& sink) {
            for (int i = 0; i < 3; ++i, ++pieces_offered) sink(piece.data(), piece.size());
          });
        },
        {paths[0].string(), "write failed (File too large)", "the previous file, if any, is intact"});
  }
  EXPECT_EQ(pieces_offered, 3);  // the producer runs to its end; the sink dropped the rest
  for (const fs::path& p : paths) EXPECT_EQ(test::readText(p), "previous " + p.filename().string());
  EXPECT_EQ(test::entriesIn(dir.path()), 2u) << "a temporary file was left behind";
}

TEST(WriteFilesAtomic, AnErrorOfTheProducerPropagatesAndReplacesNone) {
  test::TempDir dir;
  const std::vector<fs::path> paths{dir / "a.bin", dir / "b.bin"};
  writeFileAtomic(paths[0], std::string("previous"));
  test::expectError(
      [&] {
        writeFilesAtomic(paths, [&](const ByteSink& sink) {
          sink("partial", 7);
          throw Error("the producer failed");
        });
      },
      {"the producer failed"});
  EXPECT_EQ(test::readText(paths[0]), "previous");
  EXPECT_FALSE(fs::exists(paths[1]));
  EXPECT_EQ(test::entriesIn(dir.path()), 1u) << "a temporary file was left behind";
}

TEST(WriteFileAtomic, AMissingFolderNamesTheFile) {
  test::TempDir dir;
  test::expectError([&] { writeFileAtomic(dir / "no/such/folder/f.bin", std::string("x")); },
                    {(dir / "no/such/folder/f.bin").string(), "cannot create"});
}

mode_t modeOf(const fs::path& p) {
  struct stat st {};
  EXPECT_EQ(::lstat(p.c_str(), &st), 0) << p;
  return st.st_mode;
}

TEST(WriteFileAtomic, ACharacterDeviceIsWrittenInPlaceNotReplaced) {
  test::TempDir dir;
  const fs::path dev = test::makeNullDevice(dir.path());
  writeFileAtomic(dev, std::string("descriptors"));
  EXPECT_TRUE(test::isCharacterDevice(dev)) << dev << " was replaced";
  if (dev != "/dev/null") {
    EXPECT_EQ(test::entriesIn(dir.path()), 1u) << "a temporary file was left behind";
  }
}

TEST(WriteFileAtomic, AFifoWithAReaderGetsTheBytesAndStaysAFifo) {
  test::TempDir dir;
  const fs::path fifo = dir / "pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  // No reader: refused at once instead of waiting for one.
  test::expectError([&] { writeFileAtomic(fifo, std::string("x")); }, {fifo.string(), "FIFO has no reader"});
  std::string received;
  std::thread reader([&] {
    const int fd = ::open(fifo.c_str(), O_RDONLY);
    char buf[256];
    for (ssize_t n; (n = ::read(fd, buf, sizeof buf)) > 0;) received.append(buf, static_cast<std::size_t>(n));
    ::close(fd);
  });
  // The reader may not have opened yet: retry the refused write until it has.
  for (int attempt = 0;; ++attempt) {
    try {
      writeFileAtomic(fifo, std::string("through the pipe"));
      break;
    } catch (const Error&) {
      ASSERT_LT(attempt, 2000) << "the reader never opened the FIFO";
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  reader.join();
  EXPECT_EQ(received, "through the pipe");
  EXPECT_TRUE(S_ISFIFO(modeOf(fifo)));
  EXPECT_EQ(test::entriesIn(dir.path()), 1u);
}

TEST(WriteFileAtomic, ASymlinkIsKeptAndItsTargetReplaced) {
  test::TempDir dir;
  writeFileAtomic(dir / "real.json", std::string("old"));
  fs::create_symlink("real.json", dir / "link.json");
  writeFileAtomic(dir / "link.json", std::string("new"));
  EXPECT_TRUE(S_ISLNK(modeOf(dir / "link.json")));
  EXPECT_EQ(test::readText(dir / "real.json"), "new");
  EXPECT_EQ(test::entriesIn(dir.path()), 2u);
}

TEST(WriteFileAtomic, WhatCannotBeWrittenIsRefusedWithOneLine) {
  test::TempDir dir;
  fs::create_directory(dir / "folder");
  test::expectError([&] { writeFileAtomic(dir / "folder", std::string("x")); },
                    {(dir / "folder").string(), "is a directory"});
  fs::create_symlink("missing.json", dir / "dangling");
  test::expectError([&] { writeFileAtomic(dir / "dangling", std::string("x")); },
                    {(dir / "dangling").string(), "symbolic link to a missing file"});
  test::expectError([&] { writeFileAtomic("", std::string("x")); }, {"output path is empty"});
  EXPECT_TRUE(fs::is_directory(dir / "folder"));
  EXPECT_TRUE(fs::is_symlink(dir / "dangling"));
  EXPECT_EQ(test::entriesIn(dir.path()), 2u);
}

TEST(WriteFileAtomic, PendingTemporaryFilesAreRemovedOnRequest) {
  test::TempDir dir;
  const fs::path tmp = dir / "out.bin.tmp.1";
  test::writeText(tmp, "partial");
  {
    const PendingTempFile pending(tmp);
    removePendingTempFiles();  // as the signal handler does
    EXPECT_FALSE(fs::exists(tmp));
  }
  test::writeText(tmp, "kept");  // no longer registered: left alone
  removePendingTempFiles();
  EXPECT_TRUE(fs::exists(tmp));
}

/// The number of a process that has ended (a child that exited and was reaped).
pid_t endedProcess() {
  const pid_t pid = ::fork();
  if (pid == 0) ::_exit(0);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return pid;
}

TEST(WriteFileAtomic, TemporariesOfKilledRunsAreRemovedByTheNextWrite) {
  test::TempDir dir;
  const fs::path out = dir / "results.json";
  const fs::path dead = dir / ("results.json.tmp." + std::to_string(endedProcess()));
  const fs::path dead_folder = dir / ("results.json.tmp." + std::to_string(endedProcess()));
  const fs::path alive = dir / ("results.json.tmp." + std::to_string(::getppid()));
  const fs::path not_ours = dir / "results.json.tmp.draft";
  const fs::path other_target = dir / ("other.json.tmp." + std::to_string(endedProcess()));
  for (const fs::path& p : {dead, alive, not_ours, other_target}) test::writeText(p, "partial");
  fs::create_directory(dead_folder);
  test::writeText(dead_folder / "descriptors.npy", "partial");
  writeFileAtomic(out, std::string("{}"));
  EXPECT_EQ(test::readText(out), "{}");
  EXPECT_FALSE(fs::exists(dead)) << "a killed run's temporary file is still there";
  EXPECT_FALSE(fs::exists(dead_folder)) << "a killed run's staging folder is still there";
  EXPECT_TRUE(fs::exists(alive)) << "the temporary of a running process was removed";
  EXPECT_TRUE(fs::exists(not_ours));
  EXPECT_TRUE(fs::exists(other_target));  // only the temporaries of the file being written
}

}  // namespace
}  // namespace lcpr
