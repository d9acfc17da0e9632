#pragma once
// A full disk for the tests, without privileges: while a FileSizeLimit lives, writing past
// `bytes` into any file of this process fails with EFBIG (RLIMIT_FSIZE), as a write to a full
// disk fails with ENOSPC. SIGXFSZ, which would kill the process, is ignored meanwhile. (Mounting
// a tiny tmpfs would need root, which CI does not have.) Both are restored on destruction. Tests
// run one at a time per process, so no other thread writes meanwhile.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace lcpr::test {

class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t bytes) {
    if (::getrlimit(RLIMIT_FSIZE, &old_) != 0) ADD_FAILURE() << "getrlimit: " << std::strerror(errno);
    old_handler_ = ::signal(SIGXFSZ, SIG_IGN);
    rlimit r = old_;
    r.rlim_cur = old_.rlim_max == RLIM_INFINITY ? bytes : std::min(bytes, old_.rlim_max);
    if (::setrlimit(RLIMIT_FSIZE, &r) != 0) ADD_FAILURE() << "setrlimit: " << std::strerror(errno);
  }
  ~FileSizeLimit() {
    ::setrlimit(RLIMIT_FSIZE, &old_);
    ::signal(SIGXFSZ, old_handler_);
  }
  FileSizeLimit(const FileSizeLimit&) = delete;
  FileSizeLimit& operator=(const FileSizeLimit&) = delete;

 private:
  rlimit old_{};
  sighandler_t old_handler_ = SIG_DFL;
};

}  // namespace lcpr::test
