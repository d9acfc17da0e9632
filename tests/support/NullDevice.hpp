#pragma once
// A character device to write outputs onto, for the tests that check a device given as --out is
// written through and never replaced by a regular file.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

namespace lcpr::test {

/// A null device (major 1, minor 3, as /dev/null) made with mknod in `dir`. Making device nodes
/// needs root; without it the system's /dev/null is returned, whose folder such a process cannot
/// write (so even a broken writer could not replace it). Says which on stdout.
inline std::filesystem::path makeNullDevice(const std::filesystem::path& dir) {
  const std::filesystem::path dev = dir / "null-device";
  if (::mknod(dev.c_str(), S_IFCHR | 0666, makedev(1, 3)) == 0) {
    std::printf("[special files] a null device made with mknod: %s\n", dev.c_str());
    return dev;
  }
  EXPECT_TRUE(errno == EPERM || errno == EACCES) << std::strerror(errno);
  EXPECT_NE(::geteuid(), 0u) << "root could not make a device node";
  std::printf("[special files] not root: testing against /dev/null\n");
  return "/dev/null";
}

/// True if `path` is (still) a character device.
inline bool isCharacterDevice(const std::filesystem::path& path) {
  struct stat st {};
  return ::lstat(path.c_str(), &st) == 0 && S_ISCHR(st.st_mode);
}

}  // namespace lcpr::test
