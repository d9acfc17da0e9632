#include "cli/SignalHandling.hpp"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cstring>

#include "core/StopRequest.hpp"
#include "data/FileBytes.hpp"

namespace lcpr::cli {
namespace {

std::atomic<int> g_stop_points{0};

void writeStderr(const char* text) {
  const std::size_t n = std::strlen(text);
  [[maybe_unused]] const ssize_t w = ::write(STDERR_FILENO, text, n);
}

void onStopSignal(int sig) {
  if (g_stop_points.load() > 0 && stopSignal() == 0) {
    requestStop(sig);  // the command stops at its next safe point and says what it kept
    return;
  }
  removePendingTempFiles();
  writeStderr(
      sig == SIGINT   ? "lcpr: interrupted (SIGINT); files being written were removed, earlier ones kept\n"
      : sig == SIGHUP ? "lcpr: hung up (SIGHUP); files being written were removed, earlier ones kept\n"
                      : "lcpr: terminated (SIGTERM); files being written were removed, earlier ones kept\n");
  ::_exit(128 + sig);
}

}  // namespace

void installSignalHandlers() {
  struct sigaction sa {};
  sa.sa_handler = onStopSignal;
  ::sigemptyset(&sa.sa_mask);
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
    struct sigaction old {};
    // A signal the parent set to be ignored (nohup, a shell's background job) stays ignored.
    if (::sigaction(sig, nullptr, &old) == 0 && old.sa_handler == SIG_IGN) continue;
    ::sigaction(sig, &sa, nullptr);
  }
  ::signal(SIGXFSZ, SIG_IGN);
}

StopPoint::StopPoint() {
  g_stop_points.fetch_add(1);
}

StopPoint::~StopPoint() {
  g_stop_points.fetch_sub(1);
}

}  // namespace lcpr::cli
