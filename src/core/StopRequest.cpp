#include "core/StopRequest.hpp"

#include <atomic>
#include <csignal>

namespace lcpr {
namespace {

std::atomic<int> g_stop_signal{0};
static_assert(std::atomic<int>::is_always_lock_free, "requestStop must be async-signal-safe");

}  // namespace

void requestStop(int signal) noexcept {
  g_stop_signal.store(signal);
}

int stopSignal() noexcept {
  return g_stop_signal.load();
}

void clearStopRequest() noexcept {
  g_stop_signal.store(0);
}

void throwIfStopRequested(const std::string& what_was_kept) {
  if (const int s = stopSignal(); s != 0) throw Interrupted(s, what_was_kept);
}

std::string signalName(int signal) {
  switch (signal) {
    case SIGINT:
      return "SIGINT";
    case SIGTERM:
      return "SIGTERM";
    case SIGHUP:
      return "SIGHUP";
    default:
      return "signal " + std::to_string(signal);
  }
}

}  // namespace lcpr
